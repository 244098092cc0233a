//! Alignment of a land vehicle from its own data: the stationary interval at the start
//! (detected from the IMU, for leveling and the gyro bias) and heading from the GNSS course
//! once the vehicle moves fast enough.
//!
//! **Stationary detection.** The first window of `W` samples is taken as at rest and sets
//! the noise level of each of the six channels (three specific forces, three rates): sample
//! means `m₀`, standard deviations `s₀`. The following windows belong to the stationary
//! interval while, on every channel, `s_k ≤ r · s₀` (no new vibration) and
//! `|m_k − m₀| ≤ z √((s₀² + s_k²)/W)` (no change of mean beyond `z` standard errors of the
//! difference of two window means). The first window that fails ends the interval.
//! Consumer MEMS gyros cannot see the earth rate (their bias is larger), so the averaged
//! rates give the gyro bias (less the earth rate, once the heading is known), and the
//! averaged specific force gives roll and pitch ([`coarse_level`](super::coarse_level)).
//!
//! **Heading from course.** A car moves along its nose, so its heading equals the course
//! over ground `ψ = atan2(v_E, v_N)` up to the sideslip (Groves, *Principles of GNSS,
//! Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed., §14.2.1). With
//! independent velocity errors the first-order heading error is
//! `δψ = (v_N δv_E − v_E δv_N)/s²`, hence `σ_ψ² = (v_N² σ_E² + v_E² σ_N²)/s⁴` with
//! `s² = v_N² + v_E²`: the speed threshold bounds it.

use super::{AlignmentError, ImuSample};
use nalgebra::Vector3;

/// Settings of [`StationaryDetector`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationaryConfig {
    /// Samples per window `W` (about 1 s of data).
    pub window: usize,
    /// Largest ratio `r` of a window's standard deviation to the first window's.
    pub std_ratio: f64,
    /// Largest change `z` of a window mean, in standard errors.
    pub mean_sigmas: f64,
    /// Floor of the first window's specific-force standard deviation \[m/s²\] (noise-free
    /// simulations).
    pub min_force_std: f64,
    /// Floor of the first window's angular-rate standard deviation \[rad/s\].
    pub min_rate_std: f64,
}

impl Default for StationaryConfig {
    /// One-second windows at 100 Hz, `r = 1.5`, `z = 4`, floors 1 mm/s² and 10⁻⁴ rad/s.
    fn default() -> Self {
        Self {
            window: 100,
            std_ratio: 1.5,
            mean_sigmas: 4.0,
            min_force_std: 1e-3,
            min_rate_std: 1e-4,
        }
    }
}

/// The stationary interval found at the start of a log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationaryStart {
    /// Samples in the interval (whole windows).
    pub samples: usize,
    /// Its duration, the sum of the sample intervals \[s\].
    pub duration: f64,
    /// Time-weighted mean specific force `Σ f dt / Σ dt` \[m/s²\].
    pub mean_specific_force: Vector3<f64>,
    /// Time-weighted mean angular rate \[rad/s\] (gyro bias plus the earth rate).
    pub mean_angular_rate: Vector3<f64>,
    /// Per-axis sample standard deviation of the angular rate over the interval \[rad/s\].
    pub angular_rate_std: Vector3<f64>,
    /// Per-axis sample standard deviation of the specific force \[m/s²\].
    pub specific_force_std: Vector3<f64>,
}

/// Sums over a run of samples: count, Σdt, Σx dt and, per channel (f, ω), Σx and Σx².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Sums {
    n: usize,
    time: f64,
    weighted: [f64; 6],
    sum: [f64; 6],
    squares: [f64; 6],
}

impl Sums {
    fn add(&mut self, s: &ImuSample) {
        let x = channels(s);
        self.n += 1;
        self.time += s.dt;
        for (i, xi) in x.iter().enumerate() {
            self.weighted[i] += xi * s.dt;
            self.sum[i] += xi;
            self.squares[i] += xi * xi;
        }
    }

