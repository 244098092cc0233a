use super::*;
use nalgebra::DVector;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

/// A two-state system (position-like state driven by a damped rate), position measured.
fn model() -> NoiseModel {
    NoiseModel {
        f: DMatrix::from_row_slice(2, 2, &[0.9, 0.2, 0.0, 0.7]),
        g: DMatrix::identity(2, 2),
        h: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
    }
}

fn true_noise() -> (DMatrix<f64>, DMatrix<f64>) {
    (
        DMatrix::from_diagonal(&DVector::from_vec(vec![0.5, 0.2])),
        DMatrix::from_element(1, 1, 1.0),
    )
}

/// Simulates `steps` measurements of `model` with noise `q`, `r` (full or diagonal, through
/// their Cholesky factors), seeded.
fn simulate(
    model: &NoiseModel,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    steps: usize,
    seed: u64,
) -> Vec<DVector<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut normal = |d: usize| DVector::from_fn(d, |_, _| StandardNormal.sample(&mut rng));
    let lq = q.clone().cholesky().unwrap().l();
    let lr = r.clone().cholesky().unwrap().l();
    let mut x = DVector::zeros(model.f.nrows());
    (0..steps)
        .map(|_| {
            x = &model.f * &x + &model.g * (&lq * normal(q.nrows()));
            &model.h * &x + &lr * normal(r.nrows())
        })
        .collect()
}

fn guessed_gain(model: &NoiseModel) -> DMatrix<f64> {
    // a deliberately wrong tuning: Q = 0.05 I, R = 4
    steady_state_gain(
        model,
        &(DMatrix::identity(2, 2) * 0.05),
        &DMatrix::from_element(1, 1, 4.0),
    )
    .unwrap()
}

#[test]
fn predicted_autocovariances_match_a_long_simulation() {
    let model = model();
    let (q, r) = true_noise();
    let gain = guessed_gain(&model);
    let c = predicted_autocovariances(&model, &gain, &q, &r, 8).unwrap();
    // the linear map of ORR eqs. 10–12 against a long Monte Carlo run
    let z = simulate(&model, &q, &r, 200_000, 11);
    let e = innovations(&model, &gain, &DVector::zeros(2), &z, None).unwrap();
    let c_hat = empirical_autocovariances(&e[100..], 8);
    for j in 0..8 {
        assert!(
            (c[j][(0, 0)] - c_hat[j][(0, 0)]).abs() < 0.03 * c[0][(0, 0)],
            "lag {j}: {} vs {}",
            c[j],
            c_hat[j]
        );
    }
}

#[test]
fn the_optimal_gain_whitens_the_innovations() {
    let model = model();
    let (q, r) = true_noise();
    let gain = steady_state_gain(&model, &q, &r).unwrap();
    let c = predicted_autocovariances(&model, &gain, &q, &r, 6).unwrap();
    for cj in &c[1..] {
        assert!(cj.norm() < 1e-10 * c[0].norm(), "{cj}");
    }
}

fn relative_error(estimate: &NoiseEstimate) -> f64 {
    let (q, r) = true_noise();
    let truth = DVector::from_vec(vec![q[(0, 0)], q[(1, 1)], r[(0, 0)]]);
    let found = DVector::from_vec(vec![
        estimate.q[(0, 0)],
        estimate.q[(1, 1)],
        estimate.r[(0, 0)],
    ]);
    (found - &truth).norm() / truth.norm()
}

/// The evidence of the issue: the relative error of the identified (Q, R), averaged over
/// eight seeded data sets, shrinks as the data grow (roughly as 1/√T).
#[test]
fn relative_error_shrinks_as_data_grow() {
    let model = model();
    let (q, r) = true_noise();
    let gain = guessed_gain(&model);
    let mut previous = f64::INFINITY;
    for steps in [1_000, 4_000, 16_000, 64_000] {
        let mut total = 0.0;
        for seed in 0..8 {
            let z = simulate(&model, &q, &r, steps + 100, 100 + seed);
            let e = innovations(&model, &gain, &DVector::zeros(2), &z, None).unwrap();
            let estimate =
                identify_noise(&model, &gain, &e[100..], 15, NoiseStructure::Diagonal).unwrap();
            assert!(estimate.q.iter().all(|&v| v >= -1e-9) && estimate.r[(0, 0)] >= -1e-9);
            total += relative_error(&estimate);
        }
        let mean = total / 8.0;
        println!("T = {steps}: mean relative error {mean:.4}");
        assert!(mean < previous, "T = {steps}: {mean} not below {previous}");
        previous = mean;
    }
    assert!(previous < 0.1, "{previous}");
}

