//! Physics oracles for the nonlinear mechanization (fast versions run by default).

use super::*;
use crate::attitude::{Euler, rotation_matrix, unskew};
use crate::earth::{
    EARTH_RATE, SEMI_MAJOR_AXIS, geodetic_to_ecef, meridian_radius, normal_gravity,
    prime_vertical_radius,
};
use crate::transport_rate::{Azimuth, earth_rate_local};
use nalgebra::{Matrix3, Vector3};

const MODES: [Azimuth; 3] = [
    Azimuth::Geographic,
    Azimuth::WanderAzimuth,
    Azimuth::FreeAzimuth,
];

/// Ideal increments of a body at rest in L: `ω_IB^B = C_L^B ω_IE^L`, `f^B = −C_L^B g^L`.
fn static_imu(x: &NavState, dt: f64) -> ImuIncrement {
    let w = x.c_b_l.transpose() * earth_rate_local(&x.c_l_e);
    let f = -(x.c_b_l.transpose() * gravity_local(&x.c_l_e, x.h));
    ImuIncrement::from_rates(&w, &f, dt)
}

fn start(lat_deg: f64, alpha: f64) -> NavState {
    NavState::from_geodetic(
        lat_deg.to_radians(),
        0.4,
        250.0,
        alpha,
        &Vector3::zeros(),
        &Euler::new(0.02, -0.01, 0.8),
    )
}

#[test]
fn perfect_static_imu_one_hour_drift() {
    // 10 Hz, 1 h, each azimuth mode; the bound is the test's claim (see the book).
    for mode in MODES {
        let alpha = if mode == Azimuth::Geographic {
            0.0
        } else {
            0.6
        };
        let truth = start(45.0, alpha);
        let imu = static_imu(&truth, 0.1);
        let mut ins = Strapdown::new(truth, mode);
        for _ in 0..36_000 {
            ins.step(&imu, None).unwrap();
        }
        let dpv = ins.state.position_error_enu(&truth);
        let dp = dpv.xy().norm();
        let dv = (ins.state.v_enu() - truth.v_enu()).norm();
        let da = ins.state.attitude_error_enu(&truth).norm();
        println!(
            "{mode:?}: horizontal {dp:.3e} m, height {:.3e} m, velocity {dv:.3e} m/s, attitude {da:.3e} rad",
            dpv[2]
        );
        // the undamped vertical channel amplifies round-off-level accelerations
        // (≈ 1e-11 m/s²) by τ² cosh(t/τ) ≈ 9e7 s² over the hour
        assert!(
            dp < 1e-3 && dpv[2].abs() < 0.05 && dv < 1e-4 && da < 1e-9,
            "{mode:?}"
        );
    }
}

/// Linear interpolated times where `x` crosses zero.
fn zero_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] != 0.0 && x[i - 1].signum() != x[i].signum() {
            out.push(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
        }
    }
    out
}

#[test]
fn schuler_oscillation_period_of_a_velocity_error() {
    // equator (no Foucault modulation), 0.1 m/s north velocity error, height held by a
    // damped vertical channel aided with the true height.
    let truth = start(0.0, 0.0);
    let dt = 0.2;
    let imu = static_imu(&truth, dt);
    let mut x0 = truth;
    x0.v_l[1] = 0.1;
    let mut ins = Strapdown::new(x0, Azimuth::WanderAzimuth)
        .with_vertical_channel(VerticalChannel::third_order_with_time_constant(100.0));
    let (mut ts, mut vn) = (Vec::new(), Vec::new());
    for k in 1..=56_000 {
        ins.step(&imu, Some(truth.h)).unwrap();
        ts.push(k as f64 * dt);
        vn.push(ins.state.v_enu()[1]);
    }
    let z = zero_crossings(&ts, &vn);
    assert!(z.len() >= 4, "{z:?}");
    let period = z[3] - z[1];
    let expected = 2.0
        * std::f64::consts::PI
        * ((meridian_radius(0.0) + truth.h) / normal_gravity(0.0, truth.h)).sqrt();
    println!(
        "Schuler period measured {:.2} min, expected {:.2} min; crossings {z:?}",
        period / 60.0,
        expected / 60.0
    );
    assert!((period - expected).abs() / expected < 2e-3);
    assert!((period / 60.0 - 84.4).abs() < 0.3);
    // amplitude of the position error: δv0/ω_s
    let ws = 2.0 * std::f64::consts::PI / expected;
    let peak = vn.iter().cloned().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!((peak - 0.1).abs() < 2e-3, "{peak}");
    let _ = ws;
}

