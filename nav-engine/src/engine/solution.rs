//! What the engine reports: the navigation solution with its standard deviations and the
//! estimated instrument errors at every IMU epoch, and the outcome of every aiding update.

use super::correction::ImuCorrection;
use crate::io::solution_csv::FloatRow;
use aiding_models::ErrorStateIndex;
use estimation_core::filter::UpdateReport;
use ins_models::mechanization::NavState;
use nalgebra::{Const, SVector};
use serde::Serialize;

/// Degrees per hour in rad/s.
const DEG_PER_HOUR: f64 = std::f64::consts::PI / 180.0 / 3600.0;

/// One solution epoch (a CSV row: the field names are the header).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Solution {
    /// GPS seconds of week.
    pub time: f64,
    /// Latitude \[deg\].
    pub latitude_deg: f64,
    /// Longitude \[deg\].
    pub longitude_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Velocity north \[m/s\].
    pub velocity_north: f64,
    /// Velocity east \[m/s\].
    pub velocity_east: f64,
    /// Velocity down \[m/s\].
    pub velocity_down: f64,
    /// Roll \[deg\].
    pub roll_deg: f64,
    /// Pitch \[deg\].
    pub pitch_deg: f64,
    /// Yaw (heading) in \[0, 360) \[deg\].
    pub yaw_deg: f64,
    /// Position standard deviation north \[m\].
    pub sd_north: f64,
    /// Position standard deviation east \[m\].
    pub sd_east: f64,
    /// Position standard deviation down \[m\].
    pub sd_down: f64,
    /// Velocity standard deviation north \[m/s\].
    pub sd_velocity_north: f64,
    /// Velocity standard deviation east \[m/s\].
    pub sd_velocity_east: f64,
    /// Velocity standard deviation down \[m/s\].
    pub sd_velocity_down: f64,
    /// Attitude standard deviation about north (ψ_N) \[deg\].
    pub sd_tilt_north_deg: f64,
    /// Attitude standard deviation about east (ψ_E) \[deg\].
    pub sd_tilt_east_deg: f64,
    /// Heading standard deviation (ψ_U) \[deg\].
    pub sd_heading_deg: f64,
    /// Gyro bias x \[deg/h\].
    pub gyro_bias_x_dph: f64,
    /// Gyro bias y \[deg/h\].
    pub gyro_bias_y_dph: f64,
    /// Gyro bias z \[deg/h\].
    pub gyro_bias_z_dph: f64,
    /// Accelerometer bias x \[m/s²\].
    pub accel_bias_x: f64,
    /// Accelerometer bias y \[m/s²\].
    pub accel_bias_y: f64,
    /// Accelerometer bias z \[m/s²\].
    pub accel_bias_z: f64,
    /// Gyro scale factor x \[ppm\].
    pub gyro_scale_x_ppm: f64,
    /// Gyro scale factor y \[ppm\].
    pub gyro_scale_y_ppm: f64,
    /// Gyro scale factor z \[ppm\].
    pub gyro_scale_z_ppm: f64,
    /// Accelerometer scale factor x \[ppm\].
    pub accel_scale_x_ppm: f64,
    /// Accelerometer scale factor y \[ppm\].
    pub accel_scale_y_ppm: f64,
    /// Accelerometer scale factor z \[ppm\].
    pub accel_scale_z_ppm: f64,
}

impl Solution {
    /// The solution of a navigation state, the error standard deviations and corrections.
    pub fn new<const N: usize>(
        time: f64,
        nav: &NavState,
        sd: &SVector<f64, N>,
        index: &ErrorStateIndex,
        c: &ImuCorrection,
    ) -> Self {
        let (lat, lon, _) = nav.lat_lon_wander();
        let e = nav.euler();
        let (p, v, a) = (index.position, index.velocity, index.attitude);
        let yaw = e.yaw.to_degrees();
        Self {
            time,
            latitude_deg: lat.to_degrees(),
            longitude_deg: lon.to_degrees(),
            height: nav.h,
            velocity_north: nav.v_l[1],
            velocity_east: nav.v_l[0],
            velocity_down: -nav.v_l[2],
            roll_deg: e.roll.to_degrees(),
            pitch_deg: e.pitch.to_degrees(),
            yaw_deg: if yaw < 0.0 { yaw + 360.0 } else { yaw },
            sd_north: sd[p + 1],
            sd_east: sd[p],
            sd_down: sd[p + 2],
            sd_velocity_north: sd[v + 1],
            sd_velocity_east: sd[v],
            sd_velocity_down: sd[v + 2],
            sd_tilt_north_deg: sd[a + 1].to_degrees(),
            sd_tilt_east_deg: sd[a].to_degrees(),
            sd_heading_deg: sd[a + 2].to_degrees(),
            gyro_bias_x_dph: c.gyro_bias[0] / DEG_PER_HOUR,
            gyro_bias_y_dph: c.gyro_bias[1] / DEG_PER_HOUR,
            gyro_bias_z_dph: c.gyro_bias[2] / DEG_PER_HOUR,
            accel_bias_x: c.accel_bias[0],
            accel_bias_y: c.accel_bias[1],
            accel_bias_z: c.accel_bias[2],
            gyro_scale_x_ppm: c.gyro_scale_factor[0] * 1e6,
            gyro_scale_y_ppm: c.gyro_scale_factor[1] * 1e6,
            gyro_scale_z_ppm: c.gyro_scale_factor[2] * 1e6,
            accel_scale_x_ppm: c.accel_scale_factor[0] * 1e6,
            accel_scale_y_ppm: c.accel_scale_factor[1] * 1e6,
            accel_scale_z_ppm: c.accel_scale_factor[2] * 1e6,
        }
    }
}

