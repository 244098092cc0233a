use super::*;
use crate::filter::{Filter, Gate, Joseph, Kalman};
use nalgebra::Dyn;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

fn spd(seed: u64, n: usize) -> DMatrix<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let a = DMatrix::<f64>::from_fn(n, n, |_, _| StandardNormal.sample(&mut rng));
    &a * a.transpose() + DMatrix::identity(n, n) * 0.1
}

fn vector(seed: u64, n: usize) -> DVector<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    DVector::from_fn(n, |_, _| StandardNormal.sample(&mut rng))
}

/// A basis of the null space of `d` (full row rank), from the SVD.
fn null_space(d: &DMatrix<f64>) -> DMatrix<f64> {
    let n = d.ncols();
    let svd = d.clone().svd(false, true);
    let v_t = svd.v_t.unwrap();
    // v_t is min(r, n) × n; complete it with the full SVD of the padded matrix
    let mut padded = DMatrix::zeros(n, n);
    padded.rows_mut(0, d.nrows()).copy_from(d);
    let full = padded.svd(false, true).v_t.unwrap();
    let _ = v_t;
    full.rows(d.nrows(), n - d.nrows()).transpose()
}

#[test]
fn equality_projection_matches_the_null_space_closed_form() {
    for seed in 0..20 {
        let n = 5;
        let p = spd(seed, n);
        let x = vector(100 + seed, n);
        let d = DMatrix::from_fn(2, n, |i, j| {
            ((i * 7 + j * 3 + seed as usize) % 5) as f64 - 2.0
        });
        let rhs = vector(200 + seed, 2);
        let projected =
            project_equality(&x, &p, &d, &rhs, CovarianceTreatment::ProjectActive).unwrap();
        // the conditional Gaussian: x̃ = x₀ + N y, P̃ = N (Nᵀ P⁻¹ N)⁻¹ Nᵀ
        let w = p.clone().try_inverse().unwrap();
        let n_basis = null_space(&d);
        let x_particular = d.clone().pseudo_inverse(1e-14).unwrap() * &rhs;
        let reduced = n_basis.transpose() * &w * &n_basis;
        let reduced_inv = reduced.try_inverse().unwrap();
        let y = -&reduced_inv * n_basis.transpose() * &w * (&x_particular - &x);
        let x_expected = &x_particular + &n_basis * y;
        let p_expected = &n_basis * reduced_inv * n_basis.transpose();
        assert!(
            (&projected.x - &x_expected).norm() < 1e-10 * (1.0 + x_expected.norm()),
            "seed {seed}"
        );
        assert!(
            (&projected.p - &p_expected).norm() < 1e-10 * p.norm(),
            "seed {seed}"
        );
        assert!((&d * &projected.x - &rhs).norm() < 1e-10);
        assert!((&d * &projected.p).norm() < 1e-10 * p.norm());
        // stationarity x̃ = x − P Dᵀ λ
        assert!((&x - &p * d.transpose() * &projected.multipliers - &projected.x).norm() < 1e-10);
    }
}

#[test]
fn box_constraints_with_diagonal_covariance_clip() {
    let p = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 4.0, 0.25]));
    let x = DVector::from_vec(vec![2.0, -3.0, 0.5]);
    let bounds = LinearInequalities::bounds(
        3,
        &[
            (0, Some(-1.0), Some(1.0)),
            (1, Some(-1.0), None),
            (2, None, Some(1.0)),
        ],
    )
    .unwrap();
    let projected =
        project_inequality(&x, &p, &bounds, CovarianceTreatment::ProjectActive).unwrap();
    assert!(
        (&projected.x - DVector::from_vec(vec![1.0, -1.0, 0.5])).norm() < 1e-12,
        "{}",
        projected.x
    );
    assert_eq!(projected.active, vec![1, 2]);
    // the clipped states have zero variance, the free one keeps its own
    assert!(projected.p[(0, 0)].abs() < 1e-12 && projected.p[(1, 1)].abs() < 1e-12);
    assert!((projected.p[(2, 2)] - 0.25).abs() < 1e-12);
}

