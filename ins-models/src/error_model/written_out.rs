//! The augmented dynamics matrix written out: the 9-state psi-angle block of
//! [`nine_state_dynamics_matrix`](super::nine_state_dynamics_matrix), the instrument-coupling
//! columns and the Gauss–Markov diagonal, with no automatic differentiation (the fast path
//! of the IMU-rate loop; [`ErrorModel::dynamics_matrix`] is the reference it is tested
//! against).
//!
//! Coupling (eqs. (26), (27) with the notes' instrument-error equations,
//! `δa = ΔB_a + ΔK_a ∘ a + Θ_a a`, `δω = ΔB_g + ΔK_g ∘ ω + Θ_g ω`):
//!
//! | block | rows δv̇ (accelerometer) | rows ψ̇ (gyro) |
//! |---|---|---|
//! | bias | `C_B^L` | `−C_B^L` |
//! | scale factor | `C_B^L diag(a_sf^B)` | `−C_B^L diag(ω_IB^B)` |
//! | misalignment `θ_xy, θ_xz, θ_yz, θ_yx, θ_zx, θ_zy` | `c₁a_y, c₁a_z, c₂a_z, c₂a_x, c₃a_x, c₃a_y` | the same with `−C_B^L`, `ω` |
//!
//! (`cⱼ` the j-th column of `C_B^L`); a block's own rows are `0` (random constant, random
//! walk) or `−I/τ` (first-order Gauss–Markov).

use super::{ErrorModel, NavPoint, nine_state_dynamics_matrix};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Writes the columns of `C ∂ε/∂x` for one instrument block into rows `row..row+3`.
fn coupling<const N: usize>(
    m: &mut SMatrix<f64, N, N>,
    row: usize,
    c: &Matrix3<f64>,
    input: &Vector3<f64>,
    offsets: (Option<usize>, Option<usize>, Option<usize>),
) {
    let (bias, scale, misalignment) = offsets;
    let mut put = |col: usize, c_col: usize, factor: f64| {
        for i in 0..3 {
            m[(row + i, col)] = c[(i, c_col)] * factor;
        }
    };
    if let Some(o) = bias {
        for j in 0..3 {
            put(o + j, j, 1.0);
        }
    }
    if let Some(o) = scale {
        for j in 0..3 {
            put(o + j, j, input[j]);
        }
    }
    if let Some(o) = misalignment {
        // θ_xy, θ_xz, θ_yz, θ_yx, θ_zx, θ_zy: axis i error from input component j
        const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (1, 2), (1, 0), (2, 0), (2, 1)];
        for (k, &(axis, from)) in PAIRS.iter().enumerate() {
            put(o + k, axis, input[from]);
        }
    }
}

impl<const N: usize> ErrorModel<N> {
    /// The dynamics matrix `F` at `nav`, assembled from written-out blocks: equal to
    /// [`dynamics_matrix`](Self::dynamics_matrix) (num-dual) to round-off for every
    /// augmentation (test `error_model_written_out`), at a fraction of the cost.
    pub fn dynamics_matrix_written_out(&self, nav: &NavPoint<f64>) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        m.fixed_view_mut::<9, 9>(0, 0)
            .copy_from(&nine_state_dynamics_matrix(nav));
        let c = nav.c_b_l;
        let o = &self.offsets;
        coupling(
            &mut m,
            3,
            &c,
            &nav.specific_force_b,
            (o.accel_bias, o.accel_scale_factor, o.accel_misalignment),
        );
        coupling(
            &mut m,
            6,
            &(-c),
            &nav.angular_rate_b,
            (o.gyro_bias, o.gyro_scale_factor, o.gyro_misalignment),
        );
        for (i, d) in self.decay.iter().enumerate().skip(9) {
            m[(i, i)] = *d;
        }
        m
    }
}
