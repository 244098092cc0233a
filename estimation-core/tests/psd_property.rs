//! Property: over thousands of predict + update steps the Joseph, De Vries and sequential
//! filters keep P symmetric and positive semi-definite, on seeded random problems whose
//! measurement noise ranges over six decades.

use estimation_core::filter::{AnyFilter, Filter, FilterKind, Gate};
use estimation_core::health::CovarianceHealth;
use estimation_core::linalg::max_asymmetry;
use estimation_core::random::SplitMix64;
use nalgebra::{DMatrix, DVector, Dyn};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

const STEPS: usize = 2000;

fn run(
    kind: FilterKind,
    seed: u64,
    n: usize,
    m: usize,
    r_scale: f64,
    diagonal: bool,
) -> Result<(), TestCaseError> {
    let mut g = SplitMix64::new(seed);
    // a rotation-like Φ (neutrally stable) and a small Q, so P neither explodes nor vanishes
    let phi = DMatrix::identity(n, n)
        + (g.matrix(Dyn(n), Dyn(n)) - g.matrix(Dyn(n), Dyn(n)).transpose()) * 0.05;
    let q = g.spd(n, 1e-3) * 1e-3;
    let mut r = g.spd(m, 0.1) * r_scale;
    if diagonal {
        r = DMatrix::from_diagonal(&r.diagonal());
    }
    let mut f = AnyFilter::new(kind, DVector::zeros(n), g.spd(n, 0.5)).unwrap();
    for k in 0..STEPS {
        let h = g.matrix(Dyn(m), Dyn(n));
        let xp = &phi * f.state();
        f.propagate(xp, &phi, &q).unwrap();
        let nu = DVector::from_fn(m, |_, _| g.uniform() * r_scale.sqrt());
        f.correct(&nu, &h, &r, Gate::None).unwrap();
        let p = f.covariance();
        let scale = p.amax();
        let (asym, i, j) = max_asymmetry(&p);
        prop_assert!(
            asym <= 1e-12 * scale,
            "{kind} step {k}: asymmetry {asym:e} at ({i},{j})"
        );
        if kind == FilterKind::DeVries {
            prop_assert!(
                asym == 0.0,
                "De Vries output not exactly symmetric at step {k}"
            );
        }
        let health = CovarianceHealth::of(&p).unwrap();
        prop_assert!(
            health.min_eigenvalue >= -1e-12 * health.max_eigenvalue,
            "{kind} step {k}: min eigenvalue {:e}",
            health.min_eigenvalue
        );
        prop_assert!(
            health.negative_diagonal.is_none(),
            "{kind} step {k}: negative diagonal"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 12, rng_seed: RngSeed::Fixed(20_040_225), failure_persistence: None, ..Config::default() })]

    #[test]
    fn p_stays_symmetric_psd(seed in any::<u64>(), n in 2usize..7, m in 1usize..4, log_r in -6.0f64..0.0, diagonal in any::<bool>()) {
        for kind in [FilterKind::Joseph, FilterKind::DeVries, FilterKind::Sequential] {
            run(kind, seed, n, m, 10f64.powf(log_r), diagonal)?;
        }
    }
}
