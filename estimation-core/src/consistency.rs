//! Filter consistency: NEES, NIS and their χ² acceptance bands.
//!
//! For a consistent filter the normalized estimation error squared
//! `ε = (x − x̂)ᵀ P⁻¹ (x − x̂)` is χ²(n) and the normalized innovation squared
//! `ν = νᵀ S⁻¹ ν` is χ²(m). The average of `K` independent samples (over Monte Carlo runs
//! at one step, or over the steps of one run for the NIS, whose samples are white), times
//! `K`, is χ²(K·n): the two-sided acceptance band of the average at probability `1 − α` is
//!
//! $$ \left[ \frac{\chi^2_{K n}(\alpha/2)}{K},\ \frac{\chi^2_{K n}(1 - \alpha/2)}{K} \right]. $$
//!
//! ## Reference
//! Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to Tracking and Navigation*
//! (2001), § 5.4.2.

use crate::filter::chi_square_quantile;
use crate::linalg::{Cholesky, ensure_finite, ensure_shape};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};

/// The quadratic form `eᵀ A⁻¹ e` by a Cholesky solve (never an explicit inverse).
fn normalized_square<T: Real, N: Dim>(
    what: &'static str,
    e: &OVector<T, N>,
    a: &OMatrix<T, N, N>,
) -> Result<T>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    ensure_shape(what, a, e.nrows(), e.nrows())?;
    ensure_finite(what, a)?;
    ensure_finite("error vector", e)?;
    let chol = Cholesky::new(a, what)?;
    let mut w = e.clone();
    chol.solve_mut(&mut w);
    Ok(e.dot(&w))
}

/// The normalized estimation error squared `(x − x̂)ᵀ P⁻¹ (x − x̂)`, with `error = x − x̂`.
pub fn nees<T: Real, N: Dim>(error: &OVector<T, N>, p: &OMatrix<T, N, N>) -> Result<T>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    normalized_square("covariance P", error, p)
}

/// The normalized innovation squared `νᵀ S⁻¹ ν`.
pub fn nis<T: Real, M: Dim>(innovation: &OVector<T, M>, s: &OMatrix<T, M, M>) -> Result<T>
where
    DefaultAllocator: Allocator<M, M> + Allocator<M>,
{
    normalized_square("innovation covariance S", innovation, s)
}

/// A two-sided acceptance band `[lower, upper]` for an average of normalized squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcceptanceBand {
    /// Lower bound of the average.
    pub lower: f64,
    /// Upper bound of the average.
    pub upper: f64,
    /// The probability the band holds for a consistent filter.
    pub probability: f64,
}

impl AcceptanceBand {
    /// The band for the average of `count` independent χ²(`dof`) samples at probability
    /// `probability` (e.g. 0.95): `[χ²_{K·dof}(α/2), χ²_{K·dof}(1 − α/2)] / K`.
    pub fn for_average(probability: f64, dof: usize, count: usize) -> Result<Self> {
        if count == 0 {
            return Err(EstimationError::InvalidParameter {
                what: "number of samples",
                reason: "must be positive",
            });
        }
        let alpha = 1.0 - probability;
        let total = dof
            .checked_mul(count)
            .ok_or(EstimationError::InvalidParameter {
                what: "degrees of freedom",
                reason: "dof × count overflows",
            })?;
        let k = count as f64;
        Ok(Self {
            lower: chi_square_quantile(alpha / 2.0, total)? / k,
            upper: chi_square_quantile(1.0 - alpha / 2.0, total)? / k,
            probability,
        })
    }

    /// Whether `average` lies inside the band.
    pub fn contains(&self, average: f64) -> bool {
        average >= self.lower && average <= self.upper
    }
}

/// The mean of normalized squares (NEES or NIS samples); `None` for an empty slice.
pub fn average<T: Real>(samples: &[T]) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    Some(samples.iter().map(|s| s.to_f64_lossless()).sum::<f64>() / samples.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    /// Bar-Shalom, Li & Kirubarajan (2001), § 5.4.2: 50 runs of a 2-state NEES, 95 %:
    /// χ²₁₀₀(0.025) = 74.2219, χ²₁₀₀(0.975) = 129.5612, so the band is [1.484, 2.591].
    #[test]
    fn band_matches_the_textbook_example() {
        let b = AcceptanceBand::for_average(0.95, 2, 50).unwrap();
        assert!((b.lower - 74.221_927 / 50.0).abs() < 1e-6);
        assert!((b.upper - 129.561_197 / 50.0).abs() < 1e-6);
        assert!(b.contains(2.0) && !b.contains(1.4) && !b.contains(2.6));
        assert!(AcceptanceBand::for_average(0.95, 2, 0).is_err());
    }

    #[test]
    fn nees_and_nis_are_quadratic_forms() {
        let p = Matrix2::new(4.0f64, 1.0, 1.0, 2.0);
        let e = Vector2::new(1.0f64, -1.0);
        // P⁻¹ = [[2,−1],[−1,4]]/7, eᵀP⁻¹e = (2 + 2 + 4)/7
        assert!((nees(&e, &p).unwrap() - 8.0 / 7.0).abs() < 1e-15);
        assert!((nis(&e, &p).unwrap() - 8.0 / 7.0).abs() < 1e-15);
        assert!(nees(&e, &Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_err());
        assert_eq!(average::<f64>(&[]), None);
        assert_eq!(average(&[1.0, 2.0, 3.0f32]), Some(2.0));
    }
}