/// Number of columns of the solution file.
pub const SOLUTION_COLUMNS: usize = 31;

impl FloatRow<SOLUTION_COLUMNS> for Solution {
    const HEADER: [&'static str; SOLUTION_COLUMNS] = [
        "time",
        "latitude_deg",
        "longitude_deg",
        "height",
        "velocity_north",
        "velocity_east",
        "velocity_down",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "sd_north",
        "sd_east",
        "sd_down",
        "sd_velocity_north",
        "sd_velocity_east",
        "sd_velocity_down",
        "sd_tilt_north_deg",
        "sd_tilt_east_deg",
        "sd_heading_deg",
        "gyro_bias_x_dph",
        "gyro_bias_y_dph",
        "gyro_bias_z_dph",
        "accel_bias_x",
        "accel_bias_y",
        "accel_bias_z",
        "gyro_scale_x_ppm",
        "gyro_scale_y_ppm",
        "gyro_scale_z_ppm",
        "accel_scale_x_ppm",
        "accel_scale_y_ppm",
        "accel_scale_z_ppm",
    ];

    fn values(&self) -> [f64; SOLUTION_COLUMNS] {
        [
            self.time,
            self.latitude_deg,
            self.longitude_deg,
            self.height,
            self.velocity_north,
            self.velocity_east,
            self.velocity_down,
            self.roll_deg,
            self.pitch_deg,
            self.yaw_deg,
            self.sd_north,
            self.sd_east,
            self.sd_down,
            self.sd_velocity_north,
            self.sd_velocity_east,
            self.sd_velocity_down,
            self.sd_tilt_north_deg,
            self.sd_tilt_east_deg,
            self.sd_heading_deg,
            self.gyro_bias_x_dph,
            self.gyro_bias_y_dph,
            self.gyro_bias_z_dph,
            self.accel_bias_x,
            self.accel_bias_y,
            self.accel_bias_z,
            self.gyro_scale_x_ppm,
            self.gyro_scale_y_ppm,
            self.gyro_scale_z_ppm,
            self.accel_scale_x_ppm,
            self.accel_scale_y_ppm,
            self.accel_scale_z_ppm,
        ]
    }
}

/// The outcome of one aiding update (a row of the innovations file).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AidOutcome {
    /// GPS seconds of week.
    pub time: f64,
    /// Which aid (`gnss_position`, `nhc`, `zupt`).
    pub aid: &'static str,
    /// Whether the update was used (false: rejected by the gate).
    pub accepted: bool,
    /// Normalized innovation squared `νᵀ S⁻¹ ν`.
    pub nis: f64,
    /// Measurement dimension (the χ² degrees of freedom of the NIS).
    pub dim: usize,
    /// Innovation component 1 (E for GNSS position, body y for NHC).
    pub innovation_1: f64,
    /// Innovation component 2.
    pub innovation_2: f64,
    /// Innovation component 3 (0 for two-dimensional aids).
    pub innovation_3: f64,
    /// Standard deviation `√S_11` of component 1.
    pub sd_1: f64,
    /// Standard deviation of component 2.
    pub sd_2: f64,
    /// Standard deviation of component 3 (0 for two-dimensional aids).
    pub sd_3: f64,
}

impl AidOutcome {
    /// From a filter report.
    pub fn new<const M: usize>(
        aid: &'static str,
        time: f64,
        r: &UpdateReport<f64, Const<M>>,
    ) -> Self {
        let nu = |i: usize| if i < M { r.innovation[i] } else { 0.0 };
        let sd = |i: usize| {
            if i < M {
                r.innovation_covariance[(i, i)].max(0.0).sqrt()
            } else {
                0.0
            }
        };
        Self {
            time,
            aid,
            accepted: r.accepted,
            nis: r.nis,
            dim: M,
            innovation_1: nu(0),
            innovation_2: nu(1),
            innovation_3: nu(2),
            sd_1: sd(0),
            sd_2: sd(1),
            sd_3: sd(2),
        }
    }
}
