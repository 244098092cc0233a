//! The measurement noise `R` of the UD filter's update, checked and factored once.
//!
//! Bierman's update takes scalars with independent noise. A correlated `R = L Lᵀ` is
//! removed first: `z̃ = L⁻¹ z`, `H̃ = L⁻¹ H`, `R̃ = I` (Bierman 1977, §V.3; Grewal &
//! Andrews §6.5); a diagonal `R` is used as is. A constant `R` (the usual case) is checked,
//! and its Cholesky factor formed, at the first update only: [`FactoredNoise`] keeps the last
//! `R` that passed with what was derived from it, and later updates only compare `R` with
//! the kept copy (a NaN or any change fails the comparison and runs the checks again).

use crate::filter::validate::{is_diagonal, same_elements};
use crate::linalg::Cholesky;
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, allocator::Allocator};

/// The last measurement noise `R` that passed the checks, with its factor: what
/// `filter::validate::CheckedNoise` does for `Q`, for an `R` whose size is a type parameter of
/// each update rather than of the filter (so kept as slices), plus the factor.
#[derive(Debug)]
pub(super) struct FactoredNoise<T> {
    /// `R` (column-major, `m × m`); empty when no `R` is kept.
    r: Vec<T>,
    /// Whether `R` is diagonal (then it is used as is and `l` is empty).
    pub(super) diagonal: bool,
    /// The lower-triangular `L` of `R = L Lᵀ` (column-major), when `R` is not diagonal.
    pub(super) l: Vec<T>,
}

impl<T> Default for FactoredNoise<T> {
    fn default() -> Self {
        Self {
            r: Vec::new(),
            diagonal: false,
            l: Vec::new(),
        }
    }
}

impl<T: Real> FactoredNoise<T> {
    /// Whether `r` is the kept `R` (which passed every check).
    pub(super) fn holds(&self, r: &[T]) -> bool {
        !self.r.is_empty() && same_elements(&self.r, r)
    }

    /// The noise variance of decorrelated scalar `i` of the kept `R`.
    pub(super) fn variance(&self, i: usize, m: usize) -> T {
        if self.diagonal {
            self.r[i + i * m]
        } else {
            T::one()
        }
    }

    /// Checks that the (finite, symmetric) `r` is positive definite and keeps it with its
    /// factor: a diagonal `R` needs positive entries (the first other one is reported), any
    /// other `R` a Cholesky factor (the failing pivot is reported). On error nothing is kept.
    pub(super) fn factor<M: Dim>(&mut self, r: &OMatrix<T, M, M>) -> Result<()>
    where
        DefaultAllocator: Allocator<M, M>,
    {
        self.r.clear();
        self.l.clear();
        self.diagonal = is_diagonal(r);
        if self.diagonal {
            if let Some(i) = (0..r.nrows()).find(|&i| r[(i, i)] <= T::zero()) {
                return Err(EstimationError::NotPositiveDefinite {
                    what: "measurement noise R",
                    index: i,
                    pivot: r[(i, i)].to_f64_lossless(),
                });
            }
        } else {
            let chol = Cholesky::new(r, "measurement noise R")?;
            self.l.extend_from_slice(chol.l().as_slice());
        }
        self.r.extend_from_slice(r.as_slice());
        Ok(())
    }
}

