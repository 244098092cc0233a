//! The triangular factor of a tall matrix by Householder QR, for the rank of observability
//! matrices with many rows and few columns.
//!
//! `A = Q R` with `Q` orthogonal: `A` and `R` have the same singular values and right
//! singular vectors, so the SVD of a `mn × n` observability matrix (or of a stack over
//! thousands of epochs) reduces to the SVD of the `n × n` factor `R`. Householder QR is
//! backward stable (Golub & Van Loan, *Matrix Computations*, 4th ed., §5.2.1, §5.4.1): the
//! computed `R` is the exact factor of `A + E` with `‖E‖₂ ≤ c·m·n·ε·‖A‖₂`, the same order as the
//! error the rank threshold `max(m, n)·ε·σ_max` allows for.
//!
//! The reflections run over contiguous columns (nalgebra and faer store column-major), one
//! dot product and one axpy per column: for the 21 columns of the INS observability
//! matrices this plain loop is several times faster than a blocked factorization, whose
//! blocking pays only for hundreds of columns. `Q` is never formed.

use crate::linalg::kernels::dot;
use nalgebra::DMatrix;

/// `√Σx²` without overflow or harmful underflow (scaled when the entries are extreme).
fn norm2(x: &[f64]) -> f64 {
    let sum = dot(x, x);
    if sum.is_finite() && sum > f64::MIN_POSITIVE / f64::EPSILON {
        return sum.sqrt();
    }
    let big = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    big * x.iter().map(|v| (v / big) * (v / big)).sum::<f64>().sqrt()
}

/// Reduces the column-major `m × n` buffer `a` in place: on return its upper triangle (the
/// first `min(m, n)` rows) holds `R` of `A = QR`; the entries below the diagonal are
/// workspace (the Householder vectors) and must be ignored.
pub(crate) fn householder_in_place(a: &mut [f64], m: usize, n: usize) {
    debug_assert_eq!(a.len(), m * n);
    for k in 0..m.min(n) {
        let (left, right) = a.split_at_mut((k + 1) * m);
        let v = &mut left[k * m + k..];
        let norm = norm2(v);
        if norm == 0.0 {
            continue;
        }
        // reflect x onto α e₁, α = −sign(x₀)‖x‖ (no cancellation in v₀ = x₀ − α); the
        // vector is stored scaled to v₀ = 1 and H = I − τ v vᵀ with τ = (α − x₀)/α
        // (LAPACK's dlarfg), so no product of two large entries can overflow
        let x0 = v[0];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        let inv = 1.0 / (x0 - alpha);
        for x in v[1..].iter_mut() {
            *x *= inv;
        }
        let tau = (alpha - x0) / alpha;
        for j in 0..n - k - 1 {
            let c = &mut right[j * m + k..(j + 1) * m];
            let w = tau * (c[0] + dot(&v[1..], &c[1..]));
            c[0] -= w;
            for (y, x) in c[1..].iter_mut().zip(v[1..].iter()) {
                *y -= w * x;
            }
        }
        v[0] = alpha;
        for x in v[1..].iter_mut() {
            *x = 0.0;
        }
    }
}

/// The triangular factor `R` of `A = QR`: `min(m, n) × n`, upper triangular, with the
/// singular values and right singular vectors of `a`.
pub fn triangular_factor(a: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = a.shape();
    let mut work = a.as_slice().to_vec();
    householder_in_place(&mut work, m, n);
    let k = m.min(n);
    DMatrix::from_fn(k, n, |i, j| if i <= j { work[j * m + i] } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `RᵀR = AᵀA` and `R` is upper triangular, also with extreme entries.
    #[test]
    fn factor_reproduces_the_gram_matrix() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for (m, n, scale) in [(63, 21, 1.0), (5, 3, 1e200), (4, 4, 1e-200), (2, 5, 1.0)] {
            let a = DMatrix::from_fn(m, n, |_, _| next() * scale);
            let r = triangular_factor(&a);
            assert_eq!(r.shape(), (m.min(n), n));
            for i in 0..r.nrows() {
                for j in 0..i.min(n) {
                    assert_eq!(r[(i, j)], 0.0);
                }
            }
            let (ra, aa) = (&r / scale, &a / scale);
            let diff = (ra.transpose() * &ra - aa.transpose() * &aa).amax();
            assert!(diff < 1e-13 * m as f64, "{m}x{n}: {diff:e}");
        }
        // a zero column leaves a zero pivot and the rest intact
        let mut a = DMatrix::from_fn(6, 3, |i, j| (i + 2 * j) as f64);
        a.column_mut(0).fill(0.0);
        let r = triangular_factor(&a);
        assert_eq!(r[(0, 0)], 0.0);
        assert!((r.transpose() * &r - a.transpose() * &a).amax() < 1e-12);
    }
}
