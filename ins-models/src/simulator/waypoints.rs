//! Trajectories through waypoints: each leg is a smooth transition (turn toward the
//! waypoint and change to the leg's speed together), a climb/descent pair to the
//! waypoint's height, and a straight cruise, all from the raised-cosine [`Segment`]s, so
//! the truth attitude stays consistent (coordinated-turn bank, pitch = flight path) and the
//! rates stay smooth at every join.
//!
//! The heading change, the climb angle and the cruise time of each leg are found by
//! shooting: the leg's position is integrated (the same RK4 as the truth, 1-s steps) and
//! the miss at the waypoint (along track, cross track, height) is driven below
//! [`WaypointOptions::tolerance_m`] by Newton steps on these three unknowns. The
//! straight part flies a constant true heading (a rhumb line).

use super::trajectory::{InitialState, Segment, Trajectory};
use super::truth::ImuSimulator;
use crate::earth::{c_enu_to_ecef, geodetic_to_ecef};
use crate::error::{InsError, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A point to fly through, and the speed to reach it with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Geodetic latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height_m: f64,
    /// Speed on the leg that ends here \[m/s\] (> 0).
    pub speed_m_s: f64,
}

/// How the legs are flown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaypointOptions {
    /// Mean turn rate of the transitions \[deg/s\] (standard rate: 3).
    pub turn_rate_deg_s: f64,
    /// Mean along-track acceleration of the transitions \[m/s²\].
    pub acceleration_m_s2: f64,
    /// Duration of each half of a climb or descent \[s\].
    pub climb_time_s: f64,
    /// Shortest transition \[s\].
    pub min_transition_s: f64,
    /// How close the truth must pass each waypoint \[m\].
    pub tolerance_m: f64,
}

impl Default for WaypointOptions {
    fn default() -> Self {
        Self {
            turn_rate_deg_s: 3.0,
            acceleration_m_s2: 1.0,
            climb_time_s: 20.0,
            min_transition_s: 10.0,
            tolerance_m: 0.01,
        }
    }
}

fn bad(what: String, reason: &str) -> InsError {
    InsError::InvalidParameter {
        what,
        reason: reason.into(),
    }
}

/// Position of `p` relative to `w` in ENU at `w` \[m\].
fn enu_offset(p: (f64, f64, f64), w: &Waypoint) -> Vector3<f64> {
    let (lat, lon) = (w.lat_deg.to_radians(), w.lon_deg.to_radians());
    let rw = geodetic_to_ecef(lat, lon, w.height_m);
    c_enu_to_ecef(lat, lon).transpose() * (geodetic_to_ecef(p.0, p.1, p.2) - rw)
}

/// Where a leg flown from `start` with `segments` ends: (lat, lon, h).
fn fly(start: InitialState, segments: &[Segment]) -> Result<(f64, f64, f64)> {
    let traj = Trajectory::new(start, segments)?;
    let steps = traj.duration().ceil().max(1.0);
    let dt = traj.duration() / steps;
    let mut sim = ImuSimulator::new(traj, dt, 1)?;
    for _ in 0..sim.len() {
        sim.advance();
    }
    let t = sim.truth();
    Ok((t.lat, t.lon, t.h))
}

struct Leg {
    climbing: bool,
    transition: f64,
    heading_change: f64,
    climb: f64,
    cruise: f64,
}

impl Leg {
    fn segments(&self, speed_change: f64, climb_time: f64) -> Vec<Segment> {
        let mut s = vec![Segment::Transition {
            duration_s: self.transition,
            speed_change_m_s: speed_change,
            heading_change_deg: self.heading_change.to_degrees(),
            flight_path_change_deg: 0.0,
        }];
        if self.climbing {
            for sign in [1.0, -1.0] {
                s.push(Segment::Climb {
                    duration_s: climb_time,
                    flight_path_change_deg: sign * self.climb.to_degrees(),
                });
            }
        }
        s.push(Segment::Cruise {
            duration_s: self.cruise,
        });
        s
    }
}

