//! The sensors of a run from its configuration: GNSS from `[inputs]`, `[filter]` and
//! `[tight]` (unit conversions here), then each `[[aid]]` table through the registry.

use super::RunError;
use super::config::{ClockPreset, Coupling, RunConfig, aid_error};
use crate::sensors::{
    ClockSettings, GnssPositionSensor, GnssPositionSettings, JumpTest, PositionFix, SatelliteEpoch,
    SatelliteSensor, SigmaRule,
};
use aiding_models::pseudorange_simulator::SatelliteObservation;
use aiding_models::{Constellation, ConstellationDesign, ReceiverClock};
use nalgebra::{Vector2, Vector3};
use nav_engine::engine::{AnySize, EngineError, Readings};
use nav_engine::io::IoError;
use nav_engine::io::aid_text::ColumnReader;
use nav_engine::registry::{AidContext, Registry, gate_probability};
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
        gate_probability: gate_probability(c.filter.gate_probability),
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

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The GNSS settings of the `[filter]` and `[gnss]` tables.
pub fn gnss_position_settings(c: &RunConfig) -> GnssPositionSettings {
    let f = &c.filter;
    let g = c.gnss.clone().unwrap_or_default();
    let q = g.quality;
    GnssPositionSettings {
        lever_arm_b: v3(f.lever_arm),
        gate_probability: gate_probability(f.gate_probability),
        gate_nis: f.gate_nis,
        gate_reopen_after: f.gate_reopen_after,
        jump: JumpTest {
            sigmas: g.jump_sigmas,
            speed: g.jump_speed,
        },
        sigma: SigmaRule {
            position_scale: f.gnss_sigma_scale,
            position_floor: f.gnss_sigma_floor,
            velocity_scale: g.velocity_sigma_scale,
            velocity_floor: g.velocity_sigma_floor,
        },
        quality: [None, q.fixed, q.float, q.sbas, q.dgps, q.single, q.ppp].map(|r| {
            r.map(|r| SigmaRule {
                position_scale: r.sigma_scale,
                position_floor: r.sigma_floor,
                velocity_scale: r.velocity_sigma_scale,
                velocity_floor: r.velocity_sigma_floor,
            })
        }),
        velocity: g.velocity,
    }
}