#[test]
fn unidentifiable_and_invalid_inputs_are_errors() {
    let model = model();
    let gain = guessed_gain(&model);
    let e: Vec<DVector<f64>> = (0..50)
        .map(|k| DVector::from_element(1, (k as f64).sin()))
        .collect();
    // one lag cannot separate three unknowns
    assert!(matches!(
        identify_noise(&model, &gain, &e, 1, NoiseStructure::Diagonal),
        Err(ConvexError::NotIdentifiable {
            parameters: 3,
            rank: 1,
            ..
        })
    ));
    assert!(identify_noise(&model, &gain, &e, 50, NoiseStructure::Diagonal).is_err());
    let unstable = DMatrix::zeros(2, 1);
    let growing = NoiseModel {
        f: DMatrix::identity(2, 2) * 1.1,
        ..model.clone()
    };
    assert!(identify_noise(&growing, &unstable, &e, 5, NoiseStructure::Diagonal).is_err());
    let mut bad = e.clone();
    bad[3] = DVector::from_element(1, f64::NAN);
    assert!(identify_noise(&model, &gain, &bad, 5, NoiseStructure::Diagonal).is_err());
}

use crate::convex::ConvexError;

#[cfg(feature = "sdp")]
#[test]
fn full_structure_on_a_scalar_measurement_is_reported_unidentifiable() {
    // A full 2x2 Q and a scalar R are 4 unknowns, but the innovation autocovariances of this
    // one-output system span only 3 of them (the ALS rank condition of Odelson, Rajamani &
    // Rawlings 2006 fails): the fit must say so instead of returning one of many answers.
    let model = model();
    let (q, r) = true_noise();
    let gain = guessed_gain(&model);
    let z = simulate(&model, &q, &r, 16_100, 5);
    let e = innovations(&model, &gain, &DVector::zeros(2), &z, None).unwrap();
    match identify_noise(&model, &gain, &e[100..], 15, NoiseStructure::Full) {
        Err(ConvexError::NotIdentifiable {
            parameters, rank, ..
        }) => assert_eq!((parameters, rank), (4, 3)),
        other => panic!("expected NotIdentifiable, got {other:?}"),
    }
}

/// Two states, both measured (`H = I`), with correlated process and measurement noise: the
/// six entries of a full symmetric `Q` and `R` are identifiable here (the lag-1
/// autocovariance gives `Π`, hence `Q = Π − F̄ΠF̄ᵀ − …` and `R = C₀ − HΠHᵀ`; ORR 2006 §3).
#[cfg(feature = "sdp")]
fn coupled_model() -> NoiseModel {
    NoiseModel {
        f: DMatrix::from_row_slice(2, 2, &[0.9, 0.2, -0.1, 0.7]),
        g: DMatrix::identity(2, 2),
        h: DMatrix::identity(2, 2),
    }
}

#[cfg(feature = "sdp")]
fn coupled_noise() -> (DMatrix<f64>, DMatrix<f64>) {
    (
        DMatrix::from_row_slice(2, 2, &[0.5, 0.15, 0.15, 0.2]),
        DMatrix::from_row_slice(2, 2, &[1.0, -0.3, -0.3, 0.5]),
    )
}

/// The full-structure PSD fit recovers a known correlated `Q` and `R` on a system where
/// they are identifiable: the relative (Frobenius) error, averaged over six seeded data
/// sets, shrinks as the data grow, the estimates are positive semidefinite and symmetric,
/// and the off-diagonal terms come out with the right sign and size.
#[cfg(feature = "sdp")]
#[test]
fn full_structure_recovers_correlated_q_and_r_as_data_grow() {
    let model = coupled_model();
    let (q, r) = coupled_noise();
    let gain = steady_state_gain(
        &model,
        &(DMatrix::identity(2, 2) * 0.05),
        &(DMatrix::identity(2, 2) * 4.0),
    )
    .unwrap();
    let truth = (q.norm_squared() + r.norm_squared()).sqrt();
    let mut previous = f64::INFINITY;
    let mut last = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
    for steps in [1_000, 4_000, 16_000] {
        let mut total = 0.0;
        for seed in 0..6 {
            let z = simulate(&model, &q, &r, steps + 100, 300 + seed);
            let e = innovations(&model, &gain, &DVector::zeros(2), &z, None).unwrap();
            let est = identify_noise(&model, &gain, &e[100..], 10, NoiseStructure::Full).unwrap();
            assert_eq!(est.parameters, 6);
            for m in [&est.q, &est.r] {
                assert!((m - m.transpose()).norm() < 1e-12);
                assert!(m.clone().symmetric_eigenvalues().min() >= -1e-7, "{m}");
            }
            let error = ((&est.q - &q).norm_squared() + (&est.r - &r).norm_squared()).sqrt();
            total += error / truth;
            last = (est.q, est.r);
        }
        let mean = total / 6.0;
        println!("T = {steps}: mean relative error {mean:.4}");
        assert!(mean < previous, "T = {steps}: {mean} not below {previous}");
        previous = mean;
    }
    assert!(previous < 0.1, "{previous}");
    // the correlations themselves are found (truth 0.15 and −0.3)
    assert!((last.0[(0, 1)] - 0.15).abs() < 0.08, "{}", last.0);
    assert!((last.1[(0, 1)] + 0.3).abs() < 0.08, "{}", last.1);
}
