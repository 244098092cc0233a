//! Rest detection over a sliding window of IMU samples, for zero-velocity updates at any
//! time of a run (the companion of [`StationaryDetector`](super::course::StationaryDetector),
//! which finds the stationary interval at the start of a log).
//!
//! The vehicle is taken to be at rest when, over the last `W` samples (Groves 2013,
//! §15.3.2, and Skog et al. 2010's moving-window statistics),
//!
//! - the mean angular-rate magnitude `(1/W) Σ |ω_k|` is at most `gyro_tolerance`,
//! - the mean specific force is within `accel_tolerance` of gravity,
//!   `| |(1/W) Σ f_k| − g | ≤ accel_tolerance`, and
//! - the spread of the specific-force magnitude, `std(|f_k|)`, is at most `accel_std` (a
//!   moving vehicle vibrates even when its mean acceleration is zero).
//!
//! With `W = 1` the spread test is void and the detector is the last-sample test. Sums are
//! kept running (O(1) per sample) and recomputed from the window once per window length,
//! so their round-off does not accumulate.

use nalgebra::Vector3;
use std::collections::VecDeque;

/// Settings of [`RestDetector`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestConfig {
    /// Samples in the window `W` (at least 1).
    pub window: usize,
    /// Largest mean angular-rate magnitude \[rad/s\].
    pub gyro_tolerance: f64,
    /// Largest distance of the mean specific force's magnitude from gravity \[m/s²\].
    pub accel_tolerance: f64,
    /// Largest standard deviation of the specific-force magnitude \[m/s²\] (`∞`: no test).
    pub accel_std: f64,
}

/// The sliding-window rest detector (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct RestDetector {
    config: RestConfig,
    /// `(|ω|, f, |f|)` of the samples in the window, oldest first.
    samples: VecDeque<(f64, Vector3<f64>, f64)>,
    rate_sum: f64,
    force_sum: Vector3<f64>,
    norm_sum: f64,
    norm_squares: f64,
    since_refresh: usize,
}

impl RestDetector {
    /// A detector (a window of 0 is taken as 1).
    pub fn new(config: RestConfig) -> Self {
        let window = config.window.max(1);
        Self {
            config: RestConfig { window, ..config },
            samples: VecDeque::with_capacity(window),
            rate_sum: 0.0,
            force_sum: Vector3::zeros(),
            norm_sum: 0.0,
            norm_squares: 0.0,
            since_refresh: 0,
        }
    }

    /// The settings.
    pub fn config(&self) -> &RestConfig {
        &self.config
    }

    /// Adds a sample's angular rate \[rad/s\] and specific force \[m/s²\] (body axes); the
    /// oldest leaves the window when it is full.
    pub fn push(&mut self, angular_rate: &Vector3<f64>, specific_force: &Vector3<f64>) {
        let entry = (angular_rate.norm(), *specific_force, specific_force.norm());
        if self.samples.len() == self.config.window
            && let Some((w, f, n)) = self.samples.pop_front()
        {
            self.rate_sum -= w;
            self.force_sum -= f;
            self.norm_sum -= n;
            self.norm_squares -= n * n;
        }
        self.samples.push_back(entry);
        self.rate_sum += entry.0;
        self.force_sum += entry.1;
        self.norm_sum += entry.2;
        self.norm_squares += entry.2 * entry.2;
        self.since_refresh += 1;
        if self.since_refresh >= self.config.window {
            self.refresh();
        }
    }

    fn refresh(&mut self) {
        self.rate_sum = self.samples.iter().map(|s| s.0).sum();
        self.force_sum = self.samples.iter().map(|s| s.1).sum();
        self.norm_sum = self.samples.iter().map(|s| s.2).sum();
        self.norm_squares = self.samples.iter().map(|s| s.2 * s.2).sum();
        self.since_refresh = 0;
    }

    /// Whether the window is full and its statistics pass the three tests with gravity `g`
    /// \[m/s²\].
    pub fn at_rest(&self, g: f64) -> bool {
        let c = &self.config;
        let n = self.samples.len();
        if n < c.window {
            return false;
        }
        let k = n as f64;
        let mean_norm = self.norm_sum / k;
        let spread = if n > 1 {
            ((self.norm_squares / k - mean_norm * mean_norm).max(0.0) * k / (k - 1.0)).sqrt()
        } else {
            0.0
        };
        self.rate_sum / k <= c.gyro_tolerance
            && ((self.force_sum / k).norm() - g).abs() <= c.accel_tolerance
            && spread <= c.accel_std
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use estimation_core::random::SplitMix64;

    fn config(window: usize) -> RestConfig {
        RestConfig {
            window,
            gyro_tolerance: 0.01,
            accel_tolerance: 0.1,
            accel_std: 0.05,
        }
    }

    /// At rest with sensor noise it fires once the window is full; vibration of zero mean
    /// (which the one-sample test passes) keeps it from firing; after the vehicle stops it
    /// fires again within one window.
    #[test]
    fn fires_at_rest_not_under_vibration_and_again_one_window_after_stopping() {
        let g = 9.8;
        let mut rng = SplitMix64::new(3);
        let mut d = RestDetector::new(config(50));
        let still = |rng: &mut SplitMix64| {
            (
                Vector3::new(
                    1e-3 * rng.normal(),
                    1e-3 * rng.normal(),
                    1e-3 * rng.normal(),
                ),
                Vector3::new(
                    0.01 * rng.normal(),
                    0.01 * rng.normal(),
                    -g + 0.01 * rng.normal(),
                ),
            )
        };
        for k in 0..50 {
            assert!(!d.at_rest(g), "not before the window is full ({k})");
            let (w, f) = still(&mut rng);
            d.push(&w, &f);
        }
        assert!(d.at_rest(g));
        // vibration: ±0.5 m/s² vertical, alternating (zero mean), no rotation
        let mut single_fired = 0;
        for k in 0..200 {
            let f = Vector3::new(0.0, 0.0, -g + if k % 2 == 0 { 0.5 } else { -0.5 } * 0.15);
            d.push(&Vector3::zeros(), &f);
            let mut one = RestDetector::new(config(1));
            one.push(&Vector3::zeros(), &f);
            single_fired += usize::from(one.at_rest(g));
            if k >= 49 {
                assert!(!d.at_rest(g), "vibration at sample {k}");
            }
        }
        assert_eq!(
            single_fired, 200,
            "the one-sample test cannot see vibration"
        );
        for k in 0..50 {
            let (w, f) = still(&mut rng);
            d.push(&w, &f);
            if k < 10 {
                assert!(!d.at_rest(g), "vibration still dominates the window at {k}");
            }
        }
        assert!(d.at_rest(g));
        // turning at 0.1 rad/s is motion
        for _ in 0..50 {
            d.push(&Vector3::new(0.0, 0.0, 0.1), &Vector3::new(0.0, 0.0, -g));
        }
        assert!(!d.at_rest(g));
    }
}
