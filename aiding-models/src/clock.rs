//! The two-state GNSS receiver clock: bias `b = c δt` \[m\] and drift `d = c δṫ` \[m/s\].
//!
//! The clock phase and frequency are driven by two independent white noises (Brown & Hwang,
//! *Introduction to Random Signals and Applied Kalman Filtering*, 4th ed. 2012, §9.3, the
//! two-state clock model; the same model in Groves 2013, ch. 9):
//!
//! $$ \dot b = d + w_b, \qquad \dot d = w_d, \qquad F = \begin{bmatrix}0 & 1\\ 0 & 0\end{bmatrix},\qquad Q_c = c^2\begin{bmatrix}S_f & 0\\ 0 & S_g\end{bmatrix} $$
//!
//! with the spectral densities from the Allan-variance (power-law) coefficients of the
//! oscillator, white frequency noise `h₀` and random-walk frequency noise `h₋₂`
//! (the flicker term `h₋₁` is left out, as in the two-state model):
//!
//! $$ S_f = \frac{h_0}{2}, \qquad S_g = 2\pi^2 h_{-2} $$
//!
//! Since `F² = 0`, `Φ = I + FΔt` and the discrete noise is exact in closed form:
//!
//! $$ Q_d = c^2\begin{bmatrix} S_f\Delta t + S_g\Delta t^3/3 & S_g\Delta t^2/2 \\ S_g\Delta t^2/2 & S_g\Delta t\end{bmatrix} $$
//!
//! (Brown & Hwang §9.3; checked here against Van Loan's method.)

use crate::aid::AppendedBlock;
use crate::dynamics::AppendedDynamics;
use estimation_core::Scalar;
use nalgebra::{DMatrix, Matrix2, Vector2};

/// Speed of light in vacuum \[m/s\] (IS-GPS-200).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// The error-state block of the receiver clock: bias \[m\] and drift \[m/s\].
pub const CLOCK_BLOCK: AppendedBlock = ("receiver_clock", &["bias", "drift"]);

/// A receiver oscillator described by its Allan-variance coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceiverClock {
    /// White frequency noise coefficient `h₀` \[s\].
    pub h0: f64,
    /// Random-walk frequency noise coefficient `h₋₂` \[1/s\].
    pub h_minus_2: f64,
}

impl ReceiverClock {
    /// Temperature-compensated crystal (TCXO): `h₀ = 2e-19`, `h₋₂ = 2e-20` (Brown & Hwang
    /// 2012, §9.3, the table of typical Allan-variance parameters).
    pub const TCXO: Self = Self {
        h0: 2e-19,
        h_minus_2: 2e-20,
    };
    /// Oven-controlled crystal (OCXO): `h₀ = 8e-20`, `h₋₂ = 4e-23` (same table).
    pub const OCXO: Self = Self {
        h0: 8e-20,
        h_minus_2: 4e-23,
    };
    /// Rubidium standard: `h₀ = 2e-20`, `h₋₂ = 4e-29` (same table).
    pub const RUBIDIUM: Self = Self {
        h0: 2e-20,
        h_minus_2: 4e-29,
    };

    /// Phase (white frequency) noise density `S_f = h₀/2` \[s\].
    pub fn phase_density(&self) -> f64 {
        self.h0 / 2.0
    }

    /// Frequency (random-walk) noise density `S_g = 2π² h₋₂` \[1/s\].
    pub fn frequency_density(&self) -> f64 {
        2.0 * std::f64::consts::PI.powi(2) * self.h_minus_2
    }

    /// The rates `(ḃ, ḋ) = (d, 0)` of the noise-free clock (the `F` above).
    pub fn rates<S: Scalar>(&self, state: &Vector2<S>) -> Vector2<S> {
        Vector2::new(state[1], S::zero())
    }