/// `Y ← L⁻¹ Y` for the `m` columns of `y` (each `rows` long, as the rows of `H` or the one
/// innovation) and the lower-triangular `l` (`m × m`, column-major, positive diagonal):
/// column `i` becomes `(y[:, i] − Σ_{k<i} L_ik y[:, k]) / L_ii`, each element with the
/// operations of [`Cholesky::solve_lower_mut`] in the same order (the same bits), as vector
/// operations along the column instead of a scalar loop per column of `H`.
pub(super) fn decorrelate_rows<T: Real>(y: &mut [T], l: &[T], rows: usize, m: usize) {
    if rows == 0 {
        return;
    }
    for i in 0..m {
        let (done, rest) = y.split_at_mut(i * rows);
        let col = &mut rest[..rows];
        for (k, yk) in done.chunks_exact(rows).enumerate() {
            let lik = l[i + k * m];
            for (o, &v) in col.iter_mut().zip(yk) {
                *o -= lik * v;
            }
        }
        let lii = l[i + i * m];
        for o in col.iter_mut() {
            *o /= lii;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::EstimationError;
    use crate::filter::{Filter, Gate};
    use crate::ud::Ud;
    use nalgebra::{DMatrix, DVector};

    /// A filter with a full covariance (4 states).
    fn filter() -> Ud<f64, nalgebra::Dyn> {
        let a = DMatrix::from_fn(4, 4, |i, j| ((i * 4 + j) as f64 * 0.37).sin());
        let p0 = &a * a.transpose() + DMatrix::identity(4, 4);
        Ud::new(DVector::from_fn(4, |i, _| i as f64 * 0.1), p0).unwrap()
    }

    /// The update of a copy without any kept `R` or `H̃` (a clone starts with none).
    fn fresh(
        ud: &Ud<f64, nalgebra::Dyn>,
        nu: &DVector<f64>,
        h: &DMatrix<f64>,
        r: &DMatrix<f64>,
    ) -> Ud<f64, nalgebra::Dyn> {
        let mut f = ud.clone();
        f.correct(nu, h, r, Gate::None).unwrap();
        f
    }

    fn bits(ud: &Ud<f64, nalgebra::Dyn>) -> Vec<u64> {
        let (x, u, d) = (ud.state(), ud.u(), ud.d());
        x.iter()
            .chain(u.iter())
            .chain(d.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    #[test]
    fn kept_noise_and_rows_give_the_bits_of_a_fresh_update_and_a_changed_r_is_checked_again() {
        let h = DMatrix::from_fn(2, 4, |i, j| 1.0 + (i + 2 * j) as f64 * 0.25);
        let h2 = DMatrix::from_fn(2, 4, |i, j| 0.5 - (i * j) as f64 * 0.3);
        let r = DMatrix::from_row_slice(2, 2, &[0.5, 0.1, 0.1, 0.3]);
        let r_diag = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.3]);
        let nu = DVector::from_row_slice(&[0.2, -0.1]);
        let mut ud = filter();
        // every step equals the same step of a copy that keeps nothing
        for (h, r) in [
            (&h, &r),
            (&h, &r),
            (&h2, &r),
            (&h2, &r_diag),
            (&h, &r_diag),
            (&h, &r),
        ] {
            let expected = fresh(&ud, &nu, h, r);
            ud.correct(&nu, h, r, Gate::None).unwrap();
            assert_eq!(bits(&ud), bits(&expected));
        }
        // a changed R that is not positive definite is an error and changes nothing
        let before = bits(&ud);
        let not_pd = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let err = ud.correct(&nu, &h, &not_pd, Gate::None).unwrap_err();
        assert!(
            matches!(err, EstimationError::NotPositiveDefinite { index: 1, .. }),
            "{err}"
        );
        assert_eq!(bits(&ud), before);
        let bad_diag = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, -0.3]);
        let err = ud.correct(&nu, &h, &bad_diag, Gate::None).unwrap_err();
        assert!(
            matches!(err, EstimationError::NotPositiveDefinite { index: 1, .. }),
            "{err}"
        );
        assert_eq!(bits(&ud), before);
        // a NaN in a kept-looking R fails the comparison and the checks
        let mut nan_r = r.clone();
        nan_r[(0, 1)] = f64::NAN;
        assert!(ud.correct(&nu, &h, &nan_r, Gate::None).is_err());
        assert_eq!(bits(&ud), before);
        // then the good R again: the same bits as a fresh update
        let expected = fresh(&ud, &nu, &h, &r);
        ud.correct(&nu, &h, &r, Gate::None).unwrap();
        assert_eq!(bits(&ud), bits(&expected));
        // a rejected update (gate) leaves the filter as it was, the kept R in play
        let before = bits(&ud);
        let report = ud
            .correct(&(nu.clone() * 1e3), &h, &r, Gate::Threshold(1.0))
            .unwrap();
        assert!(!report.accepted);
        assert_eq!(bits(&ud), before);
        // and the next accepted one is again a fresh one's
        let expected = fresh(&ud, &nu, &h, &r);
        ud.correct(&nu, &h, &r, Gate::None).unwrap();
        assert_eq!(bits(&ud), bits(&expected));
    }
}
