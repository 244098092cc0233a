//! Errors of a streamed solution at the reference epochs, per axis, with the solution's
//! standard deviations: the data of the error plots.
//!
//! Like the evaluation protocol ([`nav_engine::evaluate`]), the compared point is the antenna
//! (the lever arm rotated by the attitude, [`antenna_position`]) and the solution is
//! interpolated linearly in time to each reference epoch; the errors are resolved north,
//! east, down, `δN = (φ_a − φ_r)(M_r + h_r)`, `δE = (λ_a − λ_r)(N_r + h_r) cos φ_r`,
//! `δD = −(h_a − h_r)`. Only the reference epochs are kept, so memory follows the reference
//! (4 Hz), not the solution (IMU rate).

use ins_models::earth::{meridian_radius, prime_vertical_radius};
use nalgebra::Vector3;
use nav_engine::evaluate::ReferenceEpoch;
use nav_engine::evaluate::antenna::antenna_position;
use nav_engine::io::kfgins_nav::NavRecord;

/// One solution epoch with its standard deviations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionPoint {
    /// Position, velocity, attitude (the KF-GINS navigation record).
    pub nav: NavRecord,
    /// Position standard deviation north, east, down \[m\].
    pub sd_position_ned: Vector3<f64>,
    /// Velocity standard deviation north, east, down \[m/s\].
    pub sd_velocity_ned: Vector3<f64>,
}

/// The errors at the reference epochs inside the solution's span (column per quantity).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReferenceErrors {
    /// Reference times \[s\].
    pub time: Vec<f64>,
    /// Antenna position error north, east, down \[m\].
    pub position: [Vec<f64>; 3],
    /// Position standard deviation north, east, down \[m\] (interpolated).
    pub position_sd: [Vec<f64>; 3],
    /// Velocity error north, east, down \[m/s\] (NaN where the reference has no velocity).
    pub velocity: [Vec<f64>; 3],
    /// Velocity standard deviation \[m/s\].
    pub velocity_sd: [Vec<f64>; 3],
    /// Reference east, north \[m\] from the first reference epoch (for the track).
    pub reference_en: [Vec<f64>; 2],
    /// Solution (antenna) east, north \[m\] from the same origin.
    pub solution_en: [Vec<f64>; 2],
}

/// Accumulates [`ReferenceErrors`] from solution epochs in time order.
#[derive(Debug, Clone)]
pub struct ReferenceErrorCollector {
    reference: Vec<ReferenceEpoch>,
    next: usize,
    lever_arm: Vector3<f64>,
    previous: Option<(f64, Vector3<f64>, SolutionPoint)>,
    errors: ReferenceErrors,
}

impl ReferenceErrorCollector {
    /// A collector against `reference` (time-ordered), antenna at `lever_arm` (body FRD).
    pub fn new(reference: Vec<ReferenceEpoch>, lever_arm: Vector3<f64>) -> Self {
        Self {
            reference,
            next: 0,
            lever_arm,
            previous: None,
            errors: ReferenceErrors::default(),
        }
    }

