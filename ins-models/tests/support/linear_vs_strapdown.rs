//! The linear error model against the project's own nonlinear [`Strapdown`] mechanization.
//!
//! A reference and a perturbed whole state (`C_B^L`, `v^L`, `C_L^E`, `h`) are integrated by
//! [`Strapdown`] from the same IMU increments, the perturbed one with gyro and accelerometer
//! biases added. Their difference, expressed as psi-angle states, is compared with `Φ δx₀`,
//! `Φ` integrated from the 15-state `F` ([`ErrorModel::dynamics_matrix_written_out`]) along
//! the reference trajectory, in the mechanization's own frame L (geographic, wander or free
//! azimuth).
//!
//! Psi-angle convention (Benson 1975; Savage 2000 §12.2; the crate's `error_model` doc): the
//! computer frame `C` is the local-level frame of the *computed* position, `Ĉ_L^E`.
//! - `ΔR = Ĉ_E^L (r̂ − r)`: the position error **vector** in metres (ECEF difference)
//!   resolved in `C`, not latitude/longitude/height angles;
//! - `δv = v̂^L − Ĉ_E^L C_L^E v^L`: both earth-relative velocities resolved in `C`
//!   (the phi-angle `δv_φ = v̂^L − v^L` compares components in different frames; the two
//!   differ by `e × v`, see `phi_to_psi`);
//! - `ψ`: `Ĉ_B^L = (I − [ψ×]) C_B^C` with `C_B^C = Ĉ_E^L C_L^E C_B^L` the true attitude
//!   resolved in `C`, so `ψ = −rotvec(Ĉ_B^L (C_B^C)ᵀ)` (exact, not only first order);
//!   the phi angle is `φ = ψ + e` with `e` the position angle.

#![allow(dead_code)]

use ins_models::attitude::{Euler, rotation_vector};
use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::error_model::*;
use ins_models::frames::c_local_to_ecef;
use ins_models::mechanization::{ImuIncrement, NavState, Strapdown, gravity_local};
use ins_models::transport_rate::{Azimuth, earth_rate_local, wander_exact};
use nalgebra::{SMatrix, SVector, Vector3};

/// 9 psi-angle states plus gyro and accelerometer biases (random constants).
pub const N: usize = 15;
/// The error-state vector.
pub type State = SVector<f64, N>;

/// A flight to compare on.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Label for the table.
    pub name: &'static str,
    /// Azimuth mode of the mechanization (and of the error model's frame).
    pub azimuth: Azimuth,
    /// Start latitude, longitude \[deg\], height \[m\].
    pub start: [f64; 3],
    /// Initial wander angle \[rad\] (0 for geographic).
    pub alpha: f64,
    /// Ground speed \[m/s\] and true heading \[deg\] at the start.
    pub speed: f64,
    /// True heading \[deg\].
    pub heading_deg: f64,
    /// Amplitude of the yaw-rate weave \[rad/s\] (period 300 s, zero mean).
    pub weave: f64,
}

/// The four flights of the book's table.
pub fn cases() -> [Case; 4] {
    [
        Case {
            name: "geographic, 45° N",
            azimuth: Azimuth::Geographic,
            start: [45.0, 10.0, 3000.0],
            alpha: 0.0,
            speed: 200.0,
            heading_deg: 60.0,
            weave: 0.01,
        },
        Case {
            name: "wander azimuth, 45° N",
            azimuth: Azimuth::WanderAzimuth,
            start: [45.0, 10.0, 3000.0],
            alpha: 0.7,
            speed: 200.0,
            heading_deg: 60.0,
            weave: 0.01,
        },
        Case {
            name: "free azimuth, 45° N",
            azimuth: Azimuth::FreeAzimuth,
            start: [45.0, 10.0, 3000.0],
            alpha: -0.4,
            speed: 200.0,
            heading_deg: 60.0,
            weave: 0.01,
        },
        Case {
            name: "wander azimuth, over the pole",
            azimuth: Azimuth::WanderAzimuth,
            start: [89.0, 30.0, 3000.0],
            alpha: 0.3,
            speed: 250.0,
            heading_deg: 0.5,
            weave: 0.002,
        },
    ]
}

