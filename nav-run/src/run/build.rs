//! From the configuration file to the engine's settings (unit conversions in one place).

use super::config::{ImuNoise, RunConfig};
use ins_models::error_model::{StochasticModel, WhiteNoise};
use nalgebra::Vector3;
use nav_engine::engine::{
    EngineSettings, ImuCorrection, InitialState, InitialUncertainty, ModelSpec,
};

/// rad/s per deg/h.
const DEG_PER_HOUR: f64 = std::f64::consts::PI / 180.0 / 3600.0;
/// m/s² per mGal.
const MGAL: f64 = 1e-5;
/// Dimensionless per ppm.
const PPM: f64 = 1e-6;
/// Seconds per hour.
const HOUR: f64 = 3600.0;

fn v3(a: [f64; 3], scale: f64) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2]) * scale
}

fn deg3(a: [f64; 3]) -> Vector3<f64> {
    v3(a, 1.0).map(f64::to_radians)
}

/// The initial state.
pub fn initial_state(c: &RunConfig) -> InitialState {
    let i = &c.initial;
    InitialState {
        geodetic: Vector3::new(
            i.position[0].to_radians(),
            i.position[1].to_radians(),
            i.position[2],
        ),
        velocity_ned: v3(i.velocity_ned, 1.0),
        attitude: deg3(i.attitude_deg),
        correction: ImuCorrection {
            gyro_bias: v3(i.gyro_bias_dph, DEG_PER_HOUR),
            accel_bias: v3(i.accel_bias_mgal, MGAL),
            gyro_scale_factor: v3(i.gyro_scale_ppm, PPM),
            accel_scale_factor: v3(i.accel_scale_ppm, PPM),
        },
    }
}

/// The initial standard deviations.
pub fn initial_uncertainty(c: &RunConfig) -> InitialUncertainty {
    let s = &c.initial_std;
    InitialUncertainty {
        position_ned: v3(s.position_ned, 1.0),
        velocity_ned: v3(s.velocity_ned, 1.0),
        attitude: deg3(s.attitude_deg),
        gyro_bias: v3(s.gyro_bias_dph, DEG_PER_HOUR),
        accel_bias: v3(s.accel_bias_mgal, MGAL),
        gyro_scale_factor: v3(s.gyro_scale_ppm, PPM),
        accel_scale_factor: v3(s.accel_scale_ppm, PPM),
    }
}

fn gauss_markov(sigma: f64, n: &ImuNoise) -> StochasticModel {
    StochasticModel::GaussMarkov {
        sigma,
        correlation_time: n.correlation_time * HOUR,
    }
}

/// The error model.
pub fn model_spec(c: &RunConfig) -> ModelSpec {
    let n = &c.imu_noise;
    ModelSpec {
        states: c.filter.states,
        noise: WhiteNoise {
            // deg/√h → rad/√s and m/s/√h → m/s/√s
            gyro_arw: n.arw.to_radians() / HOUR.sqrt(),
            accel_vrw: n.vrw / HOUR.sqrt(),
        },
        gyro_bias: gauss_markov(n.gyro_bias_std * DEG_PER_HOUR, n),
        accel_bias: gauss_markov(n.accel_bias_std * MGAL, n),
        gyro_scale_factor: gauss_markov(n.gyro_scale_std * PPM, n),
        accel_scale_factor: gauss_markov(n.accel_scale_std * PPM, n),
    }
}

/// The engine settings.
pub fn settings(c: &RunConfig) -> EngineSettings {
    let f = &c.filter;
    EngineSettings {
        filter: f.kind,
        covariance_interval_s: f.covariance_interval_s,
        jacobian: f.jacobian,
    }
}
