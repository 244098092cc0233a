//! Measurements of every aid from the truth of the [`ins_models::simulator`], with the
//! sensor's errors injected: its appended error states (bias, scale factor, boresight, …)
//! propagated by their stochastic model, and white noise, all from one seeded generator.
//!
//! Each sensor simulator follows the physics directly (positions, velocities and
//! rotations of the true state), not the aid's error-state function: the tests compare the
//! two (`h(δx_true) = z − noise`), which is the check that the aid's model is right.

#[cfg(test)]
mod agreement;
mod sensors;

pub use sensors::{BarometerSensor, DopplerSensor, GnssReceiver, HeadingSensor};

use estimation_core::random::SplitMix64;
use ins_models::error_model::StochasticModel;
use nalgebra::{DVector, Vector3};

/// One error state of a sensor: its model and its current (true) value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorProcess {
    /// Stochastic model.
    pub model: StochasticModel,
    /// Current value.
    pub value: f64,
}

impl ErrorProcess {
    /// Advances the value over `dt` by the exact discrete equivalent of the model (Gelb
    /// 1974, §4.2): random constant unchanged; random walk `x + √(q Δt) n`; Gauss–Markov
    /// `e^{−Δt/τ} x + σ √(1 − e^{−2Δt/τ}) n`, `n ~ N(0, 1)`.
    pub fn step(&mut self, dt: f64, rng: &mut SplitMix64) {
        match self.model {
            StochasticModel::RandomConstant => {}
            StochasticModel::RandomWalk { psd } => self.value += (psd * dt).sqrt() * rng.normal(),
            StochasticModel::GaussMarkov {
                sigma,
                correlation_time,
            } => {
                let phi = (-dt / correlation_time).exp();
                self.value = phi * self.value + sigma * (1.0 - phi * phi).sqrt() * rng.normal();
            }
        }
    }
}

/// The error states of one sensor, in the order of the aid's appended states.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorStates {
    processes: Vec<ErrorProcess>,
}

impl ErrorStates {
    /// States with the given models and injected initial values (same length).
    pub fn new(models: &[StochasticModel], initial: &[f64]) -> Self {
        Self {
            processes: models
                .iter()
                .zip(initial)
                .map(|(&model, &value)| ErrorProcess { model, value })
                .collect(),
        }
    }

    /// The current true values.
    pub fn values(&self) -> DVector<f64> {
        DVector::from_iterator(self.processes.len(), self.processes.iter().map(|p| p.value))
    }

    /// The value of state `i` (0 past the end).
    pub fn get(&self, i: usize) -> f64 {
        self.processes.get(i).map_or(0.0, |p| p.value)
    }

    /// Advances every state over `dt`.
    pub fn step(&mut self, dt: f64, rng: &mut SplitMix64) {
        for p in &mut self.processes {
            p.step(dt, rng);
        }
    }
}

/// A sensor whose errors are appended states: their true values and their propagation.
pub trait SensorErrors {
    /// The error states and the generator that drives them.
    fn errors(&mut self) -> (&mut ErrorStates, &mut SplitMix64);

    /// The error states.
    fn error_states(&self) -> &ErrorStates;

    /// The true values, in the order of the aid's appended states.
    fn true_states(&self) -> DVector<f64> {
        self.error_states().values()
    }

    /// Advances the error states over `dt`.
    fn advance(&mut self, dt: f64) {
        let (states, rng) = self.errors();
        states.step(dt, rng);
    }
}

/// Three independent normal samples scaled by `sigma`.
pub fn normal3(rng: &mut SplitMix64, sigma: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(rng.normal(), rng.normal(), rng.normal()).component_mul(sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Gauss–Markov step keeps the steady-state variance σ² and the lag-Δt correlation
    /// `e^{−Δt/τ}` (20,000 seeded samples, 4 % and 0.03 tolerances ≈ 3–4 standard errors).
    #[test]
    fn gauss_markov_step_has_the_steady_state_variance_and_correlation() {
        let mut rng = SplitMix64::new(7);
        let model = StochasticModel::GaussMarkov {
            sigma: 2.0,
            correlation_time: 10.0,
        };
        let mut p = ErrorProcess {
            model,
            value: 2.0 * rng.normal(),
        };
        let (mut s2, mut lag, n) = (0.0, 0.0, 20_000);
        for _ in 0..n {
            let before = p.value;
            p.step(1.0, &mut rng);
            s2 += p.value * p.value;
            lag += p.value * before;
        }
        let var = s2 / n as f64;
        assert!((var / 4.0 - 1.0).abs() < 0.04, "{var}");
        assert!((lag / s2 - (-0.1f64).exp()).abs() < 0.03, "{}", lag / s2);
        let mut c = ErrorProcess {
            model: StochasticModel::RandomConstant,
            value: 1.5,
        };
        c.step(100.0, &mut rng);
        assert_eq!(c.value, 1.5);
    }
}
