//! The interface of an aiding measurement: [`Aid`] (its name, its measured value and the
//! error states it appends) beside the model's [`Measurement`], and [`linearize`], which
//! turns the pair into the innovation, the exact `H` (num-dual) and `R` of an update.

use crate::dynamics::AppendedDynamics;
use estimation_core::StateLayout;
use estimation_core::jacobian::measurement_jacobian;
use estimation_core::model::Measurement;
use nalgebra::{SMatrix, SVector};

/// An error-state block an aid appends to the state layout: name and component names.
pub type AppendedBlock = (&'static str, &'static [&'static str]);

/// What an aiding measurement adds to [`Measurement`]: its name, the measured value `z`, and
/// the error states it brings (appended after the INS blocks).
pub trait Aid<const M: usize> {
    /// Short name used in reports and innovation files (`gnss_position`, `nhc`, …).
    const NAME: &'static str;

    /// The measured value `z`, in the units and axes of the predicted measurement.
    fn measured(&self) -> SVector<f64, M>;

    /// Error-state blocks this aid appends to the layout (none by default).
    fn appended_states() -> &'static [AppendedBlock] {
        &[]
    }

    /// Continuous dynamics `ẋ_a = F_a x_a + w_a`, `E[w_a w_aᵀ] = Q_c,a δ(t)` of the appended
    /// states, in the order of [`appended_states`](Self::appended_states) (empty by
    /// default). The filter places `F_a`, `Q_c,a` on the diagonal of the full `F`, `Q_c`
    /// beside the INS blocks: the aid's states are driven by nothing else.
    fn appended_dynamics(&self) -> AppendedDynamics {
        AppendedDynamics::default()
    }

    /// The code-generated `H = ∂h/∂δx` at `δx = 0` in an `N`-state layout, where generated
    /// code covers the layout; `None` (the default) otherwise, and [`linearize_by`] then
    /// differentiates the model with num-dual. An aid without generated code works at once;
    /// `cargo run -p codegen` can add it later (`book/src/codegen.md`).
    ///
    /// [`linearize_by`]: crate::linearize_by
    fn generated_h<const N: usize>(&self) -> Option<SMatrix<f64, M, N>> {
        None
    }

    /// Number of appended states (the sum of the blocks' components).
    fn appended_dimension() -> usize {
        Self::appended_states().iter().map(|(_, c)| c.len()).sum()
    }

    /// Appends this aid's blocks to `layout` (no-op for aids without states of their own).
    fn append_states(layout: &mut StateLayout) -> estimation_core::Result<()> {
        for (name, components) in Self::appended_states() {
            layout.push(name, components)?;
        }
        Ok(())
    }
}

/// The linearized measurement `ν = z − h(0)`, `H = ∂h/∂δx` at `δx = 0`, and `R`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearized<const N: usize, const M: usize> {
    /// Innovation `z − h(0)`.
    pub innovation: SVector<f64, M>,
    /// Sensitivity `H` (exact, num-dual).
    pub h: SMatrix<f64, M, N>,
    /// Measurement noise covariance `R`.
    pub r: SMatrix<f64, M, M>,
}

/// Linearizes an aid about the current (closed-loop, hence zero) error state.
pub fn linearize<A, const N: usize, const M: usize>(aid: &A) -> Linearized<N, M>
where
    A: Measurement<N, M> + Aid<M>,
{
    let (predicted, h) = measurement_jacobian(aid, &SVector::<f64, N>::zeros());
    Linearized {
        innovation: aid.residual(&aid.measured(), &predicted),
        h,
        r: aid.noise_covariance(),
    }
}
