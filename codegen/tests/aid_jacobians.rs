//! The generated `H` of every aid (`aiding_models::generated`) against num-dual's `H` of the
//! same generic `Measurement::predict` (1e-12 relative, 1000 seeded random linearization
//! contexts each: attitude, lever arm, gyro rate, latitude, velocity), and against central
//! finite differences of the `f64` prediction (to their own accuracy). A context value the
//! tracer had baked in as a constant instead of reading it from the arguments would fail
//! here, since every case draws a new context.

use aiding_models::generated::*;
use aiding_models::{
    Aid, ErrorStateIndex, GnssPosition, GnssVelocity, NonHolonomic, ZeroVelocity, linearize,
};
use estimation_core::jacobian::central_difference;
use estimation_core::model::Measurement;
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A linearization context drawn at random.
#[derive(Clone, Debug)]
struct Context {
    latitude: f64,
    velocity: Vector3<f64>,
    c_b_l: Matrix3<f64>,
    omega: Vector3<f64>,
    lever: Vector3<f64>,
}

prop_compose! {
    fn context()(
        latitude in -1.5f64..1.5,
        v in prop::array::uniform3(-300.0f64..300.0),
        e in prop::array::uniform3(-3.2f64..3.2),
        w in prop::array::uniform3(-3.0f64..3.0),
        l in prop::array::uniform3(-5.0f64..5.0),
    ) -> Context {
        Context {
            latitude,
            velocity: Vector3::from(v),
            c_b_l: *nalgebra::Rotation3::from_euler_angles(e[0], e[1], e[2]).matrix(),
            omega: Vector3::from(w),
            lever: Vector3::from(l),
        }
    }
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0xa1d5_0008),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Index of the 15-state layout (position, velocity, attitude, gyro bias, accel bias).
const I15: ErrorStateIndex = ErrorStateIndex {
    gyro_bias: Some(9),
    ..ErrorStateIndex::NINE
};
/// … and of the 21-state one (gyro scale factor after the accelerometer bias).
const I21: ErrorStateIndex = ErrorStateIndex {
    gyro_bias: Some(9),
    gyro_scale_factor: Some(15),
    ..ErrorStateIndex::NINE
};

/// Largest entry-wise difference relative to the larger magnitude (absolute below 1).
fn relative_error<const M: usize, const N: usize>(
    a: &SMatrix<f64, M, N>,
    b: &SMatrix<f64, M, N>,
) -> f64 {
    a.zip_map(b, |x, y| (x - y).abs() / x.abs().max(y.abs()).max(1.0))
        .max()
}

/// The generated `H` is structurally zero exactly where num-dual's is zero.
fn same_zeros<const M: usize, const N: usize>(
    a: &SMatrix<f64, M, N>,
    b: &SMatrix<f64, M, N>,
) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| (*x == 0.0) == (*y == 0.0))
}

fn position(c: &Context) -> GnssPosition {
    GnssPosition {
        ins_geodetic: Vector3::new(c.latitude, 0.3, 50.0),
        c_b_l: c.c_b_l,
        lever_arm_b: c.lever,
        fix_geodetic: Vector3::new(c.latitude, 0.3, 52.0),
        sigma_enu: Vector3::repeat(1.0),
        index: I15,
    }
}

fn velocity(c: &Context, index: ErrorStateIndex) -> GnssVelocity {
    GnssVelocity {
        ins_latitude: c.latitude,
        ins_velocity_enu: c.velocity,
        c_b_l: c.c_b_l,
        omega_ib_b: c.omega,
        lever_arm_b: c.lever,
        velocity_enu: c.velocity,
        sigma_enu: Vector3::repeat(0.1),
        index,
    }
}

fn nhc(c: &Context) -> NonHolonomic {
    NonHolonomic {
        ins_velocity_enu: c.velocity,
        c_b_l: c.c_b_l,
        sigma: Vector2::repeat(0.1),
        index: I15,
    }
}

