//! Input checks shared by the filters.

use crate::{EstimationError, Real, Result};
use nalgebra::{Dim, Matrix, RawStorage, RawStorageMut};

/// Fails with [`EstimationError::NotFinite`] at the first NaN or infinite element
/// (column-major order).
pub fn ensure_finite<T: Real, R: Dim, C: Dim, S: RawStorage<T, R, C>>(
    what: &'static str,
    m: &Matrix<T, R, C, S>,
) -> Result<()> {
    for (index, v) in m.iter().enumerate() {
        if !v.is_finite() {
            return Err(EstimationError::NotFinite {
                what,
                index,
                value: v.to_f64_lossless(),
            });
        }
    }
    Ok(())
}

/// Fails with [`EstimationError::DimensionMismatch`] unless `m` is `rows × cols`.
pub fn ensure_shape<T, R: Dim, C: Dim, S: RawStorage<T, R, C>>(
    what: &'static str,
    m: &Matrix<T, R, C, S>,
    rows: usize,
    cols: usize,
) -> Result<()> {
    if m.shape() != (rows, cols) {
        return Err(EstimationError::DimensionMismatch {
            what,
            expected: (rows, cols),
            found: m.shape(),
        });
    }
    Ok(())
}

/// The largest `|a_ij − a_ji|` and where it occurs, `(difference, row, col)` with `row < col`.
pub fn max_asymmetry<T: Real, N: Dim, S: RawStorage<T, N, N>>(
    a: &Matrix<T, N, N, S>,
) -> (T, usize, usize) {
    let n = a.nrows().min(a.ncols());
    let mut worst = (T::zero(), 0, 0);
    for j in 0..n {
        for i in 0..j {
            let d = (a[(i, j)] - a[(j, i)]).norm1();
            if d > worst.0 {
                worst = (d, i, j);
            }
        }
    }
    worst
}

/// Replaces `a` by `(a + aᵀ)/2`.
pub fn symmetrize<T: Real, N: Dim, S: RawStorageMut<T, N, N>>(a: &mut Matrix<T, N, N, S>) {
    let n = a.nrows().min(a.ncols());
    let half = T::of(0.5);
    for j in 0..n {
        for i in 0..j {
            let m = (a[(i, j)] + a[(j, i)]) * half;
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
    }
}