    fn merge(&mut self, other: &Sums) {
        self.n += other.n;
        self.time += other.time;
        for i in 0..6 {
            self.weighted[i] += other.weighted[i];
            self.sum[i] += other.sum[i];
            self.squares[i] += other.squares[i];
        }
    }

    fn mean(&self, i: usize) -> f64 {
        self.sum[i] / self.n as f64
    }

    fn std(&self, i: usize) -> f64 {
        let n = self.n as f64;
        let m = self.mean(i);
        ((self.squares[i] / n - m * m).max(0.0) * n / (n - 1.0).max(1.0)).sqrt()
    }
}

fn channels(s: &ImuSample) -> [f64; 6] {
    let (f, w) = (s.specific_force_b, s.angular_rate_b);
    [f.x, f.y, f.z, w.x, w.y, w.z]
}

/// Streaming detector of the stationary interval at the start of an IMU log (module doc).
#[derive(Debug, Clone)]
pub struct StationaryDetector {
    config: StationaryConfig,
    reference: Option<Sums>,
    window: Sums,
    total: Sums,
    ended: bool,
    pushed: usize,
}

impl StationaryDetector {
    /// A detector; refuses a window under 2 samples or non-positive thresholds.
    pub fn new(config: StationaryConfig) -> Result<Self, AlignmentError> {
        let c = &config;
        let positive = [c.std_ratio, c.mean_sigmas, c.min_force_std, c.min_rate_std]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0);
        if c.window < 2 || !positive {
            return Err(AlignmentError::InvalidParameter {
                what: "stationary detector",
                reason: "window must hold 2 samples or more and the thresholds must be positive",
            });
        }
        Ok(Self {
            config,
            reference: None,
            window: Sums::default(),
            total: Sums::default(),
            ended: false,
            pushed: 0,
        })
    }

    /// Feeds the next sample; returns whether the interval may still go on (`false` once a
    /// window has failed, after which samples are ignored). A non-finite sample ends it.
    pub fn push(&mut self, sample: &ImuSample) -> bool {
        if self.ended {
            return false;
        }
        self.pushed += 1;
        let finite = channels(sample).iter().all(|x| x.is_finite()) && sample.dt.is_finite();
        if !finite || sample.dt <= 0.0 {
            self.ended = true;
            return false;
        }
        self.window.add(sample);
        if self.window.n < self.config.window {
            return true;
        }
        let window = std::mem::take(&mut self.window);
        match &self.reference {
            None => {
                self.reference = Some(window);
                self.total = window;
            }
            Some(reference) if self.at_rest(reference, &window) => self.total.merge(&window),
            Some(_) => self.ended = true,
        }
        !self.ended
    }

    fn at_rest(&self, reference: &Sums, window: &Sums) -> bool {
        let c = &self.config;
        (0..6).all(|i| {
            let floor = if i < 3 {
                c.min_force_std
            } else {
                c.min_rate_std
            };
            let s0 = reference.std(i).max(floor);
            let sk = window.std(i);
            let standard_error = ((s0 * s0 + sk * sk) / c.window as f64).sqrt();
            sk <= c.std_ratio * s0
                && (window.mean(i) - reference.mean(i)).abs() <= c.mean_sigmas * standard_error
        })
    }

    /// Whether a window has failed (the interval is complete).
    pub fn ended(&self) -> bool {
        self.ended
    }

    /// The interval so far: its means and spreads. Fails when not even the first window
    /// was filled.
    pub fn interval(&self) -> Result<StationaryStart, AlignmentError> {
        let t = &self.total;
        if self.reference.is_none() || t.time <= 0.0 {
            return Err(AlignmentError::NoSamples {
                what: "stationary IMU (one full window)",
            });
        }
        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
        let w = |i: usize| t.weighted[i] / t.time;
        Ok(StationaryStart {
            samples: t.n,
            duration: t.time,
            mean_specific_force: v([w(0), w(1), w(2)]),
            mean_angular_rate: v([w(3), w(4), w(5)]),
            specific_force_std: v([t.std(0), t.std(1), t.std(2)]),
            angular_rate_std: v([t.std(3), t.std(4), t.std(5)]),
        })
    }
}

