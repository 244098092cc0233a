//! Errata of the course notes (Day 3) found while writing the book, each with the numbers
//! that settle it (the book's "Errata" chapter, entries 22–24 and 26). Run with `--nocapture` to
//! see the figures the book quotes.

use estimation_core::filter::{Filter, Gate, Joseph, Kalman};
use estimation_core::jacobian::central_difference;
use estimation_core::random::SplitMix64;
use nalgebra::{Matrix1, Matrix3, SVector, Vector1};

fn rotation(rng: &mut SplitMix64) -> Matrix3<f64> {
    let a = [rng.normal(), rng.normal(), rng.normal()];
    *nalgebra::Rotation3::from_euler_angles(a[0], a[1], a[2]).matrix()
}

// ANCHOR: dcm_parameters
/// Erratum 22 (Segment 2, "Coordinate Frame Conversion"): "third row is the cross product
/// of the other two ⇒ only six independent parameters". A DCM has **three**: its nine
/// entries obey six independent orthonormality equations `CᵀC = I`. The Jacobian of
/// `C ↦ upper triangle of CᵀC` has rank 6 at every rotation, so the rotations near `C`
/// form a 9 − 6 = 3-dimensional set (three angles, as Euler angles or a rotation vector).
#[test]
fn a_dcm_has_three_independent_parameters_not_six() {
    let mut rng = SplitMix64::new(22);
    for _ in 0..20 {
        let c = rotation(&mut rng);
        let x: SVector<f64, 9> = SVector::from_column_slice(c.as_slice());
        let constraints = |x: &SVector<f64, 9>| {
            let m = Matrix3::from_column_slice(x.as_slice());
            let g = m.transpose() * m;
            SVector::<f64, 6>::new(
                g[(0, 0)],
                g[(1, 1)],
                g[(2, 2)],
                g[(0, 1)],
                g[(0, 2)],
                g[(1, 2)],
            )
        };
        let jac = central_difference(constraints, &x, 1e-6);
        let sv = jac.svd(false, false).singular_values;
        let rank = sv.iter().filter(|s| **s > 1e-6 * sv.max()).count();
        assert_eq!(rank, 6, "{sv}");
        // the two rows the notes keep carry 6 numbers but 3 constraints (two unit norms, one
        // orthogonality): 3 free parameters, the same count
        assert_eq!(9 - rank, 3);
    }
}
// ANCHOR_END: dcm_parameters

// ANCHOR: product_rule
/// Erratum 23 (Segment 2, eq. (19)): with the error operator `δA = Â − A` of eq. (18),
/// `δ(AB) = δA·B + A·δB + δA·δB` exactly; the notes' rule drops `δA·δB` and holds only to
/// first order. The misfit is exactly `δA δB` and falls a hundredfold when the errors fall
/// tenfold.
#[test]
fn the_error_product_rule_is_first_order_only() {
    let mut rng = SplitMix64::new(23);
    let a = rotation(&mut rng);
    let b = rotation(&mut rng) * 3.0;
    let da0 = Matrix3::from_fn(|_, _| rng.normal()) * 1e-2;
    let db0 = Matrix3::from_fn(|_, _| rng.normal()) * 1e-2;
    let mut misfits = Vec::new();
    for scale in [1.0, 0.1] {
        let (da, db) = (da0 * scale, db0 * scale);
        let exact = (a + da) * (b + db) - a * b; // δ(AB) = (AB)^ − AB
        let notes = da * b + a * db; // eq. (19)
        let misfit = (exact - notes).norm();
        assert!(
            (exact - notes - da * db).norm() < 1e-15,
            "the remainder is δA δB"
        );
        misfits.push(misfit / exact.norm());
    }
    println!(
        "relative misfit of eq. (19): {:.2e} (errors ×1), {:.2e} (×0.1)",
        misfits[0], misfits[1]
    );
    assert!(misfits[0] > 1e-3, "not negligible at 1 % errors");
    let ratio = misfits[0] / misfits[1];
    assert!(
        (ratio - 10.0).abs() < 0.5,
        "relative misfit falls like the errors: {ratio}"
    );
}
// ANCHOR_END: product_rule

/// One extended-Kalman step of the scalar problem `x_{k+1} = x_k + 1`, `z = x² + v`, through
/// `Kalman<Joseph>`, with `H` taken at `h_at` (returns the error and the filter's variance).
fn ekf_step(x_prev: f64, x_true: f64, p0: f64, r: f64, z: f64, h_at: f64) -> (f64, f64) {
    let mut kf = Kalman::new(Vector1::new(x_prev), Matrix1::new(p0), Joseph).unwrap();
    let x_pred = x_prev + 1.0;
    kf.propagate(Vector1::new(x_pred), &Matrix1::new(1.0), &Matrix1::new(0.0))
        .unwrap();
    let innovation = Vector1::new(z - x_pred * x_pred);
    let h = Matrix1::new(2.0 * h_at);
    kf.correct(&innovation, &h, &Matrix1::new(r), Gate::None)
        .unwrap();
    (kf.state()[0] - x_true, kf.covariance()[(0, 0)])
}

