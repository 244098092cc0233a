//! Evidence for the errata in the course notes listed in `book/src/errata.md`.

use estimation_core::EstimationError;
use estimation_core::linalg::Cholesky;
use nalgebra::{Matrix2, matrix};

/// Erratum 1: the unit round-off `u` (largest ε with 1 + ε = 1) is half of the machine
/// epsilon that MATLAB's `eps` and Rust's `f64::EPSILON` hold.
#[test]
fn machine_epsilon_is_twice_the_unit_round_off() {
    let u64_ = f64::EPSILON / 2.0;
    assert_eq!(u64_, 2f64.powi(-53));
    assert_eq!(1.0 + u64_, 1.0);
    assert_ne!(1.0 + f64::EPSILON, 1.0);
    // u is the largest such ε: the next larger number already changes 1
    assert_ne!(1.0 + u64_ * (1.0 + f64::EPSILON), 1.0);
    let u32_ = f32::EPSILON / 2.0;
    assert_eq!(u32_, 2f32.powi(-24));
    assert_eq!(1.0f32 + u32_, 1.0);
    assert_ne!(1.0f32 + f32::EPSILON, 1.0);
    assert_ne!(1.0f32 + u32_ * (1.0 + f32::EPSILON), 1.0);
}

/// The notes' UD algorithm (Grewal & Andrews), transcribed with 0-based indices.
fn ud_notes(p: &Matrix2<f64>) -> (Matrix2<f64>, Matrix2<f64>) {
    let m = 2;
    let (mut u, mut d) = (Matrix2::zeros(), Matrix2::zeros());
    for j in (0..m).rev() {
        for i in (0..=j).rev() {
            let mut covar = p[(i, j)];
            for k in j + 1..m {
                covar -= u[(i, k)] * d[(k, k)] * u[(j, k)];
            }
            if i == j {
                d[(j, j)] = covar;
                u[(j, j)] = 1.0;
            } else {
                u[(i, j)] = covar / d[(j, j)];
            }
        }
    }
    (u, d)
}

/// Erratum 2: M = v vᵀ with v = [1, −2]ᵀ is singular, so only semi-definite.
#[test]
fn exercise_matrix_is_only_semidefinite() {
    let v = nalgebra::Vector2::new(1.0, -2.0);
    let m = v * v.transpose();
    assert_eq!(m.determinant(), 0.0);
    let (u, d) = ud_notes(&m);
    assert_eq!(d, Matrix2::new(0.0, 0.0, 0.0, 4.0));
    assert_eq!(u, Matrix2::new(1.0, -0.5, 0.0, 1.0));
    assert_eq!(u * d * u.transpose(), m);
    match Cholesky::new(&m, "M") {
        Err(EstimationError::NotPositiveDefinite {
            index: 1, pivot, ..
        }) => {
            assert_eq!(pivot, 0.0)
        }
        other => panic!("expected a failing pivot 1, got {other:?}"),
    }
    // the suggested replacement is positive definite
    assert!(Cholesky::new(&(m + Matrix2::identity()), "M + I").is_ok());
}

/// Erratum 4: λmax/λmin is not the condition number of a non-symmetric matrix.
#[test]
fn eigenvalue_ratio_is_not_the_condition_number_of_a_general_matrix() {
    let a: Matrix2<f64> = matrix![1.0, 1e3; 0.0, 1.0];
    let eig = a.eigenvalues().expect("real eigenvalues");
    assert_eq!((eig[0], eig[1]), (1.0, 1.0));
    let s = a.singular_values();
    let cond = s.max() / s.min();
    assert!((cond - 1e6).abs() < 1e-3 * 1e6, "{cond}");
    // for a symmetric positive definite matrix the two agree
    let p: Matrix2<f64> = matrix![4.0, 1.0; 1.0, 3.0];
    let e = p.symmetric_eigenvalues();
    let s = p.singular_values();
    assert!((e.max() / e.min() - s.max() / s.min()).abs() < 1e-12);
}
