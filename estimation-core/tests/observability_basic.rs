//! Observability of time-invariant pairs: the notes' examples, tolerances, scaling, names.

use estimation_core::StateLayout;
use estimation_core::observability::{
    Analyzer, StateScaling, SvdRank, Tolerance, numerical_rank, observability_matrix,
    singular_values,
};
use estimation_core::{EstimationError, linalg::faer_view};
use nalgebra::{DMatrix, Matrix1x2, Matrix2};

/// The notes' Day 3, Segment 1 example: ẋ₁ = ẋ₂ = 0, z = [1 0] x + v. "Here x₁ is
/// observable but x₂ is not." ẋ = 0 gives Φ = I for any step.
#[test]
fn notes_two_state_example_x2_unobservable() {
    let phi = Matrix2::<f64>::identity();
    let h = Matrix1x2::new(1.0, 0.0);
    let layout = StateLayout::new().with("x", &["x₁", "x₂"]).unwrap();
    let report = Analyzer::new(layout).analyze_pair(&phi, &h).unwrap();
    assert_eq!(report.rank(), 1);
    assert_eq!(report.unobservable.len(), 1);
    assert_eq!(report.unobservable[0].to_string(), "x₂");
    assert!(report.states[0].is_observable());
    assert!(!report.states[1].is_observable());
    assert_eq!(report.states[1].unobservable_fraction, 1.0);
    // 𝒪 = [1 0; 1 0]: σ = (√2, 0), unobservable x₁ never, x₂ always
    assert!((report.singular_values()[0] - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(report.singular_values()[1], 0.0);
    // the measurement-only σ of x₁ from two unit-noise measurements is 1/√2
    assert!((report.states[0].information_std - 0.5f64.sqrt()).abs() < 1e-15);
    let text = report.to_string();
    assert!(text.contains("rank 1 of 2"), "{text}");
    assert!(text.contains("unobservable: x₂"), "{text}");
}

/// A scalar measurement of position in a constant-velocity model makes velocity
/// observable (the notes' `1 × n` case): 𝒪 = [1 0; 1 T] has rank 2.
#[test]
fn scalar_measurement_constant_velocity_is_observable() {
    let t = 0.1;
    let phi = Matrix2::new(1.0, t, 0.0, 1.0);
    let report = Analyzer::new(StateLayout::numbered(2))
        .analyze_pair(&phi, &Matrix1x2::new(1.0, 0.0))
        .unwrap();
    assert!(report.is_observable());
    assert!(report.unobservable.is_empty());
    // closed form: 𝒪ᵀ𝒪 = [[2, T], [T, T²]], det = T², trace = 2 + T²
    let (tr, det) = (2.0 + t * t, t * t);
    let disc = (tr * tr / 4.0 - det).sqrt();
    let s = report.singular_values();
    assert!((s[0] - (tr / 2.0 + disc).sqrt()).abs() < 1e-14);
    assert!((s[1] - (tr / 2.0 - disc).sqrt()).abs() < 1e-14);
    // measuring velocity only leaves position unobservable
    let report = Analyzer::new(StateLayout::numbered(2))
        .analyze_pair(&phi, &Matrix1x2::new(0.0, 1.0))
        .unwrap();
    assert_eq!(report.unobservable.len(), 1);
    assert_eq!(report.unobservable[0].to_string(), "x1");
}

/// faer's singular values agree with nalgebra's independent SVD.
#[test]
fn faer_singular_values_agree_with_nalgebra() {
    let a = DMatrix::from_fn(7, 4, |i, j| {
        ((i * 7 + j * 3) % 5) as f64 - 1.7 + 0.1 * i as f64
    });
    let ours = singular_values(&a).unwrap();
    let mut theirs: Vec<f64> = a
        .clone()
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    theirs.sort_by(|x, y| y.partial_cmp(x).unwrap());
    for (x, y) in ours.iter().zip(&theirs) {
        assert!((x - y).abs() < 1e-13 * theirs[0], "{ours:?} vs {theirs:?}");
    }
    let v = faer_view(&a);
    assert_eq!(v[(3, 2)], a[(3, 2)]);
}

/// The default threshold is numpy's: a singular value of 10·max(r,c)·ε·σ_max counts, one
/// of 0.1·max(r,c)·ε·σ_max does not; relative and absolute tolerances move the cut.
#[test]
fn tolerance_rules_decide_the_rank() {
    let eps = f64::EPSILON;
    let small =
        |f: f64| DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, f * 3.0 * eps]));
    assert_eq!(
        numerical_rank(&small(10.0), Tolerance::Default).unwrap().0,
        2
    );
    assert_eq!(
        numerical_rank(&small(0.1), Tolerance::Default).unwrap().0,
        1
    );
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1e-6, 1e-12]));
    assert_eq!(numerical_rank(&a, Tolerance::Relative(1e-9)).unwrap().0, 2);
    assert_eq!(numerical_rank(&a, Tolerance::Absolute(1e-3)).unwrap().0, 1);
    assert_eq!(numerical_rank(&a, Tolerance::Default).unwrap().0, 3);
    assert!(matches!(
        numerical_rank(&a, Tolerance::Relative(f64::NAN)),
        Err(EstimationError::InvalidParameter { .. })
    ));
    let mut bad = a.clone();
    bad[(1, 1)] = f64::INFINITY;
    assert!(matches!(
        SvdRank::new(&bad, Tolerance::Default),
        Err(EstimationError::NotFinite { index: 4, .. })
    ));
}

