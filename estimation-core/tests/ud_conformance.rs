//! Conformance: the UD filter against `Kalman<_, _, Joseph>` on well-conditioned, seeded
//! problems (f64: 1e-9 relative), Const and Dyn dimensions, gating, NIS, failures.

use crate::ud_common;

use estimation_core::EstimationError;
use estimation_core::filter::{Filter, Gate, Gaussian, Joseph, Kalman};
use estimation_core::ud::{Ud, UdFactors};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use ud_common::Rng;

const N: usize = 5;
const M: usize = 2;

/// A well-conditioned problem: Φ near a rotation-and-drift, Q and R full and positive
/// definite, P0 moderately correlated.
struct Problem {
    phi: SMatrix<f64, N, N>,
    q: SMatrix<f64, N, N>,
    h: SMatrix<f64, M, N>,
    r: SMatrix<f64, M, M>,
    p0: SMatrix<f64, N, N>,
}

fn spd<const K: usize>(rng: &mut Rng, scale: f64) -> SMatrix<f64, K, K> {
    let a = SMatrix::<f64, K, K>::from_fn(|_, _| rng.normal());
    (a * a.transpose() * 0.2 + SMatrix::identity()) * scale
}

fn problem(seed: u64) -> Problem {
    let mut rng = Rng::new(seed);
    let phi = SMatrix::<f64, N, N>::identity() + SMatrix::from_fn(|_, _| 0.05 * rng.normal());
    let q = spd::<N>(&mut rng, 1e-2);
    let h = SMatrix::<f64, M, N>::from_fn(|_, _| rng.normal());
    let r = spd::<M>(&mut rng, 0.5);
    let p0 = spd::<N>(&mut rng, 1.0);
    Problem { phi, q, h, r, p0 }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn dmat<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

#[test]
fn ud_agrees_with_joseph_in_f64_const_and_dyn() {
    for seed in [1u64, 2, 3] {
        let pr = problem(seed);
        let mut rng = Rng::new(100 + seed);
        let x0 = SVector::<f64, N>::from_fn(|_, _| rng.normal());
        let mut joseph = Kalman::new(x0, pr.p0, Joseph).unwrap();
        let mut ud = Ud::new(x0, pr.p0).unwrap();
        let mut ud_dyn = Ud::new(DVector::from_column_slice(x0.as_slice()), dmat(&pr.p0)).unwrap();
        let (mut worst, mut worst_nis, mut worst_x) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..300 {
            let xp = pr.phi * joseph.state();
            joseph.propagate(xp, &pr.phi, &pr.q).unwrap();
            let xp = pr.phi * ud.state();
            ud.propagate(xp, &pr.phi, &pr.q).unwrap();
            let xp = dmat(&pr.phi) * ud_dyn.state();
            ud_dyn.propagate(xp, &dmat(&pr.phi), &dmat(&pr.q)).unwrap();
            let nu = SVector::<f64, M>::from_fn(|_, _| rng.normal());
            let rj = joseph.correct(&nu, &pr.h, &pr.r, Gate::None).unwrap();
            let ru = ud.correct(&nu, &pr.h, &pr.r, Gate::None).unwrap();
            let rd = ud_dyn
                .correct(
                    &DVector::from_column_slice(nu.as_slice()),
                    &dmat(&pr.h),
                    &dmat(&pr.r),
                    Gate::None,
                )
                .unwrap();
            // NIS compared relative to its expected size m (a near-zero NIS has no relative
            // accuracy in either filter)
            let nis_scale = rj.nis.max(M as f64);
            worst_nis = worst_nis
                .max((ru.nis - rj.nis).abs() / nis_scale)
                .max((rd.nis - rj.nis).abs() / nis_scale);
            worst = worst.max(
                (ru.innovation_covariance - rj.innovation_covariance).norm()
                    / rj.innovation_covariance.norm(),
            );
            let pj = joseph.covariance();
            for (p, x) in [
                (ud.covariance(), *ud.state()),
                (
                    SMatrix::<f64, N, N>::from_column_slice(ud_dyn.covariance().as_slice()),
                    SVector::<f64, N>::from_column_slice(ud_dyn.state().as_slice()),
                ),
            ] {
                worst = worst.max((p - pj).norm() / pj.norm());
                worst_x = worst_x.max((x - joseph.state()).norm() / joseph.state().norm().max(1.0));
            }
        }
        println!("seed {seed}: P, S {worst:e}; NIS {worst_nis:e}; x {worst_x:e}");
        assert!(worst < 1e-9, "seed {seed}: P, S {worst:e}");
        assert!(worst_nis < 1e-9, "seed {seed}: NIS {worst_nis:e}");
        assert!(worst_x < 1e-9, "seed {seed}: x {worst_x:e}");
        // and the difference is not trivially zero: two different algorithms
        assert_ne!(ud.covariance(), joseph.covariance());
    }
}

#[test]
fn ud_agrees_with_joseph_in_f32_to_single_precision() {
    let pr = problem(7);
    let f = |m: &SMatrix<f64, N, N>| m.map(|v| v as f32);
    let (phi, q, p0) = (f(&pr.phi), f(&pr.q), f(&pr.p0));
    let (h, r) = (pr.h.map(|v| v as f32), pr.r.map(|v| v as f32));
    let mut joseph = Kalman::new(SVector::<f32, N>::zeros(), p0, Joseph).unwrap();
    let mut ud = Ud::new(SVector::<f32, N>::zeros(), p0).unwrap();
    let mut rng = Rng::new(8);
    for _ in 0..100 {
        let xp = phi * joseph.state();
        joseph.propagate(xp, &phi, &q).unwrap();
        let xp = phi * ud.state();
        ud.propagate(xp, &phi, &q).unwrap();
        let nu = SVector::<f32, M>::from_fn(|_, _| rng.normal() as f32);
        joseph.correct(&nu, &h, &r, Gate::None).unwrap();
        ud.correct(&nu, &h, &r, Gate::None).unwrap();
    }
    let pj = joseph.covariance();
    assert!((ud.covariance() - pj).norm() / pj.norm() < 1e-4);
}

#[test]
fn gating_and_nis_match_the_covariance_filter() {
    let pr = problem(4);
    let mut joseph = Kalman::new(SVector::<f64, N>::zeros(), pr.p0, Joseph).unwrap();
    let mut ud = Ud::new(SVector::<f64, N>::zeros(), pr.p0).unwrap();
    let before = ud.clone();
    let nu = SVector::<f64, M>::new(30.0, -20.0);
    let gate = Gate::Probability(0.99);
    let rj = joseph.correct(&nu, &pr.h, &pr.r, gate).unwrap();
    let ru = ud.correct(&nu, &pr.h, &pr.r, gate).unwrap();
    assert!(!rj.accepted && !ru.accepted);
    assert_eq!(ru.threshold, rj.threshold);
    assert!(rel(ru.nis, rj.nis) < 1e-12);
    assert_eq!(
        ud, before,
        "a gated measurement leaves the filter unchanged"
    );
    let small = SVector::<f64, M>::new(0.1, 0.05);
    let rj = joseph.correct(&small, &pr.h, &pr.r, gate).unwrap();
    let ru = ud.correct(&small, &pr.h, &pr.r, gate).unwrap();
    assert!(rj.accepted && ru.accepted);
    assert!(rel(ru.nis, rj.nis) < 1e-12);
}

#[test]
fn failed_operations_leave_the_filter_unchanged() {
    let pr = problem(5);
    let mut ud = Ud::new(SVector::<f64, N>::zeros(), pr.p0).unwrap();
    let before = ud.clone();
    let nu = SVector::<f64, M>::new(f64::NAN, 0.0);
    assert!(matches!(
        ud.correct(&nu, &pr.h, &pr.r, Gate::None),
        Err(EstimationError::NotFinite {
            what: "innovation",
            ..
        })
    ));
    // R indefinite (correlated): the Cholesky of R reports it
    let bad_r = SMatrix::<f64, M, M>::new(1.0, 2.0, 2.0, 1.0);
    assert!(matches!(
        ud.correct(&SVector::zeros(), &pr.h, &bad_r, Gate::None),
        Err(EstimationError::NotPositiveDefinite {
            what: "measurement noise R",
            index: 1,
            ..
        })
    ));
    // R diagonal with a zero: scalar update 1 is refused
    let zero_r = SMatrix::<f64, M, M>::new(1.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        ud.correct(&SVector::zeros(), &pr.h, &zero_r, Gate::None),
        Err(EstimationError::NotPositiveDefinite {
            what: "measurement noise R",
            index: 1,
            ..
        })
    ));
    // Q indefinite: factorization reports the pivot
    let mut bad_q = pr.q;
    bad_q[(0, 0)] = -1.0;
    assert!(matches!(
        ud.propagate(SVector::zeros(), &pr.phi, &bad_q),
        Err(EstimationError::NotPositiveDefinite {
            what: "process noise Q",
            ..
        })
    ));
    assert!(ud.add_rank_one(-1.0, &SVector::zeros()).is_err());
    assert_eq!(ud, before);
}

