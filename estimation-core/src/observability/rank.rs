//! Numerical rank and null space by the singular value decomposition (faer).
//!
//! The rank of a matrix is not a numerical quantity: round-off turns every zero singular
//! value into a small positive one. The numerical rank counts the singular values above a
//! threshold `τ`; the right singular vectors of the others span the numerical null space.
//! The default threshold is LAPACK's and numpy's `matrix_rank` convention,
//!
//! $$ \tau = \max(\text{rows}, \text{cols}) \cdot \varepsilon \cdot \sigma_{\max}, $$
//!
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., §5.4.1): a singular value below `τ`
//! is indistinguishable from zero given the rounding errors of forming and decomposing the
//! matrix. Users who know the accuracy of their model (e.g. Φ from a truncated series) give
//! their own relative or absolute threshold.

use super::triangular::triangular_factor;
use crate::linalg::{ensure_finite, faer_view};
use crate::{EstimationError, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
use faer::{Mat, Par, diag::Diag};
use nalgebra::DMatrix;
use std::borrow::Cow;

/// How small a singular value must be to count as zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Tolerance {
    /// `τ = max(rows, cols) · ε · σ_max` (numpy's `matrix_rank`, LAPACK).
    #[default]
    Default,
    /// `τ = r · σ_max` for a user-given relative tolerance `r` (e.g. `1e-10`).
    Relative(f64),
    /// `τ = a`, an absolute threshold in the units of the (scaled) matrix.
    Absolute(f64),
}

impl Tolerance {
    /// Checks that a user tolerance is finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Tolerance::Default => Ok(()),
            Tolerance::Relative(v) | Tolerance::Absolute(v) if v.is_finite() && v >= 0.0 => Ok(()),
            _ => Err(EstimationError::InvalidParameter {
                what: "rank tolerance",
                reason: "must be finite and non-negative",
            }),
        }
    }

    /// The threshold `τ` for a `rows × cols` matrix whose largest singular value is
    /// `sigma_max`.
    pub fn threshold(&self, rows: usize, cols: usize, sigma_max: f64) -> f64 {
        match *self {
            Tolerance::Default => rows.max(cols) as f64 * f64::EPSILON * sigma_max,
            Tolerance::Relative(r) => r * sigma_max,
            Tolerance::Absolute(a) => a,
        }
    }
}

/// `a` itself, or for a tall matrix (`m > n`) its `n × n` triangular factor `R`
/// ([`triangular_factor`]): the same singular values and right singular vectors.
fn compressed(a: &DMatrix<f64>) -> Cow<'_, DMatrix<f64>> {
    if a.nrows() > a.ncols() {
        Cow::Owned(triangular_factor(a))
    } else {
        Cow::Borrowed(a)
    }
}

