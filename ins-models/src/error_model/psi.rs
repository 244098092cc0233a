//! The canonical 9-state error dynamics in the psi-angle (computer-frame) form,
//! eqs. (25)–(27), generic over the scalar.
//!
//! States, in this order (all in the computer local-level frame, ENU):
//! `ΔR` position error \[m\], `δv` velocity error \[m/s\], `ψ` attitude error \[rad\] of the
//! computed body-to-level DCM, `Ĉ_B^L = (I − [ψ×]) C_B^L`.
//!
//! $$ \Delta\dot R = \delta v - \omega_{EL}\times\Delta R \qquad (25) $$
//! $$ \delta\dot v = C_B^L\,\delta a + a_{sf}^L\times\psi - \tfrac{g}{R}\Delta R_H + \tfrac{2g}{R}\Delta R_U\,u_R - (2\omega_{IE}+\omega_{EL})\times\delta v + \delta g \qquad (26) $$
//! $$ \dot\psi = -(\omega_{IE}+\omega_{EL})\times\psi - C_B^L\,\delta\omega \qquad (27) $$
//!
//! Errors follow eq. (18), `δA = Â − A`: `δa`, `δω` are the instrument errors (measured minus
//! true). Unlike the notes' eq. (26), there is no `−(δω_EL − 2 e × ω_IE) × v` term: in the
//! computer frame it cancels exactly (Benson 1975); see the errata in the book.

use super::NavPoint;
use estimation_core::Scalar;
use nalgebra::{SVector, Vector3};

/// Instrument and gravity errors entering the error dynamics (eq. (18) signs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstrumentErrors<S> {
    /// Accelerometer error `δa^B` (measured minus true specific force) \[m/s²\].
    pub accel_b: Vector3<S>,
    /// Gyro error `δω_IB^B` (measured minus true angular rate) \[rad/s\].
    pub gyro_b: Vector3<S>,
    /// Gravity model error `δg^L` (anomaly, deflection) \[m/s²\].
    pub gravity_l: Vector3<S>,
}

impl<S: Scalar> InstrumentErrors<S> {
    /// No instrument or gravity errors.
    pub fn zero() -> Self {
        Self {
            accel_b: Vector3::zeros(),
            gyro_b: Vector3::zeros(),
            gravity_l: Vector3::zeros(),
        }
    }
}

/// The first-order change of gravity with a position error, in local level:
/// `−(g/R) ΔR_H + (2g/R) ΔR_U u_R` (point-mass gradient; the horizontal part turns the
/// gravity vector with the computer frame, the vertical part is the free-air gradient).
pub fn gravity_gradient<S: Scalar>(nav: &NavPoint<S>, dr: &Vector3<S>) -> Vector3<S> {
    let k = nav.earth.gravity / nav.earth.gravity_radius;
    Vector3::new(-k * dr[0], -k * dr[1], S::from_f64(2.0) * k * dr[2])
}

/// `ẋ = f(δx; nav, IMU)` for the 9 psi-angle states (eqs. (25)–(27)).
pub fn psi_rates<S: Scalar>(
    dx: &SVector<S, 9>,
    nav: &NavPoint<S>,
    errors: &InstrumentErrors<S>,
) -> SVector<S, 9> {
    let dr = Vector3::new(dx[0], dx[1], dx[2]);
    let dv = Vector3::new(dx[3], dx[4], dx[5]);
    let psi = Vector3::new(dx[6], dx[7], dx[8]);
    let w_ie = nav.earth_rate_l(); // eq. (11)
    let w_el = nav.transport_rate_l(); // eq. (10)
    let f_l = nav.specific_force_l();
    let two = S::from_f64(2.0);
    // eq. (25): position error in the rotating computer frame
    let dr_dot = dv - w_el.cross(&dr);
    // eq. (26), psi form
    let dv_dot = nav.c_b_l * errors.accel_b + f_l.cross(&psi) + gravity_gradient(nav, &dr)
        - (w_ie * two + w_el).cross(&dv)
        + errors.gravity_l;
    // eq. (27)
    let psi_dot = -(w_ie + w_el).cross(&psi) - nav.c_b_l * errors.gyro_b;
    let mut out = SVector::<S, 9>::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&dr_dot);
    out.fixed_rows_mut::<3>(3).copy_from(&dv_dot);
    out.fixed_rows_mut::<3>(6).copy_from(&psi_dot);
    out
}
