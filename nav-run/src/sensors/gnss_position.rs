//! GNSS position fixes of the antenna (loosely coupled), gated by χ² with a re-opening
//! rule: the [`GnssPosition`] aid.

use aiding_models::GnssPosition;
use estimation_core::filter::Gate;
use nalgebra::Vector3;
use nav_engine::engine::{Due, EngineError, Fuse, Fusion, Readings, Sensor, Timed};

/// A GNSS position fix of the antenna.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionFix {
    /// GPS seconds of week.
    pub time: f64,
    /// Latitude, longitude \[rad\], height \[m\].
    pub geodetic: Vector3<f64>,
    /// Standard deviations north, east, down \[m\].
    pub sigma_ned: Vector3<f64>,
}

impl Timed for PositionFix {
    fn time(&self) -> f64 {
        self.time
    }
}

/// How the fixes are used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssPositionSettings {
    /// Antenna lever arm from the IMU, body front, right, down \[m\].
    pub lever_arm_b: Vector3<f64>,
    /// χ² gate probability (`None`: no gate).
    pub gate_probability: Option<f64>,
    /// A fixed NIS threshold instead of the probability gate (for inputs whose standard
    /// deviations are known to be optimistic).
    pub gate_nis: Option<f64>,
    /// After this many consecutive rejected fixes the next one is used ungated, so a filter
    /// that has drifted cannot lock itself out.
    pub gate_reopen_after: usize,
    /// Scale on the standard deviations of the fixes.
    pub sigma_scale: f64,
    /// Lower bound on the standard deviations \[m\].
    pub sigma_floor: f64,
}

impl Default for GnssPositionSettings {
    fn default() -> Self {
        Self {
            lever_arm_b: Vector3::zeros(),
            gate_probability: Some(0.9999),
            gate_nis: None,
            gate_reopen_after: 8,
            sigma_scale: 1.0,
            sigma_floor: 0.0,
        }
    }
}

/// The GNSS position sensor.
#[derive(Debug)]
pub struct GnssPositionSensor<'s> {
    readings: Readings<'s, PositionFix>,
    settings: GnssPositionSettings,
    rejected_in_a_row: usize,
}

impl<'s> GnssPositionSensor<'s> {
    /// A sensor of these fixes.
    pub fn new(readings: Readings<'s, PositionFix>, settings: GnssPositionSettings) -> Self {
        Self {
            readings,
            settings,
            rejected_in_a_row: 0,
        }
    }

    /// The gate of the next update: open after `gate_reopen_after` rejections in a row.
    fn gate(&self) -> Gate<f64> {
        let s = &self.settings;
        if self.rejected_in_a_row >= s.gate_reopen_after {
            return Gate::None;
        }
        match (s.gate_nis, s.gate_probability) {
            (Some(t), _) => Gate::Threshold(t),
            (None, Some(p)) => Gate::Probability(p),
            (None, None) => Gate::None,
        }
    }
}

impl Sensor for GnssPositionSensor<'_> {
    fn name(&self) -> &'static str {
        "gnss_position"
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
}

impl<const A: usize> Fuse<A> for GnssPositionSensor<'_> {
    fn update(&mut self, fusion: &mut Fusion<'_, A>) -> Result<(), EngineError> {
        let Some(fix) = self.readings.take()? else {
            return Ok(());
        };
        let s = &self.settings;
        let nav = fusion.navigation();
        let (lat, lon, _) = nav.lat_lon_wander();
        // the fix's standard deviations scaled and floored as configured
        let sigma = fix
            .sigma_ned
            .map(|x| (x * s.sigma_scale).max(s.sigma_floor));
        let aid = GnssPosition {
            ins_geodetic: Vector3::new(lat, lon, nav.h),
            c_b_l: nav.c_b_l,
            lever_arm_b: s.lever_arm_b,
            fix_geodetic: fix.geodetic,
            sigma_enu: Vector3::new(sigma[1], sigma[0], sigma[2]),
            index: fusion.index(),
        };
        let outcome = fusion.fuse::<_, 3>(&aid, self.gate())?;
        self.rejected_in_a_row = if outcome.accepted {
            0
        } else {
            self.rejected_in_a_row + 1
        };
        Ok(())
    }
}