#[test]
fn schuler_oscillation_of_a_tilt_error() {
    // 1 mrad tilt about north at the equator (no earth-rate coupling: ω_IE ∥ north): the
    // east velocity error is −g ψ_N sin(ω_s t)/ω_s with ω_s² = g/(R_E + h).
    let truth = start(0.0, 0.0);
    let dt = 0.2;
    let imu = static_imu(&truth, dt);
    let mut x0 = truth;
    x0.c_b_l = rotation_matrix(&Vector3::new(0.0, 1e-3, 0.0)) * x0.c_b_l;
    let mut ins = Strapdown::new(x0, Azimuth::WanderAzimuth)
        .with_vertical_channel(VerticalChannel::third_order_with_time_constant(100.0));
    let (mut ts, mut ve) = (Vec::new(), Vec::new());
    for k in 1..=56_000 {
        ins.step(&imu, Some(truth.h)).unwrap();
        ts.push(k as f64 * dt);
        ve.push(ins.state.v_enu()[0]);
    }
    let z = zero_crossings(&ts, &ve);
    let period = z[2] - z[0];
    let expected = 2.0
        * std::f64::consts::PI
        * ((prime_vertical_radius(0.0) + truth.h) / normal_gravity(0.0, truth.h)).sqrt();
    println!(
        "tilt Schuler period {:.2} min, expected {:.2} min",
        period / 60.0,
        expected / 60.0
    );
    assert!((period - expected).abs() / expected < 2e-3);
    // peak velocity g ψ / ω_s ≈ 7.9 m/s
    let ws = 2.0 * std::f64::consts::PI / expected;
    let peak = ve.iter().cloned().fold(0.0f64, |a, b| a.max(b.abs()));
    let g = normal_gravity(0.0, truth.h);
    println!(
        "tilt Schuler peak velocity {peak:.4} m/s, g ψ/ω_s = {:.4} m/s",
        g * 1e-3 / ws
    );
    assert!((peak - g * 1e-3 / ws).abs() / peak < 0.01, "{peak}");
}

#[test]
fn vertical_channel_diverges_with_time_constant_sqrt_r_over_2g() {
    let truth = start(45.0, 0.0);
    let dt = 0.5;
    let imu = static_imu(&truth, dt);
    let mut x0 = truth;
    x0.h += 1.0;
    let mut ins = Strapdown::new(x0, Azimuth::WanderAzimuth);
    let t_end = 3000.0;
    for _ in 0..(t_end / dt) as usize {
        ins.step(&imu, Some(truth.h)).unwrap(); // undamped: the aid is ignored
    }
    let dh = ins.state.h - truth.h;
    // δh = δh0 cosh(t/τ) ⇒ τ = t / acosh(δh/δh0)
    let tau = t_end / dh.acosh();
    // τ from the normal-gravity gradient: 1/τ² = −∂γ/∂h
    let lat = 45f64.to_radians();
    let grad = (normal_gravity(lat, truth.h + 1.0) - normal_gravity(lat, truth.h - 1.0)) / 2.0;
    let tau_expected = (-1.0 / grad).sqrt();
    let tau_notes = (SEMI_MAJOR_AXIS / (2.0 * normal_gravity(lat, 0.0))).sqrt();
    println!("τ measured {tau:.1} s, from ∂γ/∂h {tau_expected:.1} s, √(R/2g) {tau_notes:.1} s");
    assert!((tau - tau_expected).abs() / tau_expected < 5e-3);
    assert!((tau - 570.0).abs() < 6.0);
}

