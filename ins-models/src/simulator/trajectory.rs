//! Trajectories from segments: static, cruise, accelerate, turn, climb.
//!
//! The vehicle's speed `s`, true heading `ψ` and flight-path angle `γ` change inside a
//! segment along a raised-cosine rate profile: for a change `Δ` over duration `T`,
//! `rate(τ) = (Δ/T)(1 − cos(2πτ/T))`, so every rate and its derivative are zero at both ends
//! of every segment and the joins are smooth (C¹ rates, C² values) whatever the sequence.
//! Attitude: yaw = heading, pitch = flight-path angle (no angle of attack), roll = the
//! coordinated-turn bank `atan(s ψ̇ / g₀)`.

use crate::error::{InsError, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Standard gravity for the coordinated-turn bank angle \[m/s²\].
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// One piece of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Segment {
    /// At rest (the speed must be zero when the segment starts).
    Static {
        /// Duration \[s\].
        duration_s: f64,
    },
    /// Straight, constant speed and flight-path angle.
    Cruise {
        /// Duration \[s\].
        duration_s: f64,
    },
    /// Along-track speed change.
    Accelerate {
        /// Duration \[s\].
        duration_s: f64,
        /// Speed change \[m/s\] (negative: decelerate).
        speed_change_m_s: f64,
    },
    /// Coordinated turn (banked by `atan(s ψ̇/g₀)`).
    Turn {
        /// Duration \[s\].
        duration_s: f64,
        /// Heading change \[deg\] (positive: to the right, clockwise from above).
        heading_change_deg: f64,
    },
    /// Flight-path-angle change (pitch up: positive).
    Climb {
        /// Duration \[s\].
        duration_s: f64,
        /// Flight-path-angle change \[deg\].
        flight_path_change_deg: f64,
    },
    /// Speed, heading and flight-path angle changed together (each along its own raised
    /// cosine over the same duration): the transition the waypoint legs are built from.
    Transition {
        /// Duration \[s\].
        duration_s: f64,
        /// Speed change \[m/s\].
        #[serde(default)]
        speed_change_m_s: f64,
        /// Heading change \[deg\] (positive: to the right).
        #[serde(default)]
        heading_change_deg: f64,
        /// Flight-path-angle change \[deg\].
        #[serde(default)]
        flight_path_change_deg: f64,
    },
}

impl Segment {
    fn duration(&self) -> f64 {
        match *self {
            Segment::Static { duration_s }
            | Segment::Cruise { duration_s }
            | Segment::Accelerate { duration_s, .. }
            | Segment::Turn { duration_s, .. }
            | Segment::Climb { duration_s, .. }
            | Segment::Transition { duration_s, .. } => duration_s,
        }
    }
    /// (Δspeed, Δheading \[rad\], Δflight-path \[rad\]).
    fn changes(&self) -> [f64; 3] {
        match *self {
            Segment::Static { .. } | Segment::Cruise { .. } => [0.0; 3],
            Segment::Accelerate {
                speed_change_m_s, ..
            } => [speed_change_m_s, 0.0, 0.0],
            Segment::Turn {
                heading_change_deg, ..
            } => [0.0, heading_change_deg.to_radians(), 0.0],
            Segment::Climb {
                flight_path_change_deg,
                ..
            } => [0.0, 0.0, flight_path_change_deg.to_radians()],
            Segment::Transition {
                speed_change_m_s,
                heading_change_deg,
                flight_path_change_deg,
                ..
            } => [
                speed_change_m_s,
                heading_change_deg.to_radians(),
                flight_path_change_deg.to_radians(),
            ],
        }
    }
}

/// Where and how the trajectory starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// Geodetic latitude \[deg\].
    pub lat_deg: f64,
    /// Longitude \[deg\].
    pub lon_deg: f64,
    /// Ellipsoidal height \[m\].
    pub height_m: f64,
    /// Speed \[m/s\].
    #[serde(default)]
    pub speed_m_s: f64,
    /// True heading \[deg\], clockwise from north.
    #[serde(default)]
    pub heading_deg: f64,
    /// Flight-path angle \[deg\].
    #[serde(default)]
    pub flight_path_deg: f64,
}