/// Singular values (descending) of `a`, with no singular vectors: a tall matrix is first
/// reduced to its triangular factor (Householder QR), whose singular values come from
/// nalgebra's Golub–Kahan SVD (bidiagonalization, then implicit-shift QR sweeps on the
/// bidiagonal: backward stable, like faer's, and for the `n ≤ ~50` factors of observability
/// matrices two to three times faster than faer's general driver).
pub fn singular_values(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    ensure_finite("matrix for the SVD", a)?;
    let a = compressed(a).into_owned();
    if a.nrows().min(a.ncols()) == 0 {
        return Ok(Vec::new());
    }
    // the iteration bound only guards against a non-converging sweep (never seen in
    // practice: the implicit-shift QR converges in O(n) sweeps)
    let max_iterations = 1000 * a.ncols().max(a.nrows());
    let svd = nalgebra::linalg::SVD::try_new(a, false, false, f64::EPSILON, max_iterations)
        .ok_or_else(no_convergence)?;
    let mut s: Vec<f64> = svd.singular_values.iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

/// The numerical rank of `a` and its singular values: the fast path (no vectors).
pub fn numerical_rank(a: &DMatrix<f64>, tolerance: Tolerance) -> Result<(usize, Vec<f64>)> {
    tolerance.validate()?;
    let s = singular_values(a)?;
    let tau = tolerance.threshold(a.nrows(), a.ncols(), s.first().copied().unwrap_or(0.0));
    Ok((s.iter().filter(|&&v| v > tau).count(), s))
}

fn no_convergence() -> EstimationError {
    EstimationError::InvalidParameter {
        what: "SVD",
        reason: "the singular value iteration did not converge",
    }
}

/// The SVD of an `r × n` matrix reduced to what observability needs: the `n` singular
/// values (padded with zeros when `r < n`), all `n` right singular vectors, the threshold
/// and the numerical rank.
#[derive(Debug, Clone, PartialEq)]
pub struct SvdRank {
    singular_values: Vec<f64>,
    v: DMatrix<f64>,
    threshold: f64,
    rank: usize,
}

impl SvdRank {
    /// Decomposes `a` (finite) and decides its rank with `tolerance`.
    pub fn new(a: &DMatrix<f64>, tolerance: Tolerance) -> Result<Self> {
        Self::with_row_count(a, a.nrows(), tolerance)
    }

    /// Like [`new`](Self::new), for a matrix that stands for a taller one with
    /// `stacked_rows` rows (a QR-compressed stack: same singular values and right vectors),
    /// so that the default threshold is that of the original stack.
    pub fn with_row_count(
        a: &DMatrix<f64>,
        stacked_rows: usize,
        tolerance: Tolerance,
    ) -> Result<Self> {
        tolerance.validate()?;
        ensure_finite("matrix for the SVD", a)?;
        let a = compressed(a);
        let a = a.as_ref();
        let (m, n) = a.shape();
        if n == 0 {
            return Err(EstimationError::InvalidParameter {
                what: "observability matrix",
                reason: "has no columns (no states)",
            });
        }
        let k = m.min(n);
        let mut s = Diag::<f64>::zeros(k);
        // V: all n columns, also when m < n (the null space then includes n − m columns
        // that a thin SVD would not return).
        let (v_kind, v_cols) = if m >= n {
            (ComputeSvdVectors::Thin, n)
        } else {
            (ComputeSvdVectors::Full, n)
        };
        let mut v = Mat::<f64>::zeros(n, v_cols);
        let par = Par::Seq;
        let mut buf = MemBuffer::new(svd_scratch::<f64>(
            m,
            n,
            ComputeSvdVectors::No,
            v_kind,
            par,
            Default::default(),
        ));
        if m > 0 {
            svd(
                faer_view(a),
                s.as_mut(),
                None,
                Some(v.as_mut()),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map_err(|_| no_convergence())?;
        } else {
            v = Mat::identity(n, n);
        }
        let mut sv: Vec<f64> = s.column_vector().iter().copied().collect();
        sv.resize(n, 0.0);
        let threshold = tolerance.threshold(stacked_rows, n, sv[0]);
        let rank = sv.iter().filter(|&&x| x > threshold).count();
        Ok(Self {
            singular_values: sv,
            v: crate::linalg::to_dmatrix(v.as_ref()),
            threshold,
            rank,
        })
    }

    /// The `n` singular values, descending (zero-padded if the matrix had fewer rows).
    pub fn singular_values(&self) -> &[f64] {
        &self.singular_values
    }

    /// The numerical rank: the number of singular values above the threshold.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The threshold `τ` used.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// All right singular vectors as columns, in the order of the singular values.
    pub fn right_singular_vectors(&self) -> &DMatrix<f64> {
        &self.v
    }

    /// An orthonormal basis of the numerical null space (`n × (n − rank)`).
    pub fn null_space(&self) -> DMatrix<f64> {
        let n = self.v.nrows();
        self.v.columns(self.rank, n - self.rank).into_owned()
    }

    /// An orthonormal basis of the observable (row) space (`n × rank`).
    pub fn row_space(&self) -> DMatrix<f64> {
        self.v.columns(0, self.rank).into_owned()
    }
}
