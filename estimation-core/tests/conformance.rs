//! Conformance: every filter variant runs the same seeded problems and gives the same
//! estimate and covariance to within 1e-9 relative on well-conditioned problems (f64), for
//! static (`Const`) and dynamic (`Dyn`) dimensions.

use estimation_core::filter::{AnyFilter, Filter, FilterKind, Gate};
use estimation_core::random::SplitMix64;
use nalgebra::{Const, DMatrix, DVector, Dyn, SMatrix, SVector};

/// A seeded linear problem: Φ, Q, H, R, x0, P0 and the measurements of a simulated truth.
struct Problem {
    phi: DMatrix<f64>,
    q: DMatrix<f64>,
    h: DMatrix<f64>,
    r: DMatrix<f64>,
    x0: DVector<f64>,
    p0: DMatrix<f64>,
    z: Vec<DVector<f64>>,
}

fn problem(seed: u64, n: usize, m: usize, diagonal_r: bool, steps: usize) -> Problem {
    let mut g = SplitMix64::new(seed);
    let phi = DMatrix::identity(n, n) + g.matrix(Dyn(n), Dyn(n)) * 0.1;
    let q = g.spd(n, 0.05) * 0.1;
    let h = g.matrix(Dyn(m), Dyn(n));
    let mut r = g.spd(m, 0.5);
    if diagonal_r {
        r = DMatrix::from_diagonal(&r.diagonal());
    }
    let x0 = DVector::from_fn(n, |_, _| g.uniform());
    let p0 = g.spd(n, 0.5);
    let mut x = x0.clone();
    let z = (0..steps)
        .map(|_| {
            x = &phi * &x + DVector::from_fn(n, |_, _| 0.1 * g.uniform());
            &h * &x + DVector::from_fn(m, |_, _| 0.3 * g.uniform())
        })
        .collect();
    Problem {
        phi,
        q,
        h,
        r,
        x0,
        p0,
        z,
    }
}

/// Runs `kind` on the problem with dynamic dimensions; returns the final (x, P) and NIS list.
fn run_dyn(kind: FilterKind, p: &Problem) -> (DVector<f64>, DMatrix<f64>, Vec<f64>) {
    let mut f = AnyFilter::new(kind, p.x0.clone(), p.p0.clone()).unwrap();
    let mut nis = Vec::new();
    for z in &p.z {
        let xp = &p.phi * f.state();
        f.propagate(xp, &p.phi, &p.q).unwrap();
        let nu = z - &p.h * f.state();
        nis.push(f.correct(&nu, &p.h, &p.r, Gate::None).unwrap().nis);
    }
    (f.state().clone(), f.covariance(), nis)
}

/// The same with static dimensions `N`, `M`.
fn run_static<const N: usize, const M: usize>(
    kind: FilterKind,
    p: &Problem,
) -> (DVector<f64>, DMatrix<f64>, Vec<f64>) {
    let s = |m: &DMatrix<f64>| SMatrix::<f64, N, N>::from_column_slice(m.as_slice());
    let (phi, q, p0) = (s(&p.phi), s(&p.q), s(&p.p0));
    let h = SMatrix::<f64, M, N>::from_column_slice(p.h.as_slice());
    let r = SMatrix::<f64, M, M>::from_column_slice(p.r.as_slice());
    let x0 = SVector::<f64, N>::from_column_slice(p.x0.as_slice());
    let mut f: AnyFilter<f64, Const<N>> = AnyFilter::new(kind, x0, p0).unwrap();
    let mut nis = Vec::new();
    for z in &p.z {
        let xp = phi * f.state();
        f.propagate(xp, &phi, &q).unwrap();
        let nu = SVector::<f64, M>::from_column_slice(z.as_slice()) - h * f.state();
        nis.push(f.correct(&nu, &h, &r, Gate::None).unwrap().nis);
    }
    let x = DVector::from_column_slice(f.state().as_slice());
    let pp = DMatrix::from_column_slice(N, N, f.covariance().as_slice());
    (x, pp, nis)
}

fn assert_agree(
    label: &str,
    reference: &(DVector<f64>, DMatrix<f64>, Vec<f64>),
    other: &(DVector<f64>, DMatrix<f64>, Vec<f64>),
) {
    let rel = |a: f64, b: f64| a / b.max(f64::MIN_POSITIVE);
    let dx = rel((&reference.0 - &other.0).norm(), reference.0.norm());
    let dp = rel((&reference.1 - &other.1).norm(), reference.1.norm());
    assert!(dx < 1e-9, "{label}: state differs by {dx:e} relative");
    assert!(dp < 1e-9, "{label}: covariance differs by {dp:e} relative");
    for (k, (a, b)) in reference.2.iter().zip(&other.2).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "{label}: NIS at step {k}: {a} vs {b}"
        );
    }
}

#[test]
fn all_variants_agree_on_dynamic_problems() {
    for seed in 0..12u64 {
        let n = 2 + (seed as usize % 5);
        let m = 1 + (seed as usize % 3);
        for diagonal in [true, false] {
            let p = problem(seed, n, m, diagonal, 40);
            let reference = run_dyn(FilterKind::Joseph, &p);
            for kind in FilterKind::ALL {
                let got = run_dyn(kind, &p);
                assert_agree(
                    &format!("seed {seed} n {n} m {m} diag {diagonal} {kind}"),
                    &reference,
                    &got,
                );
            }
        }
    }
}

#[test]
fn all_variants_agree_on_static_problems_and_with_dynamic() {
    for seed in 100..106u64 {
        for diagonal in [true, false] {
            let p = problem(seed, 4, 2, diagonal, 40);
            let reference = run_dyn(FilterKind::Joseph, &p);
            for kind in FilterKind::ALL {
                let got = run_static::<4, 2>(kind, &p);
                assert_agree(&format!("seed {seed} static {kind}"), &reference, &got);
            }
            let p = problem(seed, 6, 3, diagonal, 40);
            let reference = run_dyn(FilterKind::Joseph, &p);
            for kind in FilterKind::ALL {
                let got = run_static::<6, 3>(kind, &p);
                assert_agree(&format!("seed {seed} static 6x3 {kind}"), &reference, &got);
            }
        }
    }
}

/// The reference itself is right: on a scalar random walk the Joseph filter's P follows
/// the closed-form Riccati recursion p⁻ = p + q, p⁺ = p⁻ r / (p⁻ + r).
#[test]
fn reference_follows_the_scalar_riccati_recursion() {
    let (q, r) = (0.3, 0.7);
    let mut f = AnyFilter::new(
        FilterKind::Joseph,
        DVector::from_element(1, 0.0),
        DMatrix::from_element(1, 1, 2.0),
    )
    .unwrap();
    let mut p = 2.0;
    let one = DMatrix::from_element(1, 1, 1.0);
    for k in 0..30 {
        let xp = f.state().clone();
        f.propagate(xp, &one, &DMatrix::from_element(1, 1, q))
            .unwrap();
        f.correct(
            &DVector::from_element(1, 0.1 * k as f64),
            &one,
            &DMatrix::from_element(1, 1, r),
            Gate::None,
        )
        .unwrap();
        p += q;
        p = p * r / (p + r);
        assert!((f.covariance()[(0, 0)] - p).abs() < 1e-15);
    }
}
