//! Input checks shared by every filter: one definition of "a valid covariance" and of "valid
//! measurement-update inputs", so that the covariance, sequential and UD filters reject the
//! same inputs with the same errors.

use super::Gate;
use crate::linalg::{ensure_finite, ensure_shape, kernels, max_asymmetry};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// [`ensure_finite`] with a branch-free scan first (the common, all-finite case vectorizes);
/// the error, when there is one, is exactly [`ensure_finite`]'s.
pub(crate) fn ensure_finite_fast<T: Real, R: Dim, C: Dim>(
    what: &'static str,
    a: &OMatrix<T, R, C>,
) -> Result<()>
where
    DefaultAllocator: Allocator<R, C>,
{
    if kernels::all_finite(a.as_slice()) {
        Ok(())
    } else {
        ensure_finite(what, a)
    }
}

/// Checks that a covariance-like matrix is square `n × n`, finite and symmetric to a
/// tolerance relative to its largest entry (`10³ ε max |a_ij|`).
pub(crate) fn validate_covariance<T: Real, N: Dim>(
    what: &'static str,
    p: &OMatrix<T, N, N>,
    n: usize,
) -> Result<()>
where
    DefaultAllocator: Allocator<N, N>,
{
    ensure_shape(what, p, n, n)?;
    ensure_finite_fast(what, p)?;
    // fast scan first; the located error (row, col) only when the check fails
    let (scale, d) = kernels::amax_and_asymmetry(p.as_slice(), n);
    if d > scale * T::of(1e3) * T::default_epsilon() {
        let (d, row, col) = max_asymmetry(p);
        return Err(EstimationError::NotSymmetric {
            what,
            row,
            col,
            difference: d.to_f64_lossless(),
        });
    }
    Ok(())
}

/// `a == b` element by element, scanned without an early exit (so that it vectorizes); a NaN
/// in either matrix makes them differ.
pub(crate) fn same_matrix<T: Real, R: Dim, C: Dim>(
    a: &OMatrix<T, R, C>,
    b: &OMatrix<T, R, C>,
) -> bool
where
    DefaultAllocator: Allocator<R, C>,
{
    a.shape() == b.shape() && same_elements(a.as_slice(), b.as_slice())
}

/// `a == b` for two slices (equal lengths and elements), scanned without an early exit; a
/// NaN in either makes them differ.
pub(crate) fn same_elements<T: Real>(a: &[T], b: &[T]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(true, |same, (x, y)| same & (x == y))
}

/// The last process noise matrix `Q` that passed [`validate_covariance`]: a constant `Q` (the
/// usual case) is checked once, and every later step only compares it with the kept copy
/// (one contiguous, vectorized scan instead of the strided symmetry scan). Any change of `Q`,
/// or a NaN in it, fails the comparison and runs the full check again, so a bad `Q` is still
/// reported as an error at the step that passes it.
///
/// Not part of a filter's belief: two caches always compare equal, so a filter's `==` is
/// decided by its estimate and covariance alone.
#[derive(Debug, Clone, Default)]
pub(crate) struct CheckedNoise<T: Real, N: Dim>(Option<OMatrix<T, N, N>>)
where
    DefaultAllocator: Allocator<N, N>;

impl<T: Real, N: Dim> PartialEq for CheckedNoise<T, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

impl<T: Real, N: Dim> CheckedNoise<T, N>
where
    DefaultAllocator: Allocator<N, N>,
{
    /// An empty cache.
    pub(crate) fn new() -> Self {
        Self(None)
    }

    /// [`validate_covariance`] of `q`, skipped when `q` equals the kept copy of the last `q`
    /// that passed; a `q` that passes is kept.
    pub(crate) fn validate(
        &mut self,
        what: &'static str,
        q: &OMatrix<T, N, N>,
        n: usize,
    ) -> Result<()> {
        if let Some(kept) = &self.0
            && same_matrix(kept, q)
        {
            return Ok(());
        }
        validate_covariance(what, q, n)?;
        match &mut self.0 {
            Some(kept) if kept.shape() == q.shape() => kept.copy_from(q),
            _ => self.0 = Some(q.clone()),
        }
        Ok(())
    }
}

/// [`validate_covariance`] and a non-negative diagonal: the check on an initial `P0`.
pub(crate) fn validate_initial_covariance<T: Real, N: Dim>(
    what: &'static str,
    p: &OMatrix<T, N, N>,
    n: usize,
) -> Result<()>
where
    DefaultAllocator: Allocator<N, N>,
{
    validate_covariance(what, p, n)?;
    if let Some(i) = (0..n).find(|&i| p[(i, i)] < T::zero()) {
        return Err(EstimationError::NotPositiveDefinite {
            what,
            index: i,
            pivot: p[(i, i)].to_f64_lossless(),
        });
    }
    Ok(())
}

/// The checks every measurement update makes before it touches anything: `H` is `m × n`
/// for the `m`-vector innovation, innovation and `H` finite, `R` a valid `m × m`
/// covariance, and the gate's probability valid. Returns the gate's NIS threshold.
pub(crate) fn validate_correct_inputs<T: Real, N: Dim, M: Dim>(
    innovation: &OVector<T, M>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
    n: usize,
    gate: Gate<T>,
) -> Result<Option<T>>
where
    DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N>,
{
    let m = innovation.nrows();
    validate_measurement_operands(innovation, h, n)?;
    validate_covariance("measurement noise R", r, m)?;
    gate.threshold(m)
}

/// The first checks of [`validate_correct_inputs`], those on the innovation and `H` (a
/// filter that keeps a checked `R` runs them, then its own check of `R`, then the gate's).
pub(crate) fn validate_measurement_operands<T: Real, N: Dim, M: Dim>(
    innovation: &OVector<T, M>,
    h: &OMatrix<T, M, N>,
    n: usize,
) -> Result<()>
where
    DefaultAllocator: Allocator<M> + Allocator<M, N>,
{
    ensure_shape("measurement matrix H", h, innovation.nrows(), n)?;
    ensure_finite_fast("innovation", innovation)?;
    ensure_finite_fast("measurement matrix H", h)
}

/// Whether every off-diagonal element of `r` is exactly zero.
pub(crate) fn is_diagonal<T: Real, M: Dim>(r: &OMatrix<T, M, M>) -> bool
where
    DefaultAllocator: Allocator<M, M>,
{
    let m = r.nrows();
    (0..m).all(|j| (0..m).all(|i| i == j || r[(i, j)] == T::zero()))
}
