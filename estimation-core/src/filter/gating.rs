//! Chi-square innovation gating.

use crate::{EstimationError, Real, Result};

/// Which measurements an update accepts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Gate<T> {
    /// Accept every measurement.
    #[default]
    None,
    /// Accept when the NIS is below the χ²(m) quantile of this probability (e.g. 0.999).
    Probability(T),
    /// Accept when the NIS is below this threshold.
    Threshold(T),
}

impl<T: Real> Gate<T> {
    /// The NIS threshold for an `m`-dimensional measurement, or `None` for no gate.
    pub fn threshold(&self, m: usize) -> Result<Option<T>> {
        match *self {
            Gate::None => Ok(None),
            Gate::Threshold(t) => {
                if t > T::zero() {
                    Ok(Some(t))
                } else {
                    Err(EstimationError::InvalidParameter {
                        what: "gate threshold",
                        reason: "must be positive",
                    })
                }
            }
            Gate::Probability(p) => Ok(Some(T::of(chi_square_quantile(p.to_f64_lossless(), m)?))),
        }
    }
}

/// The `p`-quantile of the χ² distribution with `dof` degrees of freedom.
///
/// Solves `P(dof/2, x/2) = p` for the regularized lower incomplete gamma function `P` by
/// safeguarded Newton iteration, to about 1e-12 relative.
pub fn chi_square_quantile(p: f64, dof: usize) -> Result<f64> {
    if !(p > 0.0 && p < 1.0) {
        return Err(EstimationError::InvalidParameter {
            what: "gate probability",
            reason: "must lie in (0, 1)",
        });
    }
    if dof == 0 {
        return Err(EstimationError::InvalidParameter {
            what: "degrees of freedom",
            reason: "must be positive",
        });
    }
    let a = dof as f64 / 2.0;
    // Wilson–Hilferty start
    let k = dof as f64;
    let z = normal_quantile(p);
    let c = 2.0 / (9.0 * k);
    let mut x = (k * (1.0 - c + z * c.sqrt()).powi(3)).max(1e-8);
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    let ln_gamma_a = ln_gamma(a);
    for _ in 0..200 {
        let f = regularized_gamma_p(a, x / 2.0) - p;
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        // density of χ²(k) at x
        let pdf = ((a - 1.0) * (x / 2.0).ln() - x / 2.0 - ln_gamma_a).exp() / 2.0;
        let mut next = if pdf > 0.0 { x - f / pdf } else { f64::NAN };
        if !(next > lo && next < hi && next.is_finite()) {
            next = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * x.max(1.0)
            };
        }
        if (next - x).abs() <= 1e-14 * x.max(1e-300) {
            return Ok(next);
        }
        x = next;
    }
    Ok(x)
}

/// Regularized lower incomplete gamma function `P(a, x)`.
pub(crate) fn regularized_gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let ln_prefix = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        // series Σ xⁿ / (a (a+1) … (a+n))
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut n = 1.0;
        while term.abs() > sum.abs() * 1e-17 && n < 10_000.0 {
            term *= x / (a + n);
            sum += term;
            n += 1.0;
        }
        (sum * ln_prefix.exp()).min(1.0)
    } else {
        // continued fraction for Q(a, x) (modified Lentz)
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        let mut i = 1.0;
        loop {
            let an = -i * (i - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            i += 1.0;
            if (delta - 1.0).abs() < 1e-16 || i > 10_000.0 {
                break;
            }
        }
        (1.0 - ln_prefix.exp() * h).max(0.0)
    }
}

/// `ln Γ(a)` for `a > 0` (Lanczos approximation, g = 7, 9 terms; ~1e-15 relative).
pub(crate) fn ln_gamma(a: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if a < 0.5 {
        // reflection
        let pi = std::f64::consts::PI;
        return (pi / (pi * a).sin()).ln() - ln_gamma(1.0 - a);
    }
    let a = a - 1.0;
    let mut s = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        s += c / (a + i as f64);
    }
    let t = a + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (a + 0.5) * t.ln() - t + s.ln()
}

/// Standard normal quantile (Acklam's rational approximation, ~1e-9), used as a start.
fn normal_quantile(p: f64) -> f64 {
    let a = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    let b = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    let c = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    let d = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let pl = 0.02425;
    if p < pl {
        let q = (-2.0 * p.ln()).sqrt();
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    } else if p <= 1.0 - pl {
        let q = p - 0.5;
        let r = q * q;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    } else {
        let q = (-2.0 * (1.0 - p).ln()).sqrt();
        -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table values (e.g. Abramowitz & Stegun, table 26.8).
    #[test]
    fn quantiles_match_tables() {
        let cases = [
            (0.95, 1, 3.841_458_820_694_124),
            (0.99, 1, 6.634_896_601_021_214),
            (0.95, 2, 5.991_464_547_107_979),
            (0.999, 3, 16.266_236_196_238_13),
            (0.95, 6, 12.591_587_243_743_977),
            (0.025, 9, 2.700_389_499_980_358),
            (0.975, 27, 43.194_510_966_156_89),
        ];
        for (p, k, want) in cases {
            let got = chi_square_quantile(p, k).unwrap();
            assert!(
                (got - want).abs() < 1e-9 * want,
                "p={p} k={k}: {got} vs {want}"
            );
        }
        assert!(chi_square_quantile(1.0, 3).is_err());
        assert!(chi_square_quantile(0.5, 0).is_err());
    }
}
