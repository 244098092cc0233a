//! The 9-state psi-angle dynamics matrix written out entry by entry (the Segment 3 and 4
//! exercises), independent of [`psi_rates`](super::psi_rates): the check of the num-dual
//! `F`, and a fast path that needs no automatic differentiation.
//!
//! With `ρ = ω_EL`, `α = ω_IE`, `w = α + ρ`, `c = 2α + ρ`, `f = a_sf^L`, `k = g/R`:
//!
//! ```text
//!        ΔR_E  ΔR_N  ΔR_U   δv_E  δv_N  δv_U   ψ_E   ψ_N   ψ_U
//! ΔṘ_E [  0     ρ_z  −ρ_y    1     0     0     0     0     0  ]   eq. (25)
//! ΔṘ_N [ −ρ_z   0     ρ_x    0     1     0     0     0     0  ]
//! ΔṘ_U [  ρ_y  −ρ_x   0      0     0     1     0     0     0  ]
//! δv̇_E [ −k     0     0      0     c_z  −c_y   0    −f_z   f_y ]   eq. (26)
//! δv̇_N [  0    −k     0     −c_z   0     c_x   f_z   0    −f_x ]
//! δv̇_U [  0     0     2k     c_y  −c_x   0    −f_y   f_x   0  ]
//! ψ̇_E  [  0     0     0      0     0     0     0     w_z  −w_y ]   eq. (27)
//! ψ̇_N  [  0     0     0      0     0     0    −w_z   0     w_x ]
//! ψ̇_U  [  0     0     0      0     0     0     w_y  −w_x   0  ]
//! ```

use super::NavPoint;
use nalgebra::SMatrix;

/// The 9 × 9 psi-angle dynamics matrix at `nav`, entry by entry.
pub fn nine_state_dynamics_matrix(nav: &NavPoint<f64>) -> SMatrix<f64, 9, 9> {
    let rho = nav.transport_rate_l();
    let alpha = nav.earth_rate_l();
    let w = alpha + rho;
    let c = alpha * 2.0 + rho;
    let f = nav.specific_force_l();
    let k = nav.earth.gravity / nav.earth.gravity_radius;
    let mut m = SMatrix::<f64, 9, 9>::zeros();
    // rows 1–3, eq. (25): ΔṘ = δv − ρ × ΔR
    m[(0, 1)] = rho[2];
    m[(0, 2)] = -rho[1];
    m[(1, 0)] = -rho[2];
    m[(1, 2)] = rho[0];
    m[(2, 0)] = rho[1];
    m[(2, 1)] = -rho[0];
    m[(0, 3)] = 1.0;
    m[(1, 4)] = 1.0;
    m[(2, 5)] = 1.0;
    // rows 4–6, eq. (26): δv̇ = f × ψ − k ΔR_H + 2k ΔR_U u − c × δv
    m[(3, 0)] = -k;
    m[(4, 1)] = -k;
    m[(5, 2)] = 2.0 * k;
    m[(3, 4)] = c[2];
    m[(3, 5)] = -c[1];
    m[(4, 3)] = -c[2];
    m[(4, 5)] = c[0];
    m[(5, 3)] = c[1];
    m[(5, 4)] = -c[0];
    m[(3, 7)] = -f[2];
    m[(3, 8)] = f[1];
    m[(4, 6)] = f[2];
    m[(4, 8)] = -f[0];
    m[(5, 6)] = -f[1];
    m[(5, 7)] = f[0];
    // rows 7–9, eq. (27): ψ̇ = −w × ψ
    m[(6, 7)] = w[2];
    m[(6, 8)] = -w[1];
    m[(7, 6)] = -w[2];
    m[(7, 8)] = w[0];
    m[(8, 6)] = w[1];
    m[(8, 7)] = -w[0];
    m
}