#[test]
fn diagonal_factored_and_rank_one_propagation_agree_with_the_full_form() {
    let pr = problem(6);
    let x0 = SVector::<f64, N>::zeros();
    let g = SMatrix::<f64, N, 3>::from_fn(|i, j| ((i + 2 * j) % 3) as f64 - 0.5);
    let qd = SVector::<f64, 3>::new(0.1, 0.02, 0.3);
    let gqg = g * SMatrix::<f64, 3, 3>::from_diagonal(&qd) * g.transpose();
    let mut full = Ud::new(x0, pr.p0).unwrap();
    full.propagate(x0, &pr.phi, &gqg).unwrap();
    let mut diag = Ud::new(x0, pr.p0).unwrap();
    diag.propagate_diagonal(x0, &pr.phi, &g, &qd).unwrap();
    let mut fact = Ud::new(x0, pr.p0).unwrap();
    let q3 = SMatrix::<f64, 3, 3>::new(0.2, 0.05, 0.0, 0.05, 0.1, 0.01, 0.0, 0.01, 0.3);
    fact.propagate_factored(x0, &pr.phi, &g, &UdFactors::factor(&q3, "Q").unwrap())
        .unwrap();
    let expected = pr.phi * pr.p0 * pr.phi.transpose() + gqg;
    assert!((full.covariance() - expected).norm() < 1e-12 * expected.norm());
    assert!((diag.covariance() - expected).norm() < 1e-12 * expected.norm());
    let expected_f = pr.phi * pr.p0 * pr.phi.transpose() + g * q3 * g.transpose();
    assert!((fact.covariance() - expected_f).norm() < 1e-12 * expected_f.norm());
    // Agee–Turner: Φ P Φᵀ by MWGS without noise, then diagonal noise one component at a time
    let q_diag = pr.q.diagonal();
    let mut at = Ud::new(x0, pr.p0).unwrap();
    at.propagate_diagonal(
        x0,
        &pr.phi,
        &SMatrix::<f64, N, 0>::zeros(),
        &SVector::<f64, 0>::zeros(),
    )
    .unwrap();
    at.add_diagonal_noise(&q_diag).unwrap();
    let expected = pr.phi * pr.p0 * pr.phi.transpose() + SMatrix::from_diagonal(&q_diag);
    assert!((at.covariance() - expected).norm() < 1e-12 * expected.norm());
}

#[test]
fn conversions_between_ud_and_covariance_beliefs() {
    let pr = problem(9);
    let belief = Gaussian {
        x: SVector::<f64, N>::from_element(1.5),
        p: pr.p0,
    };
    let ud = Ud::from_gaussian(&belief).unwrap();
    let back = ud.belief();
    assert_eq!(back.x, belief.x);
    assert!((back.p - belief.p).norm() < 1e-14 * belief.p.norm());
    let again = Ud::from_factors(back.x, ud.factors()).unwrap();
    assert_eq!(again, ud);
    // malformed factors are refused
    let mut f = ud.factors();
    f.u[(3, 1)] = 0.1;
    assert!(Ud::from_factors(belief.x, f).is_err());
    let mut f = ud.factors();
    f.d[2] = -1.0;
    assert!(matches!(
        Ud::from_factors(belief.x, f),
        Err(EstimationError::NotPositiveDefinite {
            what: "factor D",
            index: 2,
            ..
        })
    ));
}
