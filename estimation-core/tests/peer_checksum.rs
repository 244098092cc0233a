//! The benchmark problem is the peers' problem: after 1000 steps of predict + update on
//! `benches/support/peer_problem.rs`, `trace(P)` and `sum(x)` match the checksums printed by the
//! peer implementations (numpy/filterpy and Eigen, `peers/`'s RESULT
//! lines, last two columns; the peers agree among themselves to ≤ 4e-9 relative).
//!
//! This guards both the generator (a wrong fill order or seed changes the checksums at the
//! first digit) and the fast kernels inside `Kalman::propagate` / `correct` for every update
//! form, on the dynamic and the static-size path.

use estimation_core::filter::{
    Conventional, CovarianceUpdate, DeVries, Filter, Gate, Joseph, Kalman,
};
#[path = "../benches/support/peer_problem.rs"]
mod peer_problem;
use estimation_core::random::SplitMix64;
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};
use peer_problem::{CHECK_STEPS, NZ, PeerProblem, peer_problem, peer_problem_static};

/// `(n, m, trace(P), sum(x))` as printed by the peers (numpy_joseph / filterpy_kf lines of
/// `results/numpy_openblas_env_unset.txt`, identical in every other results file).
const PEER_CHECKSUMS: [(usize, usize, f64, f64); 6] = [
    (9, 3, 9.663220753091e-03, 3.503187354706e-02),
    (9, 6, 8.689458416091e-03, 3.649458501360e-01),
    (15, 3, 1.831792374441e-02, 3.930585773566e-02),
    (15, 6, 1.588936415328e-02, -1.680665978063e-01),
    (21, 3, 2.614785673655e-02, 6.456501862048e-02),
    (21, 6, 2.319629430254e-02, 1.327741890637e-01),
];

/// The peers print 13 significant digits; their mutual agreement is 4e-9.
const TOLERANCE: f64 = 1e-9;

/// Runs the peers' 1000-step check: `x₀ = 0`, `P₀ = I`, predict then update with
/// `z[k & (NZ − 1)]`. Returns `(trace(P), sum(x))`.
fn run<N: Dim, M: Dim, F: CovarianceUpdate>(p: &PeerProblem<N, M>, form: F) -> (f64, f64)
where
    DefaultAllocator: Allocator<N, N>
        + Allocator<N>
        + Allocator<M, N>
        + Allocator<N, M>
        + Allocator<M, M>
        + Allocator<M>,
{
    let (n, _) = p.phi.shape_generic();
    let x0 = OVector::<f64, N>::zeros_generic(n, nalgebra::Const::<1>);
    let p0 = OMatrix::<f64, N, N>::identity_generic(n, n);
    let mut kf = Kalman::new(x0, p0, form).unwrap();
    for k in 0..CHECK_STEPS {
        let x_pred = &p.phi * kf.state();
        kf.propagate(x_pred, &p.phi, &p.q).unwrap();
        let nu = &p.z[k & (NZ - 1)] - &p.h * kf.state();
        let report = kf.correct(&nu, &p.h, &p.r, Gate::None).unwrap();
        assert!(report.accepted);
    }
    (kf.covariance_ref().trace(), kf.state().sum())
}

fn check(what: &str, n: usize, m: usize, got: (f64, f64)) {
    let &(_, _, tr, sx) = PEER_CHECKSUMS
        .iter()
        .find(|c| c.0 == n && c.1 == m)
        .unwrap();
    let e_tr = (got.0 - tr).abs() / tr.abs();
    let e_sx = (got.1 - sx).abs() / sx.abs();
    assert!(
        e_tr < TOLERANCE && e_sx < TOLERANCE,
        "{what} n={n} m={m}: trace(P) {:.12e} vs peers {tr:.12e} (rel {e_tr:.1e}), \
         sum(x) {:.12e} vs peers {sx:.12e} (rel {e_sx:.1e})",
        got.0,
        got.1
    );
}

#[test]
fn dynamic_filters_reproduce_peer_checksums_for_every_form() {
    for &(n, m, _, _) in &PEER_CHECKSUMS {
        let p = peer_problem(n, m);
        check("Joseph (Dyn)", n, m, run(&p, Joseph));
        check("DeVries (Dyn)", n, m, run(&p, DeVries));
        check("Conventional (Dyn)", n, m, run(&p, Conventional));
    }
}

macro_rules! static_case {
    ($n:literal, $m:literal) => {{
        let p = peer_problem_static::<$n, $m>();
        check("Joseph (Const)", $n, $m, run(&p, Joseph));
        check("DeVries (Const)", $n, $m, run(&p, DeVries));
        check("Conventional (Const)", $n, $m, run(&p, Conventional));
    }};
}

#[test]
fn static_filters_reproduce_peer_checksums_for_every_form() {
    static_case!(9, 3);
    static_case!(9, 6);
    static_case!(15, 3);
    static_case!(15, 6);
    static_case!(21, 3);
    static_case!(21, 6);
}

