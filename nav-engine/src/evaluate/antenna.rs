//! The antenna position from the IMU position, the attitude and the lever arm.

use ins_models::earth::{meridian_radius, prime_vertical_radius};
use nalgebra::Vector3;

use crate::io::kfgins_nav::NavRecord;
use crate::io::raw_convert::euler_zyx_dcm;

/// Geodetic position \[rad, rad, m\] with the record's velocity, at the record's time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntennaEpoch {
    /// GPS seconds of week \[s\].
    pub time: f64,
    /// Latitude \[rad\].
    pub latitude: f64,
    /// Longitude \[rad\].
    pub longitude: f64,
    /// Ellipsoidal height \[m\].
    pub height: f64,
    /// Velocity north/east/down of the IMU \[m/s\] (the lever-arm rotation term is not added,
    /// as in the peer evaluation).
    pub velocity_ned: Vector3<f64>,
}

/// Antenna position of a navigation record: the lever arm `l^b` (body = vehicle frame,
/// forward-right-down) is rotated into NED by `C_b^n = R_z(ψ) R_y(θ) R_x(φ)` of the record's
/// roll φ, pitch θ, yaw ψ, then added to the geodetic position with the curvilinear
/// conversion `δφ = δN/(M + h)`, `δλ = δE/((N + h) cos φ)`, `δh = −δD` (the
/// position-rate relations, notes eqs. (12)–(15) with (13) corrected, integrated over a small
/// displacement with the exact radii; first order, exact to well under a micrometre for a lever
/// arm of centimetres). `M` and
/// `N` are evaluated at the IMU latitude.
pub fn antenna_position(record: &NavRecord, lever_arm_body: &Vector3<f64>) -> AntennaEpoch {
    let latitude = record.latitude_deg.to_radians();
    let longitude = record.longitude_deg.to_radians();
    let h = record.height;
    let c_b_n = euler_zyx_dcm(
        record.roll_deg.to_radians(),
        record.pitch_deg.to_radians(),
        record.yaw_deg.to_radians(),
    );
    let d_ned = c_b_n * lever_arm_body;
    let m = meridian_radius(latitude);
    let n = prime_vertical_radius(latitude);
    AntennaEpoch {
        time: record.time,
        latitude: latitude + d_ned.x / (m + h),
        longitude: longitude + d_ned.y / ((n + h) * latitude.cos()),
        height: h - d_ned.z,
        velocity_ned: record.velocity_ned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(yaw: f64) -> NavRecord {
        NavRecord {
            week: 0,
            time: 0.0,
            latitude_deg: 40.0,
            longitude_deg: -105.0,
            height: 1600.0,
            velocity_north: 0.0,
            velocity_east: 0.0,
            velocity_down: 0.0,
            roll_deg: 0.0,
            pitch_deg: 0.0,
            yaw_deg: yaw,
        }
    }

    /// Independent oracle: the ECEF distance between IMU and antenna equals the lever-arm
    /// length, and heading 90° turns a rightward lever arm to the south.
    #[test]
    fn lever_arm_rotates_with_heading() {
        let lever = Vector3::new(0.0, -0.05, 0.0);
        let r = record(90.0);
        let a = antenna_position(&r, &lever);
        let imu = ins_models::earth::geodetic_to_ecef(
            40_f64.to_radians(),
            (-105_f64).to_radians(),
            1600.0,
        );
        let ant = ins_models::earth::geodetic_to_ecef(a.latitude, a.longitude, a.height);
        assert!(((ant - imu).norm() - 0.05).abs() < 1e-6);
        // Heading east: the vehicle's left (−y) points north.
        assert!(a.latitude > 40_f64.to_radians());
        assert!((a.longitude - (-105_f64).to_radians()).abs() < 1e-12);
        let north =
            (a.latitude - 40_f64.to_radians()) * (meridian_radius(40_f64.to_radians()) + 1600.0);
        assert!((north - 0.05).abs() < 1e-9);
    }

    /// The curvilinear conversion above is the position-rate relation of the notes, eqs.
    /// (12)–(15), integrated over a small displacement. Check the notes' first-order forms
    /// against the exact WGS-84 radii, and record the erratum in (13): the east transport
    /// rate is driven by the *north* velocity, `ρ_E = −(v_N/R_e)[1 − h/R_e − e(1 − 3cos²φ)]`;
    /// as printed (with `v_e`) a northward drive would give no latitude rate at all.
    #[test]
    fn notes_position_rate_equations_and_erratum_13() {
        let (lat, h) = (40_f64.to_radians(), 1600.0);
        let (r_e, e) = (
            ins_models::earth::SEMI_MAJOR_AXIS,
            ins_models::earth::FLATTENING,
        );
        let (v_n, v_e) = (10.0, 3.0);
        // Exact: φ̇ = v_N/(M + h), λ̇ = v_E/((N + h) cos φ).
        let lat_rate = v_n / (meridian_radius(lat) + h);
        // (13) corrected, then (14): φ̇ = −ρ_E.
        let rho_e = -(v_n / r_e) * (1.0 - h / r_e - e * (1.0 - 3.0 * lat.cos().powi(2)));
        assert!(
            ((-rho_e) - lat_rate).abs() < 2e-5 * lat_rate,
            "{} {}",
            -rho_e,
            lat_rate
        );
        // (13) as printed, with v_e: the latitude rate comes out 70 % wrong (3 m/s instead of 10).
        let rho_e_printed = -(v_e / r_e) * (1.0 - h / r_e - e * (1.0 - 3.0 * lat.cos().powi(2)));
        assert!(((-rho_e_printed) - lat_rate).abs() > 0.5 * lat_rate);
        // (12) and (15): λ̇ = ρ_N sec φ with ρ_N = (v_E/R_e)[1 − h/R_e − e sin²φ].
        let lon_rate = v_e / ((prime_vertical_radius(lat) + h) * lat.cos());
        let rho_n = (v_e / r_e) * (1.0 - h / r_e - e * lat.sin().powi(2));
        assert!((rho_n / lat.cos() - lon_rate).abs() < 2e-5 * lon_rate);
    }
}
