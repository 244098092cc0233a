//! The aiding updates of the [`AugmentedEngine`]: GNSS position, NHC and ZUPT as in
//! [`super::Engine`], and the sensors with appended error states — Doppler velocity,
//! barometric height, heading — each closed loop.
//!
//! Closed loop for a sensor's states: the aid models are written for the total error
//! (`h = (I + diag k) exp(−[μ×]) C_B^S v + b` for the Doppler, `ĥ − ΔR_U + … + b` for the
//! barometer, `ψ_h + b` for the heading) and linearized at `δx = 0`; the engine first removes
//! its current estimates from the reading — `z' = (z − b̂) ⊘ (1 + k̂)` with the mounting
//! turned to `exp(−[μ̂×]) C_B^S`, `z' = z − b̂` — so that the appended states of the update
//! are the residual errors `δb, δk, δμ`, fed back as `b̂ ← b̂ + δb̂` (the instrument
//! corrections' rule, `correction.rs`). At the fixed point the residuals vanish and the
//! estimates are the totals.

use super::appended::{barometer_template, doppler_template, heading_template};
use super::core::PositionFix;
use super::error::EngineError;
use super::solution::AidOutcome;
use super::start;
use super::tight::AugmentedEngine;
use aiding_models::{
    Aid, DopplerVelocity, GnssPosition, Heading, NonHolonomic, ZeroVelocity, linearize_by,
};
use estimation_core::filter::Gate;
use estimation_core::model::Measurement;
use ins_models::attitude::rotation_matrix;
use nalgebra::Vector3;

/// A Doppler velocity reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DopplerReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Velocity over the ground, sensor axes \[m/s\].
    pub velocity_s: Vector3<f64>,
}

/// A barometric height reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarometerReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Height of the pressure port \[m\] (same datum as the INS height).
    pub height: f64,
}

/// A heading reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingReading {
    /// GPS seconds of week.
    pub time: f64,
    /// Heading of the body x axis, clockwise from north \[rad\].
    pub heading: f64,
}

fn gate(p: Option<f64>) -> Gate<f64> {
    p.map_or(Gate::None, Gate::Probability)
}

fn not_configured(what: &'static str) -> EngineError {
    EngineError::Setting {
        what,
        reason: "readings given but the sensor is not configured".into(),
    }
}

impl<const N: usize, const A: usize> AugmentedEngine<N, A> {
    /// An update by the configured Jacobian method (generated `H` where it exists).
    fn update_by<T, const M: usize>(
        &mut self,
        aid: &T,
        gate: Gate<f64>,
        stage: &'static str,
    ) -> Result<AidOutcome, EngineError>
    where
        T: Measurement<A, M> + Aid<M>,
    {
        let lin = linearize_by::<T, A, M>(aid, self.settings.engine.jacobian);
        self.apply(T::NAME, &lin, gate, stage)
    }

    /// GNSS position update at the current time (the caller mechanizes to the fix time).
    pub fn update_position(&mut self, fix: &PositionFix) -> Result<AidOutcome, EngineError> {
        let s = &self.settings.engine;
        let aid = start::position_aid(&self.inertial.ins.state, fix, s, self.index);
        let gate = start::gnss_gate(s, self.rejected_in_a_row);
        let outcome = self.update_by::<GnssPosition, 3>(&aid, gate, "update gnss_position")?;
        self.rejected_in_a_row = if outcome.accepted {
            0
        } else {
            self.rejected_in_a_row + 1
        };
        Ok(outcome)
    }

    /// Non-holonomic constraint at the current time, if configured and moving.
    pub fn update_nhc(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        match start::nhc_aid(&self.inertial.ins.state, &self.settings.engine, self.index) {
            None => Ok(None),
            Some(aid) => self
                .update_by::<NonHolonomic, 2>(&aid, Gate::None, "update nhc")
                .map(Some),
        }
    }

    /// Zero-velocity update at the current time, if configured and at rest.
    pub fn update_zupt(&mut self) -> Result<Option<AidOutcome>, EngineError> {
        let s = &self.settings.engine;
        let at_rest = self.inertial.at_rest();
        match start::zupt_aid(&self.inertial.ins.state, s, at_rest, self.index) {
            None => Ok(None),
            Some(aid) => self
                .update_by::<ZeroVelocity, 3>(&aid, Gate::None, "update zupt")
                .map(Some),
        }
    }

