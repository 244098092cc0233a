//! The num-dual F of the generic error dynamics against the independently written-out F,
//! the Segment 3 and 4 exercises (7th row, first three rows), and the instrument-error
//! columns of the 15-, 21- and 33-state models.

use estimation_core::jacobian::central_difference;
use ins_models::earth::EARTH_RATE;
use ins_models::error_model::cross::{notes_printed_cross_matrix, skew_symmetric};
use ins_models::error_model::*;
use nalgebra::{Matrix3, SVector, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn rotation(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    // any proper rotation will do for these algebraic checks
    let r = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw);
    *r.matrix()
}

prop_compose! {
    fn nav_point()(
        lat in -1.4f64..1.4, h in -100.0f64..12_000.0,
        v in prop::array::uniform3(-300.0f64..300.0),
        e in prop::array::uniform3(-3.0f64..3.0),
        f in prop::array::uniform3(-30.0f64..30.0),
        w in prop::array::uniform3(-1.0f64..1.0),
    ) -> NavPoint<f64> {
        NavPoint::wgs84(lat, h, Vector3::from(v), rotation(e[0], e[1], e[2]),
            Vector3::from(f), Vector3::from(w))
    }
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x05e5_7a47),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn noise() -> WhiteNoise {
    WhiteNoise {
        accel_vrw: 1e-3,
        gyro_arw: 1e-5,
    }
}

proptest! {
    #![proptest_config(config())]

    /// F from num-dual of `rates` equals the entry-by-entry F, to round-off.
    #[test]
    fn num_dual_f_equals_hand_written_f(nav in nav_point()) {
        let model = NineStateModel::canonical(noise()).unwrap();
        let f_ad = model.dynamics_matrix(&nav);
        let f_hand = nine_state_dynamics_matrix(&nav);
        prop_assert!((f_ad - f_hand).amax() < 1e-14 * f_hand.amax().max(1.0),
            "{}", f_ad - f_hand);
    }

    /// ... and both equal central differences of the f64 evaluation (the model is linear,
    /// so differences are exact up to round-off).
    #[test]
    fn num_dual_f_equals_finite_differences(nav in nav_point()) {
        let model = FifteenStateModel::with_biases(noise(), StochasticModel::RandomConstant,
            StochasticModel::GaussMarkov { sigma: 1e-3, correlation_time: 300.0 }).unwrap();
        let f_ad = model.dynamics_matrix(&nav);
        let fd = central_difference(|x| model.rates(x, &nav), &SVector::<f64, 15>::zeros(), 1e-3);
        prop_assert!((f_ad - fd).amax() < 1e-9 * f_ad.amax().max(1.0));
    }

    /// Segment 3 exercise: the 7th row of F (ψ̇_E) is
    /// `[0 0 0 | 0 0 0 | 0, α_z + ρ_z, −(α_y + ρ_y)]`, and in the 15-state model
    /// `−(C_B^L)_{1,·}` in the gyro-bias columns (eq. (27), α = ω_IE^L, ρ = ω_EL^L).
    #[test]
    fn seventh_row_exercise(nav in nav_point()) {
        let model = FifteenStateModel::with_biases(noise(), StochasticModel::RandomConstant,
            StochasticModel::RandomConstant).unwrap();
        let f = model.dynamics_matrix(&nav);
        let a = nav.earth_rate_l();
        let r = nav.transport_rate_l();
        let mut row = [0.0; 15];
        row[7] = a[2] + r[2];
        row[8] = -(a[1] + r[1]);
        for j in 0..3 { row[9 + j] = -nav.c_b_l[(0, j)]; }
        for j in 0..15 {
            prop_assert!((f[(6, j)] - row[j]).abs() < 1e-15, "column {j}");
        }
        // with the notes' printed cross-product matrix the attitude part of the row flips
        let printed = -notes_printed_cross_matrix(&(a + r));
        prop_assert!((printed[(0, 1)] + f[(6, 7)]).abs() < 1e-18);
        prop_assert!((printed[(0, 2)] + f[(6, 8)]).abs() < 1e-18);
    }

    /// Segment 4 exercise: rows 1–3 of F from eq. (25) are `[−[ρ×] | I | 0]`.
    #[test]
    fn first_three_rows_exercise(nav in nav_point()) {
        let model = NineStateModel::canonical(noise()).unwrap();
        let f = model.dynamics_matrix(&nav);
        let minus_rho = -skew_symmetric(&nav.transport_rate_l());
        for i in 0..3 {
            for j in 0..9 {
                let expected = if j < 3 { minus_rho[(i, j)] } else if j == i + 3 { 1.0 } else { 0.0 };
                prop_assert!((f[(i, j)] - expected).abs() < 1e-18, "({i},{j})");
            }
        }
    }

    /// Instrument-error columns: `C_B^L` (accelerometer) and `−C_B^L` (gyro) times the
    /// sensitivities of the notes' error equations (bias: I, scale factor: diag(u),
    /// misalignment: the θ_ij u_j pattern), and `−1/τ` on a Gauss–Markov block.
    #[test]
    fn instrument_error_columns(nav in nav_point()) {
        let gm = StochasticModel::GaussMarkov { sigma: 1e-4, correlation_time: 100.0 };
        let model = ThirtyThreeStateModel::with_all_instrument_errors(noise(), gm,
            StochasticModel::RandomWalk { psd: 1e-10 }, StochasticModel::RandomConstant,
            StochasticModel::RandomConstant).unwrap();
        let f = model.dynamics_matrix(&nav);
        let c = nav.c_b_l;
        let (w, a) = (nav.angular_rate_b, nav.specific_force_b);
        let l = model.layout();
        let check = |block: &str, rows: usize, sens: &dyn Fn(usize) -> Vector3<f64>, sign: f64| {
            for (k, col) in l.range(block).unwrap().enumerate() {
                let expected = c * sens(k) * sign;
                for i in 0..3 {
                    assert!((f[(rows + i, col)] - expected[i]).abs() < 1e-14 * (1.0 + expected.amax()),
                        "{block} {k}");
                }
            }
        };
        let unit = |k: usize| Vector3::ith(k, 1.0);
        check("gyro_bias", 6, &unit, -1.0);
        check("accel_bias", 3, &unit, 1.0);
        check("gyro_scale_factor", 6, &|k| unit(k) * w[k], -1.0);
        check("accel_scale_factor", 3, &|k| unit(k) * a[k], 1.0);
        // θ order: xy, xz, yz, yx, zx, zy → (axis, input axis)
        let pairs = [(0, 1), (0, 2), (1, 2), (1, 0), (2, 0), (2, 1)];
        check("gyro_misalignment", 6, &|k| unit(pairs[k].0) * w[pairs[k].1], -1.0);
        check("accel_misalignment", 3, &|k| unit(pairs[k].0) * a[pairs[k].1], 1.0);
        for i in l.range("gyro_bias").unwrap() {
            prop_assert!((f[(i, i)] + 0.01).abs() < 1e-18);
        }
        for i in l.range("accel_bias").unwrap() {
            prop_assert_eq!(f[(i, i)], 0.0);
        }
        prop_assert_eq!(l.dim(), 33);
    }
}

