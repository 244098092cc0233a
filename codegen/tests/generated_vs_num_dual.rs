//! The generated `F` of the 9-, 15- and 21-state error models (geographic, wander- and
//! free-azimuth frames) against num-dual's `F` of the
//! same generic `ErrorModel::rates` (1e-12 relative, thousands of seeded random points and
//! stochastic models), and against central finite differences of the `f64` rates (to their
//! own accuracy).

use estimation_core::jacobian::central_difference;
use ins_models::error_model::*;
use ins_models::generated::*;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn rotation(e: [f64; 3]) -> Matrix3<f64> {
    *nalgebra::Rotation3::from_euler_angles(e[0], e[1], e[2]).matrix()
}

prop_compose! {
    fn nav_point()(
        lat in -1.45f64..1.45, h in -400.0f64..20_000.0,
        v in prop::array::uniform3(-400.0f64..400.0),
        e in prop::array::uniform3(-3.2f64..3.2),
        f in prop::array::uniform3(-40.0f64..40.0),
        w in prop::array::uniform3(-2.0f64..2.0),
        sphere in any::<bool>(),
    ) -> NavPoint<f64> {
        let (v, c, f, w) = (Vector3::from(v), rotation(e), Vector3::from(f), Vector3::from(w));
        if sphere {
            NavPoint::sphere(6.371e6, 3.986004418e14, 7.292115e-5, lat, h, v, c, f, w)
        } else {
            NavPoint::wgs84(lat, h, v, c, f, w)
        }
    }
}

fn stochastic_model() -> impl Strategy<Value = StochasticModel> {
    prop_oneof![
        Just(StochasticModel::RandomConstant),
        (1e-12f64..1e-6).prop_map(|psd| StochasticModel::RandomWalk { psd }),
        (1e-6f64..1e-2, 1.0f64..3600.0).prop_map(|(sigma, correlation_time)| {
            StochasticModel::GaussMarkov {
                sigma,
                correlation_time,
            }
        }),
    ]
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0xc0de_9e11),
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

/// Largest entry-wise difference relative to the larger magnitude (absolute below 1).
fn relative_error<const N: usize>(a: &SMatrix<f64, N, N>, b: &SMatrix<f64, N, N>) -> f64 {
    a.zip_map(b, |x, y| (x - y).abs() / x.abs().max(y.abs()).max(1.0))
        .max()
}

/// Same structural zeros: an entry num-dual finds exactly zero is zero in the generated
/// code too, and vice versa, unless the entry is zero only at this point.
fn same_zeros<const N: usize>(a: &SMatrix<f64, N, N>, b: &SMatrix<f64, N, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| (*x == 0.0) == (*y == 0.0))
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn psi9_equals_num_dual(nav in nav_point()) {
        let model = NineStateModel::canonical(noise()).unwrap();
        let f_gen = psi9_dynamics_matrix(&nav);
        let f_ad = model.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f_gen, &f_ad) < 1e-12, "{}", f_gen - f_ad);
        prop_assert!(same_zeros(&f_gen, &f_ad));
    }

    #[test]
    fn psi15_equals_num_dual(nav in nav_point(), gb in stochastic_model(),
                             ab in stochastic_model()) {
        let model = FifteenStateModel::with_biases(noise(), gb, ab).unwrap();
        let f_gen = psi15_dynamics_matrix(&nav, &[gb.decay_rate(), ab.decay_rate()]);
        let f_ad = model.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f_gen, &f_ad) < 1e-12, "{}", f_gen - f_ad);
        prop_assert!(same_zeros(&f_gen, &f_ad));
    }

    #[test]
    fn psi21_equals_num_dual(nav in nav_point(), gb in stochastic_model(),
                             ab in stochastic_model(), sf in stochastic_model()) {
        let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), gb, ab, sf)
            .unwrap();
        let decay = [gb.decay_rate(), ab.decay_rate(), sf.decay_rate(), sf.decay_rate()];
        let f_gen = psi21_dynamics_matrix(&nav, &decay);
        let f_ad = model.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f_gen, &f_ad) < 1e-12, "{}", f_gen - f_ad);
        prop_assert!(same_zeros(&f_gen, &f_ad));
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// Central differences of the `f64` rates (step 1e-3 on an error state of order 1:
    /// the rates are linear in δx, so only round-off of `f(δx)` ≈ 1e-16·|f|/h remains).
    #[test]
    fn psi21_equals_finite_differences(nav in nav_point(), sf in stochastic_model()) {
        let rc = StochasticModel::RandomConstant;
        let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), rc, sf, sf)
            .unwrap();
        let decay = [0.0, sf.decay_rate(), sf.decay_rate(), sf.decay_rate()];
        let f_gen = psi21_dynamics_matrix(&nav, &decay);
        let f_fd = central_difference(|x| model.rates(x, &nav), &SVector::zeros(), 1e-3);
        prop_assert!(relative_error(&f_gen, &f_fd) < 1e-9, "{}", f_gen - f_fd);
    }
}

