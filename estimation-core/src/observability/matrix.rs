//! The observability matrix of a time-invariant pair `(Φ, H)`.
//!
//! The notes (Day 3, Segment 4) state observability from `n` measurements through the rank of
//!
//! $$ \begin{bmatrix} H^\top & \Phi^\top H^\top & \cdots & (\Phi^\top)^{n-1} H^\top \end{bmatrix}, $$
//!
//! written there for a scalar measurement (`H` is `1 × n`). We build its transpose,
//!
//! $$ \mathcal{O} = \begin{bmatrix} H \\ H\Phi \\ \vdots \\ H\Phi^{n-1} \end{bmatrix}
//!    \in \mathbb{R}^{mn \times n}, $$
//!
//! which has the same rank for any number `m` of measurement rows and whose null space is
//! directly the unobservable subspace: `z_k = H Φ^k x_0` for `k = 0 … n−1` are all zero
//! exactly when `𝒪 x_0 = 0`. By the Cayley–Hamilton theorem more than `n` blocks add no rank.

use crate::linalg::{ensure_finite, ensure_shape};
use crate::{EstimationError, Result};
use nalgebra::{DMatrix, Dim, Matrix, RawStorage};

/// Copies any nalgebra matrix (static or dynamic) into a `DMatrix<f64>`.
pub(crate) fn to_dynamic<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// Checks `Φ` (`n × n`) and `H` (`m × n`): shapes and finiteness.
pub(crate) fn check_pair(phi: &DMatrix<f64>, h: &DMatrix<f64>) -> Result<usize> {
    let n = phi.nrows();
    if n == 0 {
        return Err(EstimationError::InvalidParameter {
            what: "transition matrix Φ",
            reason: "has no states",
        });
    }
    ensure_shape("transition matrix Φ", phi, n, n)?;
    ensure_shape("measurement matrix H", h, h.nrows(), n)?;
    ensure_finite("transition matrix Φ", phi)?;
    ensure_finite("measurement matrix H", h)?;
    Ok(n)
}

/// The observability matrix `𝒪 = [H; HΦ; …; HΦⁿ⁻¹]` (`mn × n`) of a time-invariant pair.
///
/// `phi` is the `n × n` transition matrix, `h` the `m × n` measurement matrix (any `m ≥ 1`;
/// `m = 1` is the notes' scalar case).
pub fn observability_matrix<R1: Dim, C1: Dim, S1, R2: Dim, C2: Dim, S2>(
    phi: &Matrix<f64, R1, C1, S1>,
    h: &Matrix<f64, R2, C2, S2>,
) -> Result<DMatrix<f64>>
where
    S1: RawStorage<f64, R1, C1>,
    S2: RawStorage<f64, R2, C2>,
{
    let n = phi.nrows();
    observability_matrix_blocks(phi, h, n)
}

/// `[H; HΦ; …; HΦ^{blocks−1}]`: the observability matrix with a chosen number of blocks
/// (fewer than `n` for a quick look, more to see the rank saturate).
pub fn observability_matrix_blocks<R1: Dim, C1: Dim, S1, R2: Dim, C2: Dim, S2>(
    phi: &Matrix<f64, R1, C1, S1>,
    h: &Matrix<f64, R2, C2, S2>,
    blocks: usize,
) -> Result<DMatrix<f64>>
where
    S1: RawStorage<f64, R1, C1>,
    S2: RawStorage<f64, R2, C2>,
{
    let phi = to_dynamic(phi);
    let h = to_dynamic(h);
    let n = check_pair(&phi, &h)?;
    let m = h.nrows();
    let mut o = DMatrix::<f64>::zeros(m * blocks, n);
    let mut block = h;
    let mut next = DMatrix::<f64>::zeros(m, n);
    for k in 0..blocks {
        o.view_mut((k * m, 0), (m, n)).copy_from(&block);
        if k + 1 < blocks {
            // H Φ^{k+1} = (H Φ^k) Φ
            next.gemm(1.0, &block, &phi, 0.0);
            std::mem::swap(&mut block, &mut next);
        }
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1x2, Matrix2};

    /// The notes' matrix `[Hᵀ ΦᵀHᵀ]` is the transpose of ours, for the two-state example.
    #[test]
    fn transpose_of_the_notes_block_matrix() {
        let phi = Matrix2::new(1.0, 0.5, 0.0, 1.0);
        let h = Matrix1x2::new(1.0, 0.0);
        let o = observability_matrix(&phi, &h).unwrap();
        let notes = nalgebra::DMatrix::from_columns(&[
            to_dynamic(&h.transpose()).column(0).into_owned(),
            to_dynamic(&(phi.transpose() * h.transpose()))
                .column(0)
                .into_owned(),
        ]);
        assert_eq!(o, notes.transpose());
    }

    #[test]
    fn rejects_bad_shapes_and_nan() {
        let phi = DMatrix::<f64>::identity(3, 3);
        let h = DMatrix::<f64>::zeros(1, 2);
        assert!(matches!(
            observability_matrix(&phi, &h),
            Err(EstimationError::DimensionMismatch { .. })
        ));
        let mut h = DMatrix::<f64>::zeros(1, 3);
        h[(0, 1)] = f64::NAN;
        assert!(matches!(
            observability_matrix(&phi, &h),
            Err(EstimationError::NotFinite { index: 1, .. })
        ));
    }
}