    /// `F` of the clock block.
    pub fn dynamics_matrix(&self) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, 0.0, 0.0)
    }

    /// Continuous noise density `Q_c = c² diag(S_f, S_g)` \[m²/s, m²/s³\].
    pub fn noise_density(&self) -> Matrix2<f64> {
        let c2 = SPEED_OF_LIGHT * SPEED_OF_LIGHT;
        Matrix2::new(
            c2 * self.phase_density(),
            0.0,
            0.0,
            c2 * self.frequency_density(),
        )
    }

    /// The exact discrete model over `dt`: `Φ = I + FΔt` and the closed-form `Q_d` above.
    pub fn discrete(&self, dt: f64) -> (Matrix2<f64>, Matrix2<f64>) {
        let c2 = SPEED_OF_LIGHT * SPEED_OF_LIGHT;
        let (sf, sg) = (self.phase_density(), self.frequency_density());
        let q12 = c2 * sg * dt * dt / 2.0;
        let qd = Matrix2::new(
            c2 * (sf * dt + sg * dt.powi(3) / 3.0),
            q12,
            q12,
            c2 * sg * dt,
        );
        (Matrix2::new(1.0, dt, 0.0, 1.0), qd)
    }

    /// The clock block's dynamics in the form every aid reports
    /// ([`crate::Aid::appended_dynamics`]).
    pub fn appended_dynamics(&self) -> AppendedDynamics {
        let m = |a: Matrix2<f64>| DMatrix::from_row_slice(2, 2, &[a.m11, a.m12, a.m21, a.m22]);
        AppendedDynamics::new(m(self.dynamics_matrix()), m(self.noise_density()))
    }

    /// The Allan variance of this two-state model at averaging time `tau` \[s\]:
    /// `σ²_y(τ) = h₀/(2τ) + (2π²/3) h₋₂ τ` (Brown & Hwang §9.3; the `h₋₁` term omitted).
    pub fn allan_variance(&self, tau: f64) -> f64 {
        self.h0 / (2.0 * tau) + 2.0 * std::f64::consts::PI.powi(2) / 3.0 * self.h_minus_2 * tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ins_models::error_model::discretize_van_loan;

    #[test]
    fn closed_form_discrete_noise_equals_van_loan() {
        for clock in [
            ReceiverClock::TCXO,
            ReceiverClock::OCXO,
            ReceiverClock::RUBIDIUM,
        ] {
            for dt in [0.01, 0.1, 1.0, 30.0] {
                let (phi, qd) = clock.discrete(dt);
                let (phi_vl, qd_vl) =
                    discretize_van_loan(&clock.dynamics_matrix(), &clock.noise_density(), dt)
                        .unwrap();
                assert!((phi - phi_vl).abs().max() < 1e-12);
                let scale = qd.abs().max();
                assert!((qd - qd_vl).abs().max() < 1e-9 * scale, "{qd} vs {qd_vl}");
            }
        }
    }

    #[test]
    fn one_second_allan_deviations_order_the_oscillators() {
        // TCXO a few 1e-10, OCXO about 2e-10, rubidium about 1e-10 at τ = 1 s
        let adev = |c: ReceiverClock| c.allan_variance(1.0).sqrt();
        assert!(adev(ReceiverClock::TCXO) > 1e-10 && adev(ReceiverClock::TCXO) < 1e-9);
        assert!(adev(ReceiverClock::OCXO) < adev(ReceiverClock::TCXO));
        assert!(adev(ReceiverClock::RUBIDIUM) < adev(ReceiverClock::OCXO));
        // at long τ the random-walk frequency term dominates: TCXO ≫ OCXO ≫ rubidium
        let long = |c: ReceiverClock| c.allan_variance(1e4);
        assert!(long(ReceiverClock::TCXO) > 100.0 * long(ReceiverClock::OCXO));
        assert!(long(ReceiverClock::OCXO) > 100.0 * long(ReceiverClock::RUBIDIUM));
    }

    #[test]
    fn appended_dynamics_carries_f_and_q() {
        let d = ReceiverClock::OCXO.appended_dynamics();
        assert_eq!(d.f, DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]));
        assert_eq!(d.qc[(0, 1)], 0.0);
        assert!(d.qc[(0, 0)] > 0.0 && d.qc[(1, 1)] > 0.0);
        let x = ReceiverClock::OCXO.rates(&Vector2::new(5.0, 0.25));
        assert_eq!(x, Vector2::new(0.25, 0.0));
    }
}
