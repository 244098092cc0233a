//! The UD consider filter (`ud::UdConsider`) against the covariance consider filter
//! (`filter::Consider`, Joseph form) and against the UD filter, on seeded problems:
//! - with no considered state it is the UD filter, bit for bit;
//! - with considered states it is the batch Schmidt–Kalman filter (1e-9 relative in f64,
//!   also in f32 to f32's precision), `x̂_c` never changes and `P_cc` is restored by every
//!   update;
//! - Schmidt's gain applied to each decorrelated scalar in turn is another estimator, with a
//!   larger `P_ee`: the reason `UdConsider` restores `P_cc` after all `m` scalars.

use crate::ud_common::Rng;
use estimation_core::filter::{Consider, Filter, Gate};
use estimation_core::ud::{Ud, UdConsider};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// A problem with `n` states, `m` measurements: `Φ` a contraction near the identity (the
/// considered states are never corrected, so with a `Φ` that grows them the problem's `P`
/// would grow without bound and with it the sensitivity to rounding), full `Q`, `R`, `P0`.
struct Problem {
    phi: DMatrix<f64>,
    q: DMatrix<f64>,
    h: DMatrix<f64>,
    r: DMatrix<f64>,
    p0: DMatrix<f64>,
}

fn spd(rng: &mut Rng, k: usize, scale: f64) -> DMatrix<f64> {
    let a = DMatrix::from_fn(k, k, |_, _| rng.normal());
    (&a * a.transpose() * 0.2 + DMatrix::identity(k, k)) * scale
}

fn problem(seed: u64, n: usize, m: usize) -> Problem {
    let mut rng = Rng::new(seed);
    let phi = (DMatrix::identity(n, n) + DMatrix::from_fn(n, n, |_, _| 0.05 * rng.normal())) * 0.9;
    Problem {
        phi,
        q: spd(&mut rng, n, 1e-2),
        h: DMatrix::from_fn(m, n, |_, _| rng.normal()),
        r: spd(&mut rng, m, 0.5),
        p0: spd(&mut rng, n, 1.0),
    }
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn with_no_considered_state_it_is_the_ud_filter_bit_for_bit() {
    for (seed, n, m) in [(1u64, 9, 3), (2, 15, 6), (3, 4, 1)] {
        let pr = problem(seed, n, m);
        let mut rng = Rng::new(50 + seed);
        let x0 = DVector::from_fn(n, |_, _| rng.normal());
        let mut ud = Ud::new(x0.clone(), pr.p0.clone()).unwrap();
        let mut cons = UdConsider::new(x0, pr.p0.clone(), &[]).unwrap();
        // a diagonal R (used as is) and the full one (decorrelated)
        let r_diag = DMatrix::from_diagonal(&pr.r.diagonal());
        for k in 0..100 {
            let xp = &pr.phi * ud.state();
            ud.propagate(xp.clone(), &pr.phi, &pr.q).unwrap();
            cons.propagate(xp, &pr.phi, &pr.q).unwrap();
            let nu = DVector::from_fn(m, |_, _| rng.normal());
            let r = if k % 2 == 0 { &pr.r } else { &r_diag };
            let a = ud.correct(&nu, &pr.h, r, Gate::None).unwrap();
            let b = cons.correct(&nu, &pr.h, r, Gate::None).unwrap();
            assert_eq!(a.nis.to_bits(), b.nis.to_bits());
            assert_eq!(a.innovation_covariance, b.innovation_covariance);
            assert_eq!(&ud, cons.ud(), "seed {seed}, step {k}");
        }
    }
}

/// Runs the UD and the covariance consider filters side by side for `steps` steps and
/// returns the largest relative differences of `P` and of `x̂` (in units of `√P_ii`).
fn against_consider(seed: u64, n: usize, m: usize, considered: &[usize], steps: usize) -> [f64; 2] {
    let pr = problem(seed, n, m);
    let mut rng = Rng::new(70 + seed);
    let x0 = DVector::from_fn(n, |_, _| rng.normal());
    let mut ud = UdConsider::new(x0.clone(), pr.p0.clone(), considered).unwrap();
    let mut cov = Consider::new(x0, pr.p0.clone(), considered).unwrap();
    let (mut worst_p, mut worst_x) = (0.0f64, 0.0f64);
    for k in 0..steps {
        let xp = &pr.phi * cov.state();
        cov.propagate(xp, &pr.phi, &pr.q).unwrap();
        let xp = &pr.phi * ud.state();
        ud.propagate(xp, &pr.phi, &pr.q).unwrap();
        let z = DVector::from_fn(m, |_, _| rng.normal());
        let x_c_before: Vec<f64> = considered.iter().map(|&i| ud.state()[i]).collect();
        let p_before = ud.covariance();
        let nu_u = &z - &pr.h * ud.state();
        let nu_c = &z - &pr.h * cov.state();
        ud.correct(&nu_u, &pr.h, &pr.r, Gate::None).unwrap();
        cov.correct(&nu_c, &pr.h, &pr.r, Gate::None).unwrap();
        // the considered states: estimate unchanged exactly, covariance block restored
        let p_after = ud.covariance();
        for (&i, &before) in considered.iter().zip(&x_c_before) {
            assert_eq!(ud.state()[i], before, "seed {seed}, step {k}, state {i}");
            for &j in considered {
                let scale = (p_before[(i, i)] * p_before[(j, j)]).sqrt();
                assert!(
                    (p_after[(i, j)] - p_before[(i, j)]).abs() <= 1e-12 * scale,
                    "seed {seed}, step {k}: P_cc[{i},{j}] {} → {}",
                    p_before[(i, j)],
                    p_after[(i, j)]
                );
            }
        }
        // the factors stay a unit upper triangular U and a non-negative D
        let f = ud.ud();
        for j in 0..n {
            assert_eq!(f.u()[(j, j)], 1.0);
            assert!(f.d()[j] >= 0.0);
            for i in j + 1..n {
                assert_eq!(f.u()[(i, j)], 0.0);
            }
        }
        let pc = cov.covariance();
        worst_p = worst_p.max(rel(&p_after, &pc));
        for i in 0..n {
            let dx = (ud.state()[i] - cov.state()[i]).abs() / pc[(i, i)].sqrt();
            worst_x = worst_x.max(dx);
        }
    }
    [worst_p, worst_x]
}

#[test]
fn it_is_the_batch_schmidt_kalman_filter_in_f64() {
    // biases considered at the end, in the middle, one state, most states
    let cases: [(u64, usize, usize, &[usize]); 5] = [
        (11, 9, 3, &[6, 7, 8]),
        (12, 9, 6, &[2, 5]),
        (13, 15, 3, &[0]),
        (14, 15, 6, &[3, 4, 5, 12, 13, 14]),
        (15, 6, 2, &[0, 1, 2, 3, 5]),
    ];
    for (seed, n, m, considered) in cases {
        let [p, x] = against_consider(seed, n, m, considered, 300);
        assert!(p < 1e-9, "seed {seed}: P differs by {p:e}");
        assert!(x < 1e-9, "seed {seed}: x̂ differs by {x:e} σ");
    }
}

#[test]
fn in_f32_it_follows_the_f64_consider_filter_to_f32_precision() {
    let (n, m, considered) = (9usize, 3usize, [6usize, 7, 8]);
    let pr = problem(21, n, m);
    let to32 = |a: &DMatrix<f64>| a.map(|v| v as f32);
    let (phi, q, h, r) = (to32(&pr.phi), to32(&pr.q), to32(&pr.h), to32(&pr.r));
    let mut ud = UdConsider::new(DVector::zeros(n), to32(&pr.p0), &considered).unwrap();
    let mut cov = Consider::new(DVector::zeros(n), pr.p0.clone(), &considered).unwrap();
    let mut rng = Rng::new(22);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let xp = &phi * ud.state();
        ud.propagate(xp, &phi, &q).unwrap();
        let xp = &pr.phi * cov.state();
        cov.propagate(xp, &pr.phi, &pr.q).unwrap();
        let z = DVector::from_fn(m, |_, _| rng.normal());
        let nu32 = z.map(|v| v as f32) - &h * ud.state();
        ud.correct(&nu32, &h, &r, Gate::None).unwrap();
        let nu = &z - &pr.h * cov.state();
        cov.correct(&nu, &pr.h, &pr.r, Gate::None).unwrap();
        worst = worst.max(rel(&ud.covariance().map(f64::from), &cov.covariance()));
    }
    // f32 carries 7 digits; the inputs are rounded to f32 as well
    assert!(worst < 1e-4, "P differs by {worst:e}");
}

