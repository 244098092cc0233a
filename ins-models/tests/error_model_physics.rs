//! Physics oracles for the linear psi-angle model of a stationary INS: Schuler, Foucault,
//! the 24-hour earth-rate mode and the unstable vertical channel in the eigenvalues of F;
//! the response to a gyro bias over hours against the textbook closed forms.

use ins_models::earth::EARTH_RATE;
use ins_models::error_model::*;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// FRD body level and heading north: body x → north, y → east, z → down.
fn level_north() -> Matrix3<f64> {
    Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0)
}

fn noise() -> WhiteNoise {
    WhiteNoise::default()
}

/// Eigenvalues of the stationary 9-state F. The horizontal channels alone (vertical channel
/// held by an ideal altimeter) have exactly `ω = ω_s' ∓ Ω sin φ` (Schuler split by
/// Foucault, `ω_s'² = g/R + (Ω sin φ)²`); the attitude block has `0, ±iΩ` (the 24-hour
/// mode); the vertical channel `±√(2g/R)`. In the full F the Coriolis term `2Ω cos φ`
/// couples the east and vertical channels and moves these by a few parts in 10³.
#[test]
fn stationary_eigenvalues_show_schuler_foucault_earth_rate_and_vertical_instability() {
    for lat_deg in [10.0f64, 45.0, 70.0] {
        let lat = lat_deg.to_radians();
        let nav = NavPoint::stationary_wgs84(lat, 0.0, level_north());
        let f = NineStateModel::canonical(noise())
            .unwrap()
            .dynamics_matrix(&nav);
        let mut f_h = f;
        for k in [2, 5] {
            for j in 0..9 {
                f_h[(k, j)] = 0.0;
                f_h[(j, k)] = 0.0;
            }
        }
        let g = nav.earth.gravity;
        let r = nav.earth.gravity_radius;
        let schuler = (g / r).sqrt();
        let vertical = (2.0 * g / r).sqrt();
        let w_u = EARTH_RATE * lat.sin();
        let centre_exact = (schuler * schuler + w_u * w_u).sqrt();
        for (label, m, tol) in [("horizontal", f_h, 1e-9), ("full", f, 1e-2)] {
            let eig = m.complex_eigenvalues();
            let mut freqs: Vec<f64> = eig.iter().filter(|z| z.im > 1e-12).map(|z| z.im).collect();
            freqs.sort_by(f64::total_cmp);
            assert_eq!(freqs.len(), 3, "{eig:?}");
            let foucault = 0.5 * (freqs[2] - freqs[1]);
            let centre = 0.5 * (freqs[2] + freqs[1]);
            let period_min = 2.0 * std::f64::consts::PI / centre / 60.0;
            println!(
                "lat {lat_deg}, {label}: ω = {freqs:?}; Schuler period {period_min:.3} min (√(g/R): {:.3} min), Foucault {foucault:.5e} vs Ω sin φ {w_u:.5e}",
                2.0 * std::f64::consts::PI / schuler / 60.0
            );
            // 24-hour (sidereal) earth-rate mode of ψ̇ = −ω_IE × ψ
            assert!((freqs[0] - EARTH_RATE).abs() < 1e-9 * EARTH_RATE);
            assert!((foucault - w_u).abs() < tol * w_u, "{foucault} vs {w_u}");
            assert!((centre - centre_exact).abs() < tol * schuler);
            assert!((84.0..84.8).contains(&period_min), "{period_min}");
            if label == "full" {
                let growth = eig.iter().map(|z| z.re).fold(f64::MIN, f64::max);
                let decay = eig.iter().map(|z| z.re).fold(f64::MAX, f64::min);
                println!(
                    "lat {lat_deg}: vertical ±{growth:.6e}/{decay:.6e} vs √(2g/R) = {vertical:.6e} (time constant {:.1} s)",
                    1.0 / vertical
                );
                assert!((growth - vertical).abs() < 5e-3 * vertical);
                assert!((decay + vertical).abs() < 5e-3 * vertical);
            }
        }
    }
}

/// Closed form of `ψ̇ = −Ω × ψ − ε` from ψ(0) = 0 (constant ε in local level):
/// `ψ = −[ε_∥ t + sin(Ωt)/Ω ε_⊥ − (1 − cos Ωt)/Ω û × ε_⊥]`.
fn psi_closed_form(eps: &Vector3<f64>, lat: f64, t: f64) -> Vector3<f64> {
    let u = Vector3::new(0.0, lat.cos(), lat.sin());
    let w = EARTH_RATE;
    let par = u * u.dot(eps);
    let perp = eps - par;
    -(par * t + perp * ((w * t).sin() / w) - u.cross(&perp) * ((1.0 - (w * t).cos()) / w))
}