/// A nav point in the wander- or free-azimuth frame, with any wander angle.
fn in_frame(mut nav: NavPoint<f64>, free: bool, wander_angle: f64) -> NavPoint<f64> {
    nav.azimuth = if free {
        ins_models::transport_rate::Azimuth::FreeAzimuth
    } else {
        ins_models::transport_rate::Azimuth::WanderAzimuth
    };
    nav.wander_angle = wander_angle;
    nav
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn wander_and_free_azimuth_equal_num_dual(nav in nav_point(), free in any::<bool>(),
                                              alpha in -3.2f64..3.2, gb in stochastic_model(),
                                              ab in stochastic_model(), sf in stochastic_model()) {
        let nav = in_frame(nav, free, alpha);
        let m9 = NineStateModel::canonical(noise()).unwrap();
        let (f9, f15, f21) = if free {
            (psi9_free_dynamics_matrix(&nav),
             psi15_free_dynamics_matrix(&nav, &[gb.decay_rate(), ab.decay_rate()]),
             psi21_free_dynamics_matrix(&nav, &[gb.decay_rate(), ab.decay_rate(),
                                                sf.decay_rate(), sf.decay_rate()]))
        } else {
            (psi9_wander_dynamics_matrix(&nav),
             psi15_wander_dynamics_matrix(&nav, &[gb.decay_rate(), ab.decay_rate()]),
             psi21_wander_dynamics_matrix(&nav, &[gb.decay_rate(), ab.decay_rate(),
                                                  sf.decay_rate(), sf.decay_rate()]))
        };
        let ad9 = m9.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f9, &ad9) < 1e-12, "{}", f9 - ad9);
        prop_assert!(same_zeros(&f9, &ad9));
        let m15 = FifteenStateModel::with_biases(noise(), gb, ab).unwrap();
        let ad15 = m15.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f15, &ad15) < 1e-12, "{}", f15 - ad15);
        prop_assert!(same_zeros(&f15, &ad15));
        let m21 = TwentyOneStateModel::with_biases_and_scale_factors(noise(), gb, ab, sf)
            .unwrap();
        let ad21 = m21.dynamics_matrix(&nav);
        prop_assert!(relative_error(&f21, &ad21) < 1e-12, "{}", f21 - ad21);
        prop_assert!(same_zeros(&f21, &ad21));
    }
}

proptest! {
    #![proptest_config(config(128))]

    /// As `psi21_equals_finite_differences`, in the wander- and free-azimuth frames.
    #[test]
    fn wander_and_free_azimuth_equal_finite_differences(nav in nav_point(),
                                                        free in any::<bool>(),
                                                        alpha in -3.2f64..3.2) {
        let nav = in_frame(nav, free, alpha);
        let rc = StochasticModel::RandomConstant;
        let model = TwentyOneStateModel::with_biases_and_scale_factors(noise(), rc, rc, rc)
            .unwrap();
        let f_gen = model.dynamics_matrix_generated(&nav).unwrap();
        let f_fd = central_difference(|x| model.rates(x, &nav), &SVector::zeros(), 1e-3);
        prop_assert!(relative_error(&f_gen, &f_fd) < 1e-9, "{}", f_gen - f_fd);
    }
}
