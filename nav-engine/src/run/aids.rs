//! The sensors of a run beyond GNSS position: their settings from the configuration (unit
//! conversions here) and their readings files, merged with the GNSS stream in time order.

use super::config::{ClockPreset, Coupling, ErrorStateConfig, RunConfig};
use crate::engine::{
    Aiding, AugmentedSettings, BarometerReading, BarometerSettings, ClockSettings, DopplerReading,
    DopplerSettings, EngineError, EngineSettings, HeadingReading, HeadingSettings,
};
use crate::io::IoError;
use crate::io::aid_text::ColumnReader;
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

/// Whether the configuration needs the augmented engine: tightly coupled, or a sensor with
/// appended states.
pub fn has_sensors(c: &RunConfig) -> bool {
    is_tight(c) || c.doppler.is_some() || c.barometer.is_some() || c.heading.is_some()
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
        constellation: Some(Constellation::walker(&ConstellationDesign::GPS)),
    }))
}

/// The pseudorange epochs of the `[tight]` file: consecutive lines of one time grouped.
pub fn satellite_epochs(c: &RunConfig) -> Result<Inputs<'static>, IoError> {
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
    Ok(Box::new(SatelliteEpochs {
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
    type Item = Result<Aiding, IoError>;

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
        Some(Ok(Aiding::Satellites { time, observations }))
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

/// The augmented engine's settings: the engine's, the clock and the configured sensors.
pub fn augmented_settings(
    c: &RunConfig,
    engine: EngineSettings,
) -> Result<AugmentedSettings, EngineError> {
    let doppler = c.doppler.as_ref().map(|d| {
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
    });
    let barometer = c.barometer.as_ref().map(|b| BarometerSettings {
        lever_arm_b: v3(b.lever_arm),
        sigma: b.sigma,
        bias: model(&b.bias, 1.0),
        initial_sigma: b.bias.sigma,
        gate_probability: gate(b.gate_probability),
    });
    let heading = c.heading.as_ref().map(|h| {
        let deg = 1f64.to_radians();
        HeadingSettings {
            sigma: h.sigma_deg * deg,
            bias: h.bias_deg.as_ref().map(|b| (model(b, deg), b.sigma * deg)),
            gate_probability: gate(h.gate_probability),
        }
    });
    Ok(AugmentedSettings {
        engine,
        clock: clock_settings(c)?,
        doppler,
        barometer,
        heading,
    })
}

/// A stream of aiding inputs.
pub type Inputs<'a> = Box<dyn Iterator<Item = Result<Aiding, IoError>> + 'a>;

/// The readings of the configured sensors, one stream each (file formats in
/// [`crate::io::aid_text`]).
pub fn sensor_streams(c: &RunConfig) -> Result<Vec<Inputs<'static>>, IoError> {
    let mut streams: Vec<Inputs<'static>> = Vec::new();
    if let Some(d) = &c.doppler {
        let r = ColumnReader::<4>::open(&d.file, ["time", "v_x", "v_y", "v_z"], "4", true)?;
        streams.push(Box::new(r.map(|v| {
            v.map(|v| {
                Aiding::Doppler(DopplerReading {
                    time: v[0],
                    velocity_s: Vector3::new(v[1], v[2], v[3]),
                })
            })
        })));
    }
    if let Some(b) = &c.barometer {
        let r = ColumnReader::<2>::open(&b.file, ["time", "height"], "2", true)?;
        streams.push(Box::new(r.map(|v| {
            v.map(|v| {
                Aiding::Barometer(BarometerReading {
                    time: v[0],
                    height: v[1],
                })
            })
        })));
    }
    if let Some(h) = &c.heading {
        let r = ColumnReader::<2>::open(&h.file, ["time", "heading_deg"], "2", true)?;
        streams.push(Box::new(r.map(|v| {
            v.map(|v| {
                Aiding::Heading(HeadingReading {
                    time: v[0],
                    heading: v[1].to_radians(),
                })
            })
        })));
    }
    Ok(streams)
}

/// Time-ordered streams merged into one (equal times: the earlier stream first); an error
/// of any stream is passed on at once.
pub struct Merged<'a> {
    streams: Vec<Peekable<Inputs<'a>>>,
}

impl<'a> Merged<'a> {
    /// Merges `streams`.
    pub fn new(streams: Vec<Inputs<'a>>) -> Self {
        Self {
            streams: streams.into_iter().map(Iterator::peekable).collect(),
        }
    }
}

impl Iterator for Merged<'_> {
    type Item = Result<Aiding, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        let mut best: Option<(usize, f64)> = None;
        for (k, s) in self.streams.iter_mut().enumerate() {
            match s.peek() {
                None => {}
                Some(Err(_)) => return s.next(),
                Some(Ok(a)) => {
                    let t = a.time();
                    if best.is_none_or(|(_, b)| t < b) {
                        best = Some((k, t));
                    }
                }
            }
        }
        best.and_then(|(k, _)| self.streams[k].next())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(times: &[f64]) -> Inputs<'static> {
        let v: Vec<Result<Aiding, IoError>> = times
            .iter()
            .map(|&time| Ok(Aiding::Barometer(BarometerReading { time, height: 0.0 })))
            .collect();
        Box::new(v.into_iter())
    }

    #[test]
    fn merged_streams_come_out_in_time_order() {
        let m = Merged::new(vec![
            stream(&[1.0, 3.0, 5.0]),
            stream(&[2.0, 3.0, 4.0]),
            stream(&[]),
        ]);
        let times: Vec<f64> = m.map(|a| a.unwrap().time()).collect();
        assert_eq!(times, [1.0, 2.0, 3.0, 3.0, 4.0, 5.0]);
    }
}
