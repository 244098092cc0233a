//! The phi-angle (true-frame) form of the 9-state error dynamics, eqs. (23), (23′), (24),
//! and its transformation to the psi-angle form (`ψ = φ − e`).
//!
//! States: `ΔR` (true frame), `δv_φ = v̂ − v^t` compared component by component, and `φ`,
//! the attitude error of the computed DCM against the true local level,
//! `Ĉ_B^L = (I − [φ×]) C_B^{L_true}`. The position angle `e` (computer frame relative to
//! the true frame, `C_t^c = I − [e×]`) is a function of `ΔR` ([`NavPoint::position_angle`]).
//!
//! $$ \Delta\dot R = \delta v_\phi + e\times v - \omega_{EL}\times\Delta R $$
//! $$ \delta\dot v_\phi = C_B^L\delta a + a_{sf}^L\times\phi - (2\omega_{IE}+\omega_{EL})\times\delta v_\phi - (\delta\omega_{EL} - 2e\times\omega_{IE})\times v + \tfrac{2g}{R}\Delta R_U u_R + \delta g \qquad (23') $$
//!
//! $$ \dot\phi = -(\omega_{IE}+\omega_{EL})\times\phi - C_B^L\delta\omega + \omega_{IE}\times e + \delta\omega_{EL} \qquad (23) $$
//!
//! with `δω_EL` the first-order change of the geographic transport rate (eq. (23)'s
//! `(u_R × δv)/R − (δh/R²)(u_R × v) + δρ_R u_R`), latitude derivative of the radii neglected.

use super::{InstrumentErrors, NavPoint};
use estimation_core::Scalar;
use nalgebra::{SVector, Vector3};

/// First-order change of the geographic transport rate for position error `dr` and
/// (true-frame) velocity error `dv`.
pub fn transport_rate_error<S: Scalar>(
    nav: &NavPoint<S>,
    dr: &Vector3<S>,
    dv: &Vector3<S>,
) -> Vector3<S> {
    let rm = nav.earth.meridian_radius + nav.height;
    let rn = nav.earth.transverse_radius + nav.height;
    let (ve, vn) = (nav.velocity_l[0], nav.velocity_l[1]);
    let dlat = dr[1] / rm;
    let dh = dr[2];
    let t = nav.latitude.tan();
    let sec2 = S::one() + t * t;
    Vector3::new(
        -dv[1] / rm + vn * dh / (rm * rm),
        dv[0] / rn - ve * dh / (rn * rn),
        dv[0] * t / rn + ve * sec2 * dlat / rn - ve * t * dh / (rn * rn),
    )
}

/// `ẋ = f(δx; nav, IMU)` for the phi-angle states `(ΔR, δv_φ, φ)`.
pub fn phi_rates<S: Scalar>(
    dx: &SVector<S, 9>,
    nav: &NavPoint<S>,
    errors: &InstrumentErrors<S>,
) -> SVector<S, 9> {
    let dr = Vector3::new(dx[0], dx[1], dx[2]);
    let dv = Vector3::new(dx[3], dx[4], dx[5]);
    let phi = Vector3::new(dx[6], dx[7], dx[8]);
    let v = nav.velocity_l;
    let w_ie = nav.earth_rate_l();
    let w_el = nav.transport_rate_l();
    let f_l = nav.specific_force_l();
    let e = nav.position_angle(&dr);
    let dw_el = transport_rate_error(nav, &dr, &dv);
    let dw_ie = w_ie.cross(&e); // δω_IE^L = Ω_IE e, eq. (23)
    let two = S::from_f64(2.0);
    let k = nav.earth.gravity / nav.earth.gravity_radius;
    let dg = Vector3::new(S::zero(), S::zero(), two * k * dr[2]);
    let dr_dot = dv + e.cross(&v) - w_el.cross(&dr);
    // eq. (23′): −(2δω_IE + δω_EL) × v = −(δω_EL − 2 e × ω_IE) × v
    let dv_dot = nav.c_b_l * errors.accel_b + f_l.cross(&phi)
        - (w_ie * two + w_el).cross(&dv)
        - (dw_ie * two + dw_el).cross(&v)
        + dg
        + errors.gravity_l;
    // eq. (23)
    let phi_dot = -(w_ie + w_el).cross(&phi) - nav.c_b_l * errors.gyro_b + dw_ie + dw_el;
    let mut out = SVector::<S, 9>::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&dr_dot);
    out.fixed_rows_mut::<3>(3).copy_from(&dv_dot);
    out.fixed_rows_mut::<3>(6).copy_from(&phi_dot);
    out
}

/// Phi-angle states to psi-angle states: `ψ = φ − e`, `δv_ψ = δv_φ + e × v`, `ΔR` unchanged
/// (to first order).
pub fn phi_to_psi<S: Scalar>(dx_phi: &SVector<S, 9>, nav: &NavPoint<S>) -> SVector<S, 9> {
    let dr = Vector3::new(dx_phi[0], dx_phi[1], dx_phi[2]);
    let e = nav.position_angle(&dr);
    let v_term = e.cross(&nav.velocity_l);
    let mut out = *dx_phi;
    for i in 0..3 {
        out[3 + i] += v_term[i];
        out[6 + i] -= e[i];
    }
    out
}

/// Psi-angle states to phi-angle states: `φ = ψ + e`, `δv_φ = δv_ψ − e × v`.
pub fn psi_to_phi<S: Scalar>(dx_psi: &SVector<S, 9>, nav: &NavPoint<S>) -> SVector<S, 9> {
    let dr = Vector3::new(dx_psi[0], dx_psi[1], dx_psi[2]);
    let e = nav.position_angle(&dr);
    let v_term = e.cross(&nav.velocity_l);
    let mut out = *dx_psi;
    for i in 0..3 {
        out[3 + i] -= v_term[i];
        out[6 + i] += e[i];
    }
    out
}
