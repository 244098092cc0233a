//! Cross-product (skew-symmetric) matrices, in the standard convention and in the course
//! notes' printed one.
//!
//! The standard matrix satisfies `[ω×] v = ω × v`. The notes (Day 3, Segment 2, "Detour into
//! cross product matrices", and the Segment 3 exercise) print
//! `Ω = [[0, ω₃, −ω₂], [−ω₃, 0, ω₁], [ω₂, −ω₁, 0]]`, which is the *transpose*, `−[ω×]`:
//! it gives `v × ω`, not `ω × v`. Equations (7), (20), (23)–(27) hold with the standard
//! matrix; the erratum and its numerical evidence are in `book/src/error-models.md`.

use estimation_core::Scalar;
use nalgebra::{Matrix3, Vector3};

/// The standard cross-product matrix `[ω×]`, with `[ω×] v = ω × v`.
pub fn skew_symmetric<S: Scalar>(w: &Vector3<S>) -> Matrix3<S> {
    let z = S::zero();
    Matrix3::new(z, -w[2], w[1], w[2], z, -w[0], -w[1], w[0], z)
}

/// The matrix printed in the course notes as the cross-product matrix of `ω`:
/// `[[0, ω₃, −ω₂], [−ω₃, 0, ω₁], [ω₂, −ω₁, 0]]`. It equals `−[ω×]` (an erratum: it
/// computes `v × ω`). Kept only to document and test the erratum.
pub fn notes_printed_cross_matrix<S: Scalar>(w: &Vector3<S>) -> Matrix3<S> {
    skew_symmetric(w).transpose()
}

/// The vector of the skew-symmetric part of `m`: the inverse of [`skew_symmetric`] on
/// skew-symmetric matrices, `vee([ω×]) = ω`.
pub fn vee<S: Scalar>(m: &Matrix3<S>) -> Vector3<S> {
    let half = S::from_f64(0.5);
    Vector3::new(
        (m[(2, 1)] - m[(1, 2)]) * half,
        (m[(0, 2)] - m[(2, 0)]) * half,
        (m[(1, 0)] - m[(0, 1)]) * half,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_matrix_is_the_cross_product_and_the_printed_one_is_its_negative() {
        let w = Vector3::new(0.3, -1.2, 2.5);
        let v = Vector3::new(-0.7, 0.4, 1.1);
        assert!((skew_symmetric(&w) * v - w.cross(&v)).norm() < 1e-15);
        assert!((notes_printed_cross_matrix(&w) * v - v.cross(&w)).norm() < 1e-15);
        assert!((notes_printed_cross_matrix(&w) + skew_symmetric(&w)).norm() < 1e-15);
        assert!((vee(&skew_symmetric(&w)) - w).norm() < 1e-15);
    }
}
