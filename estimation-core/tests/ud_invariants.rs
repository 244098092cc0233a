//! Property tests: through thousands of mixed time and measurement updates (full, diagonal
//! and rank-one process noise; scalar, diagonal and correlated measurements) `U` stays unit
//! upper triangular, `D` non-negative, and `U D Uᵀ` reproduces the `P` of a Joseph filter
//! run on the same inputs.

use crate::ud_common;

use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
use estimation_core::ud::Ud;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use ud_common::Rng;

fn random_spd(rng: &mut Rng, n: usize, scale: f64) -> DMatrix<f64> {
    let a = DMatrix::from_fn(n, n, |_, _| rng.normal());
    (&a * a.transpose() * (0.5 / n as f64) + DMatrix::identity(n, n) * 0.1) * scale
}

fn check_factors(ud: &Ud<f64, nalgebra::Dyn>) -> Result<(), TestCaseError> {
    let (u, d) = (ud.u(), ud.d());
    let n = d.nrows();
    for j in 0..n {
        prop_assert!(d[j] >= 0.0, "D[{j}] = {}", d[j]);
        prop_assert_eq!(u[(j, j)], 1.0);
        for i in j + 1..n {
            prop_assert_eq!(u[(i, j)], 0.0);
        }
    }
    Ok(())
}

fn run(n: usize, seed: u64, steps: usize) -> Result<(), TestCaseError> {
    let mut rng = Rng::new(seed);
    // a transition with spectral norm ≤ 1, so neither filter's P explodes over the run
    let a = DMatrix::identity(n, n) + DMatrix::from_fn(n, n, |_, _| 0.1 * rng.normal());
    let norm = a.clone().svd(false, false).singular_values.max();
    let phi = a / norm.max(1.0);
    let p0 = random_spd(&mut rng, n, 1.0);
    let x0 = DVector::from_fn(n, |_, _| rng.normal());
    let mut joseph = Kalman::new(x0.clone(), p0.clone(), Joseph).unwrap();
    let mut ud = Ud::new(x0, p0).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        match (rng.unit_open() * 5.0) as usize {
            0 => {
                let q = random_spd(&mut rng, n, 1e-2);
                let xp = &phi * joseph.state();
                joseph.propagate(xp.clone(), &phi, &q).unwrap();
                ud.propagate(xp, &phi, &q).unwrap();
            }
            1 => {
                let p = 1 + (rng.unit_open() * n as f64) as usize;
                let g = DMatrix::from_fn(n, p, |_, _| rng.normal());
                let q = DVector::from_fn(p, |_, _| 1e-2 * rng.unit_open());
                let xp = &phi * joseph.state();
                let gqg = &g * DMatrix::from_diagonal(&q) * g.transpose();
                joseph.propagate(xp.clone(), &phi, &gqg).unwrap();
                ud.propagate_diagonal(xp, &phi, &g, &q).unwrap();
            }
            2 => {
                // rank-one noise added with Agee–Turner (no transition)
                let v = DVector::from_fn(n, |_, _| rng.normal());
                let c = 1e-2 * rng.unit_open();
                let p = joseph.covariance() + &v * v.transpose() * c;
                joseph.set_covariance(p).unwrap();
                ud.add_rank_one(c, &v).unwrap();
            }
            k => {
                let m = 1 + (rng.unit_open() * 3.0) as usize;
                let h = DMatrix::from_fn(m, n, |_, _| rng.normal());
                let r = if k == 3 {
                    DMatrix::from_diagonal(&DVector::from_fn(m, |_, _| 0.1 + rng.unit_open()))
                } else {
                    random_spd(&mut rng, m, 1.0)
                };
                let nu = DVector::from_fn(m, |_, _| rng.normal());
                let rj = joseph.correct(&nu, &h, &r, Gate::None).unwrap();
                let ru = ud.correct(&nu, &h, &r, Gate::None).unwrap();
                worst = worst.max((ru.nis - rj.nis).abs() / rj.nis.max(1e-12));
            }
        }
        check_factors(&ud)?;
        let pj = joseph.covariance();
        worst = worst.max((ud.covariance() - &pj).norm() / pj.norm());
        worst = worst.max((ud.state() - joseph.state()).norm() / joseph.state().norm().max(1.0));
    }
    prop_assert!(
        worst < 1e-8,
        "worst relative difference from Joseph {worst:e}"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 6,
        rng_seed: RngSeed::Fixed(0x5D_F11E),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn factors_stay_valid_and_reproduce_p(n in 1usize..=6, seed in any::<u64>()) {
        run(n, seed, 2000)?;
    }
}

