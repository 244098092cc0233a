//! A small error-state filter harness for the aids: truth from the `ins-models` simulator,
//! the INS error model (9/15/21 states) with the aids' appended blocks, and an
//! `estimation-core` Kalman filter (Joseph form).
//!
//! One run is a Monte Carlo sample of the *linearized* system the filter assumes:
//!
//! - the true INS error `δx_I` starts from `N(0, P₀)` and evolves by `δx_I ← Φ δx_I + w`,
//!   `w ~ N(0, Q_d)`, with `Φ`, `Q_d` by Van Loan from `F`, `Q_c` of the error model at the
//!   truth (eqs. (25)–(27) with the instrument blocks);
//! - the true values of the aids' own states are those the sensor simulators of
//!   [`aiding_models::simulate`] inject and propagate (exact discrete Gauss–Markov);
//! - the computed INS state is the truth displaced by `δx_I` (`Â = A + δA`, eq. (18);
//!   `Ĉ_B^L = exp(−[ψ×]) C_B^L`), and each aid is built from it exactly as the engine
//!   builds it; the measurement comes from the truth through the sensor simulator, so the
//!   innovations carry every nonlinearity of the aid's model.
//!
//! The filter runs open loop (`δx̂` is kept, not fed back): innovation
//! `ν = z − h(δx̂)` and `H = ∂h/∂δx` at `δx̂`. What it tests is whether the aids' models,
//! Jacobians, appended dynamics and simulators agree with one another and with the error
//! model — a wrong sign, a missing term or an inconsistent `Q_c` shows up in NEES and NIS.

use aiding_models::{Aid, AppendedDynamics, ErrorStateIndex};
use estimation_core::filter::{Filter, Gate, Joseph, Kalman, chi_square_quantile};
use estimation_core::jacobian::measurement_jacobian;
use estimation_core::model::{ContinuousLinear, Measurement};
use estimation_core::random::SplitMix64;
use ins_models::attitude::rotation_matrix;
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::error_model::{ErrorModel, NavPoint};
use ins_models::simulator::{InitialState, Segment, TruthSample};
use nalgebra::{Const, DMatrix, DVector, Matrix3, SMatrix, SVector, SymmetricEigen, Vector3};

/// The truth every `dt` seconds along a trajectory of segments.
pub fn truth(initial: InitialState, segments: &[Segment], dt: f64) -> Vec<TruthSample> {
    let traj = ins_models::simulator::Trajectory::new(initial, segments).expect("trajectory");
    let mut sim = ins_models::simulator::ImuSimulator::new(traj, dt, 10).expect("simulator");
    let mut out = vec![sim.truth()];
    for _ in 0..sim.len() {
        out.push(sim.advance().1);
    }
    out
}

/// The computed (INS) state at one epoch: the truth displaced by the true INS error.
#[derive(Debug, Clone, Copy)]
pub struct Computed {
    /// Latitude, longitude \[rad\], height \[m\].
    pub geodetic: Vector3<f64>,
    /// Velocity ENU \[m/s\].
    pub velocity_enu: Vector3<f64>,
    /// `Ĉ_B^L`.
    pub c_b_l: Matrix3<f64>,
    /// Corrected gyro output `ω̂_IB^B` \[rad/s\].
    pub omega_ib_b: Vector3<f64>,
}

/// `Φ`, `Q_d` of every step and the factor `L` (`L Lᵀ = Q_d`, INS block) to sample `w`.
pub struct Plan<const NI: usize, const N: usize> {
    /// The truth at each epoch.
    pub truth: Vec<TruthSample>,
    /// Where the INS blocks sit.
    pub index: ErrorStateIndex,
    dt: f64,
    steps: Vec<(SMatrix<f64, N, N>, SMatrix<f64, N, N>, SMatrix<f64, NI, NI>)>,
}