// ANCHOR: ekf_point
/// Erratum 24 (Segment 4, "Non-Linearities"): "if the Jacobian is evaluated at the previous
/// optimal estimate, we call it an extended Kalman filter". The EKF takes `F` at the
/// previous estimate `x̂_{k−1}(+)` but `H` at the *prediction* `x̂_k(−)` (Gelb 1974, Table
/// 6.1-1). Taken at the previous estimate, `H` is wrong by the whole step: here
/// `h = x²` with `x̂(+) = 1`, `x̂(−) = 2` gives `H = 2` instead of 4. Over 4000 seeded runs the
/// EKF is consistent (mean NEES ≈ 1) and the other choice is not (≈ 0.5, and its actual
/// error variance is 25 % larger than the EKF's).
#[test]
fn ekf_takes_h_at_the_prediction_not_at_the_previous_estimate() {
    let (p0, r, runs) = (0.05f64.powi(2), 0.1f64.powi(2), 4000);
    let mut rng = SplitMix64::new(24);
    let (mut nees_pred, mut nees_prev, mut var_pred, mut var_prev) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..runs {
        let x_prev_est = 1.0;
        let x_true = x_prev_est + p0.sqrt() * rng.normal() + 1.0; // after the step
        let z = x_true * x_true + r.sqrt() * rng.normal();
        let (e1, p1) = ekf_step(x_prev_est, x_true, p0, r, z, x_prev_est + 1.0);
        let (e2, p2) = ekf_step(x_prev_est, x_true, p0, r, z, x_prev_est);
        nees_pred += e1 * e1 / p1;
        nees_prev += e2 * e2 / p2;
        var_pred += e1 * e1;
        var_prev += e2 * e2;
    }
    let n = runs as f64;
    let (nees_pred, nees_prev) = (nees_pred / n, nees_prev / n);
    let (var_pred, var_prev) = (var_pred / n, var_prev / n);
    println!(
        "mean NEES: H at x̂(−) {nees_pred:.3}, H at x̂(+) of the previous step {nees_prev:.3}; \
         error variance {var_pred:.3e} vs {var_prev:.3e}"
    );
    // 4000 runs: the mean of χ²(1) has standard deviation √(2/4000) = 0.022
    assert!((nees_pred - 1.0).abs() < 0.1, "{nees_pred}");
    assert!(nees_prev < 0.7, "{nees_prev}");
    assert!(var_prev > 1.15 * var_pred, "{var_prev} vs {var_pred}");
}
// ANCHOR_END: ekf_point

// ANCHOR: specific_force
/// Erratum 26 (Segment 2, "Solution in Inertial Space" and "Inertial Reference Frame
/// Integrations"): "inertial instruments sense acceleration", "integrate accelerometer
/// outputs once to get inertial velocity". Accelerometers sense the **specific force**
/// `a_sf = r̈ − g_grav`, not `r̈`: eq. (4) itself adds the gravitation, and (5), (6) also drop
/// the initial velocity and position. At rest on the equator the simulator's ideal IMU (built
/// by inverse mechanization, independent of this claim) integrates to ≈ 97.8 m/s in 10 s,
/// while the inertial velocity changes by only `Ω² R · 10 s` ≈ 0.34 m/s (the centripetal
/// acceleration of the earth's rotation).
#[test]
fn accelerometers_sense_specific_force_not_acceleration() {
    use ins_models::simulator::{ImuSimulator, InitialState, Segment, Trajectory};
    let initial = InitialState {
        lat_deg: 0.0,
        lon_deg: 0.0,
        height_m: 0.0,
        speed_m_s: 0.0,
        heading_deg: 0.0,
        flight_path_deg: 0.0,
    };
    let traj = Trajectory::new(initial, &[Segment::Static { duration_s: 10.0 }]).unwrap();
    let mut sim = ImuSimulator::new(traj, 0.01, 1).unwrap();
    let mut dv = nalgebra::Vector3::zeros();
    for _ in 0..1000 {
        let (imu, _) = sim.advance();
        dv += imu.dv;
    }
    let omega = ins_models::earth::EARTH_RATE;
    let inertial = omega * omega * 6_378_137.0 * 10.0;
    println!(
        "∫ accelerometer output over 10 s: {:.3} m/s; inertial velocity change {inertial:.3} m/s",
        dv.norm()
    );
    assert!((dv.norm() - 97.8).abs() < 0.1, "{dv}");
    assert!((inertial - 0.339).abs() < 0.001);
    // the output points up (body z is down at rest, level): it is the reaction to gravity
    assert!(dv[2] < -97.0);
}
// ANCHOR_END: specific_force