/// The psi-angle states of `est` against `truth` (the module doc's definitions).
pub fn psi_errors(truth: &NavState, est: &NavState) -> SVector<f64, 9> {
    let c_e_c = est.c_l_e.transpose(); // Ĉ_E^L
    let dr = c_e_c * (est.position_ecef() - truth.position_ecef());
    let to_c = c_e_c * truth.c_l_e; // C_L^C
    let dv = est.v_l - to_c * truth.v_l;
    let psi = -rotation_vector(&(est.c_b_l * (to_c * truth.c_b_l).transpose()));
    SVector::<f64, 9>::from_iterator(dr.iter().chain(dv.iter()).chain(psi.iter()).copied())
}

/// A perturbed state whose psi-angle errors are approximately `dx` (exactly measured
/// afterwards by [`psi_errors`]).
pub fn perturb(truth: &NavState, dx: &SVector<f64, 9>) -> NavState {
    let (lat, lon, alpha) = truth.lat_lon_wander();
    let dr_g = truth.c_l_g() * Vector3::new(dx[0], dx[1], dx[2]);
    let h = truth.h;
    let lat_hat = lat + dr_g[1] / (meridian_radius(lat) + h);
    let lon_hat = lon + dr_g[0] / ((prime_vertical_radius(lat) + h) * lat.cos());
    let c_l_e_hat = *c_local_to_ecef(lat_hat, lon_hat, alpha).matrix();
    let to_c = c_l_e_hat.transpose() * truth.c_l_e;
    let psi = Vector3::new(dx[6], dx[7], dx[8]);
    NavState {
        c_b_l: ins_models::attitude::rotation_matrix(&(-psi)) * to_c * truth.c_b_l,
        v_l: to_c * truth.v_l + Vector3::new(dx[3], dx[4], dx[5]),
        c_l_e: c_l_e_hat,
        h: h + dr_g[2],
    }
}

/// The reference trajectory's IMU: level flight that holds its velocity in L, with a
/// slow zero-mean weave in yaw and a slow along-track speed oscillation, so that `f × ψ` and the
/// transport rate change along the way. Rates at the reference state `x`, time `t`.
pub fn imu_at(x: &NavState, case: &Case, t: f64, dt: f64) -> ImuIncrement {
    let azimuth = case.azimuth;
    let w_ie = earth_rate_local(&x.c_l_e);
    let w_el = wander_exact(azimuth, &x.c_l_e, x.h, &x.v_l);
    let g = gravity_local(&x.c_l_e, x.h);
    let c_l_b = x.c_b_l.transpose();
    let weave = case.weave * (2.0 * std::f64::consts::PI * t / 300.0).cos();
    let surge = 0.5 * (2.0 * std::f64::consts::PI * t / 200.0).cos();
    let omega = c_l_b * (w_ie + w_el) + Vector3::new(0.0, 0.0, weave);
    let f = c_l_b * (-g + (w_ie * 2.0 + w_el).cross(&x.v_l)) + Vector3::new(surge, 0.0, 0.0);
    ImuIncrement::from_rates(&omega, &f, dt)
}

/// The start of a case as a mechanization state.
pub fn start(case: &Case) -> NavState {
    let [lat, lon, h] = case.start;
    let psi = case.heading_deg.to_radians();
    let v_enu = Vector3::new(psi.sin(), psi.cos(), 0.0) * case.speed;
    NavState::from_geodetic(
        lat.to_radians(),
        lon.to_radians(),
        h,
        case.alpha,
        &v_enu,
        &Euler::new(0.0, 0.0, psi),
    )
}

/// The initial error of the comparison, times `scale`: 30 m, 0.3 m/s, 0.2 mrad tilt,
/// 1 mrad heading, gyro bias 0.01°/h-class ×10, accelerometer bias 100 µg-class ×5.
pub fn initial_error(scale: f64) -> State {
    let v = [
        30.0, -20.0, 5.0, 0.3, -0.2, 0.05, 2e-4, -1.5e-4, 1e-3, 5e-7, -3e-7, 4e-7, 5e-4, -4e-4,
        3e-4,
    ];
    State::from_column_slice(&v) * scale
}

