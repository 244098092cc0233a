//! The simulated flight's solution against its truth: position errors, their statistics and
//! the consistency of the reported standard deviations.
//!
//! Per epoch the position error is resolved north, east, down at the true position
//! (`δN = δφ (R_N + h)`, `δE = δλ (R_E + h) cos φ`, `δD = −δh`; Groves 2013, eq. 2.119),
//! with the solution's standard deviations `σ_N, σ_E, σ_D`:
//! - horizontal `√(δN² + δE²)` and vertical `|δD|`: RMS and maximum over the epochs;
//! - the position NEES of the diagonal, `(δN/σ_N)² + (δE/σ_E)² + (δD/σ_D)²`, averaged and
//!   divided by its 3 degrees of freedom (about 1 for a consistent filter; the
//!   off-diagonal correlations of the position block are left out);
//! - the share of epoch-axes with `|δ| ≤ 3σ` (99.7 % for Gaussian errors);
//! - the GNSS updates' mean NIS per degree of freedom (about 1 when the innovation
//!   covariance is right; Bar-Shalom et al. 2001, §5.4).

use ins_models::earth::{meridian_radius, prime_vertical_radius};
use ins_models::simulator::TruthSample;
use nav_engine::engine::{AidOutcome, EngineError, Sink, Solution};
use serde::Serialize;

/// Error statistics of one flight.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlightErrors {
    /// Epochs compared with the truth.
    pub epochs: u64,
    /// RMS horizontal position error \[m\].
    pub rms_h: f64,
    /// Largest horizontal position error \[m\].
    pub max_h: f64,
    /// RMS vertical position error \[m\].
    pub rms_v: f64,
    /// Largest vertical position error \[m\].
    pub max_v: f64,
    /// Mean position NEES (diagonal) per degree of freedom.
    pub nees_per_dof: f64,
    /// Share of epoch-axes whose error is within 3σ.
    pub within_3_sigma: f64,
    /// Mean NIS per degree of freedom of the accepted GNSS updates.
    pub nis_per_dof: f64,
}

/// A [`Sink`] that compares every epoch with the truth at the same time.
#[derive(Debug, Clone)]
pub struct FlightSink<'a> {
    truth: &'a [TruthSample],
    next: usize,
    epochs: u64,
    sum_h2: f64,
    sum_v2: f64,
    max_h: f64,
    max_v: f64,
    sum_nees: f64,
    within: u64,
    sum_nis: f64,
    nis_dof: u64,
}

impl<'a> FlightSink<'a> {
    /// A sink over the truth samples, in time order.
    pub fn new(truth: &'a [TruthSample]) -> Self {
        Self {
            truth,
            next: 0,
            epochs: 0,
            sum_h2: 0.0,
            sum_v2: 0.0,
            max_h: 0.0,
            max_v: 0.0,
            sum_nees: 0.0,
            within: 0,
            sum_nis: 0.0,
            nis_dof: 0,
        }
    }

    /// The truth sample at `time` (`None` if there is none within 1 µs).
    fn truth_at(&mut self, time: f64) -> Option<TruthSample> {
        while self.truth.get(self.next).is_some_and(|t| t.t < time - 1e-6) {
            self.next += 1;
        }
        self.truth
            .get(self.next)
            .filter(|t| (t.t - time).abs() <= 1e-6)
            .copied()
    }

    /// The statistics.
    pub fn finish(&self) -> FlightErrors {
        let n = self.epochs.max(1) as f64;
        FlightErrors {
            epochs: self.epochs,
            rms_h: (self.sum_h2 / n).sqrt(),
            max_h: self.max_h,
            rms_v: (self.sum_v2 / n).sqrt(),
            max_v: self.max_v,
            nees_per_dof: self.sum_nees / (3.0 * n),
            within_3_sigma: self.within as f64 / (3.0 * n),
            nis_per_dof: self.sum_nis / self.nis_dof.max(1) as f64,
        }
    }
}

/// Position error north, east, down of `s` against `t` \[m\].
pub fn position_error_ned(s: &Solution, t: &TruthSample) -> [f64; 3] {
    let (lat, lon) = (s.latitude_deg.to_radians(), s.longitude_deg.to_radians());
    [
        (lat - t.lat) * (meridian_radius(t.lat) + t.h),
        (lon - t.lon) * (prime_vertical_radius(t.lat) + t.h) * t.lat.cos(),
        t.h - s.height,
    ]
}

impl Sink for FlightSink<'_> {
    fn epoch(&mut self, s: &Solution) -> Result<(), EngineError> {
        let Some(t) = self.truth_at(s.time) else {
            return Ok(());
        };
        let e = position_error_ned(s, &t);
        let sd = [s.sd_north, s.sd_east, s.sd_down];
        let h2 = e[0] * e[0] + e[1] * e[1];
        self.epochs += 1;
        self.sum_h2 += h2;
        self.sum_v2 += e[2] * e[2];
        self.max_h = self.max_h.max(h2.sqrt());
        self.max_v = self.max_v.max(e[2].abs());
        for i in 0..3 {
            let z = e[i] / sd[i];
            self.sum_nees += z * z;
            self.within += u64::from(z.abs() <= 3.0);
        }
        Ok(())
    }

    fn aid(&mut self, o: &AidOutcome) -> Result<(), EngineError> {
        if o.accepted {
            self.sum_nis += o.nis;
            self.nis_dof += o.dim as u64;
        }
        Ok(())
    }
}
