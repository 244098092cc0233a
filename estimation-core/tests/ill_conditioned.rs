//! The classic ill-conditioned measurement update (Grewal & Andrews, *Kalman Filtering:
//! Theory and Practice*, § "ill-conditioned example"; the seed, Day 3, Segment 1):
//!
//! `P0 = I₃`, `H = [[1, 1, 1], [1, 1, 1 + δ]]`, `R = δ² I₂`, with δ chosen so that
//! `1 + δ² == 1` in the working precision. The exact posterior is positive definite with
//! eigenvalues `1`, `O(1)` and `O(δ²)`; the forms differ in what round-off makes of it.
//!
//! The exact posterior of the *stored* data (`e = fl(1 + δ) − 1`, `r = fl(δ · δ)`) has a
//! closed form derived in the book chapter "Covariance updates" (every term is a sum of
//! positive quantities, so evaluating it in f64 is accurate to a few ulps, far below any
//! error measured here):
//!
//! with `det A = 2e² + 6r + 2re + re² + r²` and `g = r / det A`,
//! `P11 = P22 = ½ + g(2 + 2e + e² + r)/2`, `P12 = −½ + g(2 + 2e + e² + r)/2`,
//! `P13 = P23 = −g(2 + e)`, `P33 = g(4 + r)`.
//!
//! Run `cargo test -p estimation-core --test integration ill_conditioned:: -- --nocapture` for the table.

use estimation_core::Real;
use estimation_core::filter::{
    Conventional, CovarianceUpdate, DeVries, Filter, Gate, Joseph, Kalman, Sequential,
};
use estimation_core::health::CovarianceHealth;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, SymmetricEigen, Vector2, Vector3};

/// The exact posterior for `H = [[1,1,1],[1,1,1+e]]`, `R = r I`, `P0 = I` (f64 closed form).
fn exact_posterior(e: f64, r: f64) -> Matrix3<f64> {
    let det_a = 2.0 * e * e + 6.0 * r + 2.0 * r * e + r * e * e + r * r;
    let g = r / det_a;
    let a = g * (2.0 + 2.0 * e + e * e + r) / 2.0;
    let p11 = 0.5 + a;
    let p12 = -0.5 + a;
    let p13 = -g * (2.0 + e);
    let p33 = g * (4.0 + r);
    Matrix3::new(p11, p12, p13, p12, p11, p13, p13, p13, p33)
}

/// The smallest exact eigenvalue: `det(P_r)/λ_max(P_r)` on the 2-D range of `Hᵀ`, where
/// `det P_r = r²/det A` and `tr P_r = g(6 + 2e + e² + 2r)` (the third eigenvalue is 1).
fn exact_min_eigenvalue(e: f64, r: f64) -> f64 {
    let det_a = 2.0 * e * e + 6.0 * r + 2.0 * r * e + r * e * e + r * r;
    let g = r / det_a;
    let tr = g * (6.0 + 2.0 * e + e * e + 2.0 * r);
    let det = r * r / det_a;
    let lmax = 0.5 * tr + (0.25 * tr * tr - det).sqrt();
    det / lmax
}

#[test]
fn closed_form_is_the_posterior() {
    // moderate e, r: the f64 Joseph update is accurate to round-off here
    for (e, r) in [(0.5, 0.3), (0.1, 0.01), (1e-3, 1e-4)] {
        let h = Matrix2x3::new(1.0, 1.0, 1.0, 1.0, 1.0, 1.0 + e);
        let mut f = Kalman::new(Vector3::zeros(), Matrix3::identity(), Joseph).unwrap();
        f.correct(
            &Vector2::zeros(),
            &h,
            &(Matrix2::identity() * r),
            Gate::None,
        )
        .unwrap();
        let exact = exact_posterior(e, r);
        assert!((f.covariance() - exact).norm() < 1e-12, "e={e} r={r}");
        // information form: (I + Hᵀ H / r) P(+) = I
        let info = Matrix3::identity() + h.transpose() * h / r;
        let tol = 16.0 * f64::EPSILON * info.norm() * exact.norm();
        assert!(
            (info * exact - Matrix3::identity()).norm() < tol,
            "e={e} r={r}"
        );
        let lmin = SymmetricEigen::new(exact).eigenvalues.min();
        assert!((lmin - exact_min_eigenvalue(e, r)).abs() < 1e-12 * lmin.max(1e-300) + 1e-15);
    }
}

