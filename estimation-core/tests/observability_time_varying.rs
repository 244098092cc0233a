//! Time-varying and piecewise-constant systems: the Gramian three ways, the filter against
//! the Gramian, and the stripping theorem's premise.

use estimation_core::StateLayout;
use estimation_core::observability::{
    Analyzer, Epoch, Segment, StackedObservability, StateScaling, Tolerance, filter_observability,
    observability_gramian, singular_values, stacked_observability_matrix,
    stripped_observability_matrix, stripping_condition, total_observability_matrix,
};
use nalgebra::{DMatrix, DVector};

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn random(seed: &mut u64, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| lcg(seed))
}

/// A seeded time-varying system: Φ_k near the identity, H_k of 1 or 2 rows, SPD R_k.
fn epochs(seed: u64, n: usize, count: usize) -> Vec<Epoch> {
    let mut s = seed;
    (0..count)
        .map(|k| {
            let phi = DMatrix::<f64>::identity(n, n) + 0.1 * random(&mut s, n, n);
            let m = 1 + k % 2;
            let h = random(&mut s, m, n);
            let a = random(&mut s, m, m);
            let r = &a * a.transpose() + DMatrix::<f64>::identity(m, m) * 0.5;
            Epoch::new(phi, h).with_measurement_noise(r)
        })
        .collect()
}

/// The Gramian summed directly, from the QR-compressed stack, and from the full stack
/// (`𝒪ᵀ𝒪`) agree; the compressed factor has the full stack's singular values.
#[test]
fn gramian_three_ways() {
    let e = epochs(11, 6, 40);
    let w = observability_gramian(&e).unwrap();
    let mut stack = StackedObservability::new(6, StateScaling::none()).unwrap();
    for ep in &e {
        stack.push(ep).unwrap();
    }
    let full = stacked_observability_matrix(&e).unwrap();
    assert_eq!(full.nrows(), 60);
    assert_eq!(stack.stacked_rows(), 60);
    let scale = w.norm();
    assert!((stack.gramian() - &w).norm() < 1e-12 * scale);
    assert!((full.transpose() * &full - &w).norm() < 1e-12 * scale);
    let a = singular_values(&full).unwrap();
    let b = singular_values(stack.factor()).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-12 * a[0], "{a:?} vs {b:?}");
    }
}

/// A failed push (wrong size) leaves the window as it was.
#[test]
fn failed_push_leaves_the_window_unchanged() {
    let e = epochs(3, 4, 3);
    let mut stack = StackedObservability::new(4, StateScaling::none()).unwrap();
    stack.push(&e[0]).unwrap();
    let before = stack.clone();
    let bad = Epoch::new(DMatrix::identity(5, 5), DMatrix::zeros(1, 5));
    assert!(stack.push(&bad).is_err());
    let nan = Epoch::new(DMatrix::from_element(4, 4, f64::NAN), DMatrix::zeros(1, 4));
    assert!(stack.push(&nan).is_err());
    assert_eq!(stack, before);
}

/// Without process noise the Kalman filter's covariance is the Gramian's information
/// propagated: `P_N = Φ(N,0) (P0⁻¹ + W)⁻¹ Φ(N,0)ᵀ` (information form of the update).
#[test]
fn filter_covariance_matches_the_gramian() {
    let n = 5;
    let e = epochs(5, n, 25);
    let p0 = DMatrix::from_diagonal(&DVector::from_vec(vec![4.0, 1.0, 0.25, 9.0, 1.0]));
    let fo = filter_observability(&e, &p0, &StateLayout::numbered(n)).unwrap();
    let w = observability_gramian(&e).unwrap();
    let info = p0.clone().try_inverse().unwrap() + w;
    let p_initial = info.try_inverse().unwrap();
    let mut transition = DMatrix::<f64>::identity(n, n);
    for ep in &e[..e.len() - 1] {
        transition = &ep.phi * transition;
    }
    let expected = &transition * p_initial * transition.transpose();
    let err = (&fo.posterior - &expected).norm() / expected.norm();
    assert!(err < 1e-9, "relative difference {err:e}");
    // the open-loop covariance is Φ(N,0) P0 Φ(N,0)ᵀ and the ratios are in (0, 1]
    let open = &transition * &p0 * transition.transpose();
    assert!((&fo.open_loop - open).norm() < 1e-10 * fo.open_loop.norm());
    assert!(fo.states.iter().all(|(_, r)| *r > 0.0 && *r <= 1.0 + 1e-12));
    assert_eq!(fo.history.len(), 25);
}