#[test]
fn third_order_loop_damps_the_vertical_channel() {
    let truth = start(45.0, 0.0);
    let dt = 0.5;
    let imu = static_imu(&truth, dt);
    let mut x0 = truth;
    x0.h += 10.0;
    x0.v_l[2] = 0.5;
    let mut ins = Strapdown::new(x0, Azimuth::FreeAzimuth)
        .with_vertical_channel(VerticalChannel::third_order_with_time_constant(60.0));
    for _ in 0..4000 {
        ins.step(&imu, Some(truth.h)).unwrap();
    }
    assert!(
        (ins.state.h - truth.h).abs() < 1e-3,
        "{}",
        ins.state.h - truth.h
    );
    assert!(ins.state.v_l[2].abs() < 1e-4);
}

/// ψ from the nonlinear states: `Ĉ_B^L = (I − [ψ×]) C_B^c`, with `C_B^c` the true attitude
/// resolved in the computer frame (local level at the computed position).
fn psi_angle(ins: &NavState, truth: &NavState) -> Vector3<f64> {
    let c_t_c = ins.c_l_e.transpose() * truth.c_l_e;
    let c_b_c = c_t_c * truth.c_b_l;
    -unskew(&(ins.c_b_l * c_b_c.transpose() - Matrix3::identity()))
}

#[test]
fn gyro_bias_psi_angle_follows_the_earth_rate_closed_form_over_hours() {
    // Eq. (27), stationary: ψ̇ = −[ω_IE×] ψ − b^L. Closed form:
    // ψ(t) = −[b∥ t + sin(Ωt)/Ω b⊥ − (1 − cos Ωt)/Ω (ω̂ × b⊥)].
    let truth = start(50.0, 0.0);
    let dt = 1.0;
    let b_b = Vector3::new(0.01, -0.02, 0.015).map(|d: f64| d.to_radians() / 3600.0); // °/h
    let mut imu = static_imu(&truth, dt);
    imu.dtheta += b_b * dt;
    let mut ins = Strapdown::new(truth, Azimuth::WanderAzimuth)
        .with_vertical_channel(VerticalChannel::third_order_with_time_constant(100.0));
    let w = earth_rate_local(&truth.c_l_e);
    let w_hat = w / EARTH_RATE;
    let b_l = truth.c_b_l * b_b;
    let b_par = w_hat * w_hat.dot(&b_l);
    let b_perp = b_l - b_par;
    let mut worst: f64 = 0.0;
    for k in 1..=6 * 3600 {
        ins.step(&imu, Some(truth.h)).unwrap();
        if k % 600 == 0 {
            let t = k as f64 * dt;
            let om = EARTH_RATE;
            let closed = -(b_par * t + b_perp * ((om * t).sin() / om)
                - w_hat.cross(&b_perp) * ((1.0 - (om * t).cos()) / om));
            let psi = psi_angle(&ins.state, &truth);
            let rel = (psi - closed).norm() / closed.norm();
            worst = worst.max(rel);
        }
    }
    println!("ψ closed form: worst relative difference over 6 h {worst:.2e}");
    assert!(worst < 0.02, "{worst}");
    // and the earth-rate coupling is real: ignoring it (ψ = −b t) is far worse at 6 h
    let t = 6.0 * 3600.0;
    let naive = -b_l * t;
    let psi = psi_angle(&ins.state, &truth);
    assert!((psi - naive).norm() / naive.norm() > 0.2);
}

