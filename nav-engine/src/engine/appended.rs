//! The states a run appends after the INS error states: each sensor's block (a receiver
//! clock's bias and drift; a Doppler sensor's bias, scale factor and boresight; a
//! barometer's bias; …), with the stochastic model the sensor declares
//! ([`Sensor::appended`](super::Sensor::appended)).
//!
//! Layout of an `A`-state [`Engine`](super::Engine) with `N` INS states:
//!
//! ```text
//! 0 … N−1     INS (position, velocity, attitude, instrument errors)
//! N …         the first sensor's block, then the next sensor's, in the order of the list
//!   … A−1     unused: zero, zero variance, Φ = I, Q = 0 (the engine's fixed size)
//! ```
//!
//! Closed loop: each appended state keeps a total estimate `x̂_a`; an accepted update adds
//! its error estimate `δx̂_a` and resets it, as for the instrument corrections. A sensor
//! linearizes its aid at `δx = 0` with its reading first corrected by its estimates.

use super::sensor::Appended;
use aiding_models::AppendedDynamics;
use nalgebra::DMatrix;

/// The block-diagonal continuous dynamics of the blocks.
pub(crate) fn stacked_dynamics(blocks: &[Appended]) -> AppendedDynamics {
    let p: usize = blocks.iter().map(Appended::len).sum();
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
    use aiding_models::ReceiverClock;
    use ins_models::error_model::StochasticModel;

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