/// The fast kernels compute the textbook formulas: `Φ P Φᵀ + Q` for the prediction, and for a
/// deliberately suboptimal gain, `(I − KH) P (I − KH)ᵀ + K R Kᵀ` (Joseph and De Vries, both
/// valid for any gain) and `(I − KH) P` (conventional), on the static and the dynamic path.
#[test]
fn kernels_match_textbook_formulas_for_an_arbitrary_gain() {
    use nalgebra::{DMatrix, DVector};
    let p15 = peer_problem(15, 6);
    let (phi, q, h, r) = (&p15.phi, &p15.q, &p15.h, &p15.r);
    // a covariance from a short run
    let mut kf = Kalman::new(DVector::zeros(15), DMatrix::identity(15, 15), Joseph).unwrap();
    for k in 0..5 {
        let x_pred = phi * kf.state();
        kf.propagate(x_pred, phi, q).unwrap();
        let nu = &p15.z[k] - h * kf.state();
        kf.correct(&nu, h, r, Gate::None).unwrap();
    }
    let p0 = kf.covariance();
    let x_pred = phi * kf.state();
    kf.propagate(x_pred, phi, q).unwrap();
    let textbook_pred = phi * &p0 * phi.transpose() + q;
    let scale = textbook_pred.amax();
    assert!((kf.covariance_ref() - &textbook_pred).amax() < 1e-14 * scale);
    assert_eq!(kf.covariance_ref(), &kf.covariance_ref().transpose());

    let p = kf.covariance();
    let s = h * &p * h.transpose() + r;
    let k_opt = &p * h.transpose() * s.try_inverse().unwrap();
    // suboptimal: scaled and perturbed
    let k = &k_opt * 0.7 + DMatrix::from_fn(15, 6, |i, j| 1e-3 * ((i * 7 + j * 3) % 5) as f64);
    let i_kh = DMatrix::identity(15, 15) - &k * h;
    let joseph = &i_kh * &p * i_kh.transpose() + &k * r * k.transpose();
    let conventional = &i_kh * &p;
    let nu = DVector::from_element(6, 0.1);
    let tol = 1e-13 * p.amax();

    let mut a = Kalman::new(kf.state().clone(), p.clone(), Joseph).unwrap();
    let pa = a.correct_with_gain(&nu, h, r, &k).unwrap();
    assert!(
        (&pa - &joseph).amax() < tol,
        "Joseph {}",
        (&pa - &joseph).amax()
    );

    let mut b = Kalman::new(kf.state().clone(), p.clone(), DeVries).unwrap();
    let pb = b.correct_with_gain(&nu, h, r, &k).unwrap();
    assert!(
        (&pb - &joseph).amax() < tol,
        "De Vries {}",
        (&pb - &joseph).amax()
    );
    assert_eq!(pb, pb.transpose(), "De Vries is symmetric by construction");

    let mut c = Kalman::new(kf.state().clone(), p.clone(), Conventional).unwrap();
    let pc = c.correct_with_gain(&nu, h, r, &k).unwrap();
    assert!((&pc - &conventional).amax() < tol);
    // and with this gain the conventional form is wrong, as it should be
    assert!((&pc - &joseph).amax() > 1e3 * tol);

    // the static path computes the same numbers as the dynamic one
    let s15 = peer_problem_static::<15, 6>();
    let ps = nalgebra::SMatrix::<f64, 15, 15>::from_column_slice(p.as_slice());
    let ks = nalgebra::SMatrix::<f64, 15, 6>::from_column_slice(k.as_slice());
    let mut d = Kalman::new(nalgebra::SVector::<f64, 15>::zeros(), ps, Joseph).unwrap();
    let pd = d
        .correct_with_gain(&nalgebra::SVector::<f64, 6>::zeros(), &s15.h, &s15.r, &ks)
        .unwrap();
    assert!((DMatrix::from_column_slice(15, 15, pd.as_slice()) - &joseph).amax() < tol);
}

#[test]
fn static_and_dynamic_problems_are_identical() {
    let s = peer_problem_static::<9, 3>();
    let d = peer_problem(9, 3);
    assert_eq!(s.phi.as_slice(), d.phi.as_slice());
    assert_eq!(s.q.as_slice(), d.q.as_slice());
    assert_eq!(s.h.as_slice(), d.h.as_slice());
    assert_eq!(s.r.as_slice(), d.r.as_slice());
    assert_eq!(s.z[1023].as_slice(), d.z[1023].as_slice());
    // row-major fill: H's first row holds consecutive draws after A and B
    let mut g = SplitMix64::new(12345 + 9000 + 3);
    for _ in 0..2 * 81 {
        g.uniform();
    }
    assert_eq!(d.h[(0, 1)], {
        g.uniform();
        g.uniform()
    });
}
