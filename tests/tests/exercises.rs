//! Every exercise of the course notes (Day 3), answered by the project's own code.
//!
//! The book's chapter "Exercises" includes each test below (the `ANCHOR` markers) and
//! prints the answer it asserts. Each test checks the code's answer against a value worked
//! by hand, so a change of the code's answer fails here. Run with
//! `cargo test -p scenario-tests --test integration exercises:: -- --nocapture` to see the answers.

use estimation_core::StateLayout;
use estimation_core::jacobian::central_difference;
use estimation_core::observability::Analyzer;
use estimation_core::ud::UdFactors;
use ins_models::error_model::{InstrumentErrors, NavPoint, NineStateModel, WhiteNoise, phi_rates};
use ins_models::frames::{Dcm, Enu, LocalLevel};
use ins_models::transport_rate::{geographic_exact, geographic_first_order, latitude_rate};
use nalgebra::{Matrix1x2, Matrix2, Matrix3, SMatrix, SVector, SymmetricEigen, Vector2, Vector3};

/// `[a×]` with `[a×] b = a × b` (the standard cross-product matrix, erratum 10).
fn cross_matrix(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

/// A flying nav point: 37° N, 3 km, 120 m/s north-east and climbing, banked and pitched.
fn flying() -> NavPoint<f64> {
    let c_b_l = *nalgebra::Rotation3::from_euler_angles(0.1, -0.05, 0.7).matrix();
    NavPoint::wgs84(
        37f64.to_radians(),
        3000.0,
        Vector3::new(80.0, 90.0, 2.0),
        c_b_l,
        Vector3::new(0.5, -0.3, -9.8),
        Vector3::new(0.01, -0.02, 0.03),
    )
}

fn nine_state_f(nav: &NavPoint<f64>) -> SMatrix<f64, 9, 9> {
    let noise = WhiteNoise {
        accel_vrw: 1e-3,
        gyro_arw: 1e-5,
    };
    NineStateModel::canonical(noise)
        .unwrap()
        .dynamics_matrix(nav)
}

// ANCHOR: segment1
/// Segment 1, exercises 1 and 2: `M = v vᵀ` for `v = [1, −2]ᵀ`, factored as `U D Uᵀ` by the
/// Grewal & Andrews algorithm (`UdFactors::factor`).
#[test]
fn segment1_exercises_1_and_2_m_and_its_ud_factors() {
    let v = Vector2::new(1.0f64, -2.0);
    let m = v * v.transpose();
    assert_eq!(m, Matrix2::new(1.0, -2.0, -2.0, 4.0));
    let ud = UdFactors::factor(&m, "M").unwrap();
    println!("M = {m}U = {}D = {}", ud.u, ud.d);
    assert_eq!(ud.u, Matrix2::new(1.0, -0.5, 0.0, 1.0)); // U₁₂ = M₁₂ / D₂₂ = −2/4
    assert_eq!(ud.d, Vector2::new(0.0, 4.0)); // D₁₁ = 1 − U₁₂² D₂₂ = 0
    assert_eq!(ud.reconstruct(), m);
    // erratum 2: M is only positive semi-definite (eigenvalues 0 and |v|² = 5)
    let eig = SymmetricEigen::new(m).eigenvalues;
    let (lo, hi) = (eig.min(), eig.max());
    assert!(lo.abs() < 1e-15 && (hi - 5.0).abs() < 1e-14, "{eig}");
}
// ANCHOR_END: segment1

// ANCHOR: segment2_dcm
/// Segment 2, exercise 1: the DCM from `U` (standard basis) to
/// `V = {(−1,0,0), (0,1,0), (0,0,−1)}` (`Dcm::from_bases`).
#[test]
fn segment2_exercise1_dcm_from_u_to_v() {
    let u = [Vector3::x(), Vector3::y(), Vector3::z()];
    let v = [-Vector3::x(), Vector3::y(), -Vector3::z()];
    let c: Dcm<Enu, LocalLevel> = Dcm::from_bases(&u, &v);
    println!("C_U^V = {}", c.matrix());
    assert_eq!(
        *c.matrix(),
        Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0)
    );
    // 180° about the common y axis: a proper rotation
    assert_eq!(c.matrix().determinant(), 1.0);
}
// ANCHOR_END: segment2_dcm

