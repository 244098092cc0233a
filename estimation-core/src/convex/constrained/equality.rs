//! Projection onto linear equality constraints `D x = d`, in closed form.

use super::{ConstrainedEstimate, CovarianceTreatment};
use crate::convex::{ConvexError, ensure_symmetric};
use crate::linalg::{Cholesky, ensure_finite, ensure_shape, symmetrize};
use nalgebra::{DMatrix, DVector, Dyn};

/// Projects `N(x, P)` onto `D x = d` in the metric of `P⁻¹` (Simon 2010, eq. 11):
/// $$ \tilde x = x - K (D x - d), \quad K = P D^\top (D P D^\top)^{-1}, $$
/// the same as an update with the perfect measurement `d = D x` (`R = 0`). With
/// [`CovarianceTreatment::ProjectActive`] the covariance is `P̃ = (I − K D) P` (eq. 14).
///
/// The multipliers `λ = (D P Dᵀ)⁻¹ (D x − d)` satisfy `x̃ = x − P Dᵀ λ`.
///
/// Fails unless `P` is symmetric positive definite and `D` has full row rank (`D P Dᵀ`
/// positive definite).
pub fn project_equality(
    x: &DVector<f64>,
    p: &DMatrix<f64>,
    d: &DMatrix<f64>,
    rhs: &DVector<f64>,
    treatment: CovarianceTreatment,
) -> Result<ConstrainedEstimate, ConvexError> {
    let n = x.len();
    ensure_finite("state x", x)?;
    ensure_symmetric("covariance P", p, n)?;
    Cholesky::<f64, Dyn>::new(p, "covariance P")?;
    let r = d.nrows();
    ensure_shape("constraint matrix D", d, r, n)?;
    ensure_finite("constraint matrix D", d)?;
    ensure_shape("constraint values d", rhs, r, 1)?;
    ensure_finite("constraint values d", rhs)?;
    let pdt = p * d.transpose();
    let dpdt = d * &pdt;
    let chol = Cholesky::<f64, Dyn>::new(&dpdt, "D P Dᵀ (constraint rows dependent?)")?;
    let mut lambda = d * x - rhs;
    chol.solve_mut(&mut lambda);
    let x_new = x - &pdt * &lambda;
    let p_new = match treatment {
        CovarianceTreatment::Unchanged => p.clone(),
        CovarianceTreatment::ProjectActive => {
            // P − P Dᵀ (D P Dᵀ)⁻¹ D P
            let mut k_t = pdt.transpose();
            chol.solve_mut(&mut k_t);
            let mut p_new = p - &pdt * k_t;
            symmetrize(&mut p_new);
            p_new
        }
    };
    Ok(ConstrainedEstimate {
        x: x_new,
        p: p_new,
        active: (0..r).collect(),
        multipliers: lambda,
    })
}