/// What one form did to P.
#[derive(Debug, Clone, PartialEq)]
enum Outcome {
    /// The update returned an error (`what`, failing pivot index).
    Failed(String, usize),
    /// The update returned a P(+).
    Done {
        min_eigenvalue: f64,
        negative_diagonal: Option<usize>,
        /// `None` if the Cholesky factorization of P(+) succeeds, else the failing pivot.
        cholesky_failure: Option<usize>,
        symmetry_error: f64,
        /// ‖P − P_exact‖_F / ‖P_exact‖_F
        relative_error: f64,
    },
}

fn outcome<T: Real, F: Filter<T, nalgebra::Const<3>>>(
    mut f: F,
    delta: T,
    exact: &Matrix3<f64>,
) -> Outcome {
    let one = T::one();
    let h = Matrix2x3::new(one, one, one, one, one, one + delta);
    let r = Matrix2::identity() * (delta * delta);
    let result = f.correct(&Vector2::zeros(), &h, &r, Gate::None);
    if result.is_err() {
        // a failed update leaves the filter exactly as it was
        assert_eq!(f.covariance(), Matrix3::identity());
        assert_eq!(f.state(), &Vector3::zeros());
    }
    match result {
        Err(estimation_core::EstimationError::NotPositiveDefinite { what, index, .. }) => {
            Outcome::Failed(what.to_string(), index)
        }
        Err(e) => Outcome::Failed(e.to_string(), usize::MAX),
        Ok(_) => {
            let p = f.covariance();
            let health = CovarianceHealth::of(&p).unwrap();
            let p64 = p.map(|v| v.to_f64_lossless());
            println!("P(+) = {p64:.6e}");
            Outcome::Done {
                min_eigenvalue: health.min_eigenvalue.to_f64_lossless(),
                negative_diagonal: health.negative_diagonal.map(|d| d.0),
                cholesky_failure: health.cholesky_failure.map(|f| f.0),
                symmetry_error: health.symmetry_error.to_f64_lossless(),
                relative_error: (p64 - exact).norm() / exact.norm(),
            }
        }
    }
}

fn batch<T: Real, F: CovarianceUpdate>(form: F) -> Kalman<T, nalgebra::Const<3>, F> {
    Kalman::new(Vector3::zeros(), Matrix3::identity(), form).unwrap()
}

fn sequential<T: Real, F: CovarianceUpdate>(form: F) -> Sequential<T, nalgebra::Const<3>, F> {
    Sequential::new(Vector3::zeros(), Matrix3::identity(), form).unwrap()
}

