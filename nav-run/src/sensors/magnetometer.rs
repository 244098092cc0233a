//! A three-axis magnetometer with its hard-iron bias states: the [`Magnetometer`] aid,
//! closed loop (the reading corrected by the bias estimate, `z' = z − b̂`).

use aiding_models::{ErrorStateIndex, Magnetometer};
use nalgebra::{Matrix3, Vector3};
use nav_engine::engine::{Appended, Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};
use nav_engine::registry::{
    AidConfig, AidContext, BoxedSensor, ErrorStateConfig, default_gate, gate,
};
use serde::Deserialize;
use std::path::PathBuf;

/// A magnetometer reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldReading {
    /// GPS seconds of week.
    pub time: f64,
    /// The field in body axes (units of `field_enu`).
    pub field_b: Vector3<f64>,
}

impl Timed for FieldReading {
    fn time(&self) -> f64 {
        self.time
    }
}

/// `[[aid]] kind = "magnetometer"`: the earth's field in body axes, hard-iron bias states.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetometerConfig {
    /// Readings file `sow m_x m_y m_z`, body axes (see [`nav_engine::io::aid_text`]).
    pub file: PathBuf,
    /// The local field east, north, up, in the readings' units (a geomagnetic model's
    /// value for the place and date, e.g. the WMM's).
    #[serde(deserialize_with = "nav_engine::checked::finite3")]
    pub field_enu: [f64; 3],
    /// Standard deviations of the three axes.
    #[serde(deserialize_with = "nav_engine::checked::positive3")]
    pub sigma: [f64; 3],
    /// Hard-iron bias of each axis.
    pub bias: ErrorStateConfig,
    /// χ² gate probability (0 disables the gate): magnetic disturbances (steel, currents)
    /// are outliers.
    #[serde(default = "default_gate")]
    #[serde(deserialize_with = "nav_engine::checked::probability")]
    pub gate_probability: Option<f64>,
}

impl AidConfig for MagnetometerConfig {
    const KIND: &'static str = "magnetometer";
    const ABOUT: &'static str = "earth's field in body axes (`sow m_x m_y m_z`), hard-iron bias";

    fn sensor(self, context: &AidContext) -> Result<BoxedSensor, EngineError> {
        let r = context.columns(&self.file, ["time", "m_x", "m_y", "m_z"])?;
        let readings = Readings::new(r.map(|v| {
            v.map(|v| FieldReading {
                time: v[0],
                field_b: Vector3::new(v[1], v[2], v[3]),
            })
        }));
        Ok(Box::new(MagnetometerSensor {
            readings,
            config: self,
        }))
    }
}

/// The magnetometer sensor.
#[derive(Debug)]
pub struct MagnetometerSensor {
    readings: Readings<'static, FieldReading>,
    config: MagnetometerConfig,
}

impl MagnetometerSensor {
    /// The aid at a zero state with the reading `field_b` (already corrected).
    fn aid(&self, field_b: Vector3<f64>) -> Magnetometer {
        let c = &self.config;
        Magnetometer {
            c_b_l: Matrix3::identity(),
            field_enu: Vector3::from(c.field_enu),
            field_b,
            sigma: Vector3::from(c.sigma),
            index: ErrorStateIndex::NINE,
            state: 0,
            bias: c.bias.model(1.0),
        }
    }
}

impl Sensor for MagnetometerSensor {
    fn name(&self) -> &'static str {
        "magnetometer"
    }

    fn appended(&self) -> Appended {
        let s = self.config.bias.sigma;
        Appended::of_aid::<3, _>(&self.aid(Vector3::zeros()), vec![s; 3])
    }

    fn next(&mut self) -> Result<Option<Due>, EngineError> {
        self.readings.due()
    }

    fn skip(&mut self) {
        let _ = self.readings.take();
    }
}

impl<const A: usize> Fuse<A> for MagnetometerSensor {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(r) = self.readings.take()? else {
            return Ok(());
        };
        let b = fusion.estimates();
        let aid = Magnetometer {
            c_b_l: fusion.navigation().c_b_l,
            index: fusion.index(),
            state: fusion.first_state(),
            ..self.aid(r.field_b - Vector3::new(b[0], b[1], b[2]))
        };
        let g = gate(self.config.gate_probability);
        fusion.fuse::<_, 3>(&aid, g).map(|_| ())
    }
}
