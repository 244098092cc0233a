//! The ill-conditioned measurement problem `P0 = I₃`, `H = [[1,1,1],[1,1,1+δ]]`, `R = δ² I`,
//! `1 + δ² = 1` in the working precision, in f32 and f64, batch and sequential, through the
//! conventional, Joseph and De Vries forms and UD. The assertions record the behaviour
//! observed (see the table in the book chapter "Numerical stability"; regenerate it with
//! `cargo run -p estimation-core --example ill_conditioned`).

use crate::ud_common;

use estimation_core::Real;
use estimation_core::filter::{Filter, Gate};
use estimation_core::ud::Ud;
use nalgebra::{Matrix3, Vector2, Vector3};
use ud_common::{Outcome, Row, exact_posterior, problem, table};

fn row<'a>(rows: &'a [Row], form: &str, mode: &str) -> &'a Row {
    rows.iter()
        .find(|r| r.form == form && r.mode == mode)
        .unwrap()
}

fn is_s_failure(r: &Row) -> bool {
    matches!(&r.outcome, Outcome::Error(e) if e.starts_with("innovation covariance S is not positive definite"))
}

fn check_precision<T: Real>(
    ud_tolerance: f64,
    joseph_error_at_least: f64,
    joseph_outcome: Outcome,
) {
    // the premise: 1 + δ² == 1, 1 + δ != 1
    let d = ud_common::delta::<T>();
    assert_eq!(T::one() + d * d, T::one());
    assert_ne!(T::one() + d, T::one());
    let rows = table::<T>();
    println!("{}", ud_common::markdown(&rows));
    // batch: H P Hᵀ + R rounds to an indefinite S (its δ² terms are lost), so every
    // covariance form fails at the gain, reporting the failed Cholesky pivot of S
    for form in ["conventional", "joseph", "joseph-congruence", "devries"] {
        let r = row(&rows, form, "batch");
        assert!(is_s_failure(r), "{} batch {form}: {:?}", T::NAME, r.outcome);
    }
    // sequential: the first scalar update leaves a P(+) whose small direction is below
    // round-off; conventional and De Vries then meet a negative scalar S at the second row
    for form in ["conventional", "devries"] {
        let r = row(&rows, form, "sequential");
        assert!(
            is_s_failure(r),
            "{} sequential {form}: {:?}",
            T::NAME,
            r.outcome
        );
    }
    // Joseph survives the second row, but the huge gain (~1/δ) amplifies round-off into a
    // wrong P, exactly symmetric (one triangle mirrored) and far from the exact posterior,
    // with nothing to warn the user. The explicit congruence stays positive definite; the
    // O(n²m) form `M − (MHᵀ − KR)Kᵀ` is indefinite in f32 and positive definite in f64
    let c = row(&rows, "joseph-congruence", "sequential");
    assert_eq!(c.outcome, Outcome::SemiDefinite, "{} {c:?}", T::NAME);
    let j = row(&rows, "joseph", "sequential");
    assert_eq!(j.outcome, joseph_outcome, "{} {j:?}", T::NAME);
    for r in [c, j] {
        assert!(
            r.relative_error > joseph_error_at_least,
            "{} {r:?}",
            T::NAME
        );
        assert_eq!(r.asymmetry, 0.0);
    }
    // UD: semi-definite and close to the exact posterior, batch and sequential alike
    for mode in ["batch", "sequential"] {
        let r = row(&rows, "ud", mode);
        assert_eq!(
            r.outcome,
            Outcome::SemiDefinite,
            "{} ud {mode}: {r:?}",
            T::NAME
        );
        assert!(
            r.relative_error < ud_tolerance,
            "{} ud {mode}: {r:?}",
            T::NAME
        );
        assert_eq!(r.asymmetry, 0.0);
    }
}

#[test]
fn f32_forms_on_the_ill_conditioned_problem() {
    check_precision::<f32>(1e-4, 0.1, Outcome::NegativeEigenvalue);
}

#[test]
fn f64_forms_on_the_ill_conditioned_problem() {
    check_precision::<f64>(1e-9, 0.1, Outcome::SemiDefinite);
}

#[test]
fn ud_factors_stay_positive() {
    fn check<T: Real>() {
        let (p0, h, r) = problem::<T>();
        let mut f = Ud::new(Vector3::zeros(), p0).unwrap();
        f.correct(&Vector2::zeros(), &h, &r, Gate::None).unwrap();
        // D > 0 exactly: the products d_j α_{j−1}/α_j never cancel
        assert!(f.d().iter().all(|&d| d > T::zero()), "{}", f.d());
        // and its smallest element carries the tiny posterior variance that P cannot show
        let d_min = f.d().min().to_f64_lossless();
        assert!(d_min < 1e-6, "{d_min}");
    }
    check::<f32>();
    check::<f64>();
}

#[test]
fn exact_reference_is_the_information_form_posterior() {
    // independent check of the closed form on a well-conditioned instance: δ = 0.5 in f64,
    // against (I + HᵀH/r)⁻¹ by inversion
    let e = 0.5f64;
    let h = nalgebra::Matrix2x3::new(1.0, 1.0, 1.0, 1.0, 1.0, 1.0 + e);
    let info = Matrix3::identity() + h.transpose() * h / (e * e);
    let p = info.try_inverse().unwrap();
    let den = e * e * e * e + 2.0 * e * e + 2.0 * e * e * e + e.powi(4) + 6.0 * e * e;
    let r = e * e;
    let p00 = (e * e * r + e * e + 2.0 * e * r + r * r + 4.0 * r) / den;
    assert!((p[(0, 0)] - p00).abs() < 1e-14);
    // and the shared reference function is exact on the stored problem up to f64 round-off:
    // it is a posterior (P⁻¹ = I + HᵀH/r checked in f64 for the f32 problem, well scaled)
    let p_ref = exact_posterior::<f32>();
    let (_, h32, r32) = problem::<f32>();
    let h64 = h32.map(|v| v as f64);
    let info = Matrix3::identity() + h64.transpose() * h64 / (r32[(0, 0)] as f64);
    let resid = (info * p_ref - Matrix3::identity()).norm();
    assert!(resid < 1e-6, "{resid:e}");
}
