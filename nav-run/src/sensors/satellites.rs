//! Tightly coupled GNSS: every tracked satellite's pseudorange and pseudorange rate, one
//! scalar update each gated by χ² with one degree of freedom (Groves 2013, §14.3.2 and
//! §14.4), with the receiver clock's bias and drift appended as states.
//!
//! Unlike the loosely coupled [`GnssPositionSensor`](super::GnssPositionSensor), which
//! needs a position fix (four or more satellites) before it can update, every tracked
//! satellite contributes, so with two or three satellites the position error stays bounded
//! along their lines of sight.

use aiding_models::pseudorange_simulator::SatelliteObservation;
use aiding_models::{
    AppendedDynamics, Constellation, Pseudorange, PseudorangeRate, Receiver, ReceiverClock,
};
use ins_models::mechanization::ImuIncrement;
use nalgebra::{DMatrix, SVector, Vector2, Vector3};
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::gate;

/// One epoch of pseudoranges and rates.
#[derive(Debug, Clone, PartialEq)]
pub struct SatelliteEpoch {
    /// GPS seconds of week.
    pub time: f64,
    /// The tracked satellites.
    pub observations: Vec<SatelliteObservation>,
}

impl Timed for SatelliteEpoch {
    fn time(&self) -> f64 {
        self.time
    }
}

/// The receiver clock and the measurement noise of a tightly coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct ClockSettings {
    /// The receiver oscillator (its h₀, h₋₂).
    pub clock: ReceiverClock,
    /// Initial clock bias \[m\] and drift \[m/s\] estimates.
    pub initial: Vector2<f64>,
    /// Their standard deviations.
    pub initial_sigma: Vector2<f64>,
    /// Pseudorange standard deviation \[m\].
    pub sigma_pseudorange: f64,
    /// Pseudorange-rate standard deviation \[m/s\].
    pub sigma_pseudorange_rate: f64,
    /// Antenna lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// χ² gate probability of each scalar update (`None`: no gate).
    pub gate_probability: Option<f64>,
}

/// The tightly coupled GNSS sensor: the satellites' orbits, the clock, the epochs.
#[derive(Debug)]
pub struct SatelliteSensor<'s> {
    readings: Readings<'s, SatelliteEpoch>,
    settings: ClockSettings,
    constellation: Constellation,
}

impl<'s> SatelliteSensor<'s> {
    /// A sensor of these epochs; the satellite positions come from `constellation` by the
    /// light-time equation from the INS antenna position (unknown satellites are skipped).
    pub fn new(
        readings: Readings<'s, SatelliteEpoch>,
        settings: ClockSettings,
        constellation: Constellation,
    ) -> Self {
        Self {
            readings,
            settings,
            constellation,
        }
    }
}

impl Sensor for SatelliteSensor<'_> {
    fn name(&self) -> &'static str {
        "satellites"
    }

    fn outcome_names(&self) -> Vec<&'static str> {
        vec!["pseudorange", "pseudorange_rate"]
    }

    fn appended(&self) -> Appended {
        let c = &self.settings;
        let f = c.clock.dynamics_matrix();
        let q = c.clock.noise_density();
        Appended {
            names: vec!["clock_bias".into(), "clock_drift".into()],
            dynamics: AppendedDynamics::new(
                DMatrix::from_fn(2, 2, |i, j| f[(i, j)]),
                DMatrix::from_fn(2, 2, |i, j| q[(i, j)]),
            ),
            initial: vec![c.initial[0], c.initial[1]],
            sigma: vec![c.initial_sigma[0], c.initial_sigma[1]],
        }
    }

    fn is_gnss(&self) -> bool {
        true
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }

    /// The clock estimate runs with its drift, `b̂ ← b̂ + d̂ Δt`.
    fn advance(&mut self, imu: &ImuIncrement, clock: &mut [f64]) {
        clock[0] += clock[1] * imu.dt;
    }
}

impl<const A: usize> Fuse<A> for SatelliteSensor<'_> {
    /// Every satellite's pseudorange, then every rate.
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(epoch) = self.readings.take()? else {
            return Ok(());
        };
        let c = &self.settings;
        let g = gate(c.gate_probability);
        for ranges in [true, false] {
            for obs in &epoch.observations {
                let nav = fusion.navigation();
                let (lat, lon, _) = nav.lat_lon_wander();
                let x = fusion.estimates();
                let rx = Receiver {
                    ins_geodetic: Vector3::new(lat, lon, nav.h),
                    ins_velocity_enu: nav.v_l,
                    c_b_l: nav.c_b_l,
                    omega_ib_b: fusion.angular_rate(),
                    lever_arm_b: c.lever_arm_b,
                    clock: Vector2::new(x[0], x[1]),
                    clock_model: c.clock,
                    index: fusion.index(),
                    clock_index: fusion.first_state(),
                };
                let r_a = rx.antenna_position(&SVector::<f64, A>::zeros());
                let Some(satellite) =
                    self.constellation
                        .transmission(obs.satellite, fusion.time(), &r_a)
                else {
                    continue;
                };
                if ranges {
                    let aid = Pseudorange {
                        receiver: rx,
                        satellite,
                        pseudorange: obs.pseudorange,
                        sigma: c.sigma_pseudorange,
                    };
                    fusion.fuse::<_, 1>(&aid, g)?;
                } else {
                    let aid = PseudorangeRate {
                        receiver: rx,
                        satellite,
                        rate: obs.pseudorange_rate,
                        sigma: c.sigma_pseudorange_rate,
                    };
                    fusion.fuse::<_, 1>(&aid, g)?;
                }
            }
        }
        Ok(())
    }
}
