//! Simulated pseudoranges and pseudorange rates: exact light-time geometry, a random
//! receiver clock from its two-state model, white measurement noise, all seeded.
//!
//! The simulator is the models' independent oracle: it rotates the satellite position by
//! the earth's turn during the signal's travel, `ρ_geo = |R₃(ω_ie τ) r_s^E(t − τ) − r_a^E|`
//! (no first-order Sagnac formula), and forms the rate as the central difference of that
//! exact range over ±`RATE_STEP` (not the line-of-sight formula).

use crate::clock::ReceiverClock;
use crate::constellation::{Constellation, Visibility, earth_rotation};
use nalgebra::{Matrix2, Vector2, Vector3};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

/// Half the interval of the central difference that forms the exact range rate \[s\].
pub const RATE_STEP: f64 = 0.05;

/// One satellite's measurements at one epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SatelliteObservation {
    /// Satellite number.
    pub satellite: usize,
    /// Pseudorange \[m\].
    pub pseudorange: f64,
    /// Pseudorange rate \[m/s\].
    pub pseudorange_rate: f64,
}

/// Why a simulation step failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// An epoch earlier than (or equal to) the previous one.
    #[error("GNSS epoch at {time} s is not after the previous one at {previous} s")]
    TimeBackwards {
        /// The requested epoch \[s\].
        time: f64,
        /// The previous epoch \[s\].
        previous: f64,
    },
}

/// The exact geometric range from an antenna at `r_a` to satellite `k` received at `t`.
pub fn exact_range(
    constellation: &Constellation,
    satellite: usize,
    t: f64,
    r_a: &Vector3<f64>,
) -> Option<f64> {
    let tx = constellation.transmission(satellite, t, r_a)?;
    Some((earth_rotation(tx.travel_time) * tx.position - r_a).norm())
}

/// The measurement generator of one receiver.
#[derive(Debug)]
pub struct PseudorangeSimulator {
    /// The constellation.
    pub constellation: Constellation,
    /// Which satellites are tracked.
    pub visibility: Visibility,
    /// The receiver oscillator.
    pub clock_model: ReceiverClock,
    /// Pseudorange noise standard deviation \[m\].
    pub sigma_range: f64,
    /// Pseudorange-rate noise standard deviation \[m/s\].
    pub sigma_rate: f64,
    clock: Vector2<f64>,
    time: Option<f64>,
    rng: StdRng,
}

impl PseudorangeSimulator {
    /// A simulator whose true clock (bias \[m\], drift \[m/s\]) starts at `initial_clock`,
    /// with the generator seeded by `seed`.
    pub fn new(
        constellation: Constellation,
        visibility: Visibility,
        clock_model: ReceiverClock,
        initial_clock: Vector2<f64>,
        sigma: (f64, f64),
        seed: u64,
    ) -> Self {
        Self {
            constellation,
            visibility,
            clock_model,
            sigma_range: sigma.0,
            sigma_rate: sigma.1,
            clock: initial_clock,
            time: None,
            rng: StdRng::seed_from_u64(seed),
        }
    }