impl<const NI: usize, const N: usize> Plan<NI, N> {
    /// Discretizes the INS model with the aids' blocks (placed after the INS states in the
    /// given order) along the truth (epochs `dt` apart).
    pub fn new(
        model: &ErrorModel<NI>,
        aids: &[AppendedDynamics],
        truth: Vec<TruthSample>,
        dt: f64,
    ) -> Self {
        let total: usize = aids.iter().map(AppendedDynamics::dim).sum();
        assert_eq!(NI + total, N, "state count: INS {NI} + aids {total} != {N}");
        let mut steps = Vec::with_capacity(truth.len());
        for t in &truth {
            let c = t.euler.to_dcm_enu();
            let nav = NavPoint::wgs84(t.lat, t.h, t.v_enu, c, t.f_b, t.omega_ib_b);
            let ins = model.continuous(&nav);
            let mut f = SMatrix::<f64, N, N>::zeros();
            let mut qc = SMatrix::<f64, N, N>::zeros();
            f.fixed_view_mut::<NI, NI>(0, 0).copy_from(&ins.f);
            qc.fixed_view_mut::<NI, NI>(0, 0).copy_from(&ins.qc);
            let mut at = NI;
            for a in aids {
                let n = a.dim();
                f.view_mut((at, at), (n, n)).copy_from(&a.f);
                qc.view_mut((at, at), (n, n)).copy_from(&a.qc);
                at += n;
            }
            let sys = ContinuousLinear {
                f,
                g: SMatrix::<f64, N, N>::identity(),
                qc,
            };
            let (phi, qd) = sys.discretize(dt).expect("Van Loan");
            // Q_d = V Λ Vᵀ, L = V Λ^½ (Q_d is only semi-definite with random constants)
            let e = SymmetricEigen::new(DMatrix::from_fn(NI, NI, |i, j| qd[(i, j)]));
            let root = e.eigenvalues.map(|l| l.max(0.0).sqrt());
            let l_dyn = &e.eigenvectors * DMatrix::from_diagonal(&root);
            let l = SMatrix::<f64, NI, NI>::from_fn(|i, j| l_dyn[(i, j)]);
            steps.push((phi, qd, l));
        }
        Self {
            index: ErrorStateIndex::from_layout(model.layout()).expect("layout"),
            truth,
            dt,
            steps,
        }
    }

    /// Seconds between epochs.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// A run: true INS error drawn from `N(0, diag(sd²))` (INS part of `sd`), the filter at
    /// `δx̂ = 0`, `P₀ = diag(sd²)`.
    pub fn start(&self, sd: &SVector<f64, N>, seed: u64) -> Run<'_, NI, N> {
        let mut rng = SplitMix64::new(seed);
        let x_true =
            SVector::<f64, N>::from_fn(|i, _| if i < NI { sd[i] * rng.normal() } else { 0.0 });
        let p0 = SMatrix::<f64, N, N>::from_diagonal(&sd.component_mul(sd));
        Run {
            plan: self,
            x_true,
            filter: Kalman::new(SVector::zeros(), p0, Joseph).expect("P0"),
            rng,
            k: 0,
        }
    }
}

/// One Monte Carlo run of a [`Plan`].
pub struct Run<'a, const NI: usize, const N: usize> {
    plan: &'a Plan<NI, N>,
    /// The true error state (INS part propagated here, aid part set from the sensors).
    pub x_true: SVector<f64, N>,
    /// The filter.
    pub filter: Kalman<f64, Const<N>, Joseph>,
    rng: SplitMix64,
    k: usize,
}

