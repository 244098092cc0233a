//! Thinning a long series for drawing, keeping its envelope.

/// The points `(time, value)` of a series thinned to at most about `2 * buckets` points:
/// the samples are cut into `buckets` runs of equal count and each run contributes its
/// minimum and its maximum, in time order. Non-finite samples are skipped. A series with
/// at most `2 * buckets` finite samples is returned whole.
///
/// Keeping both extremes (rather than every k-th sample) means a one-sample spike, an
/// outage's peak error or a gated outlier's NIS stays visible however long the run.
pub fn decimate(time: &[f64], values: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = time
        .iter()
        .zip(values)
        .filter(|(t, v)| t.is_finite() && v.is_finite())
        .map(|(&t, &v)| (t, v))
        .collect();
    let buckets = buckets.max(1);
    if points.len() <= 2 * buckets {
        return points;
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let run = &points[b * points.len() / buckets..(b + 1) * points.len() / buckets];
        let mut low = 0;
        let mut high = 0;
        for (i, p) in run.iter().enumerate() {
            if p.1 < run[low].1 {
                low = i;
            }
            if p.1 > run[high].1 {
                high = i;
            }
        }
        let (first, second) = if low <= high {
            (low, high)
        } else {
            (high, low)
        };
        out.push(run[first]);
        if second != first {
            out.push(run[second]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn short_series_pass_whole_without_non_finite_points() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let v = [1.0, f64::NAN, 3.0, f64::INFINITY];
        assert_eq!(decimate(&t, &v, 10), vec![(0.0, 1.0), (2.0, 3.0)]);
    }

    #[test]
    fn a_single_spike_survives_thinning() {
        let t: Vec<f64> = (0..100_000).map(|i| i as f64 * 0.01).collect();
        let mut v: Vec<f64> = t.iter().map(|t| (t * 0.1).sin()).collect();
        v[54_321] = 40.0;
        let d = decimate(&t, &v, 500);
        assert!(d.len() <= 1000);
        assert!(d.contains(&(t[54_321], 40.0)));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(6), ..ProptestConfig::default() })]
        /// The thinned series is a time-ordered subset with the same extremes.
        #[test]
        fn keeps_order_extremes_and_bound(values in proptest::collection::vec(-1e3..1e3f64, 1..3000), buckets in 1usize..200) {
            let time: Vec<f64> = (0..values.len()).map(|i| i as f64).collect();
            let d = decimate(&time, &values, buckets);
            prop_assert!(d.len() <= 2 * buckets.max(1));
            prop_assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
            for &(t, v) in &d {
                prop_assert_eq!(values[t as usize], v);
            }
            let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let min = values.iter().copied().fold(f64::INFINITY, f64::min);
            prop_assert!(d.iter().any(|p| p.1 == max));
            prop_assert!(d.iter().any(|p| p.1 == min));
        }
    }
}
