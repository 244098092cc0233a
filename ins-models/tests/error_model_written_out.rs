//! The written-out augmented `F` against the num-dual `F` for every augmentation and frame
//! variant, and the sparse covariance propagation against the dense `Φ P Φᵀ + Q_d`: the
//! per-call pattern, the cached model pattern of [`FSparsity`] (it covers `F` at any nav
//! point of any azimuth mode) and the second-order `Φ`, `Q_d` of `discretize_series`.

use ins_models::error_model::*;
use ins_models::transport_rate::Azimuth;
use nalgebra::{Rotation3, SMatrix, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x0f_0a11),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const MODES: [Azimuth; 3] = [
    Azimuth::Geographic,
    Azimuth::WanderAzimuth,
    Azimuth::FreeAzimuth,
];

prop_compose! {
    /// A random nav point in a random azimuth mode (wander angle 0 for geographic).
    fn nav_point()(
        lat in -1.55f64..1.55, h in -400.0f64..15_000.0,
        v in prop::array::uniform3(-300.0f64..300.0),
        e in prop::array::uniform3(-3.1f64..3.1),
        f in prop::array::uniform3(-40.0f64..40.0),
        w in prop::array::uniform3(-2.0f64..2.0),
        mode in 0usize..3, alpha in -3.1f64..3.1,
    ) -> NavPoint<f64> {
        let mut p = NavPoint::wgs84(lat, h, Vector3::from(v),
            *Rotation3::from_euler_angles(e[0], e[1], e[2]).matrix(),
            Vector3::from(f), Vector3::from(w));
        p.azimuth = MODES[mode];
        p.wander_angle = if mode == 0 { 0.0 } else { alpha };
        p
    }
}

prop_compose! {
    fn stochastic()(kind in 0usize..3, a in 1e-8f64..1e-2, tau in 1.0f64..1e4) -> StochasticModel {
        match kind {
            0 => StochasticModel::RandomConstant,
            1 => StochasticModel::RandomWalk { psd: a },
            _ => StochasticModel::GaussMarkov { sigma: a, correlation_time: tau },
        }
    }
}

fn noise() -> WhiteNoise {
    WhiteNoise {
        accel_vrw: 1e-3,
        gyro_arw: 1e-5,
    }
}

