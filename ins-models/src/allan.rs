//! Allan variance of an inertial sensor's output, and the noise terms read from it: the
//! random walk of the angle or velocity (the white noise of the rate), the bias
//! instability (the flicker floor) and the rate random walk (IEEE Std 952-1997, annex C;
//! El-Sheimy, Hou & Niu 2008).
//!
//! From the integrated output `θ_k` (angle or velocity at sample `k`, interval `Δt`) the
//! overlapping Allan variance of the rate at the cluster time `τ = mΔt` is
//!
//! $$ \sigma^2(\tau) = \frac{1}{2\tau^2 (N - 2m)} \sum_{k=0}^{N-2m-1} \big(\theta_{k+2m} - 2\theta_{k+m} + \theta_k\big)^2 $$
//!
//! and on a log–log plot each noise has its slope: a random walk of the integral with
//! density `N` gives `σ(τ) = N/√τ` (slope −½, read at `τ = 1 s`), a bias instability `B`
//! the flat floor `σ ≈ 0.664 B`, a rate random walk `K` gives `K √(τ/3)` (slope +½, read
//! at `τ = 3 s`).

/// One point of the Allan deviation curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllanPoint {
    /// Cluster time `τ` \[s\].
    pub tau: f64,
    /// Allan deviation `σ(τ)` (units of the rate).
    pub deviation: f64,
    /// Independent clusters behind it, `N / m` (its relative uncertainty is about
    /// `1/√(2(clusters − 1))`).
    pub clusters: usize,
}

/// The overlapping Allan deviation of the rate whose running integral is `theta` (sample
/// 0 the start, interval `dt`), at cluster sizes spaced by `per_decade` per decade up to a
/// ninth of the record (at least nine clusters).
pub fn allan_deviation(theta: &[f64], dt: f64, per_decade: usize) -> Vec<AllanPoint> {
    let n = theta.len();
    if n < 3 || dt.is_nan() || dt <= 0.0 {
        return Vec::new();
    }
    let mut sizes: Vec<usize> = Vec::new();
    let step = 10f64.powf(1.0 / per_decade.max(1) as f64);
    let mut m = 1.0_f64;
    while (m as usize) <= (n - 1) / 9 {
        let k = m.round() as usize;
        if sizes.last() != Some(&k) {
            sizes.push(k);
        }
        m *= step;
    }
    sizes
        .into_iter()
        .map(|m| {
            let tau = m as f64 * dt;
            let terms = n - 2 * m;
            let sum: f64 = (0..terms)
                .map(|k| {
                    let d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
                    d * d
                })
                .sum();
            AllanPoint {
                tau,
                deviation: (sum / (2.0 * tau * tau * terms as f64)).sqrt(),
                clusters: (n - 1) / m,
            }
        })
        .collect()
}

/// The noise terms read from a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseTerms {
    /// Random walk of the integral `N` (angle: rad/√s; velocity: m/s/√s): the −½-slope
    /// line through the curve's short-τ points, at `τ = 1 s`.
    pub random_walk: f64,
    /// Bias instability `B` (units of the rate): the curve's minimum over 0.664.
    pub bias_instability: f64,
    /// Cluster time of that minimum \[s\].
    pub bias_instability_tau: f64,
}

/// Reads the terms: `N` by least squares of `log σ + ½ log τ` over the points whose local
/// slope is within 0.25 of −½ (the white-noise region), the first third of the curve if
/// none is; `B` from the minimum.
pub fn noise_terms(curve: &[AllanPoint]) -> Option<NoiseTerms> {
    let min = curve
        .iter()
        .filter(|p| p.deviation.is_finite() && p.deviation > 0.0)
        .min_by(|a, b| a.deviation.total_cmp(&b.deviation))?;
    let slope = |i: usize| {
        let (a, b) = (&curve[i], &curve[i + 1]);
        (b.deviation.ln() - a.deviation.ln()) / (b.tau.ln() - a.tau.ln())
    };
    let white: Vec<&AllanPoint> = (0..curve.len().saturating_sub(1))
        .filter(|&i| (slope(i) + 0.5).abs() < 0.25)
        .map(|i| &curve[i])
        .collect();
    let region: Vec<&AllanPoint> = if white.is_empty() {
        curve.iter().take(curve.len().div_ceil(3)).collect()
    } else {
        white
    };
    // log N = mean of (log σ + ½ log τ): the −½ line through the points
    let log_n = region
        .iter()
        .map(|p| p.deviation.ln() + 0.5 * p.tau.ln())
        .sum::<f64>()
        / region.len() as f64;
    Some(NoiseTerms {
        random_walk: log_n.exp(),
        bias_instability: min.deviation / 0.664,
        bias_instability_tau: min.tau,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normals(seed: u64, n: usize) -> Vec<f64> {
        let mut rng = estimation_core::random::SplitMix64::new(seed);
        (0..n).map(|_| rng.normal()).collect()
    }

    /// White rate noise of density `N` integrates to a random walk whose Allan deviation is
    /// `N/√τ`: the curve follows it within its cluster statistics and `N` comes back to 2 %;
    /// a constant bias changes nothing (it cancels in the second difference).
    #[test]
    fn white_rate_noise_gives_its_random_walk() {
        let (dt, density): (f64, f64) = (0.01, 2e-3);
        let w = normals(7, 200_000);
        let mut theta = vec![0.0];
        for x in &w {
            let last = *theta.last().unwrap_or(&0.0);
            theta.push(last + (0.3 + density / dt.sqrt() * x) * dt);
        }
        let curve = allan_deviation(&theta, dt, 10);
        assert!(curve.len() > 30);
        for p in &curve {
            let expected = density / p.tau.sqrt();
            let tolerance = 4.0 / (2.0 * (p.clusters as f64 - 1.0)).sqrt();
            assert!(
                (p.deviation / expected - 1.0).abs() < tolerance,
                "τ {}: {} against {expected}",
                p.tau,
                p.deviation
            );
        }
        let terms = noise_terms(&curve).expect("terms");
        assert!(
            (terms.random_walk / density - 1.0).abs() < 0.02,
            "{terms:?}"
        );
    }

    /// A bias that random-walks (rate random walk `K`) rises as `K √(τ/3)`: with white noise
    /// below it the curve has its minimum between the two regions, and B is read there.
    #[test]
    fn a_rate_random_walk_rises_with_slope_one_half() {
        let (dt, n_white, k_rrw): (f64, f64, f64) = (0.01, 1e-3, 1e-4);
        let w = normals(11, 300_000);
        let v = normals(12, 300_000);
        let (mut theta, mut bias) = (vec![0.0], 0.0);
        for (x, y) in w.iter().zip(&v) {
            bias += k_rrw * dt.sqrt() * y;
            let last = *theta.last().unwrap_or(&0.0);
            theta.push(last + (bias + n_white / dt.sqrt() * x) * dt);
        }
        let curve = allan_deviation(&theta, dt, 10);
        let terms = noise_terms(&curve).expect("terms");
        assert!(
            (terms.random_walk / n_white - 1.0).abs() < 0.05,
            "{terms:?}"
        );
        // the white and the rate-random-walk lines cross at τ = √3 N/K ≈ 17 s
        assert!(
            terms.bias_instability_tau > 3.0 && terms.bias_instability_tau < 100.0,
            "{terms:?}"
        );
        let late = curve.last().expect("points");
        let expected = k_rrw * (late.tau / 3.0).sqrt();
        assert!(
            (late.deviation / expected - 1.0).abs() < 0.6,
            "{late:?} against {expected}"
        );
    }
}
