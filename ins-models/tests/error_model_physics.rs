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

// ---- issue 5: the ins21 stripped vs total rank after the accelerate leg

/// The two legs of `nav observability --model ins21 --aid gnss-position --trajectory
/// turns` up to the end of the accelerate leg (nav-cli `observability/ins.rs`): 120 s at
/// rest, then 10 m/s north in 60 s; epochs of 2 s; each leg constant at its middle
/// (`Φ = e^{F·2 s}`, Van Loan), position aiding; all in units of the prior σ
/// (`Φ_s = S⁻¹ΦS`, `H_s = HS`).
fn ins21_static_accelerate_segments() -> Vec<estimation_core::observability::Segment> {
    use ins_models::simulator::{ImuSimulator, InitialState, Segment as Leg, Trajectory};
    let legs = [
        Leg::Static { duration_s: 120.0 },
        Leg::Accelerate {
            duration_s: 60.0,
            speed_change_m_s: 10.0,
        },
        Leg::Turn {
            duration_s: 60.0,
            heading_change_deg: 90.0,
        },
    ];
    let start = InitialState {
        lat_deg: 30.0,
        lon_deg: 114.0,
        height_m: 20.0,
        speed_m_s: 0.0,
        heading_deg: 0.0,
        flight_path_deg: 0.0,
    };
    let rc = StochasticModel::RandomConstant;
    let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), rc, rc, rc).unwrap();
    let deg_per_hour = 1f64.to_radians() / 3600.0;
    let mut sigma = vec![10.0, 10.0, 10.0, 0.1, 0.1, 0.1, 1e-3, 1e-3, 1e-2];
    sigma.extend([deg_per_hour; 3]);
    sigma.extend([9.806_65e-3; 3]);
    sigma.extend([3e-4; 6]);
    let s = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(sigma.clone()));
    let s_inv = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        21,
        sigma.iter().map(|v| 1.0 / v),
    ));
    let mut h = nalgebra::DMatrix::zeros(3, 21);
    for i in 0..3 {
        h[(i, i)] = 1.0;
    }
    let mut sim = ImuSimulator::new(Trajectory::new(start, &legs).unwrap(), 1.0, 4).unwrap();
    let mut truth = vec![sim.truth()];
    for _ in 0..180 {
        truth.push(sim.advance().1);
    }
    [(60, 60), (150, 30)]
        .into_iter()
        .map(|(mid, steps)| {
            let t = &truth[mid];
            let nav = NavPoint::wgs84(
                t.lat,
                t.h,
                t.v_enu,
                t.euler.to_dcm_enu(),
                t.f_b,
                t.omega_ib_b,
            );
            let f = model.dynamics_matrix(&nav);
            let (phi, _) = discretize_van_loan(&f, &SMatrix::<f64, 21, 21>::zeros(), 2.0).unwrap();
            let phi = nalgebra::DMatrix::from_column_slice(21, 21, phi.as_slice());
            estimation_core::observability::Segment {
                phi: &s_inv * phi * &s,
                h: &h * &s,
                steps,
            }
        })
        .collect()
}

/// Session 2's open question, answered: after the accelerate leg the stripped matrix had
/// rank 18 and the total one 17 although the stripping premise holds. Both matrices have
/// the same structural rank 18: their singular values (in prior-σ units) fall from
/// `σ₁₈/σ₁ ≈ 2.4e-13` (stripped) and `≈ 2.1e-14` (total) to `σ₁₉/σ₁ ≈ 1e-17` (the SVD's
/// own round-off), and the default threshold `126·ε ≈ 2.8e-14` cuts the total matrix's
/// 18th value, just inside the gap. Numerical (a rank decision at the threshold), not
/// structural and not a bug: any tolerance inside the gap gives 18 for both with the same
/// null space; one above both 18th values gives 17 for both.
#[test]
fn ins21_stripped_and_total_rank_after_accelerating() {
    use estimation_core::observability::*;
    let segments = &ins21_static_accelerate_segments();
    let stripped = stripped_observability_matrix(segments).unwrap();
    let total = total_observability_matrix(segments).unwrap();
    let rank = |o: &nalgebra::DMatrix<f64>, t| SvdRank::new(o, t).unwrap();
    // the observation of session 2, reproduced
    assert_eq!(rank(&stripped, Tolerance::Default).rank(), 18);
    assert_eq!(rank(&total, Tolerance::Default).rank(), 17);
    for o in [&stripped, &total] {
        let svd = rank(o, Tolerance::Default);
        let s: Vec<f64> = svd
            .singular_values()
            .iter()
            .map(|v| v / svd.singular_values()[0])
            .collect();
        // the gap: the 18th value within a decade of the threshold, the 19th far below
        assert!(s[17] > 1e-14 && s[17] < 1e-12, "σ18/σ1 {:e}", s[17]);
        assert!(s[18] < 1e-16, "σ19/σ1 {:e}", s[18]);
    }
    // a tolerance inside the gap: rank 18 for both, the same unobservable subspace
    let inside = Tolerance::Relative(1e-15);
    let (a, b) = (rank(&stripped, inside), rank(&total, inside));
    assert_eq!((a.rank(), b.rank()), (18, 18));
    let angle = largest_principal_angle(&a.null_space(), &b.null_space()).unwrap();
    eprintln!("principal angle between the null spaces at 1e-15: {angle:e}");
    let rc = StochasticModel::RandomConstant;
    let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), rc, rc, rc).unwrap();
    let names = model.layout().state_names();
    let lost = rank(&total, Tolerance::Default).null_space();
    let kept = a.null_space();
    for c in 0..lost.ncols() {
        // the part of the total's null direction outside the structural null space
        let v = lost.column(c).into_owned();
        let outside = &v - &kept * (kept.transpose() * &v);
        if outside.norm() > 0.5 {
            let terms: Vec<String> = (0..21)
                .filter(|&i| v[i].abs() > 0.05)
                .map(|i| format!("{:.2}·{}", v[i], names[i]))
                .collect();
            eprintln!(
                "direction the default threshold drops from the total: {}",
                terms.join(" + ")
            );
        }
    }
    assert!(angle < 1e-3, "principal angle {angle:e}");
    // a tolerance above both 18th values: 17 for both
    let above = Tolerance::Relative(1e-12);
    assert_eq!(
        (rank(&stripped, above).rank(), rank(&total, above).rank()),
        (17, 17)
    );
}