#[test]
fn one_violated_inequality_is_the_equality_projection() {
    for seed in 0..20 {
        let n = 4;
        let p = spd(seed, n);
        let x = vector(300 + seed, n);
        let a = DMatrix::from_row_slice(1, n, vector(400 + seed, n).as_slice());
        let limit = (&a * &x)[0] - 1.0; // violated by 1
        let constraints =
            LinearInequalities::new(a.clone(), DVector::from_element(1, limit)).unwrap();
        let by_qp =
            project_inequality(&x, &p, &constraints, CovarianceTreatment::ProjectActive).unwrap();
        let closed = project_equality(
            &x,
            &p,
            &a,
            &DVector::from_element(1, limit),
            CovarianceTreatment::ProjectActive,
        )
        .unwrap();
        assert!(
            (&by_qp.x - &closed.x).norm() < 1e-12 * (1.0 + x.norm()),
            "seed {seed}"
        );
        assert!((&by_qp.p - &closed.p).norm() < 1e-12 * p.norm());
        assert!((by_qp.multipliers[0] - closed.multipliers[0]).abs() < 1e-10);
        assert!(by_qp.multipliers[0] > 0.0);
    }
}

#[test]
fn satisfied_constraints_change_nothing_and_infeasible_ones_fail() {
    let p = spd(1, 3);
    let x = DVector::from_vec(vec![0.1, 0.2, 0.3]);
    let loose = LinearInequalities::bounds(3, &[(0, Some(-1.0), Some(1.0))]).unwrap();
    let same = project_inequality(&x, &p, &loose, CovarianceTreatment::ProjectActive).unwrap();
    assert_eq!(same.x, x);
    assert_eq!(same.p, p);
    assert!(same.active.is_empty());
    let empty = LinearInequalities::bounds(3, &[(0, Some(1.0), Some(-1.0))]).unwrap();
    assert!(matches!(
        project_inequality(&x, &p, &empty, CovarianceTreatment::Unchanged),
        Err(crate::convex::ConvexError::Infeasible { .. })
    ));
    let mut bad = p.clone();
    bad[(0, 1)] += 1.0;
    assert!(project_inequality(&x, &bad, &loose, CovarianceTreatment::Unchanged).is_err());
}

#[test]
fn speed_limit_is_a_second_order_cone() {
    // state (east, north) velocity; ‖v‖ ≤ 1 with isotropic covariance: radial scaling
    let p = DMatrix::identity(2, 2) * 2.0;
    let x = DVector::from_vec(vec![3.0, 4.0]);
    let limit = LinearInequalities::bounds(2, &[])
        .unwrap()
        .with_norm_bound(DMatrix::identity(2, 2), 1.0)
        .unwrap();
    let projected = project_inequality(&x, &p, &limit, CovarianceTreatment::Unchanged).unwrap();
    assert!(
        (&projected.x - DVector::from_vec(vec![0.6, 0.8])).norm() < 1e-6,
        "{}",
        projected.x
    );
}

/// Non-expansiveness: for every truth inside the constraint set, the projected estimate is
/// no farther from it than the unconstrained one, in the P⁻¹ norm.
#[test]
fn projection_never_moves_away_from_a_feasible_truth() {
    for seed in 0..30 {
        let n = 3;
        let p = spd(seed, n);
        let w = p.clone().try_inverse().unwrap();
        let bounds = LinearInequalities::bounds(
            n,
            &[
                (0, Some(-0.5), Some(0.5)),
                (1, Some(0.0), Some(2.0)),
                (2, None, Some(0.2)),
            ],
        )
        .unwrap();
        let truth = DVector::from_vec(vec![0.4, 0.1, 0.0]);
        let x = &truth + vector(700 + seed, n) * 1.5;
        let projected =
            project_inequality(&x, &p, &bounds, CovarianceTreatment::Unchanged).unwrap();
        let before = (&x - &truth).dot(&(&w * (&x - &truth)));
        let after = (&projected.x - &truth).dot(&(&w * (&projected.x - &truth)));
        assert!(
            after <= before * (1.0 + 1e-9),
            "seed {seed}: {after} > {before}"
        );
        assert!(bounds.violation(&projected.x) <= 1e-9);
    }
}