impl<const NI: usize, const N: usize> Run<'_, NI, N> {
    /// The current epoch.
    pub fn epoch(&self) -> usize {
        self.k
    }

    /// The truth at the current epoch.
    pub fn truth(&self) -> &TruthSample {
        &self.plan.truth[self.k]
    }

    /// Whether another epoch follows.
    pub fn has_next(&self) -> bool {
        self.k + 1 < self.plan.truth.len()
    }

    /// To the next epoch: true INS error `Φ δx + w`, filter time update.
    pub fn propagate(&mut self) {
        let (phi, qd, l) = &self.plan.steps[self.k];
        let w = l * SVector::<f64, NI>::from_fn(|_, _| self.rng.normal());
        let next = phi * self.x_true;
        self.x_true
            .fixed_rows_mut::<NI>(0)
            .copy_from(&(next.fixed_rows::<NI>(0) + w));
        let x_pred = phi * self.filter.state();
        self.filter.propagate(x_pred, phi, qd).expect("propagate");
        self.k += 1;
    }

    /// Sets the true values of an aid's states (from its sensor simulator).
    pub fn set_true_states(&mut self, offset: usize, values: &DVector<f64>) {
        for (i, v) in values.iter().enumerate() {
            self.x_true[offset + i] = *v;
        }
    }

    /// The computed INS state: `ΔR`, `δv`, `ψ` of the true error applied to the truth, and
    /// the gyro output that the bias / scale-factor states make (`ω̂ = (ω + b) ⊘ (1 − k)`,
    /// the inverse of `ω = ω̂ − b − k ⊙ ω̂`).
    pub fn computed(&self) -> Computed {
        let t = self.truth();
        let x = &self.x_true;
        let i = &self.plan.index;
        let v3 = |k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        let dr = v3(i.position);
        let m = meridian_radius(t.lat) + t.h;
        let n = prime_vertical_radius(t.lat) + t.h;
        let geodetic = Vector3::new(
            t.lat + dr[1] / m,
            t.lon + dr[0] / (n * t.lat.cos()),
            t.h + dr[2],
        );
        let bias = i.gyro_bias.map_or(Vector3::zeros(), v3);
        let scale = i.gyro_scale_factor.map_or(Vector3::zeros(), v3);
        Computed {
            geodetic,
            velocity_enu: t.v_enu + v3(i.velocity),
            c_b_l: rotation_matrix(&(-v3(i.attitude))) * t.euler.to_dcm_enu(),
            omega_ib_b: (t.omega_ib_b + bias).component_div(&(Vector3::repeat(1.0) - scale)),
        }
    }

    /// Updates with `aid` (innovation `z − h(δx̂)`, `H` at `δx̂`, no gate); returns the NIS.
    pub fn update<A, const M: usize>(&mut self, aid: &A) -> f64
    where
        A: Measurement<N, M> + Aid<M>,
    {
        let (predicted, h) = measurement_jacobian(aid, self.filter.state());
        let nu = aid.residual(&aid.measured(), &predicted);
        let report = self
            .filter
            .correct(&nu, &h, &aid.noise_covariance(), Gate::None)
            .expect("update");
        report.nis
    }

    /// Estimation error `δx − δx̂`.
    pub fn error(&self) -> SVector<f64, N> {
        self.x_true - self.filter.state()
    }

    /// NEES `eᵀ P⁻¹ e` of the whole state.
    pub fn nees(&self) -> f64 {
        let e = self.error();
        let p = self.filter.covariance_ref();
        let chol = p.cholesky().expect("P positive definite");
        e.dot(&chol.solve(&e))
    }

    /// Standard deviation of state `i`.
    pub fn sigma(&self, i: usize) -> f64 {
        self.filter.covariance_ref()[(i, i)].sqrt()
    }
}

/// The two-sided `probability` band of the average of `runs` independent χ²(`dof`)
/// values: `χ²_{R·dof}((1−p)/2)/R`, `χ²_{R·dof}((1+p)/2)/R` (Bar-Shalom et al. 2001,
/// §5.4.2).
pub fn chi_square_band(dof: usize, runs: usize, probability: f64) -> (f64, f64) {
    let n = dof * runs;
    let tail = 0.5 * (1.0 - probability);
    let lo = chi_square_quantile(tail, n).expect("quantile") / runs as f64;
    let hi = chi_square_quantile(1.0 - tail, n).expect("quantile") / runs as f64;
    (lo, hi)
}

/// The receiver of the harness's scenarios: lever arm (0.5, 0.2, −1) m, position σ
/// (0.5, 0.5, 1) m, velocity σ (0.05, 0.05, 0.1) m/s.
pub fn receiver(seed: u64) -> aiding_models::simulate::GnssReceiver {
    aiding_models::simulate::GnssReceiver::new(
        Vector3::new(0.5, 0.2, -1.0),
        Vector3::new(0.5, 0.5, 1.0),
        Vector3::new(0.05, 0.05, 0.1),
        seed,
    )
}

/// The start of the simulated flight: 30.5° N, 114.3° E, 500 m, 50 m/s heading 10°.
pub fn flight_start() -> InitialState {
    InitialState {
        lat_deg: 30.5,
        lon_deg: 114.3,
        height_m: 500.0,
        speed_m_s: 50.0,
        heading_deg: 10.0,
        flight_path_deg: 0.0,
    }
}

