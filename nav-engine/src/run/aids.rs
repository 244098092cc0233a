//! The sensors of a run from its configuration: their settings (unit conversions here)
//! and their readings files, in update order.

use super::config::{ClockPreset, Coupling, ErrorStateConfig, RunConfig};
use crate::engine::{AnySize, EngineError, Readings};
use crate::io::IoError;
use crate::io::aid_text::ColumnReader;
use crate::sensors::{
    BarometerReading, BarometerSensor, BarometerSettings, ClockSettings, DopplerReading,
    DopplerSensor, DopplerSettings, GnssPositionSensor, GnssPositionSettings, HeadingReading,
    HeadingSensor, HeadingSettings, NhcSensor, NhcSettings, PositionFix, SatelliteEpoch,
    SatelliteSensor, ZuptSensor, ZuptSettings,
};
use aiding_models::pseudorange_simulator::SatelliteObservation;
use aiding_models::{Constellation, ConstellationDesign, DopplerErrors, ReceiverClock};
use ins_models::attitude::rotation_matrix;
use ins_models::error_model::StochasticModel;
use nalgebra::{Vector2, Vector3};
use std::iter::Peekable;

/// Whether the run is tightly coupled.
pub fn is_tight(c: &RunConfig) -> bool {
    c.filter.coupling == Coupling::Tight
}

/// The clock settings of a tightly coupled run (the simulated GPS constellation of
/// [`Constellation::walker`]: no ephemeris is decoded).
pub fn clock_settings(c: &RunConfig) -> Result<Option<ClockSettings>, EngineError> {
    if !is_tight(c) {
        return Ok(None);
    }
    let Some(t) = &c.tight else {
        return Err(EngineError::Setting {
            what: "filter.coupling",
            reason: "\"tight\" needs a [tight] table (pseudoranges, clock)".into(),
        });
    };
    Ok(Some(ClockSettings {
        clock: match t.clock {
            ClockPreset::Tcxo => ReceiverClock::TCXO,
            ClockPreset::Ocxo => ReceiverClock::OCXO,
            ClockPreset::Rubidium => ReceiverClock::RUBIDIUM,
        },
        initial: Vector2::new(t.initial_clock[0], t.initial_clock[1]),
        initial_sigma: Vector2::new(t.initial_clock_sigma[0], t.initial_clock_sigma[1]),
        sigma_pseudorange: t.sigma_pseudorange,
        sigma_pseudorange_rate: t.sigma_pseudorange_rate,
        lever_arm_b: v3(c.filter.lever_arm),
        gate_probability: gate(c.filter.gate_probability),
    }))
}

/// The pseudorange epochs of the `[tight]` file: consecutive lines of one time grouped.
pub fn satellite_epochs(c: &RunConfig) -> Result<Readings<'static, SatelliteEpoch>, IoError> {
    let path = c
        .tight
        .as_ref()
        .map(|t| t.pseudoranges.clone())
        .unwrap_or_default();
    let r = ColumnReader::<4>::open(
        &path,
        ["time", "satellite", "pseudorange", "pseudorange_rate"],
        "4",
        false,
    )?;
    Ok(Readings::new(SatelliteEpochs {
        lines: r.peekable(),
        path,
    }))
}

/// Groups pseudorange lines by time.
struct SatelliteEpochs {
    lines: Peekable<ColumnReader<4>>,
    path: std::path::PathBuf,
}

impl Iterator for SatelliteEpochs {
    type Item = Result<SatelliteEpoch, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        let first = match self.lines.next()? {
            Ok(v) => v,
            Err(e) => return Some(Err(e)),
        };
        let time = first[0];
        let mut observations = Vec::new();
        let mut line = Some(first);
        while let Some(v) = line {
            if v[1] < 0.0 || v[1].fract() != 0.0 {
                return Some(Err(IoError::BadRecord {
                    path: self.path.clone(),
                    record: 0,
                    problem: format!("satellite number {} at {time} is not a whole number", v[1]),
                }));
            }
            observations.push(SatelliteObservation {
                satellite: v[1] as usize,
                pseudorange: v[2],
                pseudorange_rate: v[3],
            });
            line = match self.lines.peek() {
                Some(Ok(n)) if n[0] == time => self.lines.next().and_then(Result::ok),
                _ => None,
            };
        }
        Some(Ok(SatelliteEpoch { time, observations }))
    }
}

/// The model of a configured error state, its values multiplied by `scale` (unit change).
fn model(e: &ErrorStateConfig, scale: f64) -> StochasticModel {
    match e.correlation_time {
        Some(tau) => StochasticModel::GaussMarkov {
            sigma: e.sigma * scale,
            correlation_time: tau,
        },
        None => StochasticModel::RandomConstant,
    }
}

