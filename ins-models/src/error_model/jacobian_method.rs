//! Which code computes the dynamics matrix `F`: the code-generated Jacobian (the default),
//! the hand-assembled written-out one, or num-dual's automatic differentiation of
//! [`ErrorModel::rates`]. All three equal each other to round-off (tests
//! `error_model_written_out`, `codegen/tests/generated_vs_num_dual.rs` and
//! `jacobian_method`); they differ in speed (generated ≈ 1.4 µs, num-dual ≈ 50 µs for 21
//! states, `cargo bench -p codegen`).
//!
//! **Coverage of the generated code.** `cargo run -p codegen` emits `F` for the 9-state
//! model and for the 15- and 21-state augmentations with biases (and scale factors) in the
//! layout of [`ErrorModel::with_biases`] / [`ErrorModel::with_biases_and_scale_factors`],
//! in each of the three frames: geographic (`α = 0`, [`Azimuth::Geographic`]), wander
//! azimuth and free azimuth (any wander angle `α`). Anywhere else (the 33-state
//! misalignment model, a geographic nav point with `α ≠ 0`) [`JacobianMethod::Generated`]
//! falls back to the written-out `F`, which covers every augmentation and azimuth mode;
//! [`ErrorModel::generated_covers`] tells which applies.

use super::{ErrorModel, NavPoint};
use crate::generated::{
    psi9_dynamics_matrix, psi9_free_dynamics_matrix, psi9_wander_dynamics_matrix,
    psi15_dynamics_matrix, psi15_free_dynamics_matrix, psi15_wander_dynamics_matrix,
    psi21_dynamics_matrix, psi21_free_dynamics_matrix, psi21_wander_dynamics_matrix,
};
use crate::transport_rate::Azimuth;
use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

/// How `F` is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JacobianMethod {
    /// The code-generated `F` of `src/generated/` (falls back to the written-out `F` where
    /// no generated function covers the model or frame: see the module documentation).
    #[default]
    Generated,
    /// The hand-assembled `F` ([`ErrorModel::dynamics_matrix_written_out`]).
    WrittenOut,
    /// Forward-mode automatic differentiation of the error dynamics
    /// ([`ErrorModel::dynamics_matrix`]).
    NumDual,
}

impl JacobianMethod {
    /// Every method, in report order.
    pub const ALL: [JacobianMethod; 3] = [
        JacobianMethod::Generated,
        JacobianMethod::WrittenOut,
        JacobianMethod::NumDual,
    ];

    /// The configuration name (`generated`, `written-out`, `num-dual`).
    pub fn name(self) -> &'static str {
        match self {
            JacobianMethod::Generated => "generated",
            JacobianMethod::WrittenOut => "written-out",
            JacobianMethod::NumDual => "num-dual",
        }
    }
}

/// Copies a fixed-size result into `N × N` storage (`N == M` is checked by the caller).
fn resize<const M: usize, const N: usize>(f: &SMatrix<f64, M, M>) -> SMatrix<f64, N, N> {
    let mut m = SMatrix::<f64, N, N>::zeros();
    m.as_mut_slice().copy_from_slice(f.as_slice());
    m
}

impl<const N: usize> ErrorModel<N> {
    /// Whether a generated `F` covers this model at `nav`: 9 states, or the 15/21-state
    /// bias (and scale-factor) layout, in the geographic frame with `α = 0` or in the
    /// wander- or free-azimuth frame with any `α`.
    pub fn generated_covers(&self, nav: &NavPoint<f64>) -> bool {
        if nav.azimuth == Azimuth::Geographic && nav.wander_angle != 0.0 {
            return false;
        }
        let o = &self.offsets;
        let no_misalignment = o.gyro_misalignment.is_none() && o.accel_misalignment.is_none();
        let biases = o.gyro_bias == Some(9) && o.accel_bias == Some(12);
        let scale = o.gyro_scale_factor == Some(15) && o.accel_scale_factor == Some(18);
        no_misalignment
            && match N {
                9 => true,
                15 => biases && o.gyro_scale_factor.is_none() && o.accel_scale_factor.is_none(),
                21 => biases && scale,
                _ => false,
            }
    }

    /// The generated `F` at `nav`, or `None` where no generated function covers the model
    /// ([`generated_covers`](Self::generated_covers)).
    pub fn dynamics_matrix_generated(&self, nav: &NavPoint<f64>) -> Option<SMatrix<f64, N, N>> {
        if !self.generated_covers(nav) {
            return None;
        }
        let d = &self.decay;
        // read only in the 15- and 21-state arms (`decay` has N entries)
        let d15 = || [d[9], d[12]];
        let d21 = || [d[9], d[12], d[15], d[18]];
        Some(match (N, nav.azimuth) {
            (9, Azimuth::Geographic) => resize(&psi9_dynamics_matrix(nav)),
            (9, Azimuth::WanderAzimuth) => resize(&psi9_wander_dynamics_matrix(nav)),
            (9, Azimuth::FreeAzimuth) => resize(&psi9_free_dynamics_matrix(nav)),
            (15, Azimuth::Geographic) => resize(&psi15_dynamics_matrix(nav, &d15())),
            (15, Azimuth::WanderAzimuth) => resize(&psi15_wander_dynamics_matrix(nav, &d15())),
            (15, Azimuth::FreeAzimuth) => resize(&psi15_free_dynamics_matrix(nav, &d15())),
            (_, Azimuth::Geographic) => resize(&psi21_dynamics_matrix(nav, &d21())),
            (_, Azimuth::WanderAzimuth) => resize(&psi21_wander_dynamics_matrix(nav, &d21())),
            (_, Azimuth::FreeAzimuth) => resize(&psi21_free_dynamics_matrix(nav, &d21())),
        })
    }

    /// `F` at `nav` by `method` ([`JacobianMethod::Generated`] falls back to the
    /// written-out `F` where it does not cover the model).
    pub fn dynamics_matrix_by(
        &self,
        method: JacobianMethod,
        nav: &NavPoint<f64>,
    ) -> SMatrix<f64, N, N> {
        match method {
            JacobianMethod::Generated => self
                .dynamics_matrix_generated(nav)
                .unwrap_or_else(|| self.dynamics_matrix_written_out(nav)),
            JacobianMethod::WrittenOut => self.dynamics_matrix_written_out(nav),
            JacobianMethod::NumDual => self.dynamics_matrix(nav),
        }
    }
}
