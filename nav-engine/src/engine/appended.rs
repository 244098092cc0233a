//! The states a run appends after the INS error states: the receiver clock (tightly
//! coupled) and the error states of the configured sensors (Doppler bias, scale factor and
//! boresight; barometer bias; heading bias), each block with the stochastic model its aid
//! declares ([`Aid::appended_dynamics`]).
//!
//! Layout of an `A`-state [`AugmentedEngine`](super::AugmentedEngine) with `N` INS states:
//!
//! ```text
//! 0 … N−1     INS (position, velocity, attitude, instrument errors)
//! N …         clock bias, drift            (if tightly coupled)
//!   …         Doppler b (3), k (K), μ (3)  (if a Doppler sensor is configured)
//!   …         barometer bias               (if a barometer is configured)
//!   …         heading bias                 (if a heading sensor with a bias is configured)
//!   … A−1     unused: zero, zero variance, Φ = I, Q = 0 (the engine's fixed size)
//! ```
//!
//! Closed loop: each appended state keeps a total estimate `x̂_a`; an accepted update adds
//! its error estimate `δx̂_a` and resets it, as for the instrument corrections. The aids are
//! linearized at `δx = 0` with their measurement first corrected by the estimates (see
//! [`super::AugmentedEngine`]).

use super::settings::EngineSettings;
use aiding_models::{
    Aid, AppendedDynamics, Barometer, Constellation, DopplerErrors, DopplerVelocity,
    ErrorStateIndex, Heading, ReceiverClock,
};
use ins_models::error_model::StochasticModel;
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

/// The receiver clock of a tightly coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClockSettings {
    /// The receiver oscillator (its h₀, h₋₂).
    pub clock: ReceiverClock,
    /// Initial clock bias \[m\] and drift \[m/s\] estimates.
    pub initial: Vector2<f64>,
    /// Their standard deviations.
    pub initial_sigma: Vector2<f64>,
    /// Pseudorange standard deviation \[m\].
    pub sigma_pseudorange: f64,
    /// Pseudorange-rate standard deviation \[m/s\].
    pub sigma_pseudorange_rate: f64,
    /// The satellites' orbits (`None`: given to each update by the caller).
    pub constellation: Option<Constellation>,
}

/// A Doppler velocity sensor (radar, DVL) and its error states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerSettings {
    /// Sensor lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Nominal mounting `C_B^S` (body to sensor axes).
    pub c_b_s: Matrix3<f64>,
    /// Measurement standard deviations, sensor axes \[m/s\].
    pub sigma: Vector3<f64>,
    /// Scale-factor states: 1 (common to the three axes) or 3 (one per axis).
    pub scale_factors: usize,
    /// Stochastic models of bias, scale factor and boresight.
    pub errors: DopplerErrors,
    /// Initial standard deviations of bias \[m/s\], scale factor \[–\], boresight \[rad\].
    pub initial_sigma: Vector3<f64>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

/// A barometric altimeter and its bias state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarometerSettings {
    /// Pressure-port lever arm from the IMU, body axes \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// Measurement standard deviation \[m\].
    pub sigma: f64,
    /// Stochastic model of the bias.
    pub bias: StochasticModel,
    /// Initial standard deviation of the bias \[m\].
    pub initial_sigma: f64,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

/// A heading sensor (compass) and its optional bias state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingSettings {
    /// Measurement standard deviation \[rad\].
    pub sigma: f64,
    /// Stochastic model of the bias, and its initial standard deviation \[rad\] (`None`: no
    /// bias state).
    pub bias: Option<(StochasticModel, f64)>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
}

/// Everything an [`AugmentedEngine`](super::AugmentedEngine) is told.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedSettings {
    /// Filter form, covariance interval, lever arm, GNSS gating, NHC, ZUPT.
    pub engine: EngineSettings,
    /// The receiver clock (tightly coupled), if any.
    pub clock: Option<ClockSettings>,
    /// A Doppler sensor, if any.
    pub doppler: Option<DopplerSettings>,
    /// A barometer, if any.
    pub barometer: Option<BarometerSettings>,
    /// A heading sensor, if any.
    pub heading: Option<HeadingSettings>,
}