/// Simulation: a constant-velocity track whose true speed obeys |v| ≤ 1, position measured.
/// The projected estimate (an output step, the filter runs unconstrained) never has a larger
/// velocity error than the filter's, and a smaller one on the steps where the limit is active.
#[test]
fn speed_limit_in_a_simulation_reduces_the_error_where_active() {
    let dt = 1.0;
    let f = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
    let q = DMatrix::from_row_slice(2, 2, &[1e-4, 0.0, 0.0, 1e-2]);
    let h = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let r = DMatrix::from_element(1, 1, 4.0);
    let limit = LinearInequalities::bounds(2, &[(1, Some(-1.0), Some(1.0))]).unwrap();
    let mut rng = StdRng::seed_from_u64(42);
    let mut truth = DVector::from_vec(vec![0.0, 0.9]);
    let mut filter =
        Kalman::<f64, Dyn, Joseph>::new(DVector::zeros(2), DMatrix::identity(2, 2) * 10.0, Joseph)
            .unwrap();
    let (mut free_sq, mut projected_sq, mut active_steps) = (0.0, 0.0, 0);
    let (mut free_active_sq, mut projected_active_sq) = (0.0, 0.0);
    for _ in 0..2000 {
        let w: f64 = StandardNormal.sample(&mut rng);
        let speed = (truth[1] + 0.1 * w).clamp(-1.0, 1.0);
        truth = DVector::from_vec(vec![truth[0] + dt * speed, speed]);
        let v: f64 = StandardNormal.sample(&mut rng);
        let z = &h * &truth + DVector::from_element(1, 2.0 * v);
        let x_pred = &f * filter.state();
        filter.propagate(x_pred, &f, &q).unwrap();
        let nu = z - &h * filter.state();
        filter.correct(&nu, &h, &r, Gate::None).unwrap();
        let projected = project_inequality(
            filter.state(),
            &filter.covariance(),
            &limit,
            CovarianceTreatment::Unchanged,
        )
        .unwrap();
        let free_error = (filter.state()[1] - truth[1]).powi(2);
        let projected_error = (projected.x[1] - truth[1]).powi(2);
        free_sq += free_error;
        projected_sq += projected_error;
        if !projected.active.is_empty() {
            active_steps += 1;
            free_active_sq += free_error;
            projected_active_sq += projected_error;
        }
    }
    eprintln!(
        "velocity RMS free {:.4}, projected {:.4}; active {active_steps}/2000: free {:.4}, projected {:.4}",
        (free_sq / 2000.0f64).sqrt(),
        (projected_sq / 2000.0f64).sqrt(),
        (free_active_sq / active_steps as f64).sqrt(),
        (projected_active_sq / active_steps as f64).sqrt()
    );
    assert!(active_steps > 50, "{active_steps}");
    assert!(projected_sq <= free_sq);
    assert!(projected_active_sq < 0.9 * free_active_sq);
}

#[test]
fn the_filter_step_writes_the_projected_state_back() {
    let mut filter = Kalman::<f64, Dyn, Joseph>::new(
        DVector::from_vec(vec![2.0, 0.0]),
        DMatrix::identity(2, 2),
        Joseph,
    )
    .unwrap();
    let bounds = LinearInequalities::bounds(2, &[(0, None, Some(1.0))]).unwrap();
    let estimate =
        project_filter_estimate(&mut filter, &bounds, CovarianceTreatment::ProjectActive).unwrap();
    assert_eq!(filter.state(), &estimate.x);
    assert!((filter.state()[0] - 1.0).abs() < 1e-12);
    assert_eq!(filter.covariance(), DMatrix::identity(2, 2));
}