/// A time update that overflows fails and leaves the filter as it was; the next, finite one
/// gives the bits of a filter that never saw the failure (the sweep's kept workspace, which
/// the failed update left holding non-finite values, does not leak into it). n = 21 and
/// 13: the workspace's columns have padding rows.
#[test]
fn an_overflowing_time_update_fails_and_the_next_one_is_unaffected() {
    for n in [21, 13] {
        let mut rng = Rng::new(404 + n as u64);
        let p0 = random_spd(&mut rng, n, 1.0);
        let q = random_spd(&mut rng, n, 0.01);
        let phi = DMatrix::identity(n, n) + DMatrix::from_fn(n, n, |_, _| 0.05 * rng.normal());
        let huge = &phi * 1e200;
        let x = DVector::zeros(n);
        let mut ud = Ud::new(x.clone(), p0.clone()).unwrap();
        let before = ud.clone();
        assert!(ud.propagate(x.clone(), &huge, &q).is_err(), "n = {n}");
        assert_eq!(ud.u(), before.u(), "n = {n}: a failed update changed U");
        assert_eq!(ud.d(), before.d(), "n = {n}: a failed update changed D");
        ud.propagate(x.clone(), &phi, &q).unwrap();
        let mut clean = Ud::new(x.clone(), p0).unwrap();
        clean.propagate(x, &phi, &q).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(ud.u().as_slice()),
            bits(clean.u().as_slice()),
            "n = {n}"
        );
        assert_eq!(
            bits(ud.d().as_slice()),
            bits(clean.d().as_slice()),
            "n = {n}"
        );
    }
}

/// The same for the measurement update: one whose `H` overflows fails and leaves the filter
/// as it was, and the next, finite one gives the bits of a filter that never failed (the
/// kept Bierman workspace, the kept `R` and the kept decorrelated `H` included).
#[test]
fn an_overflowing_measurement_update_fails_and_the_next_one_is_unaffected() {
    for (n, m) in [(21, 3), (13, 6), (9, 1)] {
        let mut rng = Rng::new(505 + n as u64);
        let p0 = random_spd(&mut rng, n, 1.0);
        let r = random_spd(&mut rng, m, 0.1);
        let h = DMatrix::from_fn(m, n, |_, _| rng.normal());
        let nu = DVector::from_fn(m, |_, _| rng.normal());
        let x = DVector::from_fn(n, |_, _| rng.normal());
        let mut ud = Ud::new(x.clone(), p0.clone()).unwrap();
        // a first update with this H and R, so that both are kept when the bad one comes
        ud.correct(&nu, &h, &r, Gate::None).unwrap();
        let mut clean = ud.clone();
        let before = ud.clone();
        let huge = &h * 1e200;
        assert!(
            ud.correct(&nu, &huge, &r, Gate::None).is_err(),
            "(n, m) = ({n}, {m}): an overflowing H was accepted"
        );
        assert_eq!(ud.state(), before.state(), "({n}, {m}): x changed");
        assert_eq!(ud.u(), before.u(), "({n}, {m}): U changed");
        assert_eq!(ud.d(), before.d(), "({n}, {m}): D changed");
        for ud in [&mut ud, &mut clean] {
            ud.correct(&nu, &h, &r, Gate::None).unwrap();
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(ud.state().as_slice()), bits(clean.state().as_slice()));
        assert_eq!(bits(ud.u().as_slice()), bits(clean.u().as_slice()));
        assert_eq!(bits(ud.d().as_slice()), bits(clean.d().as_slice()));
    }
}