/// Meridian flight over the north pole: the truth in the frame M (x = east of the start
/// meridian, constant in ECEF; y along track; z up), which is exactly a wander-azimuth
/// frame (its vertical transport rate is zero). μ is the geodetic latitude continued past
/// 90° along the meridian.
fn meridian_truth(mu: f64, lon0: f64, h: f64) -> (Matrix3<f64>, Vector3<f64>) {
    let (sm, cm) = (mu.sin(), mu.cos());
    let (sl, cl) = (lon0.sin(), lon0.cos());
    let x = Vector3::new(-sl, cl, 0.0);
    let y = Vector3::new(-sm * cl, -sm * sl, cm);
    let z = Vector3::new(cm * cl, cm * sl, sm);
    let c_m_e = Matrix3::from_columns(&[x, y, z]);
    let rn = prime_vertical_radius(mu);
    let e2 = crate::earth::ECCENTRICITY_SQUARED;
    let r = Vector3::new(
        (rn + h) * cm * cl,
        (rn + h) * cm * sl,
        (rn * (1.0 - e2) + h) * sm,
    );
    (c_m_e, r)
}

#[test]
fn wander_azimuth_flies_over_the_pole() {
    let (lon0, h, speed) = (0.3f64, 1000.0, 250.0);
    let mu0 = 89.6f64.to_radians();
    let dt = 0.1;
    let t_end = 800.0; // crosses the pole at about 180 s
    let c_b_m = Euler::new(0.0, 0.0, 0.0).to_dcm_enu(); // nose along +y_M, level
    let v_m = Vector3::new(0.0, speed, 0.0);
    // rates at meridian angle μ
    let rates = |mu: f64| {
        let (c_m_e, _) = meridian_truth(mu, lon0, h);
        let mu_dot = speed / (meridian_radius(mu) + h);
        let w_ie = c_m_e.transpose() * Vector3::new(0.0, 0.0, EARTH_RATE);
        let w_em = Vector3::new(-mu_dot, 0.0, 0.0);
        let g = Vector3::new(0.0, 0.0, -normal_gravity(mu, h));
        let omega_b = c_b_m.transpose() * (w_ie + w_em);
        let f_b = c_b_m.transpose() * (-g + (w_ie * 2.0 + w_em).cross(&v_m));
        (mu_dot, omega_b, f_b)
    };
    for mode in [Azimuth::WanderAzimuth, Azimuth::FreeAzimuth] {
        let (c_m_e, _) = meridian_truth(mu0, lon0, h);
        let x = NavState {
            c_b_l: c_b_m,
            v_l: v_m,
            c_l_e: c_m_e,
            h,
        };
        // the IMU is fixed in M whatever the navigation frame; in free azimuth the L frame
        // turns relative to M by β about up, β̇ = −Ω sin μ (ρ_z = −Ω_e sin φ)
        let mut ins = Strapdown::new(x, mode);
        let mut mu = mu0;
        let mut beta = 0.0;
        let mut crossed = false;
        for _ in 0..(t_end / dt) as usize {
            // RK4 on μ and Simpson on the body rates over the step
            let (k1, w1, f1) = rates(mu);
            let (k2, w2, f2) = rates(mu + 0.5 * dt * k1);
            let (k3, _, _) = rates(mu + 0.5 * dt * k2);
            let (k4, w4, f4) = rates(mu + dt * k3);
            let mu_next = mu + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let dtheta = (w1 + w2 * 4.0 + w4) * (dt / 6.0);
            let dv = (f1 + f2 * 4.0 + f4) * (dt / 6.0);
            let beta_mid = -EARTH_RATE * (0.5 * (mu + mu_next)).sin();
            beta += dt * beta_mid;
            ins.step(&ImuIncrement { dt, dtheta, dv }, None).unwrap();
            mu = mu_next;
            if mu > std::f64::consts::FRAC_PI_2 {
                crossed = true;
            }
        }
        assert!(crossed);
        let (_, r_true) = meridian_truth(mu, lon0, h);
        let r_ins = geodetic_to_ecef(
            ins.state.lat_lon_wander().0,
            ins.state.lat_lon_wander().1,
            ins.state.h,
        );
        let err = (r_ins - r_true).norm();
        println!("{mode:?}: over the pole, position error after {t_end} s: {err:.3e} m");
        if mode == Azimuth::WanderAzimuth {
            assert!(err < 0.05, "{err}");
            // and the computed frame is M itself: wander angle jumps by π across the pole
            let (c_m_e_end, _) = meridian_truth(mu, lon0, h);
            assert!((ins.state.c_l_e - c_m_e_end).norm() < 1e-6);
        } else {
            assert!(err < 0.05, "{err}");
            // C_L^M = R_z(β): the free-azimuth frame has turned by β relative to M
            let (c_m_e_end, _) = meridian_truth(mu, lon0, h);
            let rz = rotation_matrix(&Vector3::new(0.0, 0.0, beta));
            assert!((ins.state.c_l_e - c_m_e_end * rz).norm() < 1e-6);
            assert!((ins.state.c_b_l - rz.transpose() * c_b_m).norm() < 1e-6);
        }
    }
}