/// The singular-value measure and the filter measure rank the states alike when the prior
/// is weak: the filter's ratio `P_ii/P̄_ii` tends to the measurement-only variance over
/// the prior variance, `(σ_i^info)² / 1` in prior-σ units.
#[test]
fn weak_prior_filter_ratio_tends_to_the_information_bound() {
    let n = 4;
    let e: Vec<Epoch> = epochs(9, n, 30)
        .into_iter()
        .map(|mut ep| {
            ep.phi = DMatrix::identity(n, n); // constant states: Φ(k,0) = I
            ep
        })
        .collect();
    let p0 = DMatrix::from_diagonal_element(n, n, 1e8);
    let fo = filter_observability(&e, &p0, &StateLayout::numbered(n)).unwrap();
    let a = Analyzer::new(StateLayout::numbered(n))
        .with_scaling(StateScaling::from_prior_covariance(&p0).unwrap())
        .unwrap();
    let report = a
        .analyze_matrix(&stacked_observability_matrix(&e).unwrap())
        .unwrap();
    for ((_, ratio), s) in fo.states.iter().zip(&report.states) {
        let bound = s.information_std * s.information_std;
        assert!((ratio - bound).abs() < 1e-6 * bound, "{ratio} vs {bound}");
    }
}

/// The stripping theorem's premise fails when a segment's unobservable state is not
/// constant there: Φ₁ = diag(1, 0) resets the unmeasured x₂, so x₂(0) is lost (total
/// matrix: rank 1) although the stripped matrix claims rank 2.
#[test]
fn stripped_matrix_is_wrong_when_the_premise_fails() {
    let s1 = Segment {
        phi: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
        h: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        steps: 3,
    };
    let s2 = Segment {
        phi: DMatrix::identity(2, 2),
        h: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
        steps: 3,
    };
    let segs = [s1, s2];
    let checks = stripping_condition(&segs, Tolerance::Default).unwrap();
    assert!(!checks[0].holds(1e-9));
    assert!(checks[1].holds(1e-9));
    let a = Analyzer::new(StateLayout::numbered(2));
    let tom = a
        .analyze_matrix(&total_observability_matrix(&segs).unwrap())
        .unwrap();
    let som = a
        .analyze_matrix(&stripped_observability_matrix(&segs).unwrap())
        .unwrap();
    assert_eq!(tom.rank(), 1);
    assert_eq!(tom.unobservable[0].to_string(), "x2");
    assert_eq!(som.rank(), 2);
}

/// When the premise holds (each segment's unobservable states constant), the total and
/// stripped matrices have the same null space, here on a seeded pair of segments.
#[test]
fn stripped_and_total_agree_when_the_premise_holds() {
    // segment j: x = (p, v, c): p' = v (Φ: p += T v), one of p, c measured
    let t = 0.5;
    let phi = DMatrix::from_row_slice(3, 3, &[1.0, t, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    let s1 = Segment {
        phi: phi.clone(),
        h: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
        steps: 4,
    };
    let s2 = Segment {
        phi,
        h: DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 1.0]),
        steps: 4,
    };
    let segs = [s1, s2];
    assert!(
        stripping_condition(&segs, Tolerance::Default)
            .unwrap()
            .iter()
            .all(|c| c.holds(1e-12))
    );
    let a = Analyzer::new(StateLayout::numbered(3));
    let tom = a
        .analyze_matrix(&total_observability_matrix(&segs).unwrap())
        .unwrap();
    let som = a
        .analyze_matrix(&stripped_observability_matrix(&segs).unwrap())
        .unwrap();
    assert_eq!(tom.rank(), 3);
    assert_eq!(som.rank(), 3);
    // the first segment alone leaves the constant c unobservable
    let one = a
        .analyze_matrix(&stripped_observability_matrix(&segs[..1]).unwrap())
        .unwrap();
    assert_eq!(one.unobservable[0].to_string(), "x3");
}