fn zupt(c: &Context) -> ZeroVelocity {
    ZeroVelocity {
        ins_velocity_enu: c.velocity,
        sigma: 0.01,
        index: I15,
    }
}

/// num-dual's `H` at `δx = 0` (what `aiding_models::linearize` uses).
fn num_dual<A: Measurement<N, M> + Aid<M>, const N: usize, const M: usize>(
    aid: &A,
) -> SMatrix<f64, M, N> {
    linearize(aid).h
}

proptest! {
    #![proptest_config(config(1000))]

    #[test]
    fn gnss_position_equals_num_dual(c in context()) {
        let h = gnss_position_h15(&c.c_b_l, &c.lever);
        let ad = num_dual::<_, 15, 3>(&position(&c));
        prop_assert!(relative_error(&h, &ad) < 1e-12, "{}", h - ad);
        prop_assert!(same_zeros(&h, &ad));
    }

    #[test]
    fn gnss_velocity_15_equals_num_dual(c in context()) {
        let h = gnss_velocity_h15(c.latitude, &c.c_b_l, &c.omega, &c.lever);
        let ad = num_dual::<_, 15, 3>(&velocity(&c, I15));
        prop_assert!(relative_error(&h, &ad) < 1e-12, "{}", h - ad);
        prop_assert!(same_zeros(&h, &ad));
    }

    #[test]
    fn gnss_velocity_21_equals_num_dual(c in context()) {
        let h = gnss_velocity_h21(c.latitude, &c.c_b_l, &c.omega, &c.lever);
        let ad = num_dual::<_, 21, 3>(&velocity(&c, I21));
        prop_assert!(relative_error(&h, &ad) < 1e-12, "{}", h - ad);
        prop_assert!(same_zeros(&h, &ad));
    }

    #[test]
    fn nhc_equals_num_dual(c in context()) {
        let h = nhc_h15(&c.velocity, &c.c_b_l);
        let ad = num_dual::<_, 15, 2>(&nhc(&c));
        prop_assert!(relative_error(&h, &ad) < 1e-12, "{}", h - ad);
        prop_assert!(same_zeros(&h, &ad));
    }

    #[test]
    fn zupt_equals_num_dual(c in context()) {
        let h = zupt_h15();
        let ad = num_dual::<_, 15, 3>(&zupt(&c));
        prop_assert_eq!(h, ad);
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// Central differences of the `f64` prediction (step 1e-6 rad/m: truncation of the
    /// attitude terms ≈ h²·|l|·|ω|, round-off ≈ 1e-16·|h(0)|/h with |h(0)| ≲ 300 m/s).
    #[test]
    fn every_aid_equals_finite_differences(c in context()) {
        let fd = |a: &dyn Fn(&SVector<f64, 21>) -> SVector<f64, 3>| {
            central_difference(a, &SVector::<f64, 21>::zeros(), 1e-6)
        };
        let (v, p) = (velocity(&c, I21), position(&c));
        let h_fd = fd(&|x| Measurement::<21, 3>::predict(&v, x));
        let h = gnss_velocity_h21(c.latitude, &c.c_b_l, &c.omega, &c.lever);
        prop_assert!((h - h_fd).abs().max() < 1e-6, "{}", h - h_fd);
        let h_fd = fd(&|x| Measurement::<21, 3>::predict(&p, x));
        let h = gnss_position_h15(&c.c_b_l, &c.lever);
        prop_assert!((h - h_fd.fixed_columns::<15>(0)).abs().max() < 1e-6);
        let n = nhc(&c);
        let h_fd = central_difference(
            |x| Measurement::<15, 2>::predict(&n, x), &SVector::<f64, 15>::zeros(), 1e-6);
        prop_assert!((nhc_h15(&c.velocity, &c.c_b_l) - h_fd).abs().max() < 1e-6);
    }
}