/// Speed, heading and flight-path angle with their rates at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Profile {
    /// Speed \[m/s\], its rate and second derivative.
    pub speed: [f64; 3],
    /// Heading \[rad\], rate, second derivative.
    pub heading: [f64; 3],
    /// Flight-path angle \[rad\], rate, second derivative.
    pub flight_path: [f64; 3],
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Compiled {
    t0: f64,
    duration: f64,
    start: [f64; 3],
    change: [f64; 3],
}

/// A validated sequence of segments.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The start.
    pub initial: InitialState,
    segments: Vec<Compiled>,
    total: f64,
    /// Times at which the waypoints of [`Trajectory::from_waypoints`] are reached.
    pub(super) waypoint_times: Vec<f64>,
}

/// `(value offset, rate, rate derivative)` of the raised-cosine profile.
fn raised_cosine(delta: f64, duration: f64, tau: f64) -> [f64; 3] {
    let w = 2.0 * PI / duration;
    [
        delta * (tau / duration - (w * tau).sin() / (2.0 * PI)),
        delta / duration * (1.0 - (w * tau).cos()),
        delta / duration * w * (w * tau).sin(),
    ]
}

impl Trajectory {
    /// Validates and compiles the segments.
    pub fn new(initial: InitialState, segments: &[Segment]) -> Result<Self> {
        let bad = |what: String, reason: &str| InsError::InvalidParameter {
            what,
            reason: reason.into(),
        };
        if !(initial.lat_deg.abs() < 90.0 && initial.lon_deg.is_finite()) {
            return Err(bad("initial latitude".into(), "must be inside (−90°, 90°)"));
        }
        if !(initial.height_m.is_finite() && initial.speed_m_s >= 0.0) {
            return Err(bad(
                "initial state".into(),
                "height must be finite, speed ≥ 0",
            ));
        }
        let mut value = [
            initial.speed_m_s,
            initial.heading_deg.to_radians(),
            initial.flight_path_deg.to_radians(),
        ];
        let mut t0 = 0.0;
        let mut compiled = Vec::with_capacity(segments.len());
        for (i, s) in segments.iter().enumerate() {
            let d = s.duration();
            if !(d > 0.0 && d.is_finite()) {
                return Err(bad(format!("segment {i}"), "duration must be > 0"));
            }
            if matches!(s, Segment::Static { .. }) && value[0].abs() > 1e-9 {
                return Err(bad(
                    format!("segment {i} (static)"),
                    "the vehicle is moving when the static segment starts",
                ));
            }
            let change = s.changes();
            if change.iter().any(|c| !c.is_finite()) {
                return Err(bad(format!("segment {i}"), "changes must be finite"));
            }
            compiled.push(Compiled {
                t0,
                duration: d,
                start: value,
                change,
            });
            for k in 0..3 {
                value[k] += change[k];
            }
            if value[0] < -1e-9 {
                return Err(bad(format!("segment {i}"), "speed would become negative"));
            }
            if value[2].abs() >= 0.5 * PI {
                return Err(bad(
                    format!("segment {i}"),
                    "flight-path angle must stay inside (−90°, 90°)",
                ));
            }
            t0 += d;
        }
        Ok(Self {
            initial,
            segments: compiled,
            total: t0,
            waypoint_times: Vec::new(),
        })
    }
    /// Times \[s\] at which the waypoints are reached (empty for a segment trajectory).
    pub fn waypoint_times(&self) -> &[f64] {
        &self.waypoint_times
    }
    /// Total duration \[s\].
    pub fn duration(&self) -> f64 {
        self.total
    }
    /// Speed, heading and flight path with their rates at time `t` (clamped to the
    /// trajectory's span; after the end the vehicle cruises on).
    pub fn profile(&self, t: f64) -> Profile {
        let start = [
            self.initial.speed_m_s,
            self.initial.heading_deg.to_radians(),
            self.initial.flight_path_deg.to_radians(),
        ];
        if self.segments.is_empty() {
            return Profile {
                speed: [start[0], 0.0, 0.0],
                heading: [start[1], 0.0, 0.0],
                flight_path: [start[2], 0.0, 0.0],
            };
        }
        // binary search for the segment containing t
        let idx = match self
            .segments
            .binary_search_by(|s| s.t0.partial_cmp(&t).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i,
            Err(0) => 0,
            Err(i) => i - 1,
        };
        let seg = &self.segments[idx];
        let tau = (t - seg.t0).clamp(0.0, seg.duration);
        let out: [[f64; 3]; 3] = std::array::from_fn(|k| {
            let r = raised_cosine(seg.change[k], seg.duration, tau);
            [seg.start[k] + r[0], r[1], r[2]]
        });
        let mut out = out;
        if t > self.total {
            for o in out.iter_mut() {
                o[1] = 0.0;
                o[2] = 0.0;
            }
        }
        Profile {
            speed: out[0],
            heading: out[1],
            flight_path: out[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn init() -> InitialState {
        InitialState {
            lat_deg: 30.0,
            lon_deg: 114.0,
            height_m: 20.0,
            speed_m_s: 0.0,
            heading_deg: 0.0,
            flight_path_deg: 0.0,
        }
    }

    #[test]
    fn segment_changes_are_reached_and_joins_are_smooth() {
        let segs = [
            Segment::Static { duration_s: 10.0 },
            Segment::Accelerate {
                duration_s: 20.0,
                speed_change_m_s: 50.0,
            },
            Segment::Turn {
                duration_s: 30.0,
                heading_change_deg: 90.0,
            },
            Segment::Climb {
                duration_s: 10.0,
                flight_path_change_deg: 5.0,
            },
        ];
        let tr = Trajectory::new(init(), &segs).unwrap();
        assert_eq!(tr.duration(), 70.0);
        let end = tr.profile(70.0);
        assert!((end.speed[0] - 50.0).abs() < 1e-12);
        assert!((end.heading[0] - 90f64.to_radians()).abs() < 1e-12);
        assert!((end.flight_path[0] - 5f64.to_radians()).abs() < 1e-12);
        // continuity of values and rates across the joins
        for &tj in &[10.0, 30.0, 60.0] {
            let a = tr.profile(tj - 1e-9);
            let b = tr.profile(tj + 1e-9);
            for k in 0..2 {
                assert!((a.speed[k] - b.speed[k]).abs() < 1e-6);
                assert!((a.heading[k] - b.heading[k]).abs() < 1e-6);
            }
        }
        // rates integrate to the values (finite-difference check mid-turn)
        let (p0, p1) = (tr.profile(44.999), tr.profile(45.001));
        let rate = (p1.heading[0] - p0.heading[0]) / 0.002;
        assert!((rate - tr.profile(45.0).heading[1]).abs() < 1e-6);
        let acc = (p1.heading[1] - p0.heading[1]) / 0.002;
        assert!((acc - tr.profile(45.0).heading[2]).abs() < 1e-6);
    }

    #[test]
    fn invalid_trajectories_are_rejected() {
        let mut moving = init();
        moving.speed_m_s = 10.0;
        assert!(Trajectory::new(moving, &[Segment::Static { duration_s: 1.0 }]).is_err());
        assert!(Trajectory::new(init(), &[Segment::Cruise { duration_s: -1.0 }]).is_err());
        assert!(
            Trajectory::new(
                init(),
                &[Segment::Accelerate {
                    duration_s: 1.0,
                    speed_change_m_s: -5.0
                }]
            )
            .is_err()
        );
    }
}
