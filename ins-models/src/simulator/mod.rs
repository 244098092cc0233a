//! Trajectory and IMU simulator: trajectories from segments or waypoints, the truth along them, ideal
//! IMU increments by inverse mechanization, instrument errors injected from the presets,
//! and seeded Monte Carlo of free-inertial runs. A scenario is data
//! ([`Scenario`], deserialized from TOML).

mod scenario;
mod trajectory;
mod truth;
mod waypoints;

#[cfg(test)]
mod tests;

pub use scenario::{ImuSpec, RunSummary, Scenario, free_inertial_run, monte_carlo, rms_horizontal};
pub use trajectory::{InitialState, Profile, STANDARD_GRAVITY, Segment, Trajectory};
pub use truth::{ImuSimulator, TruthSample};
pub use waypoints::{Waypoint, WaypointOptions};