    /// The true clock bias \[m\] and drift \[m/s\] at the last epoch.
    pub fn clock(&self) -> Vector2<f64> {
        self.clock
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Advances the true clock to `t`: `x ← Φ x + w`, `w ~ N(0, Q_d)` by the 2×2 Cholesky
    /// factor of the closed-form `Q_d` ([`ReceiverClock::discrete`]).
    fn advance_clock(&mut self, t: f64) -> Result<(), SimulationError> {
        let Some(previous) = self.time else {
            self.time = Some(t);
            return Ok(());
        };
        if t.is_nan() || t <= previous {
            return Err(SimulationError::TimeBackwards { time: t, previous });
        }
        let (phi, q): (Matrix2<f64>, Matrix2<f64>) = self.clock_model.discrete(t - previous);
        let l11 = q[(0, 0)].sqrt();
        let l21 = if l11 > 0.0 { q[(1, 0)] / l11 } else { 0.0 };
        let l22 = (q[(1, 1)] - l21 * l21).max(0.0).sqrt();
        let (n1, n2) = (self.normal(), self.normal());
        self.clock = phi * self.clock + Vector2::new(l11 * n1, l21 * n1 + l22 * n2);
        self.time = Some(t);
        Ok(())
    }

    /// The measurements at receive time `t` of an antenna at ECEF `r_a` moving with ECEF
    /// velocity `v_a` (both true), for every tracked satellite.
    pub fn observe(
        &mut self,
        t: f64,
        r_a: &Vector3<f64>,
        v_a: &Vector3<f64>,
    ) -> Result<Vec<SatelliteObservation>, SimulationError> {
        self.advance_clock(t)?;
        let tracked = self.visibility.tracked(&self.constellation, t, r_a);
        let mut out = Vec::with_capacity(tracked.len());
        for tx in tracked {
            let k = tx.satellite;
            let range = |dt: f64| exact_range(&self.constellation, k, t + dt, &(r_a + v_a * dt));
            let (Some(now), Some(ahead), Some(behind)) =
                (range(0.0), range(RATE_STEP), range(-RATE_STEP))
            else {
                continue;
            };
            let rate = (ahead - behind) / (2.0 * RATE_STEP);
            let (n1, n2) = (self.normal(), self.normal());
            out.push(SatelliteObservation {
                satellite: k,
                pseudorange: now + self.clock[0] + self.sigma_range * n1,
                pseudorange_rate: rate + self.clock[1] + self.sigma_rate * n2,
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constellation::ConstellationDesign;
    use ins_models::earth::geodetic_to_ecef;

    fn simulator(clock: ReceiverClock, seed: u64) -> PseudorangeSimulator {
        PseudorangeSimulator::new(
            Constellation::walker(&ConstellationDesign::GPS),
            Visibility {
                mask: 0.1,
                windows: vec![],
            },
            clock,
            Vector2::new(100.0, 2.0),
            (0.0, 0.0),
            seed,
        )
    }

    #[test]
    fn noise_free_measurements_are_exact_range_plus_clock_and_time_must_advance() {
        let mut s = simulator(ReceiverClock::RUBIDIUM, 1);
        let r = geodetic_to_ecef(0.7, 0.3, 100.0);
        let obs = s.observe(10.0, &r, &Vector3::zeros()).unwrap();
        assert!(obs.len() >= 5);
        for o in &obs {
            let exact = exact_range(&s.constellation, o.satellite, 10.0, &r).unwrap();
            assert_eq!(o.pseudorange, exact + 100.0);
        }
        // one second later the rubidium clock has run on with its drift (the bias walk over
        // 1 s has σ = c √(h₀/2) ≈ 3 cm, the drift walk σ ≈ 3e-6 m/s)
        let later = s.observe(11.0, &r, &Vector3::zeros()).unwrap();
        let sigma = ReceiverClock::RUBIDIUM.discrete(1.0).1[(0, 0)].sqrt();
        assert!((s.clock()[0] - 102.0).abs() < 5.0 * sigma);
        assert!((s.clock()[1] - 2.0).abs() < 1e-4);
        assert!(!later.is_empty());
        let before = s.clock();
        let err = s.observe(11.0, &r, &Vector3::zeros());
        assert!(matches!(err, Err(SimulationError::TimeBackwards { .. })));
        assert_eq!(s.clock(), before);
    }

    /// The sampled clock walk has the covariance of the closed-form Q_d (seeded, 4000 runs:
    /// the relative standard error of a variance estimate is √(2/4000) ≈ 2.2 %).
    #[test]
    fn the_simulated_clock_walk_has_the_model_covariance() {
        let clock = ReceiverClock::TCXO;
        let runs = 4000;
        let dt = 30.0;
        let mut sum = nalgebra::Matrix2::<f64>::zeros();
        let mut s = simulator(clock, 42);
        for _ in 0..runs {
            s.clock = Vector2::zeros();
            s.time = Some(0.0);
            s.advance_clock(dt).unwrap();
            sum += s.clock() * s.clock().transpose();
        }
        let sample = sum / runs as f64;
        let q = clock.discrete(dt).1;
        for (i, j) in [(0, 0), (1, 1), (0, 1)] {
            let scale = (q[(i, i)] * q[(j, j)]).sqrt();
            assert!(
                (sample[(i, j)] - q[(i, j)]).abs() < 0.08 * scale,
                "{i}{j}: {} vs {}",
                sample[(i, j)],
                q[(i, j)]
            );
        }
    }
}