/// Runs every form in precision `T` with the given δ; returns (exact λmin, rows).
fn table<T: Real>(delta: T) -> (f64, Vec<(&'static str, Outcome)>) {
    let one = T::one();
    assert!(
        one + delta * delta == one,
        "δ² must vanish against 1 in {}",
        T::NAME
    );
    let e = ((one + delta) - one).to_f64_lossless(); // exact (Sterbenz)
    let r = (delta * delta).to_f64_lossless();
    let exact = exact_posterior(e, r);
    let rows = vec![
        (
            "batch conventional",
            outcome(batch::<T, _>(Conventional), delta, &exact),
        ),
        (
            "batch joseph",
            outcome(batch::<T, _>(Joseph), delta, &exact),
        ),
        (
            "batch devries",
            outcome(batch::<T, _>(DeVries), delta, &exact),
        ),
        (
            "sequential conventional",
            outcome(sequential::<T, _>(Conventional), delta, &exact),
        ),
        (
            "sequential joseph",
            outcome(sequential::<T, _>(Joseph), delta, &exact),
        ),
        (
            "sequential devries",
            outcome(sequential::<T, _>(DeVries), delta, &exact),
        ),
    ];
    println!("exact P(+) = {exact:.6e}");
    println!(
        "\n{} δ = {:e}: exact λmin = {:.3e}",
        T::NAME,
        delta.to_f64_lossless(),
        exact_min_eigenvalue(e, r)
    );
    println!("| form | outcome | λmin | neg. diag | Cholesky | asymmetry | ‖P−P*‖/‖P*‖ |");
    println!("|---|---|---|---|---|---|---|");
    for (name, o) in &rows {
        match o {
            Outcome::Failed(what, i) => {
                println!("| {name} | error: {what} not PD, pivot {i} | | | | | |")
            }
            Outcome::Done {
                min_eigenvalue,
                negative_diagonal,
                cholesky_failure,
                symmetry_error,
                relative_error,
            } => println!(
                "| {name} | P(+) | {min_eigenvalue:.3e} | {} | {} | {symmetry_error:.1e} | {relative_error:.2e} |",
                negative_diagonal.map_or("none".to_string(), |i| format!("P{i}{i}")),
                cholesky_failure.map_or("succeeds".to_string(), |i| format!("fails at pivot {i}")),
            ),
        }
    }
    (exact_min_eigenvalue(e, r), rows)
}

fn failed_at(rows: &[(&str, Outcome)], name: &str) -> Option<(String, usize)> {
    rows.iter().find(|r| r.0 == name).and_then(|r| match &r.1 {
        Outcome::Failed(what, i) => Some((what.clone(), *i)),
        Outcome::Done { .. } => None,
    })
}

fn done(rows: &[(&str, Outcome)], name: &str) -> (f64, Option<usize>, Option<usize>, f64, f64) {
    match &rows.iter().find(|r| r.0 == name).unwrap().1 {
        Outcome::Done {
            min_eigenvalue,
            negative_diagonal,
            cholesky_failure,
            symmetry_error,
            relative_error,
        } => (
            *min_eigenvalue,
            *negative_diagonal,
            *cholesky_failure,
            *symmetry_error,
            *relative_error,
        ),
        Outcome::Failed(what, i) => panic!("{name}: failed ({what}, pivot {i})"),
    }
}

/// The batch forms never reach their covariance formula: `S` is stored as
/// `[[3, 3+e], [3+e, 3+2e]]` (δ² vanished against 3), whose determinant is `−e²`, and its
/// Cholesky factorization fails at pivot 1. The failure is reported, not a garbage `P`.
fn assert_batch_forms_fail_on_s(rows: &[(&str, Outcome)]) {
    for name in ["batch conventional", "batch joseph", "batch devries"] {
        assert_eq!(
            failed_at(rows, name),
            Some(("innovation covariance S".to_string(), 1)),
            "{name}"
        );
    }
}

// The assertions below record what was OBSERVED (see the book chapter's table). A change in
// the order of floating-point operations inside an update form may legitimately move a row
// from one outcome to another; if so, update the table and these assertions together.

#[test]
fn f64_ill_conditioned() {
    let (exact_lmin, rows) = table(1e-8f64);
    assert!(exact_lmin > 0.0 && exact_lmin < 1e-16);
    assert_batch_forms_fail_on_s(&rows);
    // sequential conventional and De Vries: exactly symmetric, no negative diagonal, but
    // numerically singular (Cholesky fails at pivot 2) and about 9 % off the exact posterior
    for name in ["sequential conventional", "sequential devries"] {
        let (lmin, neg, chol, asym, rel) = done(&rows, name);
        assert_eq!((neg, chol, asym), (None, Some(2), 0.0), "{name}");
        assert!(lmin.abs() < 1e-15, "{name}: λmin {lmin:e}");
        assert!(rel > 0.05 && rel < 0.2, "{name}: {rel:e}");
    }
    // sequential Joseph: the gain of the second scalar is O(1/δ); the O(n²m) form keeps
    // P(+) exactly symmetric and positive definite, but it is about 12 % off the exact
    // posterior: a positive definite but wrong P, which no health check flags
    let (lmin, neg, chol, asym, rel) = done(&rows, "sequential joseph");
    assert_eq!((neg, chol, asym), (None, None, 0.0));
    assert!(lmin > 0.0 && rel > 0.05, "{lmin:e} {asym:e} {rel:e}");
}

#[test]
fn f32_ill_conditioned() {
    let (exact_lmin, rows) = table(1e-4f32);
    assert!(exact_lmin > 0.0 && exact_lmin < 1e-8);
    assert_batch_forms_fail_on_s(&rows);
    // sequential conventional and De Vries: the second scalar's h P hᵀ + r comes out ≤ 0
    for name in ["sequential conventional", "sequential devries"] {
        let (what, i) = failed_at(&rows, name).unwrap_or_else(|| panic!("{name} did not fail"));
        assert!(
            what.starts_with("scalar innovation variance"),
            "{name}: {what}"
        );
        assert_eq!(i, 1, "{name}");
    }
    // sequential Joseph (the O(n²m) form M − (MHᵀ − KR)Kᵀ): exactly symmetric but
    // indefinite (λmin ≈ −6e−5, Cholesky fails at pivot 2) and 12 % off; the explicit
    // congruence (`JosephCongruence`, tests/ud_ill_conditioned.rs) stays positive definite
    // here, 19 % off
    let (lmin, neg, chol, asym, rel) = done(&rows, "sequential joseph");
    assert_eq!((neg, chol, asym), (None, Some(2), 0.0));
    assert!(lmin < 0.0 && rel > 0.1, "{lmin:e} {asym:e} {rel:e}");
}