/// Stationary INS over 24 h with a constant gyro bias, vertical channel held (an ideal
/// altimeter: rows and columns of ΔR_U, δv_U removed). The attitude errors follow the
/// earth-rate closed form exactly; latitude and longitude errors follow the quasi-static
/// Schuler balance `ΔR_N = R ψ_E`, `ΔR_E = −R ψ_N` (Britting 1971, Titterton & Weston
/// §12.3) up to a Schuler ripple of amplitude ≈ R ε / ω_s.
#[test]
fn gyro_bias_response_over_a_day_follows_the_earth_rate_closed_forms() {
    let lat = 45f64.to_radians();
    let c = level_north();
    let nav = NavPoint::stationary_wgs84(lat, 0.0, c);
    let model = FifteenStateModel::with_biases(
        noise(),
        StochasticModel::RandomConstant,
        StochasticModel::RandomConstant,
    )
    .unwrap();
    let mut f = model.dynamics_matrix(&nav);
    for k in [2, 5] {
        for j in 0..15 {
            f[(k, j)] = 0.0;
            f[(j, k)] = 0.0;
        }
    }
    let dt = 60.0;
    let (phi, _) = discretize_van_loan(&f, &SMatrix::<f64, 15, 15>::zeros(), dt).unwrap();
    let r = nav.earth.gravity_radius;
    let schuler = (nav.earth.gravity / r).sqrt();
    let deg_per_hour = 1f64.to_radians() / 3600.0;
    for (name, eps_l) in [
        ("east", Vector3::new(0.01, 0.0, 0.0) * deg_per_hour),
        ("north", Vector3::new(0.0, 0.01, 0.0) * deg_per_hour),
        ("up", Vector3::new(0.0, 0.0, 0.01) * deg_per_hour),
    ] {
        let mut x = SVector::<f64, 15>::zeros();
        let b = c.transpose() * eps_l; // body gyro bias whose local-level image is ε
        for i in 0..3 {
            x[9 + i] = b[i];
        }
        let ripple = 2.0 * r * eps_l.norm() / schuler;
        let (mut worst_psi, mut worst_pos) = (0.0f64, 0.0f64);
        for k in 1..=(24 * 60) {
            x = phi * x;
            let t = k as f64 * dt;
            let psi = psi_closed_form(&eps_l, lat, t);
            let psi_lin = Vector3::new(x[6], x[7], x[8]);
            worst_psi = worst_psi.max((psi_lin - psi).norm() / (eps_l.norm() / EARTH_RATE));
            let dr_closed = Vector3::new(-r * psi[1], r * psi[0], 0.0);
            let dr_lin = Vector3::new(x[0], x[1], 0.0);
            worst_pos = worst_pos.max((dr_lin - dr_closed).norm() / ripple);
            if k % 360 == 0 {
                println!(
                    "{name} gyro bias, t = {:>2} h: δlat {:+.4e} (closed {:+.4e}) rad, δlon {:+.4e} (closed {:+.4e}) rad, ψ_U {:+.4e} (closed {:+.4e})",
                    k / 60,
                    x[1] / r,
                    psi[0],
                    x[0] / (r * lat.cos()),
                    -psi[1] / lat.cos(),
                    x[8],
                    psi[2]
                );
            }
        }
        println!(
            "{name}: worst ψ misfit {worst_psi:.2e} (rel.), worst position misfit {worst_pos:.2} ripple units"
        );
        assert!(worst_psi < 1e-5, "{name}: {worst_psi}");
        assert!(worst_pos < 1.0, "{name}: {worst_pos}");
    }
}

/// Single-channel Schuler response to a north gyro bias over the first hours (before
/// earth-rate coupling matters): `ΔR_E = R ε (t − sin(ω_s t)/ω_s)` (Titterton & Weston
/// §12.3.3).
#[test]
fn north_gyro_bias_short_term_position_error() {
    let lat = 30f64.to_radians();
    let c = level_north();
    let nav = NavPoint::stationary_wgs84(lat, 0.0, c);
    let model = FifteenStateModel::with_biases(
        noise(),
        StochasticModel::RandomConstant,
        StochasticModel::RandomConstant,
    )
    .unwrap();
    let f = model.dynamics_matrix(&nav);
    let (phi, _) = discretize_van_loan(&f, &SMatrix::<f64, 15, 15>::zeros(), 10.0).unwrap();
    let eps = 0.01f64.to_radians() / 3600.0;
    let b = c.transpose() * Vector3::new(0.0, eps, 0.0);
    let mut x = SVector::<f64, 15>::zeros();
    for i in 0..3 {
        x[9 + i] = b[i];
    }
    let r = nav.earth.gravity_radius;
    let ws = (nav.earth.gravity / r).sqrt();
    // 40 minutes: earth-rate and Coriolis coupling still below a few per cent
    for _ in 0..240 {
        x = phi * x;
    }
    let t = 2400.0;
    let closed = r * eps * (t - (ws * t).sin() / ws);
    println!("ΔR_E(40 min) = {:.3} m, closed form {closed:.3} m", x[0]);
    assert!((x[0] - closed).abs() < 0.05 * closed.abs());
}

/// The vertical channel diverges as `δh(t) = δh₀ cosh(√(2g/R) t)` (over 10 min; the
/// Coriolis coupling to the east channel changes this by ~1e-4).
#[test]
fn vertical_channel_diverges_with_the_textbook_time_constant() {
    let lat = 45f64.to_radians();
    let nav = NavPoint::stationary_wgs84(lat, 0.0, level_north());
    let f = NineStateModel::canonical(noise())
        .unwrap()
        .dynamics_matrix(&nav);
    let (phi, _) = discretize_van_loan(&f, &SMatrix::<f64, 9, 9>::zeros(), 600.0).unwrap();
    let mut x = SVector::<f64, 9>::zeros();
    x[2] = 1.0;
    let x = phi * x;
    let k = (2.0 * nav.earth.gravity / nav.earth.gravity_radius).sqrt();
    let closed = (k * 600.0).cosh();
    println!(
        "δh(600 s) = {:.6} m from 1 m (closed form {closed:.6}), time constant {:.1} s",
        x[2],
        1.0 / k
    );
    assert!((x[2] - closed).abs() < 1e-3 * closed);
}