    /// Doppler velocity update at the current time (the caller mechanizes to the reading).
    pub fn update_doppler(&mut self, r: &DopplerReading) -> Result<AidOutcome, EngineError> {
        let (Some(d), Some(at)) = (self.settings.doppler, self.layout.doppler) else {
            return Err(not_configured("doppler"));
        };
        if d.scale_factors == 1 {
            self.doppler::<1>(&d, at, r)
        } else {
            self.doppler::<3>(&d, at, r)
        }
    }

    fn doppler<const K: usize>(
        &mut self,
        d: &super::appended::DopplerSettings,
        at: usize,
        r: &DopplerReading,
    ) -> Result<AidOutcome, EngineError> {
        let x = &self.appended;
        let b = Vector3::new(x[at], x[at + 1], x[at + 2]);
        let k = Vector3::from_fn(|i, _| x[at + 3 + if K == 1 { 0 } else { i }]);
        let mu = Vector3::new(x[at + 3 + K], x[at + 4 + K], x[at + 5 + K]);
        let one_plus_k = Vector3::repeat(1.0) + k;
        let nav = &self.inertial.ins.state;
        let (lat, _, _) = nav.lat_lon_wander();
        let aid = DopplerVelocity::<K> {
            ins_latitude: lat,
            ins_velocity_enu: nav.v_l,
            c_b_l: nav.c_b_l,
            omega_ib_b: self.omega_ib_b,
            c_b_s: rotation_matrix(&(-mu)) * d.c_b_s,
            velocity_s: (r.velocity_s - b).component_div(&one_plus_k),
            sigma_s: d.sigma.component_div(&one_plus_k),
            index: self.index,
            states: at,
            ..doppler_template::<K>(d)
        };
        let lin = linearize_by::<_, A, 3>(&aid, self.settings.engine.jacobian);
        self.apply(
            DopplerVelocity::<K>::NAME,
            &lin,
            gate(d.gate_probability),
            "update doppler",
        )
    }

    /// Barometric height update at the current time.
    pub fn update_barometer(&mut self, r: &BarometerReading) -> Result<AidOutcome, EngineError> {
        let (Some(b), Some(at)) = (self.settings.barometer, self.layout.barometer) else {
            return Err(not_configured("barometer"));
        };
        let nav = &self.inertial.ins.state;
        let aid = aiding_models::Barometer {
            ins_height: nav.h,
            c_b_l: nav.c_b_l,
            height: r.height - self.appended[at],
            index: self.index,
            state: at,
            ..barometer_template(&b)
        };
        let lin = linearize_by::<_, A, 1>(&aid, self.settings.engine.jacobian);
        self.apply(
            aiding_models::Barometer::NAME,
            &lin,
            gate(b.gate_probability),
            "update barometer",
        )
    }

    /// Heading update at the current time (with a bias state if configured).
    pub fn update_heading(&mut self, r: &HeadingReading) -> Result<AidOutcome, EngineError> {
        let Some(h) = self.settings.heading else {
            return Err(not_configured("heading"));
        };
        let c_b_l = self.inertial.ins.state.c_b_l;
        let lin = match (h.bias, self.layout.heading) {
            (Some((model, _)), Some(at)) => {
                let aid = Heading::<true> {
                    c_b_l,
                    heading: r.heading - self.appended[at],
                    index: self.index,
                    state: at,
                    ..heading_template(model, h.sigma)
                };
                linearize_by::<_, A, 1>(&aid, self.settings.engine.jacobian)
            }
            _ => {
                let aid = Heading::<false> {
                    c_b_l,
                    heading: r.heading,
                    sigma: h.sigma,
                    index: self.index,
                    state: 0,
                    bias: ins_models::error_model::StochasticModel::RandomConstant,
                };
                linearize_by::<_, A, 1>(&aid, self.settings.engine.jacobian)
            }
        };
        self.apply(
            Heading::<false>::NAME,
            &lin,
            gate(h.gate_probability),
            "update heading",
        )
    }
}