/// The worked answer of the 7th-row exercise for a stationary INS, without transport
/// rate: `[0, 0, 0, 0, 0, 0, 0, Ω sin φ, −Ω cos φ]`.
#[test]
fn seventh_row_worked_answer_stationary() {
    let lat = 45f64.to_radians();
    let nav = NavPoint::stationary_wgs84(lat, 0.0, Matrix3::identity());
    let f = NineStateModel::canonical(noise())
        .unwrap()
        .dynamics_matrix(&nav);
    let expected = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        EARTH_RATE * lat.sin(),
        -EARTH_RATE * lat.cos(),
    ];
    for j in 0..9 {
        assert!((f[(6, j)] - expected[j]).abs() < 1e-18, "column {j}");
    }
}

#[test]
fn wrong_state_count_is_a_typed_error() {
    let r = ErrorModel::<12>::new(
        Augmentation::biases(StochasticModel::RandomConstant),
        noise(),
    );
    assert_eq!(
        r.unwrap_err(),
        ErrorModelError::StateCount {
            expected: 12,
            found: 15
        }
    );
    let bad = StochasticModel::GaussMarkov {
        sigma: 1.0,
        correlation_time: 0.0,
    };
    assert!(matches!(
        FifteenStateModel::with_biases(noise(), bad, bad),
        Err(ErrorModelError::InvalidStochasticModel { .. })
    ));
}
