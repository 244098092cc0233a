//! The angle between two subspaces, to compare a computed null space with a known one.

use super::rank::singular_values;
use crate::Result;
use nalgebra::DMatrix;

/// The largest principal angle (radians) between the column spaces of `a` and `b`
/// (each `n × k`, full column rank), from its sine (Golub & Van Loan §6.4.3):
///
/// $$ \sin\theta_{\max} = \big\| (I - Q_a Q_a^\top)\, Q_b \big\|_2 , $$
///
/// accurate for small angles where the cosine form is not. Subspaces of different
/// dimensions are `π/2` apart; two empty subspaces are `0` apart.
pub fn largest_principal_angle(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<f64> {
    crate::linalg::ensure_finite("subspace basis a", a)?;
    crate::linalg::ensure_finite("subspace basis b", b)?;
    if a.ncols() != b.ncols() || a.nrows() != b.nrows() {
        return Ok(std::f64::consts::FRAC_PI_2);
    }
    if a.ncols() == 0 {
        return Ok(0.0);
    }
    let qa = a.clone().qr().q();
    let qb = b.clone().qr().q();
    let residual = &qb - &qa * (qa.transpose() * &qb);
    let s = singular_values(&residual)?;
    Ok(s.first().copied().unwrap_or(0.0).clamp(0.0, 1.0).asin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_of_known_subspaces() {
        let e1 = DMatrix::from_column_slice(3, 1, &[1.0, 0.0, 0.0]);
        let e2 = DMatrix::from_column_slice(3, 1, &[0.0, 2.0, 0.0]);
        let t = 1e-9f64;
        let tilted = DMatrix::from_column_slice(3, 1, &[t.cos(), t.sin(), 0.0]);
        assert!(
            (largest_principal_angle(&e1, &e2).unwrap() - std::f64::consts::FRAC_PI_2).abs()
                < 1e-15
        );
        assert!((largest_principal_angle(&e1, &tilted).unwrap() - t).abs() < 1e-20);
        assert_eq!(largest_principal_angle(&e1, &(&e1 * 3.0)).unwrap(), 0.0);
    }
}