/// The segments of the simulated flight, about 4 minutes: cruise, turns both ways, speed
/// changes and a climb and descent (every error state the aids bring is excited except a
/// Doppler boresight about the velocity axis).
pub fn flight_segments() -> Vec<Segment> {
    let turn = |d: f64, deg: f64| Segment::Turn {
        duration_s: d,
        heading_change_deg: deg,
    };
    let speed = |d: f64, dv: f64| Segment::Accelerate {
        duration_s: d,
        speed_change_m_s: dv,
    };
    let climb = |d: f64, deg: f64| Segment::Climb {
        duration_s: d,
        flight_path_change_deg: deg,
    };
    vec![
        Segment::Cruise { duration_s: 20.0 },
        turn(20.0, 90.0),
        speed(20.0, 25.0),
        turn(30.0, -180.0),
        climb(10.0, 5.0),
        Segment::Cruise { duration_s: 20.0 },
        climb(10.0, -5.0),
        speed(20.0, -35.0),
        turn(20.0, 120.0),
        Segment::Cruise { duration_s: 20.0 },
        speed(20.0, 20.0),
        turn(20.0, -60.0),
    ]
}

/// The simulated flight ([`flight_segments`]) at `dt` epochs.
pub fn flight(dt: f64) -> Vec<TruthSample> {
    truth(flight_start(), &flight_segments(), dt)
}

/// GNSS position and velocity updates at the current epoch from the receiver (aids built
/// from the computed state as the engine builds them); returns their NIS.
pub fn gnss_updates<const NI: usize, const N: usize>(
    run: &mut Run<'_, NI, N>,
    receiver: &mut aiding_models::simulate::GnssReceiver,
) -> (f64, f64) {
    let c = run.computed();
    let t = *run.truth();
    let index = run.plan.index;
    let p = aiding_models::GnssPosition {
        ins_geodetic: c.geodetic,
        c_b_l: c.c_b_l,
        lever_arm_b: receiver.lever_arm_b,
        fix_geodetic: receiver.position(&t),
        sigma_enu: receiver.sigma_position_enu,
        index,
    };
    let v = aiding_models::GnssVelocity {
        ins_latitude: c.geodetic[0],
        ins_velocity_enu: c.velocity_enu,
        c_b_l: c.c_b_l,
        omega_ib_b: c.omega_ib_b,
        lever_arm_b: receiver.lever_arm_b,
        velocity_enu: receiver.velocity(&t),
        sigma_enu: receiver.sigma_velocity_enu,
        index,
    };
    (run.update(&p), run.update(&v))
}

/// Standard deviations of the INS states for `P₀` (tactical grade after a coarse start):
/// position 1 m, velocity 0.1 m/s, level 1 mrad, heading 3 mrad, gyro bias 1e-5 rad/s,
/// accelerometer bias 1e-3 m/s², scale factors 1e-4.
pub fn ins_sigma(i: usize) -> f64 {
    match i {
        0..3 => 1.0,
        3..6 => 0.1,
        6 | 7 => 1e-3,
        8 => 3e-3,
        9..12 => 1e-5,
        12..15 => 1e-3,
        _ => 1e-4,
    }
}

/// The INS error model of the harness: `NI` = 15 (biases) or 21 (and scale factors), all
/// random constants, with tactical white noise (ARW 0.1°/√h, VRW 0.05 (m/s)/√h).
pub fn ins_model<const NI: usize>() -> ErrorModel<NI> {
    use ins_models::error_model::{Augmentation, StochasticModel, WhiteNoise};
    let noise = WhiteNoise {
        accel_vrw: 0.05 / 60.0,
        gyro_arw: 0.1f64.to_radians() / 60.0,
    };
    let rc = Some(StochasticModel::RandomConstant);
    let mut aug = Augmentation {
        gyro_bias: rc,
        accel_bias: rc,
        ..Augmentation::default()
    };
    if NI == 21 {
        aug.gyro_scale_factor = rc;
        aug.accel_scale_factor = rc;
    }
    ErrorModel::new(aug, noise).expect("model")
}

/// A Doppler aid (one scale factor, nominal mounting `I`) with its fixed parts: lever arm
/// `l^B`, noise σ and error models, its appended states from index `states`; the INS
/// fields and the reading are filled in per update.
pub fn doppler_template(
    lever_arm_b: Vector3<f64>,
    sigma_s: Vector3<f64>,
    errors: aiding_models::DopplerErrors,
    states: usize,
) -> aiding_models::DopplerVelocity<1> {
    aiding_models::DopplerVelocity {
        ins_latitude: 0.0,
        ins_velocity_enu: Vector3::zeros(),
        c_b_l: Matrix3::identity(),
        omega_ib_b: Vector3::zeros(),
        lever_arm_b,
        c_b_s: Matrix3::identity(),
        velocity_s: Vector3::zeros(),
        sigma_s,
        index: ErrorStateIndex::NINE,
        states,
        errors,
    }
}