#[test]
fn bad_input_is_rejected_and_leaves_the_state_unchanged() {
    let truth = start(10.0, 0.0);
    let mut ins = Strapdown::new(truth, Azimuth::Geographic);
    let mut imu = static_imu(&truth, 0.01);
    ins.step(&imu, None).unwrap();
    let before = ins.clone();
    imu.dt = -0.01;
    assert!(ins.step(&imu, None).is_err());
    imu.dt = 0.01;
    imu.dv[1] = f64::NAN;
    assert!(ins.step(&imu, None).is_err());
    assert_eq!(ins, before);
}

#[test]
fn rate_form_equals_increment_form_for_constant_rates() {
    let truth = start(30.0, 0.0);
    let w = Vector3::new(0.01, -0.02, 0.03);
    let f = Vector3::new(0.5, 0.1, -9.7);
    let mut a = Strapdown::new(truth, Azimuth::Geographic);
    let mut b = a.clone();
    for _ in 0..100 {
        a.step_rates(&w, &f, 0.01, None).unwrap();
        b.reset_history();
        b.step(&ImuIncrement::from_rates(&w, &f, 0.01), None)
            .unwrap();
    }
    assert_eq!(a.state, b.state);
}

#[test]
fn coning_correction_removes_the_coning_drift() {
    // Classical coning motion (Savage 1998, §7.1.1.1.1): a body whose rate is
    // ω = [−2Ω sin²(Θ/2), −Ω sinΘ sin Ωt, Ω sinΘ cos Ωt] has exact attitude
    // C(t) = exp(ψ(t)) with a known closed form; the two-sample coning term reduces the
    // drift of the uncorrected first-order algorithm by orders of magnitude.
    let (big_theta, om) = (0.02f64, 2.0 * std::f64::consts::PI * 2.0); // 2 Hz cone
    let exact = |t: f64| {
        // C(t) = Rx(Ωt)... written as a product: rotation about x by Ω t after the cone tilt
        let a = rotation_matrix(&Vector3::new(om * t, 0.0, 0.0));
        let b = rotation_matrix(&Vector3::new(0.0, 0.0, big_theta));
        let c = rotation_matrix(&Vector3::new(-om * t, 0.0, 0.0));
        a * b * c
    };
    // body rate from the exact attitude: ω = unskew(Cᵀ Ċ)
    let rate = |t: f64| {
        let h = 1e-6;
        unskew(&(exact(t).transpose() * (exact(t + h) - exact(t - h)) / (2.0 * h)))
    };
    let dt = 0.01;
    let integrate = |with_coning: bool| {
        let mut c = exact(0.0);
        let mut prev = Vector3::zeros();
        for k in 0..1000 {
            let t0 = k as f64 * dt;
            // Simpson integral of the rate over the step
            let d = (rate(t0) + rate(t0 + 0.5 * dt) * 4.0 + rate(t0 + dt)) * (dt / 6.0);
            let phi = if with_coning && k > 0 {
                d + prev.cross(&d) / 12.0
            } else {
                d
            };
            c *= rotation_matrix(&phi);
            prev = d;
        }
        crate::attitude::rotation_vector(&(c * exact(1000.0 * dt).transpose())).norm()
    };
    let (plain, coned) = (integrate(false), integrate(true));
    println!("coning drift over 10 s: uncorrected {plain:.3e} rad, corrected {coned:.3e} rad");
    assert!(coned < plain / 50.0, "{plain} {coned}");
}