/// A wide matrix (fewer rows than states) still yields a full null space.
#[test]
fn fewer_rows_than_states_gives_the_full_null_space() {
    let a = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]);
    let svd = SvdRank::new(&a, Tolerance::Default).unwrap();
    assert_eq!(svd.rank(), 1);
    let z = svd.null_space();
    assert_eq!(z.shape(), (3, 2));
    assert!((&a * &z).norm() < 1e-15);
    assert!((z.transpose() * &z - DMatrix::<f64>::identity(2, 2)).norm() < 1e-14);
    let report = Analyzer::new(StateLayout::numbered(3))
        .analyze_matrix(&a)
        .unwrap();
    let names: Vec<String> = report.unobservable.iter().map(|d| d.to_string()).collect();
    assert_eq!(
        names,
        vec!["x3".to_string(), "0.71·x1 − 0.71·x2".to_string()]
    );
}

/// Scaling by the prior σ reports directions in units of σ and maps back to state units.
#[test]
fn prior_scaling_reports_in_sigma_units() {
    // two states measured only as the sum 1000·x1 + x2 (x1 in km, x2 in m)
    let a = DMatrix::from_row_slice(1, 2, &[1000.0, 1.0]);
    let p0 = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e-6, 1.0]));
    let analyzer = Analyzer::new(StateLayout::numbered(2))
        .with_scaling(StateScaling::from_prior_covariance(&p0).unwrap())
        .unwrap();
    let report = analyzer.analyze_matrix(&a).unwrap();
    // scaled: [1, 1] → null direction (1, −1)/√2 in σ units
    assert_eq!(report.unobservable[0].to_string(), "0.71·x1 − 0.71·x2");
    let z = report.null_space();
    assert!((&a * &z).norm() < 1e-15);
    let unscaled = Analyzer::new(StateLayout::numbered(2))
        .analyze_matrix(&a)
        .unwrap();
    assert_eq!(unscaled.unobservable[0].to_string(), "1.00e-3·x1 − 1.00·x2");
    // bad inputs
    assert!(StateScaling::from_prior_covariance(&DMatrix::zeros(2, 2)).is_err());
    assert!(StateScaling::from_units(&[1.0, -1.0]).is_err());
    assert!(
        Analyzer::new(StateLayout::numbered(3))
            .with_scaling(StateScaling::from_units(&[1.0, 2.0]).unwrap())
            .is_err()
    );
    assert!(
        observability_matrix(&DMatrix::<f64>::zeros(0, 0), &DMatrix::<f64>::zeros(1, 0)).is_err()
    );
}
