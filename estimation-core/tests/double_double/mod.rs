//! A scalar of the user's own through every filter: the double-double [`Dd`] runs the
//! conventional, Joseph, De Vries, sequential and UD filters of `estimation-core`, which know
//! it only as a [`Real`](estimation_core::Real).
//!
//! - On a well-conditioned problem the forms agree with each other to double-double round-off
//!   (≤ 1e-28), and with `f64` to `f64` round-off: the double-double path computes the same
//!   filter, 16 digits further.
//! - On the ill-conditioned problem of the numerical-stability chapter (`P0 = I₃`,
//!   `H = [[1,1,1],[1,1,1+δ]]`, `R = δ² I`), solved for the data as stored in `f32` and in
//!   `f64`, double-double gives the posterior against which the `f64` and `f32` forms are
//!   measured. Its own error is bounded by `u · κ(S)` (u = 2⁻¹⁰⁶, κ(S) ≈ 6/λ_min(S) the
//!   condition of the innovation covariance), which the test states and checks.
//!
//! `cargo test -p estimation-core --test integration double_double -- --nocapture` prints the
//! tables.

pub mod scalar;

use crate::ud_common;
use estimation_core::Real;
use estimation_core::filter::{
    Conventional, CovarianceUpdate, DeVries, Filter, Gate, Joseph, JosephCongruence, Kalman,
    Sequential,
};
use estimation_core::ud::Ud;
use nalgebra::{Matrix2, Matrix2x3, Matrix3, SMatrix, SVector, Vector2, Vector3};
pub use scalar::Dd;

/// The ill-conditioned problem with the stored data `e = fl(1 + δ) − 1` and `r = fl(δ²)`
/// of a working precision, in precision `T`.
fn problem<T: Real>(e: f64, r: f64) -> (Matrix2x3<T>, Matrix2<T>) {
    let one = T::one();
    let h = Matrix2x3::new(one, one, one, one, one, one + T::of(e));
    (h, Matrix2::identity() * T::of(r))
}

/// The stored data of the problem of precision `T` (`ud_common`'s δ for `f32` and `f64`).
fn stored_data<T: Real>() -> (f64, f64) {
    let (_, h, r) = ud_common::problem::<T>();
    (
        h[(1, 2)].to_f64_lossless() - 1.0,
        r[(0, 0)].to_f64_lossless(),
    )
}

/// The closed form of the posterior `(I + HᵀH/r)⁻¹` (the numerical-stability chapter's
/// derivation) evaluated in double-double: every term is a sum of positive quantities of
/// exact `f64` data, so this is accurate to a few units of 2⁻¹⁰⁶.
fn closed_form(e: f64, r: f64) -> Matrix3<Dd> {
    let (e, r) = (Dd::of(e), Dd::of(r));
    let (two, four, six) = (Dd::of(2.0), Dd::of(4.0), Dd::of(6.0));
    let ee = e * e;
    let den = ee * r + two * ee + two * e * r + r * r + six * r;
    let p00 = (ee * r + ee + two * e * r + r * r + four * r) / den;
    let p01 = -(ee + two * r) / den;
    let p02 = -(r * (e + two)) / den;
    let p22 = r * (r + four) / den;
    Matrix3::new(p00, p01, p02, p01, p00, p02, p02, p02, p22)
}

/// `‖A − B‖_F / ‖B‖_F` in double-double.
fn relative_error(a: &Matrix3<Dd>, b: &Matrix3<Dd>) -> f64 {
    ((a - b).norm() / b.norm()).to_f64_lossless()
}

/// The posterior of one update from `N(0, I)`, or the update's error.
fn posterior<T: Real, F: Filter<T, nalgebra::U3>>(
    f: estimation_core::Result<F>,
    h: &Matrix2x3<T>,
    r: &Matrix2<T>,
) -> Result<Matrix3<T>, String> {
    let mut f = f.map_err(|e| e.to_string())?;
    f.correct(&Vector2::zeros(), h, r, Gate::None)
        .map_err(|e| e.to_string())?;
    Ok(f.covariance())
}

