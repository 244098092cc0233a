//! Numerical evidence for the errata recorded in the book chapter "Covariance updates"
//! (the course notes, Day 3, Segment 1).

use estimation_core::Real;
use estimation_core::linalg::Cholesky;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, SymmetricEigen};

/// "Unit round-off value is largest number ε such that 1 + ε = 1. In Matlab, the global
/// symbol eps stores the unit round-off value." Under round-to-nearest-even the largest
/// such ε is u = 2⁻⁵³ (f64), but Matlab's `eps` is 2⁻⁵² = `f64::EPSILON`, for which
/// 1 + eps ≠ 1: eps is the machine epsilon (the spacing at 1), twice the unit round-off.
#[test]
fn unit_roundoff_is_half_of_matlab_eps() {
    let u = f64::unit_roundoff();
    assert_eq!(u, 2f64.powi(-53));
    assert_eq!(1.0 + u, 1.0);
    // anything larger rounds up: the next double above u
    let above = f64::from_bits(u.to_bits() + 1);
    assert!(1.0 + above > 1.0);
    // Matlab's eps
    assert!(1.0 + std::hint::black_box(f64::EPSILON) > 1.0);
    assert_eq!(f64::EPSILON, 2.0 * u);
    // the same in single precision
    let u32 = f32::unit_roundoff();
    assert_eq!(1.0f32 + u32, 1.0);
    assert!(1.0f32 + f32::from_bits(u32.to_bits() + 1) > 1.0);
    assert!(1.0f32 + std::hint::black_box(f32::EPSILON) > 1.0);
}

/// "cond(M) = λmax/λmin": true for a symmetric positive definite M (the covariance case),
/// not in general. The 2-norm condition number is σmax/σmin; for a non-normal matrix the
/// eigenvalue ratio can be 1 while the matrix is nearly singular for inversion.
#[test]
fn eigenvalue_ratio_is_not_the_condition_number_of_a_general_matrix() {
    let m = Matrix2::new(1.0f64, 1e4, 0.0, 1.0); // eigenvalues 1, 1
    let sv = m.singular_values();
    let cond = sv.max() / sv.min();
    assert!(cond > 9.9e7, "{cond}");
    // for a symmetric positive definite matrix the two agree
    let s = Matrix2::new(4.0f64, 1.0, 1.0, 2.0);
    let ev = SymmetricEigen::new(s).eigenvalues;
    let sv = s.singular_values();
    assert!((ev.max() / ev.min() - sv.max() / sv.min()).abs() < 1e-12);
}

/// "Solve UDUᵀX = H … which will yield X = [HPHᵀ + R]⁻¹H": the dimensions are consistent
/// (S is m × m, H and X are m × n), but UDUᵀ is not a triangular system (it takes a back
/// substitution, a diagonal scaling and a forward substitution), and X is not the gain:
/// K = P Hᵀ S⁻¹ = P Xᵀ, because S is symmetric. (The UD filter proper factors P, not S.)
#[test]
fn solving_s_x_equals_h_gives_the_transposed_gain_after_multiplying_by_p() {
    let p = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.0);
    let h = Matrix2x3::new(1.0, 0.5, 0.0, 0.0, 1.0, -1.0);
    let r = Matrix2::new(0.5, 0.1, 0.1, 0.2);
    let s = h * p * h.transpose() + r;
    let mut x = h; // m × n
    Cholesky::new(&s, "S").unwrap().solve_mut(&mut x);
    let k_oracle = p * h.transpose() * s.try_inverse().unwrap();
    assert!((p * x.transpose() - k_oracle).norm() < 1e-14);
    assert_eq!(x.shape(), (2, 3));
}

/// Exercise 1: "Let v = [1 −2]ᵀ. Compute the positive definite, symmetric matrix M = vvᵀ."
/// M = [[1, −2], [−2, 4]] has rank 1 (eigenvalues 0 and 5): positive SEMI-definite. The
/// exercise's algorithm (Grewal & Andrews' UDUᵀ, transcribed here with 0-based indices and
/// without the listing's surplus `end`) still runs and yields U = [[1, −½], [0, 1]],
/// D = diag(0, 4): the zero pivot is the rank deficiency.
#[test]
fn exercise_matrix_is_only_semidefinite() {
    let v = nalgebra::Vector2::new(1.0f64, -2.0);
    let m = v * v.transpose();
    let ev = SymmetricEigen::new(m).eigenvalues;
    assert_eq!(ev.min(), 0.0);
    assert!((ev.max() - 5.0).abs() < 1e-14);
    assert!(Cholesky::new(&m, "M").is_err());
    let n = 2;
    let (mut u, mut d) = (Matrix2::<f64>::zeros(), Matrix2::<f64>::zeros());
    for j in (0..n).rev() {
        for i in (0..=j).rev() {
            let mut covar = m[(i, j)];
            for k in j + 1..n {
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
    assert_eq!(u, Matrix2::new(1.0, -0.5, 0.0, 1.0));
    assert_eq!(d, Matrix2::new(0.0, 0.0, 0.0, 4.0));
    assert_eq!(u * d * u.transpose(), m);
}