#[test]
fn mechanization_is_generic_over_dual_numbers() {
    // The same step with num-dual: derivative of the velocity after 10 s with respect to
    // the initial north velocity (≈ 1 minus Schuler/Coriolis effects of order 1e-5), checked
    // against a central difference of the f64 mechanization.
    use num_dual::Dual64;
    let truth = start(45.0, 0.0);
    let imu = static_imu(&truth, 0.1);
    let lift = |x: &NavState| NavState::<Dual64> {
        c_b_l: x.c_b_l.map(Dual64::from),
        v_l: x.v_l.map(Dual64::from),
        c_l_e: x.c_l_e.map(Dual64::from),
        h: Dual64::from(x.h),
    };
    let mut xd = lift(&truth);
    xd.v_l[1] = Dual64::from(0.0).derivative();
    let imu_d = ImuIncrement {
        dt: Dual64::from(imu.dt),
        dtheta: imu.dtheta.map(Dual64::from),
        dv: imu.dv.map(Dual64::from),
    };
    let mut ins_d = Strapdown::new(xd, Azimuth::WanderAzimuth);
    for _ in 0..100 {
        ins_d.step(&imu_d, None).unwrap();
    }
    let run = |dv: f64| {
        let mut x = truth;
        x.v_l[1] = dv;
        let mut ins = Strapdown::new(x, Azimuth::WanderAzimuth);
        for _ in 0..100 {
            ins.step(&imu, None).unwrap();
        }
        ins.state.v_l[1]
    };
    let fd = (run(1e-3) - run(-1e-3)) / 2e-3;
    let ad = ins_d.state.v_l[1].eps;
    assert!((ad - fd).abs() < 1e-8, "{ad} {fd}");
    assert!((ad - 1.0).abs() < 1e-3);
}

/// Gravity from `sin²φ = c₃₃² / |row 3|²` equals Somigliana at the latitude of
/// `lat_lon_wander_matrix` (three `atan2`) to round-off, at every latitude (poles and
/// equator included), wander angle and height of a flight, also for a `C_L^E` that has
/// drifted from orthonormality as much as between two re-orthonormalizations.
#[test]
fn gravity_without_atan2_equals_gravity_at_the_atan2_latitude() {
    let mut worst: f64 = 0.0;
    for i in 0..=36 {
        let lat = (-90.0 + 5.0 * i as f64).to_radians();
        for &alpha in &[0.0, 0.7, -2.9] {
            for &h in &[-100.0, 0.0, 20.0, 12_000.0] {
                for &drift in &[0.0, 1e-12] {
                    let mut c = *crate::frames::c_local_to_ecef(lat, 1.3, alpha).matrix();
                    c *= 1.0 + drift;
                    let (lat_atan2, _, _) = crate::frames::lat_lon_wander_matrix(&c);
                    let reference = normal_gravity(lat_atan2, h);
                    let g = -gravity_local(&c, h)[2];
                    worst = worst.max(((g - reference) / reference).abs());
                }
            }
        }
    }
    assert!(worst < 4.0 * f64::EPSILON, "relative difference {worst:e}");
}