/// The posterior of every form in precision `T`, by name (or the form's error).
fn every_form<T: Real>(
    h: &Matrix2x3<T>,
    r: &Matrix2<T>,
) -> Vec<(&'static str, Result<Matrix3<T>, String>)> {
    let (x0, p0) = (Vector3::zeros(), Matrix3::identity());
    fn kalman<T: Real, F: CovarianceUpdate>(
        form: F,
    ) -> estimation_core::Result<Kalman<T, nalgebra::U3, F>> {
        Kalman::new(Vector3::zeros(), Matrix3::identity(), form)
    }
    vec![
        ("conventional", posterior(kalman(Conventional), h, r)),
        ("joseph", posterior(kalman(Joseph), h, r)),
        (
            "joseph-congruence",
            posterior(kalman(JosephCongruence), h, r),
        ),
        ("devries", posterior(kalman(DeVries), h, r)),
        (
            "sequential",
            posterior(Sequential::new(x0, p0, Joseph), h, r),
        ),
        ("ud", posterior(Ud::new(x0, p0), h, r)),
    ]
}

/// The smallest eigenvalue of `S = H Hᵀ + r I` over its largest (`1/κ(S)`), in closed form:
/// `λ = (tr ∓ √(tr² − 4 det)) / 2` with `det = det(HHᵀ) + r tr(HHᵀ) + r²`, evaluated as
/// `det / λ_max` (no cancellation).
fn inverse_condition(e: f64, r: f64) -> f64 {
    let (a, b, c) = (3.0 + r, 3.0 + e, 3.0 + 2.0 * e + e * e + r);
    let det = 2.0 * e * e + r * (6.0 + 2.0 * e + e * e) + r * r;
    let tr = a + c;
    let lmax = 0.5 * tr + (0.25 * (a - c) * (a - c) + b * b).sqrt();
    det / lmax / lmax
}

#[test]
fn every_form_runs_in_double_double_and_agrees_to_its_round_off() {
    // a well-conditioned 6-state problem with predictions: the forms differ only by
    // round-off, which is 2⁻¹⁰⁶ here
    const N: usize = 6;
    let mut rng = ud_common::Rng::new(0x5eed_d0b1e);
    let spd = |rng: &mut ud_common::Rng| {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| rng.normal());
        a * a.transpose() + SMatrix::<f64, N, N>::identity()
    };
    let phi64 = SMatrix::<f64, N, N>::identity() + SMatrix::from_fn(|_, _| 0.1 * rng.normal());
    let (p0, q) = (spd(&mut rng), spd(&mut rng) * 0.01);
    let h64 = SMatrix::<f64, 2, N>::from_fn(|_, _| rng.normal());
    let r64 = Matrix2::new(0.5, 0.1, 0.1, 0.3);
    let z: Vec<Vector2<f64>> = (0..20)
        .map(|_| Vector2::new(rng.normal(), rng.normal()))
        .collect();

    fn run<T: Real, F: Filter<T, nalgebra::Const<N>>>(
        mut f: F,
        phi: &SMatrix<f64, N, N>,
        q: &SMatrix<f64, N, N>,
        h: &SMatrix<f64, 2, N>,
        r: &Matrix2<f64>,
        z: &[Vector2<f64>],
    ) -> (SVector<T, N>, SMatrix<T, N, N>) {
        let (phi, q, h, r) = (phi.map(T::of), q.map(T::of), h.map(T::of), r.map(T::of));
        for zk in z {
            let x_pred = phi * f.state();
            f.propagate(x_pred, &phi, &q).expect("predict");
            let nu = zk.map(T::of) - h * f.state();
            f.correct(&nu, &h, &r, Gate::None).expect("update");
        }
        (*f.state(), f.covariance())
    }
    macro_rules! all {
        ($t:ty) => {{
            let x0 = SVector::<$t, N>::zeros();
            let p = p0.map(<$t>::of);
            vec![
                (
                    "conventional",
                    run(
                        Kalman::new(x0, p, Conventional).unwrap(),
                        &phi64,
                        &q,
                        &h64,
                        &r64,
                        &z,
                    ),
                ),
                (
                    "joseph",
                    run(
                        Kalman::new(x0, p, Joseph).unwrap(),
                        &phi64,
                        &q,
                        &h64,
                        &r64,
                        &z,
                    ),
                ),
                (
                    "devries",
                    run(
                        Kalman::new(x0, p, DeVries).unwrap(),
                        &phi64,
                        &q,
                        &h64,
                        &r64,
                        &z,
                    ),
                ),
                (
                    "sequential",
                    run(
                        Sequential::new(x0, p, Joseph).unwrap(),
                        &phi64,
                        &q,
                        &h64,
                        &r64,
                        &z,
                    ),
                ),
                (
                    "ud",
                    run(Ud::new(x0, p).unwrap(), &phi64, &q, &h64, &r64, &z),
                ),
            ]
        }};
    }
    let dd = all!(Dd);
    let f64s = all!(f64);
    let (x_ref, p_ref) = &dd[1].1;
    for ((name, (x, p)), (_, (x64, p64))) in dd.iter().zip(&f64s) {
        let ex = ((x - x_ref).norm() / x_ref.norm()).to_f64_lossless();
        let ep = ((p - p_ref).norm() / p_ref.norm()).to_f64_lossless();
        let x64_dd = x64.map(Dd::of);
        let p64_dd = p64.map(Dd::of);
        let ex64 = ((x64_dd - x_ref).norm() / x_ref.norm()).to_f64_lossless();
        let ep64 = ((p64_dd - p_ref).norm() / p_ref.norm()).to_f64_lossless();
        println!(
            "{name:>12}: double-double vs Joseph x {ex:.1e} P {ep:.1e}; f64 vs double-double x {ex64:.1e} P {ep64:.1e}"
        );
        assert!(ex < 1e-28 && ep < 1e-28, "{name}: {ex:e} {ep:e}");
        assert!(ex64 < 1e-12 && ep64 < 1e-12, "{name}: {ex64:e} {ep64:e}");
        // f64 is not double-double: its error is at least its own round-off somewhere
        assert!(
            ep64 > 1e-18,
            "{name}: f64 agrees with double-double to {ep64:e}?"
        );
    }
}