// ANCHOR: segment2_transport
/// Segment 2, exercise 2: transport rates at the equator, 5 m/s due north, h = 0,
/// first order (eqs. (12), (13) with `v_n` in (13), erratum 12) and exact.
#[test]
fn segment2_exercise2_transport_rates_at_the_equator() {
    let v_enu = Vector3::new(0.0f64, 5.0, 0.0);
    let first = geographic_first_order(0.0f64, 0.0, &v_enu);
    let exact = geographic_exact(0.0f64, 0.0, &v_enu);
    println!(
        "first order: rho_e = {:.6e}, rho_n = {:e} rad/s; exact: rho_e = {:.6e} rad/s; \
         latitude rate {:.6e} rad/s",
        first[0],
        first[1],
        exact[0],
        latitude_rate(exact[0])
    );
    assert_eq!(first[1], 0.0); // ρ_n = (v_e/R_e)[…] = 0: no east velocity
    assert!((first[0] + 7.891_847e-7).abs() < 5e-13); // −(5/R_e)(1 + 2f)
    assert!((exact[0] + 7.892_113e-7).abs() < 5e-13); // −v_N/(R_N + h), R_N = a(1 − e²)
    assert!((latitude_rate(exact[0]) - 7.892_113e-7).abs() < 5e-13); // eq. (14): northward
}
// ANCHOR_END: segment2_transport

// ANCHOR: segment3_canonical
/// Segment 3, exercise 1: eq. (20) in canonical order. With `δC_B^L = −[φ×] C_B^L` it is
/// eq. (23); its Jacobian with respect to (ΔR, δv, φ) is, block by block,
/// `∂φ̇/∂ΔR = [ω_IE×] ∂e/∂ΔR + ∂δω_EL/∂ΔR`, `∂φ̇/∂δv = ∂δω_EL/∂δv`,
/// `∂φ̇/∂φ = −[(ω_IE + ω_EL)×]`. The test writes each block out by hand and compares it
/// with the rows 7–9 of the derivative of the code's `phi_rates`.
#[test]
fn segment3_exercise1_eq20_in_canonical_order() {
    let nav = flying();
    let jac = central_difference(
        |x: &SVector<f64, 9>| phi_rates(x, &nav, &InstrumentErrors::zero()),
        &SVector::zeros(),
        1.0,
    );
    let rm = nav.earth.meridian_radius + nav.height;
    let rn = nav.earth.transverse_radius + nav.height;
    let (ve, vn) = (nav.velocity_l[0], nav.velocity_l[1]);
    let (t, sec2) = (nav.latitude.tan(), 1.0 / nav.latitude.cos().powi(2));
    // position angle e = (−ΔR_N/R_M, ΔR_E/R_N, ΔR_E tanφ/R_N) and transport-rate error δω_EL
    let de_dr = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, t / rn, 0.0, 0.0);
    let dwel_dr = Matrix3::new(
        0.0,
        0.0,
        vn / rm.powi(2), //
        0.0,
        0.0,
        -ve / rn.powi(2), //
        0.0,
        ve * sec2 / (rn * rm),
        -ve * t / rn.powi(2),
    );
    let dwel_dv = Matrix3::new(0.0, -1.0 / rm, 0.0, 1.0 / rn, 0.0, 0.0, t / rn, 0.0, 0.0);
    let w_ie = nav.earth_rate_l();
    let w_el = nav.transport_rate_l();
    let position = cross_matrix(&w_ie) * de_dr + dwel_dr;
    let velocity = dwel_dv;
    let attitude = -cross_matrix(&(w_ie + w_el));
    let rows = jac.fixed_rows::<3>(6);
    println!("∂φ̇/∂ΔR = {position}∂φ̇/∂δv = {velocity}∂φ̇/∂φ = {attitude}");
    for (block, hand) in [(0, position), (3, velocity), (6, attitude)] {
        let code = rows.fixed_columns::<3>(block).into_owned();
        assert!(
            (code - hand).amax() <= 1e-9 * hand.amax(),
            "block at column {block}: code {code} hand {hand}"
        );
    }
    // in the psi form (eq. (27)) the position and velocity columns vanish
    let f = nine_state_f(&nav);
    assert_eq!(f.fixed_view::<3, 6>(6, 0).amax(), 0.0);
}
// ANCHOR_END: segment3_canonical

