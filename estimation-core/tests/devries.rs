//! The De Vries derivation as a test (seed eqs. (1)–(3)).
//!
//! Expanding the Joseph form gives `P(+) = P − K Fᵀ − F Kᵀ + K D Kᵀ` with `F = P Hᵀ` (1) and
//! `D = H F + R` (2), an identity in `K`: with `G = F − K D/2`, `P(+) = P − G Kᵀ − (G Kᵀ)ᵀ`
//! (3) for ANY gain. The conventional `(I − K H) P` equals it only for the optimal gain
//! `K = F D⁻¹`.

use estimation_core::filter::{Conventional, DeVries, Filter, Gate, Joseph, Kalman};
use estimation_core::linalg::max_asymmetry;
use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2, Vector3};

fn setup() -> (Matrix3<f64>, nalgebra::Matrix2x3<f64>, Matrix2<f64>) {
    let p = Matrix3::new(2.0, 0.3, -0.4, 0.3, 1.7, 0.25, -0.4, 0.25, 0.9);
    let h = nalgebra::Matrix2x3::new(1.0, -0.3, 0.7, 0.2, 1.1, -0.5);
    let r = Matrix2::new(0.3, 0.05, 0.05, 0.45);
    (p, h, r)
}

fn updated<F: estimation_core::filter::CovarianceUpdate>(
    form: F,
    k: &Matrix3x2<f64>,
) -> Matrix3<f64> {
    let (p, h, r) = setup();
    let mut f = Kalman::new(Vector3::new(0.1, 0.2, 0.3), p, form).unwrap();
    f.correct_with_gain(&Vector2::new(0.5, -0.25), &h, &r, k)
        .unwrap()
}

#[test]
fn de_vries_equals_joseph_for_a_suboptimal_gain_and_conventional_does_not() {
    let (p, h, r) = setup();
    let s = h * p * h.transpose() + r;
    let k_opt = p * h.transpose() * s.try_inverse().unwrap(); // test oracle only
    // a deliberately suboptimal gain: the optimal one scaled and perturbed
    let k = k_opt * 0.6 + Matrix3x2::new(0.05, -0.02, 0.01, 0.03, -0.04, 0.02);
    let joseph = updated(Joseph, &k);
    let devries = updated(DeVries, &k);
    let conventional = updated(Conventional, &k);
    // the identity behind eq. (3), computed independently here
    let i_kh = Matrix3::identity() - k * h;
    let direct = i_kh * p * i_kh.transpose() + k * r * k.transpose();
    assert!((joseph - direct).norm() < 1e-14);
    assert!(
        (devries - joseph).norm() < 8.0 * f64::EPSILON * joseph.norm(),
        "{:e}",
        (devries - joseph).norm()
    );
    // the conventional form is wrong for this gain by far more than round-off: (I − KH)P
    // minus the Joseph form is F Kᵀ − K D Kᵀ = (F − K D) Kᵀ = −(K − K_opt) D Kᵀ, which
    // vanishes only for K = K_opt = F D⁻¹ and is not symmetric
    let gap = conventional - joseph;
    assert!(gap.norm() > 1e-3);
    let exact_gap = (p * h.transpose() - k * s) * k.transpose();
    assert!((gap - exact_gap).norm() < 1e-14);
    assert!((exact_gap + (k - k_opt) * s * k.transpose()).norm() < 1e-14);
    // De Vries is exactly symmetric by construction; the conventional form is not
    assert_eq!(max_asymmetry(&devries).0, 0.0);
    assert!(max_asymmetry(&conventional).0 > 1e-6);
    // and for the optimal gain all three agree to round-off
    let j = updated(Joseph, &k_opt);
    assert!((updated(DeVries, &k_opt) - j).norm() < 1e-14);
    assert!((updated(Conventional, &k_opt) - j).norm() < 1e-14);
}

#[test]
fn de_vries_output_is_exactly_symmetric_after_many_optimal_updates() {
    let (p, h, r) = setup();
    let mut f = Kalman::new(Vector3::zeros(), p, DeVries).unwrap();
    let phi = Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.1, 0.05, 0.0, 0.98);
    let q = Matrix3::identity() * 0.01;
    for _ in 0..200 {
        let xp = phi * f.state();
        f.propagate(xp, &phi, &q).unwrap();
        f.correct(&Vector2::new(0.1, -0.1), &h, &r, Gate::None)
            .unwrap();
        assert_eq!(max_asymmetry(f.covariance_ref()).0, 0.0);
    }
}