/// One comparison: nonlinear psi-angle difference and `Φ δx₀` at each of `horizons`.
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// Nonlinear difference (9 psi states; the bias states are constant and exact).
    pub nonlinear: SVector<f64, 9>,
    /// Linear prediction `Φ δx₀` (first 9 states).
    pub linear: SVector<f64, 9>,
    /// Highest latitude of the reference so far \[deg\].
    pub max_lat_deg: f64,
    /// Largest norm of each block of the nonlinear difference so far (the misfit's scale:
    /// a block passing through zero would make a plain relative error meaningless).
    pub peak: [f64; 6],
}

const BLOCKS: [(usize, usize); 6] = [(0, 2), (2, 1), (3, 2), (5, 1), (6, 2), (8, 1)];

fn block_norms(x: &SVector<f64, 9>) -> [f64; 6] {
    BLOCKS.map(|(i, n)| x.rows(i, n).norm())
}

fn model() -> FifteenStateModel {
    let rc = StochasticModel::RandomConstant;
    FifteenStateModel::with_biases(WhiteNoise::default(), rc, rc).unwrap()
}

/// Flies `case` at IMU interval `dt` with initial error `initial_error(scale)` and reports
/// at each horizon (seconds, ascending).
pub fn compare(case: &Case, scale: f64, dt: f64, horizons: &[f64]) -> Vec<Sample> {
    let model = model();
    let x0 = start(case);
    let dx = initial_error(scale);
    let est0 = perturb(&x0, &dx.fixed_rows::<9>(0).into_owned());
    let mut dx0 = dx;
    dx0.fixed_rows_mut::<9>(0)
        .copy_from(&psi_errors(&x0, &est0));
    let b_g = Vector3::new(dx[9], dx[10], dx[11]);
    let b_a = Vector3::new(dx[12], dx[13], dx[14]);
    let mut reference = Strapdown::new(x0, case.azimuth);
    let mut perturbed = Strapdown::new(est0, case.azimuth);
    let mut phi = SMatrix::<f64, N, N>::identity();
    let eye = SMatrix::<f64, N, N>::identity();
    let mut out = Vec::new();
    let mut next = 0;
    let mut max_lat = f64::MIN;
    let mut peak = [0.0f64; 6];
    let steps = (horizons.last().copied().unwrap_or(0.0) / dt).round() as usize;
    let mut imu = imu_at(&x0, case, 0.0, dt);
    let nav_of = |x: &NavState, imu: &ImuIncrement| {
        NavPoint::from_nav_state(x, case.azimuth, imu.dv / imu.dt, imu.dtheta / imu.dt)
    };
    let mut f_start = model.dynamics_matrix_written_out(&nav_of(&x0, &imu));
    for k in 1..=steps {
        let t = k as f64 * dt;
        let mut errored = imu;
        errored.dtheta += b_g * dt;
        errored.dv += b_a * dt;
        reference.step(&imu, None).unwrap();
        perturbed.step(&errored, None).unwrap();
        // Φ over the step: second-order series of the mean of F at both ends
        let f_end = model.dynamics_matrix_written_out(&nav_of(&reference.state, &imu));
        let a = (f_start + f_end) * (0.5 * dt);
        phi = (eye + a + a * a * 0.5) * phi;
        imu = imu_at(&reference.state, case, t, dt);
        f_start = model.dynamics_matrix_written_out(&nav_of(&reference.state, &imu));
        max_lat = max_lat.max(reference.state.lat_lon_wander().0.to_degrees());
        let now = block_norms(&psi_errors(&reference.state, &perturbed.state));
        for (p, n) in peak.iter_mut().zip(now) {
            *p = p.max(n);
        }
        while next < horizons.len() && (t - horizons[next]).abs() < 0.5 * dt {
            let lin = phi * dx0;
            out.push(Sample {
                t,
                nonlinear: psi_errors(&reference.state, &perturbed.state),
                linear: lin.fixed_rows::<9>(0).into_owned(),
                max_lat_deg: max_lat,
                peak,
            });
            next += 1;
        }
    }
    out
}

/// Misfit `|nonlinear − linear|` per block relative to the block's largest nonlinear norm
/// so far: horizontal position, height, horizontal velocity, vertical velocity, tilt,
/// heading (ψ_U).
pub fn misfits(s: &Sample) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (k, &(i, n)) in BLOCKS.iter().enumerate() {
        out[k] = (s.nonlinear.rows(i, n) - s.linear.rows(i, n)).norm() / s.peak[k];
    }
    out
}