/// Where each appended block starts in the error state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AppendedLayout {
    /// Clock bias, drift.
    pub clock: Option<usize>,
    /// Doppler bias (3), then scale factor (K), then boresight (3).
    pub doppler: Option<usize>,
    /// Barometer bias.
    pub barometer: Option<usize>,
    /// Heading bias.
    pub heading: Option<usize>,
    /// One past the last appended state used.
    pub end: usize,
}

/// A template of the Doppler aid for its appended blocks (names, dynamics).
pub(crate) fn doppler_template<const K: usize>(d: &DopplerSettings) -> DopplerVelocity<K> {
    DopplerVelocity {
        ins_latitude: 0.0,
        ins_velocity_enu: Vector3::zeros(),
        c_b_l: Matrix3::identity(),
        omega_ib_b: Vector3::zeros(),
        lever_arm_b: d.lever_arm_b,
        c_b_s: d.c_b_s,
        velocity_s: Vector3::zeros(),
        sigma_s: d.sigma,
        index: ErrorStateIndex::NINE,
        states: 0,
        errors: d.errors,
    }
}

/// A template of the barometer aid.
pub(crate) fn barometer_template(b: &BarometerSettings) -> Barometer {
    Barometer {
        ins_height: 0.0,
        c_b_l: Matrix3::identity(),
        lever_arm_b: b.lever_arm_b,
        height: 0.0,
        sigma: b.sigma,
        index: ErrorStateIndex::NINE,
        state: 0,
        bias: b.bias,
    }
}

/// A template of the heading aid with a bias state.
pub(crate) fn heading_template(bias: StochasticModel, sigma: f64) -> Heading<true> {
    Heading {
        c_b_l: Matrix3::identity(),
        heading: 0.0,
        sigma,
        index: ErrorStateIndex::NINE,
        state: 0,
        bias,
    }
}

/// One appended block: name, component names, dynamics and initial standard deviations.
pub(crate) struct Block {
    pub names: Vec<String>,
    pub dynamics: AppendedDynamics,
    pub sigma: Vec<f64>,
}

fn block_of<const M: usize, T: Aid<M>>(aid: &T, sigma: Vec<f64>) -> Block {
    let names = T::appended_states()
        .iter()
        .flat_map(|(_, components)| components.iter().map(|c| (*c).to_string()))
        .collect();
    Block {
        names,
        dynamics: aid.appended_dynamics(),
        sigma,
    }
}

impl AugmentedSettings {
    /// The appended blocks in layout order, starting at state `n`, and their layout.
    pub(crate) fn blocks(&self, n: usize) -> (AppendedLayout, Vec<Block>) {
        let mut layout = AppendedLayout::default();
        let mut blocks = Vec::new();
        let mut at = n;
        let mut place = |slot: &mut Option<usize>, block: Block| {
            *slot = Some(at);
            at += block.sigma.len();
            blocks.push(block);
        };
        if let Some(c) = &self.clock {
            let f = c.clock.dynamics_matrix();
            let q = c.clock.noise_density();
            place(
                &mut layout.clock,
                Block {
                    names: vec!["clock_bias".into(), "clock_drift".into()],
                    dynamics: AppendedDynamics::new(
                        DMatrix::from_fn(2, 2, |i, j| f[(i, j)]),
                        DMatrix::from_fn(2, 2, |i, j| q[(i, j)]),
                    ),
                    sigma: vec![c.initial_sigma[0], c.initial_sigma[1]],
                },
            );
        }
        if let Some(d) = &self.doppler {
            let s = d.initial_sigma;
            let k = if d.scale_factors == 1 { 1 } else { 3 };
            let mut sigma = vec![s[0]; 3];
            sigma.extend(std::iter::repeat_n(s[1], k));
            sigma.extend([s[2]; 3]);
            let block = if k == 1 {
                block_of::<3, _>(&doppler_template::<1>(d), sigma)
            } else {
                block_of::<3, _>(&doppler_template::<3>(d), sigma)
            };
            place(&mut layout.doppler, block);
        }
        if let Some(b) = &self.barometer {
            place(
                &mut layout.barometer,
                block_of::<1, _>(&barometer_template(b), vec![b.initial_sigma]),
            );
        }
        if let Some(h) = &self.heading
            && let Some((model, sigma)) = h.bias
        {
            place(
                &mut layout.heading,
                block_of::<1, _>(&heading_template(model, h.sigma), vec![sigma]),
            );
        }
        layout.end = at;
        (layout, blocks)
    }
}

