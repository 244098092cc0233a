//! The generated `H` of every aid (`aiding_models::generated`) against num-dual's `H` of the
//! same generic `Measurement::predict` (1e-12 relative, 1000 seeded random linearization
//! contexts each: attitude, lever arm, gyro rate, latitude, velocity), and against central
//! finite differences of the `f64` prediction (to their own accuracy). A context value the
//! tracer had baked in as a constant instead of reading it from the arguments would fail
//! here, since every case draws a new context.
//!
//! The aids with appended states (Doppler, barometer, heading, pseudorange and rate) are
//! checked through `Aid::generated_h` in the engine's layout (21 INS states, then the
//! aid's), so the placement of the generated columns is checked with them.

use aiding_models::constellation::Transmission;
use aiding_models::generated::*;
use aiding_models::{
    Aid, Barometer, DopplerErrors, DopplerVelocity, ErrorStateIndex, GnssPosition, GnssVelocity,
    Heading, NonHolonomic, Pseudorange, PseudorangeRate, Receiver, ReceiverClock, ZeroVelocity,
    linearize, linearize_by,
};
use estimation_core::jacobian::central_difference;
use estimation_core::model::Measurement;
use ins_models::error_model::{JacobianMethod, StochasticModel};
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

// ---- the aids with appended states, through `Aid::generated_h` in the engine's layout

/// The 21 INS states, then the aid's own (as `nav-cli`'s engines append them).
const APPENDED_AT: usize = 21;

/// The rest of a random context for the aids with appended states.
#[derive(Clone, Debug)]
struct Extra {
    longitude: f64,
    height: f64,
    c_b_s: Matrix3<f64>,
    satellite: Vector3<f64>,
    satellite_velocity: Vector3<f64>,
}

prop_compose! {
    fn extra()(
        longitude in -3.1f64..3.1,
        height in -300.0f64..9000.0,
        m in prop::array::uniform3(-3.2f64..3.2),
        azimuth in -3.1f64..3.1,
        elevation in -1.4f64..1.4,
        sv in prop::array::uniform3(-3900.0f64..3900.0),
    ) -> Extra {
        let (ce, se) = (elevation.cos(), elevation.sin());
        Extra {
            longitude,
            height,
            c_b_s: *nalgebra::Rotation3::from_euler_angles(m[0], m[1], m[2]).matrix(),
            satellite: Vector3::new(ce * azimuth.cos(), ce * azimuth.sin(), se) * 2.656e7,
            satellite_velocity: Vector3::from(sv),
        }
    }
}

fn doppler<const K: usize>(c: &Context, e: &Extra, index: ErrorStateIndex) -> DopplerVelocity<K> {
    let rc = StochasticModel::RandomConstant;
    DopplerVelocity {
        ins_latitude: c.latitude,
        ins_velocity_enu: c.velocity,
        c_b_l: c.c_b_l,
        omega_ib_b: c.omega,
        lever_arm_b: c.lever,
        c_b_s: e.c_b_s,
        velocity_s: Vector3::zeros(),
        sigma_s: Vector3::repeat(0.05),
        index,
        states: APPENDED_AT,
        errors: DopplerErrors {
            bias: rc,
            scale_factor: rc,
            boresight: rc,
        },
    }
}

fn barometer(c: &Context, e: &Extra) -> Barometer {
    Barometer {
        ins_height: e.height,
        c_b_l: c.c_b_l,
        lever_arm_b: c.lever,
        height: e.height,
        sigma: 0.5,
        index: I21,
        state: APPENDED_AT,
        bias: StochasticModel::RandomConstant,
    }
}

fn heading<const BIAS: bool>(c: &Context) -> Heading<BIAS> {
    Heading {
        c_b_l: c.c_b_l,
        heading: 0.0,
        sigma: 0.01,
        index: I21,
        state: APPENDED_AT,
        bias: StochasticModel::RandomConstant,
    }
}

fn receiver(c: &Context, e: &Extra, index: ErrorStateIndex) -> Receiver {
    Receiver {
        ins_geodetic: Vector3::new(c.latitude, e.longitude, e.height),
        ins_velocity_enu: c.velocity,
        c_b_l: c.c_b_l,
        omega_ib_b: c.omega,
        lever_arm_b: c.lever,
        clock: Vector2::new(12.3, -0.4),
        clock_model: ReceiverClock::TCXO,
        index,
        clock_index: APPENDED_AT,
    }
}

fn transmission(e: &Extra) -> Transmission {
    Transmission {
        satellite: 3,
        position: e.satellite,
        velocity: e.satellite_velocity,
        travel_time: 0.07,
    }
}

fn pseudorange(c: &Context, e: &Extra) -> Pseudorange {
    Pseudorange {
        receiver: receiver(c, e, I21),
        satellite: transmission(e),
        pseudorange: 0.0,
        sigma: 3.0,
    }
}

fn pseudorange_rate(c: &Context, e: &Extra, index: ErrorStateIndex) -> PseudorangeRate {
    PseudorangeRate {
        receiver: receiver(c, e, index),
        satellite: transmission(e),
        rate: 0.0,
        sigma: 0.1,
    }
}

/// The generated `H` (placed in the aid's layout by `Aid::generated_h`) equals
/// num-dual's to 1e-12 relative, with the same zeros.
fn generated_equals_num_dual<A, const N: usize, const M: usize>(
    aid: &A,
) -> Result<(), TestCaseError>
where
    A: Measurement<N, M> + Aid<M>,
{
    let h = aid
        .generated_h()
        .ok_or_else(|| TestCaseError::fail("no generated H for this layout"))?;
    let ad = num_dual::<A, N, M>(aid);
    if relative_error(&h, &ad) >= 1e-12 || !same_zeros(&h, &ad) {
        return Err(TestCaseError::fail(format!("generated\n{h}num-dual\n{ad}")));
    }
    Ok(())
}