    /// Feeds the next solution epoch.
    pub fn push(&mut self, point: &SolutionPoint) {
        let a = antenna_position(&point.nav, &self.lever_arm);
        let current = (
            a.time,
            Vector3::new(a.latitude, a.longitude, a.height),
            *point,
        );
        let Some(previous) = self.previous.replace(current) else {
            // reference epochs before the solution starts are skipped
            while self
                .reference
                .get(self.next)
                .is_some_and(|r| r.time < a.time)
            {
                self.next += 1;
            }
            return;
        };
        while let Some(r) = self.reference.get(self.next).filter(|r| r.time <= a.time) {
            self.next += 1;
            let (t0, p0, s0) = &previous;
            let (t1, p1, s1) = &current;
            let u = if t1 > t0 {
                (r.time - t0) / (t1 - t0)
            } else {
                0.0
            };
            let lerp3 = |x: Vector3<f64>, y: Vector3<f64>| x + (y - x) * u;
            let p = lerp3(*p0, *p1);
            let v = lerp3(velocity(&s0.nav), velocity(&s1.nav));
            let sp = lerp3(s0.sd_position_ned, s1.sd_position_ned);
            let sv = lerp3(s0.sd_velocity_ned, s1.sd_velocity_ned);
            let e = &mut self.errors;
            let (m, n) = (
                meridian_radius(r.latitude),
                prime_vertical_radius(r.latitude),
            );
            let d = Vector3::new(
                (p.x - r.latitude) * (m + r.height),
                (p.y - r.longitude) * (n + r.height) * r.latitude.cos(),
                -(p.z - r.height),
            );
            let origin = &self.reference[0];
            let en = |lat: f64, lon: f64| {
                [
                    (lon - origin.longitude) * (n + r.height) * r.latitude.cos(),
                    (lat - origin.latitude) * (m + r.height),
                ]
            };
            e.time.push(r.time);
            let dv = r
                .velocity_ned
                .map_or(Vector3::repeat(f64::NAN), |rv| v - rv);
            for i in 0..3 {
                e.position[i].push(d[i]);
                e.position_sd[i].push(sp[i]);
                e.velocity[i].push(dv[i]);
                e.velocity_sd[i].push(sv[i]);
            }
            let [re, rn] = en(r.latitude, r.longitude);
            let [se, sn] = en(p.x, p.y);
            e.reference_en[0].push(re);
            e.reference_en[1].push(rn);
            e.solution_en[0].push(se);
            e.solution_en[1].push(sn);
        }
    }

    /// The errors collected.
    pub fn finish(self) -> ReferenceErrors {
        self.errors
    }
}

fn velocity(nav: &NavRecord) -> Vector3<f64> {
    Vector3::new(nav.velocity_north, nav.velocity_east, nav.velocity_down)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(time: f64, lat_deg: f64, v_north: f64) -> SolutionPoint {
        SolutionPoint {
            nav: NavRecord {
                week: 0,
                time,
                latitude_deg: lat_deg,
                longitude_deg: -105.0,
                height: 1600.0,
                velocity_north: v_north,
                velocity_east: 0.0,
                velocity_down: 0.0,
                roll_deg: 0.0,
                pitch_deg: 0.0,
                yaw_deg: 0.0,
            },
            sd_position_ned: Vector3::new(0.1, 0.2, 0.3) * time,
            sd_velocity_ned: Vector3::repeat(0.01),
        }
    }

    #[test]
    fn a_north_offset_and_interpolation_are_recovered() {
        let lat = 40.0_f64.to_radians();
        let m = meridian_radius(lat);
        // reference at 40 deg; the solution 1 m north of it, at t = 1 and 2
        let dlat = (1.0 / (m + 1600.0)).to_degrees();
        let reference: Vec<ReferenceEpoch> = [0.5, 1.25, 1.5, 2.0, 3.0]
            .iter()
            .map(|&t| ReferenceEpoch {
                time: t,
                latitude: lat,
                longitude: (-105.0_f64).to_radians(),
                height: 1600.0,
                velocity_ned: Some(Vector3::new(1.0, 0.0, 0.0)),
            })
            .collect();
        let mut c = ReferenceErrorCollector::new(reference, Vector3::zeros());
        c.push(&point(1.0, 40.0 + dlat, 1.0));
        c.push(&point(2.0, 40.0 + dlat, 3.0));
        let e = c.finish();
        // 0.5 precedes the solution, 3.0 follows it
        assert_eq!(e.time, vec![1.25, 1.5, 2.0]);
        for i in 0..3 {
            assert!(
                (e.position[0][i] - 1.0).abs() < 1e-6,
                "{}",
                e.position[0][i]
            );
            assert!(e.position[1][i].abs() < 1e-9 && e.position[2][i].abs() < 1e-9);
        }
        // interpolated velocity error 1 + 2u - 1 and sigma 0.1 t
        assert!((e.velocity[0][0] - 0.5).abs() < 1e-12);
        assert!((e.position_sd[0][1] - 0.15).abs() < 1e-12);
        assert!((e.solution_en[1][0] - 1.0).abs() < 1e-6);
    }
}