#[test]
fn schmidt_per_decorrelated_scalar_is_another_estimator_with_a_larger_p_ee() {
    let (n, m, considered) = (6usize, 3usize, [4usize, 5]);
    let pr = problem(31, n, m);
    // decorrelate: R = L Lᵀ, H̃ = L⁻¹ H, R̃ = I
    let l = pr.r.clone().cholesky().unwrap().l();
    let h_t = l.solve_lower_triangular(&pr.h).unwrap();
    let x0 = DVector::zeros(n);
    let nu = DVector::from_column_slice(&[0.3, -0.2, 0.5]);
    let mut batch = UdConsider::new(x0.clone(), pr.p0.clone(), &considered).unwrap();
    batch.correct(&nu, &pr.h, &pr.r, Gate::None).unwrap();
    let mut per_scalar = Consider::new(x0, pr.p0.clone(), &considered).unwrap();
    let nu_t = l.solve_lower_triangular(&nu).unwrap();
    for i in 0..m {
        let h_i = h_t.rows(i, 1).into_owned();
        let nu_i = DVector::from_element(1, nu_t[i]) - &h_i * per_scalar.state();
        per_scalar
            .correct(&nu_i, &h_i, &DMatrix::identity(1, 1), Gate::None)
            .unwrap();
    }
    let est = 0..n - considered.len();
    let (pb, ps) = (batch.covariance(), per_scalar.covariance());
    let block = |p: &DMatrix<f64>| p.view((0, 0), (est.len(), est.len())).into_owned();
    let excess = block(&ps) - block(&pb);
    let eig = SymmetricEigen::new(excess.clone()).eigenvalues;
    // the batch filter is the best linear estimator of x_e: the difference is PSD, and
    // here far from zero
    assert!(eig.min() > -1e-12, "eigenvalues {eig}");
    assert!(
        excess.trace() > 1e-3 * block(&pb).trace(),
        "trace excess {}",
        excess.trace()
    );
}