/// Central differences of the `f64` prediction at `δx = 0`, Richardson-extrapolated
/// (`(4 D(s/2) − D(s))/3`, error `O(s⁴)`) when `richardson`: the pseudorange is ~2e7 m, so
/// its round-off (~4e-9 m) allows only large steps.
fn finite_differences<A, const N: usize, const M: usize>(
    aid: &A,
    step: f64,
    richardson: bool,
) -> SMatrix<f64, M, N>
where
    A: Measurement<N, M>,
{
    let zero = SVector::<f64, N>::zeros();
    let d = |s| central_difference(|x| aid.predict(x), &zero, s);
    match richardson {
        true => (d(step / 2.0) * 4.0 - d(step)) / 3.0,
        false => d(step),
    }
}

fn equals_finite_differences<A, const N: usize, const M: usize>(
    aid: &A,
    step: f64,
    richardson: bool,
) -> Result<(), TestCaseError>
where
    A: Measurement<N, M> + Aid<M>,
{
    let h = aid
        .generated_h::<N>()
        .ok_or_else(|| TestCaseError::fail("no generated H for this layout"))?;
    let fd = finite_differences(aid, step, richardson);
    let e = (h - fd).abs().max();
    if e >= 1e-6 {
        return Err(TestCaseError::fail(format!("|H − FD| = {e:e}\n{}", h - fd)));
    }
    Ok(())
}

const APPENDED_CASES: u32 = 300;

proptest! {
    #![proptest_config(config(APPENDED_CASES))]

    #[test]
    fn doppler_equals_num_dual(c in context(), e in extra()) {
        generated_equals_num_dual::<_, 28, 3>(&doppler::<1>(&c, &e, I21))?;
        generated_equals_num_dual::<_, 30, 3>(&doppler::<3>(&c, &e, I21))?;
    }

    /// Without gyro scale factors (and the aid's states right after the 15 INS states):
    /// the traced scale-factor columns are dropped, the rest placed at the offsets.
    #[test]
    fn doppler_and_rate_in_a_15_state_layout_equal_num_dual(c in context(), e in extra()) {
        let mut d = doppler::<3>(&c, &e, I15);
        d.states = 15;
        generated_equals_num_dual::<_, 24, 3>(&d)?;
        let mut r = pseudorange_rate(&c, &e, I15);
        r.receiver.clock_index = 15;
        generated_equals_num_dual::<_, 17, 1>(&r)?;
    }

    #[test]
    fn barometer_and_heading_equal_num_dual(c in context(), e in extra()) {
        generated_equals_num_dual::<_, 22, 1>(&barometer(&c, &e))?;
        generated_equals_num_dual::<_, 21, 1>(&heading::<false>(&c))?;
        generated_equals_num_dual::<_, 22, 1>(&heading::<true>(&c))?;
    }

    #[test]
    fn pseudorange_and_rate_equal_num_dual(c in context(), e in extra()) {
        generated_equals_num_dual::<_, 23, 1>(&pseudorange(&c, &e))?;
        generated_equals_num_dual::<_, 23, 1>(&pseudorange_rate(&c, &e, I21))?;
    }
}

proptest! {
    #![proptest_config(config(100))]

    /// Central differences (step 1e-6, 1e-4 for the barometer's heights; Richardson from
    /// 2e-2 for the pseudorange, from 1e-3 for its rate, whose line of sight comes from
    /// ~2e7 m coordinates) to 1e-6.
    #[test]
    fn appended_aids_equal_finite_differences(c in context(), e in extra()) {
        equals_finite_differences::<_, 28, 3>(&doppler::<1>(&c, &e, I21), 1e-6, false)?;
        equals_finite_differences::<_, 30, 3>(&doppler::<3>(&c, &e, I21), 1e-6, false)?;
        // heights to 9 km: round-off ulp(9e3)/(2 step) needs a step above 1e-6
        equals_finite_differences::<_, 22, 1>(&barometer(&c, &e), 1e-4, false)?;
        equals_finite_differences::<_, 21, 1>(&heading::<false>(&c), 1e-6, false)?;
        equals_finite_differences::<_, 22, 1>(&heading::<true>(&c), 1e-6, false)?;
        equals_finite_differences::<_, 23, 1>(&pseudorange(&c, &e), 2e-2, true)?;
        let rate = pseudorange_rate(&c, &e, I21);
        equals_finite_differences::<_, 23, 1>(&rate, 1e-3, true)?;
    }
}

/// A layout the aid's blocks do not fit falls back to num-dual (no out-of-range writes).
#[test]
fn appended_aids_outside_the_layout_have_no_generated_h() {
    let c = Context {
        latitude: 0.5,
        velocity: Vector3::new(10.0, 2.0, 0.1),
        c_b_l: Matrix3::identity(),
        omega: Vector3::new(0.01, 0.02, 0.03),
        lever: Vector3::new(1.0, 0.5, -0.2),
    };
    let mut b = barometer(
        &c,
        &Extra {
            longitude: 0.1,
            height: 50.0,
            c_b_s: Matrix3::identity(),
            satellite: Vector3::zeros(),
            satellite_velocity: Vector3::zeros(),
        },
    );
    assert!(Aid::<1>::generated_h::<22>(&b).is_some());
    b.state = 22;
    assert!(Aid::<1>::generated_h::<22>(&b).is_none());
    let lin = linearize_by::<_, 23, 1>(&b, JacobianMethod::Generated);
    assert_eq!((lin.h[(0, 2)], lin.h[(0, 22)]), (-1.0, 1.0));
}