/// Every entry equal to `1e-12` relative (the two are the same arithmetic in a different
/// order, so they agree to a few ulps).
fn assert_same<const N: usize>(
    written: &SMatrix<f64, N, N>,
    dual: &SMatrix<f64, N, N>,
) -> Result<(), TestCaseError> {
    for i in 0..N {
        for j in 0..N {
            let (a, b) = (written[(i, j)], dual[(i, j)]);
            prop_assert!(
                (a - b).abs() <= 1e-12 * b.abs(),
                "({i}, {j}): written {a:e} vs num-dual {b:e}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(1000))]

    /// 9, 15, 21 and 33 states: written-out `F` equals num-dual `F` at 1000 random nav
    /// points each (4000 comparisons), all three azimuth modes, all stochastic models.
    #[test]
    fn written_out_f_equals_num_dual_f(
        nav in nav_point(),
        gb in stochastic(), ab in stochastic(), sf in stochastic(), ma in stochastic(),
    ) {
        let m9 = NineStateModel::canonical(noise()).unwrap();
        assert_same(&m9.dynamics_matrix_written_out(&nav), &m9.dynamics_matrix(&nav))?;
        let m15 = FifteenStateModel::with_biases(noise(), gb, ab).unwrap();
        assert_same(&m15.dynamics_matrix_written_out(&nav), &m15.dynamics_matrix(&nav))?;
        let m21 = TwentyOneStateModel::with_biases_and_scale_factors(noise(), gb, ab, sf).unwrap();
        assert_same(&m21.dynamics_matrix_written_out(&nav), &m21.dynamics_matrix(&nav))?;
        let m33 = ThirtyThreeStateModel::with_all_instrument_errors(noise(), gb, ab, sf, ma)
            .unwrap();
        assert_same(&m33.dynamics_matrix_written_out(&nav), &m33.dynamics_matrix(&nav))?;
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// The sparse propagation equals the dense `Φ P Φᵀ + Q_d` with `Φ = I + FΔt`.
    #[test]
    fn sparse_propagation_equals_dense(
        nav in nav_point(), seed in prop::array::uniform32(-1.0f64..1.0),
        dt in 1e-3f64..1.0,
    ) {
        let rc = StochasticModel::RandomConstant;
        let gm = StochasticModel::GaussMarkov { sigma: 1e-4, correlation_time: 100.0 };
        let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), gm, rc, gm)
            .unwrap();
        let f = model.dynamics_matrix_written_out(&nav);
        let q = model.noise_density(&nav) * dt;
        // a random symmetric positive-definite P with spread-out scales
        let l = SMatrix::<f64, 21, 21>::from_fn(|i, j| {
            if j <= i { seed[(i * 7 + j * 3) % 32] * 10f64.powi((i % 5) as i32 - 2) } else { 0.0 }
        });
        let p0 = l * l.transpose() + SMatrix::<f64, 21, 21>::identity();
        let phi = SMatrix::<f64, 21, 21>::identity() + f * dt;
        let dense = propagate_covariance(&p0, &phi, &q);
        let mut sparse = p0;
        propagate_covariance_sparse(&mut sparse, &f, &q, dt);
        let scale = dense.amax();
        prop_assert!((sparse - dense).amax() <= 1e-13 * scale,
            "{:e} of {scale:e}", (sparse - dense).amax());
        prop_assert_eq!(sparse, sparse.transpose());
    }
}

/// The sparse propagation must see every non-zero of `F`: a single off-diagonal entry
/// moves exactly the entries it should.
#[test]
fn sparse_propagation_single_entry() {
    let mut f = SMatrix::<f64, 9, 9>::zeros();
    f[(0, 3)] = 1.0; // ΔṘ_E = δv_E
    let mut p = SMatrix::<f64, 9, 9>::identity();
    let q = SMatrix::<f64, 9, 9>::zeros();
    propagate_covariance_sparse(&mut p, &f, &q, 2.0);
    // Φ = I + 2 e₀e₃ᵀ: P₀₀ = 1 + 4, P₀₃ = P₃₀ = 2, the rest unchanged
    assert_eq!(p[(0, 0)], 5.0);
    assert_eq!(p[(0, 3)], 2.0);
    assert_eq!(p[(3, 0)], 2.0);
    assert_eq!(p[(3, 3)], 1.0);
    assert_eq!(p[(1, 1)], 1.0);
    assert_eq!(p.iter().filter(|x| **x != 0.0).count(), 9 + 2);
}

// ---- the cached pattern of F (FSparsity)

fn pattern_model() -> TwentyOneStateModel {
    let gm = StochasticModel::GaussMarkov {
        sigma: 1e-4,
        correlation_time: 100.0,
    };
    TwentyOneStateModel::with_biases_and_scale_factors(
        WhiteNoise {
            accel_vrw: 1e-3,
            gyro_arw: 1e-5,
        },
        gm,
        StochasticModel::RandomConstant,
        gm,
    )
    .unwrap()
}

/// A symmetric positive-definite P with spread-out scales from 32 numbers.
fn covariance(seed: &[f64; 32]) -> SMatrix<f64, 21, 21> {
    let l = SMatrix::<f64, 21, 21>::from_fn(|i, j| {
        if j <= i {
            seed[(i * 7 + j * 3) % 32] * 10f64.powi((i % 5) as i32 - 2)
        } else {
            0.0
        }
    });
    l * l.transpose() + SMatrix::<f64, 21, 21>::identity()
}

fn max_abs_diff<const N: usize>(a: &SMatrix<f64, N, N>, b: &SMatrix<f64, N, N>) -> f64 {
    (a - b).amax()
}

proptest! {
    #![proptest_config(config(300))]

    /// The model's pattern holds every non-zero of F, written out and num-dual, anywhere.
    #[test]
    fn model_pattern_covers_f(nav in nav_point()) {
        let m = pattern_model();
        let pattern = FSparsity::of_model(&m);
        prop_assert!(pattern.covers(&m.dynamics_matrix_written_out(&nav)));
        prop_assert!(pattern.covers(&m.dynamics_matrix(&nav)));
        prop_assert!(pattern.nnz() < 21 * 21 / 4, "nnz {}", pattern.nnz());
    }

    /// First order with the cached pattern: equal to the dense `(I + FΔt) P (I + FΔt)ᵀ + Q_d`.
    #[test]
    fn cached_pattern_propagation_equals_dense(
        nav in nav_point(), seed in prop::array::uniform32(-1.0f64..1.0), dt in 1e-3f64..1.0,
    ) {
        let m = pattern_model();
        let pattern = FSparsity::of_model(&m);
        let f = m.dynamics_matrix_written_out(&nav);
        let q = m.noise_density(&nav) * dt;
        let p0 = covariance(&seed);
        let phi = SMatrix::<f64, 21, 21>::identity() + f * dt;
        let dense = propagate_covariance(&p0, &phi, &q);
        let mut sparse = p0;
        pattern.propagate(&mut sparse, &f, &q, dt);
        let scale = dense.amax();
        prop_assert!(max_abs_diff(&sparse, &dense) <= 1e-13 * scale,
            "{:e} of {scale:e}", max_abs_diff(&sparse, &dense));
        prop_assert_eq!(sparse, sparse.transpose());
    }

    /// Second order: `Φ − I` and `Q_d` equal `discretize_series(…, Second)`, and the
    /// propagation with the pattern of `A + A²` equals the dense one.
    #[test]
    fn second_order_equals_dense_series(
        nav in nav_point(), seed in prop::array::uniform32(-1.0f64..1.0), dt in 1e-3f64..0.5,
    ) {
        let m = pattern_model();
        let pattern = FSparsity::of_model(&m);
        let square = pattern.with_square();
        let f = m.dynamics_matrix_written_out(&nav);
        let q = m.noise_density(&nav);
        let (phi, qd) = discretize_series(&f, &q, dt, SeriesOrder::Second);
        let step = pattern.second_order_step(&f, dt);
        let eye = SMatrix::<f64, 21, 21>::identity();
        prop_assert!(max_abs_diff(&(eye + step), &phi) <= 1e-13 * phi.amax());
        prop_assert!(square.covers(&step));
        let qd_sparse = pattern.second_order_noise(&f, &q, dt);
        prop_assert!(max_abs_diff(&qd_sparse, &qd) <= 1e-13 * qd.amax(),
            "{:e} of {:e}", max_abs_diff(&qd_sparse, &qd), qd.amax());
        prop_assert_eq!(qd_sparse, qd_sparse.transpose());
        let p0 = covariance(&seed);
        let dense = propagate_covariance(&p0, &phi, &qd);
        let mut sparse = p0;
        square.propagate(&mut sparse, &step, &qd_sparse, 1.0);
        prop_assert!(max_abs_diff(&sparse, &dense) <= 1e-13 * dense.amax(),
            "{:e} of {:e}", max_abs_diff(&sparse, &dense), dense.amax());
    }
}

/// A pattern sees only its own entries: an `F` entry outside it is ignored, and `covers`
/// says so.
#[test]
fn entries_outside_the_pattern_are_ignored() {
    let mut f = SMatrix::<f64, 4, 4>::zeros();
    f[(0, 2)] = 1.0;
    let pattern = FSparsity::of(&f);
    assert_eq!(pattern.nnz(), 1);
    assert!(pattern.contains(0, 2) && !pattern.contains(2, 0));
    f[(1, 3)] = 5.0;
    assert!(!pattern.covers(&f));
    let mut p = SMatrix::<f64, 4, 4>::identity();
    pattern.propagate(&mut p, &f, &SMatrix::zeros(), 1.0);
    // Φ = I + e₀e₂ᵀ only: P₀₀ = 2, P₀₂ = P₂₀ = 1, P₁₃ untouched (0)
    assert_eq!(p[(0, 0)], 2.0);
    assert_eq!(p[(0, 2)], 1.0);
    assert_eq!(p[(2, 0)], 1.0);
    assert_eq!(p[(1, 3)], 0.0);
    assert_eq!(p[(1, 1)], 1.0);
}