#[test]
fn ill_conditioned_posterior_in_double_double() {
    println!("| data of | κ(S) | form | double-double rel. error | bound u·κ(S) |");
    println!("|---|---|---|---|---|");
    for (data, (e, r)) in [("f32", stored_data::<f32>()), ("f64", stored_data::<f64>())] {
        let exact = closed_form(e, r);
        let kappa = 1.0 / inverse_condition(e, r);
        let bound = Dd::unit_roundoff().to_f64_lossless() * kappa;
        let (h, rr) = problem::<Dd>(e, r);
        for (form, p) in every_form(&h, &rr) {
            let p = p.unwrap_or_else(|e| panic!("{data} {form} failed in double-double: {e}"));
            let err = relative_error(&p, &exact);
            println!("| {data} | {kappa:.1e} | {form} | {err:.1e} | {bound:.1e} |");
            assert!(
                err <= 16.0 * bound,
                "{data} {form}: {err:e} > 16 u κ(S) = {:e}",
                16.0 * bound
            );
            // the square-root and Joseph forms keep to double-double round-off far below
            // the bound: the exact posterior of both problems
            match form {
                "ud" => assert!(err <= 1e-25, "{data} {form}: {err:e}"),
                "joseph" | "joseph-congruence" => assert!(err <= 1e-24, "{data} {form}: {err:e}"),
                _ => {}
            }
        }
    }
}

#[test]
fn f64_round_off_of_each_form_against_double_double() {
    // the double-double posterior of the f64 problem as reference: the f64 forms' error
    // measured against it equals their error against the f64 closed form (which is accurate
    // to a few f64 ulps), to well within the error itself
    let (e, r) = stored_data::<f64>();
    let (h, rr) = problem::<Dd>(e, r);
    let reference = posterior(Ud::new(Vector3::zeros(), Matrix3::identity()), &h, &rr)
        .expect("the double-double UD update runs");
    let closed = ud_common::exact_posterior::<f64>().map(Dd::of);
    let (h64, r64) = problem::<f64>(e, r);
    println!("| f64 form | rel. error vs double-double | vs f64 closed form |");
    println!("|---|---|---|");
    let mut measured = Vec::new();
    for (form, p) in every_form(&h64, &r64) {
        match p {
            Err(e) => println!("| {form} | error: {e} | |"),
            Ok(p) => {
                let p = p.map(Dd::of);
                let (a, b) = (relative_error(&p, &reference), relative_error(&p, &closed));
                println!("| {form} | {a:.3e} | {b:.3e} |");
                assert!((a - b).abs() <= 1e-3 * a + 1e-13, "{form}: {a:e} vs {b:e}");
                measured.push(form);
            }
        }
    }
    // in f64 `1 + δ² = 1`: S = H Hᵀ + R is singular as stored and every batch form fails;
    // the scalar updates of the sequential and UD filters run
    assert_eq!(measured, ["sequential", "ud"]);
}