fn gate(p: Option<f64>) -> Option<f64> {
    p.filter(|&p| p > 0.0)
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The GNSS position settings of the `[filter]` table.
pub fn gnss_position_settings(c: &RunConfig) -> GnssPositionSettings {
    let f = &c.filter;
    GnssPositionSettings {
        lever_arm_b: v3(f.lever_arm),
        gate_probability: gate(f.gate_probability),
        gate_nis: f.gate_nis,
        gate_reopen_after: f.gate_reopen_after,
        sigma_scale: f.gnss_sigma_scale,
        sigma_floor: f.gnss_sigma_floor,
    }
}

/// The Doppler sensor's settings.
fn doppler_settings(d: &super::config::DopplerConfig) -> DopplerSettings {
    let deg = 1f64.to_radians();
    DopplerSettings {
        lever_arm_b: v3(d.lever_arm),
        c_b_s: rotation_matrix(&(-v3(d.mounting_deg) * deg)),
        sigma: v3(d.sigma),
        scale_factors: d.scale_factors,
        errors: DopplerErrors {
            bias: model(&d.bias, 1.0),
            scale_factor: model(&d.scale_factor, 1.0),
            boresight: model(&d.boresight_deg, deg),
        },
        initial_sigma: Vector3::new(
            d.bias.sigma,
            d.scale_factor.sigma,
            d.boresight_deg.sigma * deg,
        ),
        gate_probability: gate(d.gate_probability),
    }
}

/// The sensors of a run, in the order they update at equal times: GNSS (the position
/// fixes `gnss`, or the pseudoranges of `[tight]` on the simulated GPS constellation of
/// [`Constellation::walker`]: no ephemeris is decoded), the Doppler sensor, the barometer
/// and the heading sensor with their readings files (formats in [`crate::io::aid_text`]),
/// then the non-holonomic constraint and the zero-velocity update.
pub fn sensors<'s>(
    c: &RunConfig,
    gnss: Readings<'s, PositionFix>,
) -> Result<Vec<Box<dyn AnySize + 's>>, EngineError> {
    let mut list: Vec<Box<dyn AnySize + 's>> = Vec::new();
    match clock_settings(c)? {
        Some(clock) => list.push(Box::new(SatelliteSensor::new(
            satellite_epochs(c)?,
            clock,
            Constellation::walker(&ConstellationDesign::GPS),
        ))),
        None => list.push(Box::new(GnssPositionSensor::new(
            gnss,
            gnss_position_settings(c),
        ))),
    }
    if let Some(d) = &c.doppler {
        let r = ColumnReader::<4>::open(&d.file, ["time", "v_x", "v_y", "v_z"], "4", true)?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| DopplerReading {
                time: v[0],
                velocity_s: Vector3::new(v[1], v[2], v[3]),
            })
        }));
        list.push(Box::new(DopplerSensor::new(readings, doppler_settings(d))));
    }
    if let Some(b) = &c.barometer {
        let r = ColumnReader::<2>::open(&b.file, ["time", "height"], "2", true)?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| BarometerReading {
                time: v[0],
                height: v[1],
            })
        }));
        let settings = BarometerSettings {
            lever_arm_b: v3(b.lever_arm),
            sigma: b.sigma,
            bias: model(&b.bias, 1.0),
            initial_sigma: b.bias.sigma,
            gate_probability: gate(b.gate_probability),
        };
        list.push(Box::new(BarometerSensor::new(readings, settings)));
    }
    if let Some(h) = &c.heading {
        let r = ColumnReader::<2>::open(&h.file, ["time", "heading_deg"], "2", true)?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| HeadingReading {
                time: v[0],
                heading: v[1].to_radians(),
            })
        }));
        let deg = 1f64.to_radians();
        let settings = HeadingSettings {
            sigma: h.sigma_deg * deg,
            bias: h.bias_deg.as_ref().map(|b| (model(b, deg), b.sigma * deg)),
            gate_probability: gate(h.gate_probability),
        };
        list.push(Box::new(HeadingSensor::new(readings, settings)));
    }
    if let Some(n) = &c.nhc {
        list.push(Box::new(NhcSensor::new(NhcSettings {
            sigma: Vector2::new(n.sigma[0], n.sigma[1]),
            interval: n.interval,
            min_speed: n.min_speed,
        })));
    }
    if let Some(z) = &c.zupt {
        list.push(Box::new(ZuptSensor::new(ZuptSettings {
            sigma: z.sigma,
            interval: z.interval,
            gyro_tolerance: z.gyro_tolerance_dps.to_radians(),
            accel_tolerance: z.accel_tolerance,
            window: z.window.max(1),
            accel_std: z.accel_std.unwrap_or(f64::INFINITY),
        })));
    }
    Ok(list)
}
