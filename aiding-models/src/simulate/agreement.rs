//! The sensor simulators against the aids' error-state functions: for a true state, a
//! computed state displaced from it by `δx`, and injected sensor errors, `h(δx)` built from
//! the computed state equals the noise-free reading the simulator makes from the truth.

use super::*;
use crate::index::ErrorStateIndex;
use crate::testing::{Case, cases};
use crate::{Barometer, DopplerErrors, DopplerVelocity, Heading};
use estimation_core::model::Measurement;
use ins_models::attitude::{Euler, rotation_matrix};
use ins_models::simulator::TruthSample;
use nalgebra::{SVector, Vector1, Vector3};

const RC: StochasticModel = StochasticModel::RandomConstant;

/// The truth of a case: the case's state is the truth, the computed state is displaced.
fn truth(c: &Case) -> TruthSample {
    TruthSample {
        t: 0.0,
        lat: c.geodetic[0],
        lon: c.geodetic[1],
        h: c.geodetic[2],
        v_enu: c.v_enu,
        euler: Euler::from_dcm_enu(&c.c_b_l),
        omega_ib_b: c.omega_ib_b,
        f_b: Vector3::zeros(),
    }
}

fn v3(x: &SVector<f64, 21>, i: usize) -> Vector3<f64> {
    Vector3::new(x[i], x[i + 1], x[i + 2])
}

const INDEX: ErrorStateIndex = ErrorStateIndex {
    gyro_bias: Some(9),
    gyro_scale_factor: Some(15),
    ..ErrorStateIndex::NINE
};

#[test]
fn doppler_model_reproduces_the_simulated_reading() {
    let errors = DopplerErrors {
        bias: RC,
        scale_factor: RC,
        boresight: RC,
    };
    for (n, c) in cases().iter().enumerate() {
        let t = truth(c);
        let dx = c.error_21();
        let injected = [0.05, -0.02, 0.03, 0.01, -0.02, 0.015, 0.004, -0.012, 0.008];
        let mount = rotation_matrix(&Vector3::new(0.2, 0.1, -0.3));
        let mut s = DopplerSensor::<3>::new(
            c.lever_arm_b,
            mount,
            Vector3::zeros(),
            &errors,
            &injected,
            n as u64,
        );
        let z = s.measure(&t);
        let (b, k) = (v3(&dx, 9), v3(&dx, 15));
        let aid = DopplerVelocity::<3> {
            ins_latitude: c.geodetic[0],
            ins_velocity_enu: c.v_enu + v3(&dx, 3),
            c_b_l: rotation_matrix(&(-v3(&dx, 6))) * t.euler.to_dcm_enu(),
            omega_ib_b: (c.omega_ib_b + b).component_div(&(Vector3::repeat(1.0) - k)),
            lever_arm_b: c.lever_arm_b,
            c_b_s: mount,
            velocity_s: z,
            sigma_s: Vector3::repeat(0.01),
            index: INDEX,
            states: 21,
            errors,
        };
        let x = SVector::<f64, 30>::from_fn(|i, _| if i < 21 { dx[i] } else { injected[i - 21] });
        let p = aid.predict(&x);
        assert!(
            (p - z).abs().max() < 1e-9,
            "case {n}: {}",
            (p - z).abs().max()
        );
    }
}

#[test]
fn barometer_and_heading_models_reproduce_the_simulated_readings() {
    for (n, c) in cases().iter().enumerate() {
        let t = truth(c);
        let dx = c.error_21();
        let c_hat = rotation_matrix(&(-v3(&dx, 6))) * t.euler.to_dcm_enu();
        let mut baro = BarometerSensor::new(c.lever_arm_b, 0.0, RC, 3.5, 1);
        let b = Barometer {
            ins_height: c.geodetic[2] + dx[2],
            c_b_l: c_hat,
            lever_arm_b: c.lever_arm_b,
            height: baro.measure(&t),
            sigma: 1.0,
            index: INDEX,
            state: 21,
            bias: RC,
        };
        let x = SVector::<f64, 22>::from_fn(|i, _| if i < 21 { dx[i] } else { 3.5 });
        assert!((b.predict(&x)[0] - b.height).abs() < 1e-9, "case {n}");
        let mut compass = HeadingSensor::new(0.0, RC, -0.04, 2);
        let h = Heading::<true> {
            c_b_l: c_hat,
            heading: compass.measure(&t),
            sigma: 0.01,
            index: INDEX,
            state: 21,
            bias: RC,
        };
        let x = SVector::<f64, 22>::from_fn(|i, _| if i < 21 { dx[i] } else { -0.04 });
        let r = Measurement::<22, 1>::residual(&h, &Vector1::new(h.heading), &h.predict(&x));
        assert!(r[0].abs() < 1e-12, "case {n}: {}", r[0]);
    }
}

#[test]
fn gnss_models_reproduce_the_simulated_fixes() {
    for c in cases() {
        let t = truth(&c);
        let dx = c.error_21();
        let c_hat = rotation_matrix(&(-v3(&dx, 6))) * t.euler.to_dcm_enu();
        let mut gp = GnssReceiver::new(c.lever_arm_b, Vector3::zeros(), Vector3::zeros(), 1);
        let m = ins_models::earth::meridian_radius(t.lat) + t.h;
        let r = ins_models::earth::prime_vertical_radius(t.lat) + t.h;
        let ins = Vector3::new(
            t.lat + dx[1] / m,
            t.lon + dx[0] / (r * t.lat.cos()),
            t.h + dx[2],
        );
        let p = crate::GnssPosition {
            ins_geodetic: ins,
            c_b_l: c_hat,
            lever_arm_b: c.lever_arm_b,
            fix_geodetic: gp.position(&t),
            sigma_enu: Vector3::repeat(1.0),
            index: INDEX,
        };
        // the ENU offset uses the radii of the INS point: second order in ΔR (< 1 µm here)
        let e = crate::Aid::measured(&p) - p.predict(&dx);
        assert!(e.abs().max() < 1e-5, "{e}");
    }
}