impl Trajectory {
    /// A trajectory from `initial` through `waypoints` in order (see the module doc).
    ///
    /// Errors: a waypoint with a non-positive speed or a latitude beyond ±89°, a leg too
    /// short for its transition and climb, or a leg whose shooting does not converge.
    pub fn from_waypoints(
        initial: InitialState,
        waypoints: &[Waypoint],
        options: &WaypointOptions,
    ) -> Result<Self> {
        if !(options.turn_rate_deg_s > 0.0
            && options.acceleration_m_s2 > 0.0
            && options.climb_time_s > 0.0
            && options.min_transition_s > 0.0
            && options.tolerance_m > 0.0)
        {
            return Err(bad("waypoint options".into(), "all must be positive"));
        }
        let mut start = initial;
        start.flight_path_deg = 0.0;
        if initial.flight_path_deg != 0.0 {
            return Err(bad(
                "initial flight path".into(),
                "must be 0 for a waypoint trajectory",
            ));
        }
        let mut segments = Vec::new();
        let mut times = Vec::with_capacity(waypoints.len());
        let mut t = 0.0;
        for (i, w) in waypoints.iter().enumerate() {
            let what = || format!("waypoint {i}");
            if !(w.speed_m_s > 0.0 && w.speed_m_s.is_finite()) {
                return Err(bad(what(), "speed must be positive"));
            }
            if !(w.lat_deg.abs() <= 89.0 && w.lon_deg.is_finite() && w.height_m.is_finite()) {
                return Err(bad(what(), "latitude must be inside ±89°, all finite"));
            }
            let here = (
                start.lat_deg.to_radians(),
                start.lon_deg.to_radians(),
                start.height_m,
            );
            let d = -enu_offset(here, w); // waypoint relative to the start, ENU at w
            let distance = d.xy().norm();
            let heading0 = start.heading_deg.to_radians();
            let mut turn = (d[0].atan2(d[1]) - heading0 + PI).rem_euclid(2.0 * PI) - PI;
            let speed_change = w.speed_m_s - start.speed_m_s;
            let transition = (turn.abs().to_degrees() / options.turn_rate_deg_s)
                .max(speed_change.abs() / options.acceleration_m_s2)
                .max(options.min_transition_s);
            let climb_time = options.climb_time_s;
            let mean_speed = 0.5 * (start.speed_m_s + w.speed_m_s);
            // flight path 0 holds the height exactly: climb only if the height changes
            let dh = w.height_m - start.height_m;
            let climbing = dh != 0.0;
            let mut leg = Leg {
                climbing,
                transition,
                heading_change: turn,
                climb: if climbing {
                    dh / (w.speed_m_s * climb_time)
                } else {
                    0.0
                },
                cruise: (distance - mean_speed * transition) / w.speed_m_s
                    - if climbing { 2.0 * climb_time } else { 0.0 },
            };
            let mut converged = false;
            for _ in 0..40 {
                if leg.cruise.is_nan() || leg.cruise <= 0.0 {
                    return Err(bad(what(), "too close for the transition and climb"));
                }
                if leg.climb.abs() > 0.5 {
                    return Err(bad(what(), "climb steeper than 0.5 rad; lengthen the leg"));
                }
                let end = fly(start, &leg.segments(speed_change, climb_time))?;
                let miss = enu_offset(end, w);
                if miss.norm() < options.tolerance_m {
                    converged = true;
                    break;
                }
                let psi = heading0 + leg.heading_change;
                let along = Vector3::new(psi.sin(), psi.cos(), 0.0);
                let right = Vector3::new(psi.cos(), -psi.sin(), 0.0);
                // the straight part after the transition: climbs and cruise
                let straight = leg.cruise + if climbing { 2.0 * climb_time } else { 0.0 };
                let run = (w.speed_m_s * straight).max(1.0);
                leg.cruise -= miss.dot(&along) / w.speed_m_s;
                leg.heading_change -= miss.dot(&right) / run;
                if climbing {
                    leg.climb -= miss[2] / (w.speed_m_s * climb_time);
                }
            }
            if !converged {
                return Err(bad(what(), "the leg's shooting did not converge"));
            }
            turn = leg.heading_change;
            let leg_segments = leg.segments(speed_change, climb_time);
            let leg_time: f64 = Trajectory::new(start, &leg_segments)?.duration();
            t += leg_time;
            times.push(t);
            let end = fly(start, &leg_segments)?;
            segments.extend(leg_segments);
            start = InitialState {
                lat_deg: end.0.to_degrees(),
                lon_deg: end.1.to_degrees(),
                height_m: end.2,
                speed_m_s: w.speed_m_s,
                heading_deg: start.heading_deg + turn.to_degrees(),
                flight_path_deg: 0.0,
            };
        }
        let mut traj = Trajectory::new(initial, &segments)?;
        traj.waypoint_times = times;
        Ok(traj)
    }
}