/// The block-diagonal continuous dynamics of the blocks, padded with zeros to `p` states.
pub(crate) fn stacked_dynamics(blocks: &[Block], p: usize) -> AppendedDynamics {
    let mut f = DMatrix::zeros(p, p);
    let mut qc = DMatrix::zeros(p, p);
    let mut at = 0;
    for b in blocks {
        let d = b.dynamics.dim();
        f.view_mut((at, at), (d, d)).copy_from(&b.dynamics.f);
        qc.view_mut((at, at), (d, d)).copy_from(&b.dynamics.qc);
        at += d;
    }
    AppendedDynamics::new(f, qc)
}

/// Van Loan's discretization of `ẋ = F x + w`, `E[w wᵀ] = Q_c δ(t)` over `dt` (Van Loan
/// 1978; Brown & Hwang 2012, §3.9): with `M = [[−F, Q_c], [0, Fᵀ]] dt` and
/// `e^M = [[·, E₁₂], [0, E₂₂]]`, `Φ = E₂₂ᵀ` and `Q_d = Φ E₁₂`. Exact for constant `F`,
/// `Q_c` (the appended states' models are).
pub fn van_loan(d: &AppendedDynamics, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let p = d.dim();
    if p == 0 {
        return (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
    }
    let mut m = DMatrix::zeros(2 * p, 2 * p);
    m.view_mut((0, 0), (p, p)).copy_from(&(-&d.f * dt));
    m.view_mut((0, p), (p, p)).copy_from(&(&d.qc * dt));
    m.view_mut((p, p), (p, p))
        .copy_from(&(d.f.transpose() * dt));
    let e = m.exp();
    let phi = e.view((p, p), (p, p)).transpose();
    let qd = &phi * e.view((0, p), (p, p));
    // symmetric to round-off; make it exactly so for the filter's symmetry check
    let qd = (&qd + qd.transpose()) * 0.5;
    (phi, qd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Van Loan reproduces the closed forms: the clock's `Φ`, `Q_d` (Brown & Hwang 2012,
    /// eq. 9.3.11) and a Gauss–Markov state's `e^{−Δt/τ}`, `σ²(1 − e^{−2Δt/τ})`.
    #[test]
    fn van_loan_equals_the_closed_forms() {
        let clock = ReceiverClock::TCXO;
        let (f, q) = (clock.dynamics_matrix(), clock.noise_density());
        let d = AppendedDynamics::new(
            DMatrix::from_fn(2, 2, |i, j| f[(i, j)]),
            DMatrix::from_fn(2, 2, |i, j| q[(i, j)]),
        );
        let dt = 0.5;
        let (phi, qd) = van_loan(&d, dt);
        let (phi_c, qd_c) = clock.discrete(dt);
        for i in 0..2 {
            for j in 0..2 {
                assert!((phi[(i, j)] - phi_c[(i, j)]).abs() < 1e-14);
                assert!((qd[(i, j)] - qd_c[(i, j)]).abs() <= 1e-10 * qd_c.abs().max());
            }
        }
        let (sigma, tau) = (2.0, 30.0);
        let gm = AppendedDynamics::diagonal(&[StochasticModel::GaussMarkov {
            sigma,
            correlation_time: tau,
        }]);
        let (phi, qd) = van_loan(&gm, dt);
        let e = (-dt / tau).exp();
        assert!((phi[(0, 0)] - e).abs() < 1e-15);
        assert!((qd[(0, 0)] - sigma * sigma * (1.0 - e * e)).abs() < 1e-13);
    }
}