/// The stationary interval at the start of `samples` (see [`StationaryDetector`]).
pub fn detect_stationary_start(
    samples: &[ImuSample],
    config: StationaryConfig,
) -> Result<StationaryStart, AlignmentError> {
    let mut detector = StationaryDetector::new(config)?;
    for s in samples {
        if !detector.push(s) {
            break;
        }
    }
    detector.interval()
}

/// Heading from the course over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CourseHeading {
    /// Heading = course `atan2(v_E, v_N)` in `[0, 2π)` \[rad\].
    pub heading: f64,
    /// Its first-order standard deviation from the velocity errors \[rad\].
    pub sigma: f64,
    /// Horizontal speed \[m/s\].
    pub speed: f64,
}

/// Heading from the north and east velocity \[m/s\] and their standard deviations, refused
/// below `min_speed` (the course of a slow vehicle is noise). Sideslip is not modelled.
pub fn heading_from_course(
    v_north: f64,
    v_east: f64,
    sigma_north: f64,
    sigma_east: f64,
    min_speed: f64,
) -> Result<CourseHeading, AlignmentError> {
    for (what, v) in [
        ("north velocity", v_north),
        ("east velocity", v_east),
        ("north velocity sigma", sigma_north),
        ("east velocity sigma", sigma_east),
        ("minimum speed", min_speed),
    ] {
        if !v.is_finite() {
            return Err(AlignmentError::NotFinite { what, index: 0 });
        }
    }
    if sigma_north < 0.0 || sigma_east < 0.0 || min_speed <= 0.0 {
        return Err(AlignmentError::InvalidParameter {
            what: "course heading",
            reason: "sigmas must be non-negative and the minimum speed positive",
        });
    }
    let speed_squared = v_north * v_north + v_east * v_east;
    let speed = speed_squared.sqrt();
    if speed < min_speed {
        return Err(AlignmentError::InvalidParameter {
            what: "course heading",
            reason: "horizontal speed below the minimum speed",
        });
    }
    let heading = v_east.atan2(v_north).rem_euclid(std::f64::consts::TAU);
    let variance = (v_north.powi(2) * sigma_east.powi(2) + v_east.powi(2) * sigma_north.powi(2))
        / (speed_squared * speed_squared);
    Ok(CourseHeading {
        heading,
        sigma: variance.sqrt(),
        speed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    fn sample(rng: &mut StdRng, f: Vector3<f64>, w: Vector3<f64>, sf: f64, sw: f64) -> ImuSample {
        let nf = Normal::new(0.0, sf).unwrap();
        let nw = Normal::new(0.0, sw).unwrap();
        ImuSample {
            specific_force_b: f + Vector3::from_fn(|_, _| nf.sample(rng)),
            angular_rate_b: w + Vector3::from_fn(|_, _| nw.sample(rng)),
            dt: 0.01,
        }
    }

    #[test]
    fn the_interval_ends_at_the_first_motion_and_averages_the_rest() {
        let mut rng = StdRng::seed_from_u64(708);
        let f0 = Vector3::new(0.05, -0.1, -9.8);
        let bias = Vector3::new(4e-4, -1e-3, 3e-3);
        let mut samples: Vec<ImuSample> = (0..2050)
            .map(|_| sample(&mut rng, f0, bias, 0.05, 0.01))
            .collect();
        // the vehicle pulls away: 0.3 m/s² forward and a 2 deg/s turn
        samples.extend((0..500).map(|_| {
            sample(
                &mut rng,
                f0 + Vector3::new(0.3, 0.0, 0.0),
                bias + Vector3::new(0.0, 0.0, 0.035),
                0.05,
                0.01,
            )
        }));
        let s = detect_stationary_start(&samples, StationaryConfig::default()).unwrap();
        // 20 whole windows; the window that holds the pull-away fails
        assert_eq!(s.samples, 2000);
        assert!((s.duration - 20.0).abs() < 1e-9);
        // means within 4 standard errors of the truth
        let se_f = 0.05 / (2000.0_f64).sqrt();
        let se_w = 0.01 / (2000.0_f64).sqrt();
        assert!(
            (s.mean_specific_force - f0).amax() < 4.0 * se_f,
            "{}",
            s.mean_specific_force - f0
        );
        assert!(
            (s.mean_angular_rate - bias).amax() < 4.0 * se_w,
            "{}",
            s.mean_angular_rate - bias
        );
        assert!((s.angular_rate_std.x - 0.01).abs() < 1e-3);
    }

    #[test]
    fn a_moving_start_has_only_its_first_window_and_garbage_is_refused() {
        let mut rng = StdRng::seed_from_u64(1);
        let f0 = Vector3::new(0.0, 0.0, -9.8);
        let samples: Vec<ImuSample> = (0..1000)
            .map(|k| {
                sample(
                    &mut rng,
                    f0 + Vector3::new(0.002 * k as f64, 0.0, 0.0),
                    Vector3::zeros(),
                    0.01,
                    1e-3,
                )
            })
            .collect();
        let s = detect_stationary_start(&samples, StationaryConfig::default()).unwrap();
        assert_eq!(s.samples, 100);
        assert!(matches!(
            detect_stationary_start(&samples[..99], StationaryConfig::default()),
            Err(AlignmentError::NoSamples { .. })
        ));
        let bad = StationaryConfig {
            window: 1,
            ..StationaryConfig::default()
        };
        assert!(StationaryDetector::new(bad).is_err());
        let mut nan = samples.clone();
        nan[150].dt = f64::NAN;
        assert_eq!(
            detect_stationary_start(&nan, StationaryConfig::default())
                .unwrap()
                .samples,
            100
        );
    }

    #[test]
    fn course_heading_quadrants_and_its_sigma_against_monte_carlo() {
        let deg = |h: f64| h.to_degrees();
        for (vn, ve, want) in [
            (5.0, 0.0, 0.0),
            (0.0, 5.0, 90.0),
            (-5.0, 0.0, 180.0),
            (0.0, -5.0, 270.0),
            (3.0, -3.0, 315.0),
        ] {
            let c = heading_from_course(vn, ve, 0.0, 0.0, 1.0).unwrap();
            assert!(
                (deg(c.heading) - want).abs() < 1e-12,
                "{vn} {ve}: {}",
                deg(c.heading)
            );
        }
        assert!(heading_from_course(0.5, 0.5, 0.01, 0.01, 1.0).is_err());
        assert!(heading_from_course(f64::NAN, 5.0, 0.01, 0.01, 1.0).is_err());
        // first-order sigma against the spread of a seeded Monte Carlo
        let (vn, ve, sn, se) = (2.4, -1.9, 0.05, 0.08);
        let c = heading_from_course(vn, ve, sn, se, 1.0).unwrap();
        let mut rng = StdRng::seed_from_u64(42);
        let (nn, ne) = (Normal::new(0.0, sn).unwrap(), Normal::new(0.0, se).unwrap());
        let draws: Vec<f64> = (0..20_000)
            .map(|_| {
                let h = heading_from_course(
                    vn + nn.sample(&mut rng),
                    ve + ne.sample(&mut rng),
                    sn,
                    se,
                    0.1,
                )
                .unwrap()
                .heading;
                (h - c.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI
            })
            .collect();
        let spread = (draws.iter().map(|d| d * d).sum::<f64>() / draws.len() as f64).sqrt();
        assert!(
            (spread / c.sigma - 1.0).abs() < 0.03,
            "{spread} vs {}",
            c.sigma
        );
    }
}