/// The sensors of a run, in the order they update at equal times: GNSS (the position
/// fixes `gnss`, or the pseudoranges of `[tight]` on the simulated GPS constellation of
/// [`Constellation::walker`]: no ephemeris is decoded), then each `[[aid]]` table in the
/// order of the file, built by `registry`.
pub fn sensors<'s>(
    c: &RunConfig,
    registry: &Registry,
    gnss: Readings<'s, PositionFix>,
) -> Result<Vec<Box<dyn AnySize + 's>>, RunError> {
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
    let context = AidContext::new(&c.base);
    for table in &c.aid {
        let sensor = registry
            .build(&table.kind, table.table.clone(), &context)
            .map_err(|e| aid_error(&c.path, table, &e))?;
        list.push(sensor);
    }
    Ok(list)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::config::ConfigError;
    use std::path::Path;

    const HEAD: &str = "[inputs]\nimu = \"imu.txt\"\ngnss = \"gnss.txt\"\nstart_time = 0.0\n\n\
        [output]\n\n\
        [initial]\nposition = [40.0, -105.0, 1600.0]\nvelocity_ned = [0.0, 0.0, 0.0]\n\
        attitude_deg = [0.0, 0.0, 0.0]\n\n\
        [initial_std]\nposition_ned = [1.0, 1.0, 1.0]\nvelocity_ned = [0.1, 0.1, 0.1]\n\
        attitude_deg = [1.0, 1.0, 1.0]\ngyro_bias_dph = [1.0, 1.0, 1.0]\n\
        accel_bias_mgal = [1.0, 1.0, 1.0]\ngyro_scale_ppm = [1.0, 1.0, 1.0]\n\
        accel_scale_ppm = [1.0, 1.0, 1.0]\n\n\
        [imu_noise]\narw = 0.1\nvrw = 0.1\ngyro_bias_std = 1.0\naccel_bias_std = 1.0\n\
        gyro_scale_std = 1.0\naccel_scale_std = 1.0\ncorrelation_time = 1.0\n";

    /// The error of building the sensors of `HEAD` followed by `aids`, and the line of
    /// `aids` it points at (1 = the first line after `HEAD`).
    fn error(aids: &str) -> (usize, usize, String) {
        let text = format!("{HEAD}{aids}");
        let head_lines = HEAD.matches('\n').count();
        let registry = crate::sensors::registry();
        let mut c = match RunConfig::parse_with(&text, Path::new("run.toml"), &registry) {
            Ok(c) => c,
            // an error of the settings is found when the file is read
            Err(super::super::config::ConfigError::Invalid {
                line,
                column,
                message,
                ..
            }) => return (line - head_lines, column, message),
            Err(e) => panic!("{e}"),
        };
        c.base = std::env::temp_dir();
        let gnss = Readings::new(std::iter::empty());
        match sensors(&c, &crate::sensors::registry(), gnss) {
            Err(RunError::Config(super::super::config::ConfigError::Invalid {
                path,
                line,
                column,
                message,
            })) => {
                assert_eq!(path, Path::new("run.toml"));
                (line - head_lines, column, message)
            }
            Err(e) => panic!("not a located error: {e}"),
            Ok(_) => panic!("no error"),
        }
    }

    #[test]
    fn aid_tables_become_sensors_in_file_order() {
        let text = format!(
            "{HEAD}\n[[aid]]\nkind = \"zupt\"\nsigma = 0.01\ninterval = 0.1\n\
             gyro_tolerance_dps = 0.5\naccel_tolerance = 0.1\n\n\
             [[aid]]\nkind = \"nhc\"\nsigma = [0.1, 0.1]\ninterval = 0.1\nmin_speed = 0.5\n"
        );
        let c = RunConfig::parse(&text, Path::new("run.toml")).expect("parses");
        let gnss = Readings::new(std::iter::empty());
        let list = sensors(&c, &crate::sensors::registry(), gnss).expect("builds");
        let names: Vec<_> = list.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["gnss_position", "zupt", "nhc"]);
    }

    #[test]
    fn a_bad_aid_table_is_an_error_at_its_key() {
        let (line, column, message) = error("[[aid]]\nkind = \"odometer\"\n");
        assert_eq!((line, column), (2, 8), "{message}");
        assert!(message.contains("unknown aid kind `odometer`"), "{message}");
        assert!(message.contains("barometer"), "{message}");

        let nhc = "[[aid]]\nkind = \"nhc\"\nsigma = [0.1, 0.1]\ninterval = 0.1\nmin_speed = 0.5\n";
        let (line, column, message) = error(&format!("{nhc}bogus = 3\n"));
        assert_eq!((line, column), (6, 1), "{message}");
        assert!(message.contains("unknown field `bogus`"), "{message}");

        let (line, column, message) = error(&nhc.replace("interval = 0.1", "interval = \"x\""));
        assert_eq!((line, column), (4, 12), "{message}");
        assert!(message.contains("invalid type"), "{message}");

        let (line, column, message) = error("[[aid]]\nkind = \"nhc\"\nsigma = [0.1, 0.1]\n");
        assert_eq!((line, column), (1, 1), "{message}");
        assert!(message.contains("missing field `interval`"), "{message}");

        let baro = "[[aid]]\nkind = \"barometer\"\nfile = \"no-such-readings.txt\"\n\
                    sigma = 0.5\nbias = { sigma = 5.0 }\n";
        let (line, column, message) = error(baro);
        assert_eq!((line, column), (3, 8), "{message}");
        assert!(message.contains("no-such-readings.txt"), "{message}");
    }

    #[test]
    fn the_gnss_table_sets_velocity_and_the_sigma_rules_by_quality() {
        let text = format!(
            "{HEAD}\n[gnss]\nvelocity = true\nvelocity_sigma_floor = 0.05\n\
             quality.float = {{ sigma_floor = 0.3 }}\nquality.single = {{ sigma_scale = 2.0 }}\n"
        );
        let c = RunConfig::parse(&text, Path::new("run.toml")).expect("parses");
        let s = gnss_position_settings(&c);
        assert!(s.velocity);
        assert_eq!(s.sigma.velocity_floor, 0.05);
        assert_eq!(s.quality[1], None);
        let float = s.quality[2].expect("float rule");
        assert_eq!((float.position_scale, float.position_floor), (1.0, 0.3));
        assert_eq!(s.quality[5].map(|r| r.position_scale), Some(2.0));
        let bad = format!("{HEAD}\n[gnss]\nquality.rtk = {{ sigma_floor = 0.3 }}\n");
        let e = RunConfig::parse(&bad, Path::new("run.toml")).unwrap_err();
        assert!(e.to_string().contains("unknown field `rtk`"), "{e}");
    }

    /// An invalid number is rejected when the file is read, at its value: a negative σ of
    /// a main table, of an aid's table, a negative gate, an out-of-range probability.
    #[test]
    fn invalid_numbers_are_errors_at_their_values() {
        let at = |text: &str| match RunConfig::parse(text, Path::new("run.toml")) {
            Err(ConfigError::Invalid {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            other => panic!("{other:?}"),
        };
        let head_lines = HEAD.matches('\n').count();
        let bad_std = HEAD.replace(
            "position_ned = [1.0, 1.0, 1.0]",
            "position_ned = [1.0, -1.0, 1.0]",
        );
        let (line, column, message) = at(&bad_std);
        assert_eq!(
            bad_std.lines().nth(line - 1).map(str::trim_start),
            Some("position_ned = [1.0, -1.0, 1.0]")
        );
        assert_eq!(column, 16, "{message}");
        assert!(
            message.contains("-1 is not a finite number, zero or above"),
            "{message}"
        );
        let (line, column, message) = at(&format!("{HEAD}[filter]\ngate_nis = -5.0\n"));
        assert_eq!((line - head_lines, column), (2, 12), "{message}");
        let (_, _, message) = at(&format!("{HEAD}[filter]\ngate_probability = 1.5\n"));
        assert!(message.contains("probability"), "{message}");
        let nhc = "[[aid]]\nkind = \"nhc\"\nsigma = [0.1, -0.1]\ninterval = 0.1\nmin_speed = 0.5\n";
        let (line, column, message) = at(&format!("{HEAD}{nhc}"));
        assert_eq!((line - head_lines, column), (3, 9), "{message}");
        assert!(message.contains("kind = \"nhc\": -0.1 is not"), "{message}");
    }

    #[test]
    fn an_aid_table_without_kind_is_a_parse_error() {
        let text = format!("{HEAD}[[aid]]\nsigma = 1.0\n");
        let e = RunConfig::parse(&text, Path::new("run.toml")).unwrap_err();
        assert!(e.to_string().contains("needs `kind"), "{e}");
    }
}