// ANCHOR: segment3_row7
/// Segment 3, exercise 2: the 7th row of F (ψ̇_E from eq. (27)), with `α = ω_IE^L`:
/// `[0, 0, 0, 0, 0, 0, 0, α_z + ρ_z, −(α_y + ρ_y)]`.
#[test]
fn segment3_exercise2_seventh_row_of_f() {
    let nav = flying();
    let alpha = nav.earth_rate_l();
    let rho = nav.transport_rate_l();
    let row7 = nine_state_f(&nav).row(6).into_owned();
    println!("F row 7 = {row7}");
    for j in 0..7 {
        assert_eq!(row7[j], 0.0);
    }
    assert!((row7[7] - (alpha[2] + rho[2])).abs() < 1e-18);
    assert!((row7[8] + (alpha[1] + rho[1])).abs() < 1e-18);
    // stationary at 45° N: [0 … 0, Ω sin φ, −Ω cos φ]
    let rest = NavPoint::stationary_wgs84(45f64.to_radians(), 0.0, Matrix3::identity());
    let row = nine_state_f(&rest).row(6).into_owned();
    let omega = ins_models::earth::EARTH_RATE;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((row[7] - omega * s).abs() < 1e-18 && (row[8] + omega * s).abs() < 1e-18);
}
// ANCHOR_END: segment3_row7

// ANCHOR: segment4_rows123
/// Segment 4 exercise: rows 1–3 of F from eq. (25), `ΔṘ = δv − Ω_EL ΔR`:
/// `[−[ρ×] | I | 0]`, ρ the geographic transport rate.
#[test]
fn segment4_exercise_first_three_rows_of_f() {
    let nav = flying();
    let rm = nav.earth.meridian_radius + nav.height;
    let rn = nav.earth.transverse_radius + nav.height;
    let (ve, vn) = (nav.velocity_l[0], nav.velocity_l[1]);
    let rho = Vector3::new(-vn / rm, ve / rn, ve * nav.latitude.tan() / rn);
    let f = nine_state_f(&nav);
    let rows = f.fixed_rows::<3>(0).into_owned();
    println!("F rows 1–3 = {rows}");
    let hand_position = -cross_matrix(&rho);
    assert!((rows.fixed_columns::<3>(0) - hand_position).amax() < 1e-20);
    assert_eq!(rows.fixed_columns::<3>(3).into_owned(), Matrix3::identity());
    assert_eq!(rows.fixed_columns::<3>(6).amax(), 0.0);
}
// ANCHOR_END: segment4_rows123

// ANCHOR: sensor_selection
/// Segment 1, "choose sensors to match states": `ẋ₁ = ẋ₂ = 0`, `z = [1 0] x + v`.
/// x₁ is observable, x₂ is not; a second sensor `z₂ = x₂` makes both observable.
#[test]
fn segment1_sensor_selection_example() {
    let phi = Matrix2::<f64>::identity(); // Φ = e^{0·Δt}
    let layout = StateLayout::new().with("x", &["x₁", "x₂"]).unwrap();
    let one = Analyzer::new(layout.clone())
        .analyze_pair(&phi, &Matrix1x2::new(1.0, 0.0))
        .unwrap();
    println!("{one}");
    assert_eq!(one.rank(), 1);
    assert_eq!(one.unobservable[0].to_string(), "x₂");
    let both = Analyzer::new(layout)
        .analyze_pair(&phi, &Matrix2::identity())
        .unwrap();
    assert_eq!(both.rank(), 2);
    assert!(both.unobservable.is_empty());
}
// ANCHOR_END: sensor_selection
