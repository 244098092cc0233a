//! Outage windows, from the `outages` array of an `info.json` file
//! (`[[start, end], ...]`, GPS seconds of week; other keys are ignored).

use std::path::Path;

use super::EvaluationError;

/// GNSS outage windows `[start, end)` in GPS seconds of week, in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outages {
    /// The windows.
    pub windows: Vec<(f64, f64)>,
}

/// A rule for outage windows: the first starts `first_start_s` after an origin (the first
/// GNSS epoch), each lasts `length_s`, one starts every `period_s`, and none ends later than
/// `end_margin_s` before the end of the data (info.json's are 40, 15, 45 and 0 s).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutageSchedule {
    /// Start of the first window after the origin \[s\].
    #[serde(deserialize_with = "crate::checked::non_negative")]
    pub first_start_s: f64,
    /// Length of each window \[s\].
    #[serde(deserialize_with = "crate::checked::positive")]
    pub length_s: f64,
    /// From one window's start to the next's \[s\] (at least the length).
    #[serde(deserialize_with = "crate::checked::positive")]
    pub period_s: f64,
    /// No window ends within this time of the end \[s\].
    #[serde(default, deserialize_with = "crate::checked::non_negative")]
    pub end_margin_s: f64,
}

impl OutageSchedule {
    /// The windows between `origin` and `end` \[s of week\] (`end` infinite: as far as
    /// `limit` windows; a period shorter than the length is taken as the length, so windows
    /// never overlap).
    pub fn windows(&self, origin: f64, end: f64, limit: usize) -> Vec<(f64, f64)> {
        let period = self.period_s.max(self.length_s);
        let last_end = end - self.end_margin_s;
        (0..limit)
            .map(|k| origin + self.first_start_s + k as f64 * period)
            .map(|start| (start, start + self.length_s))
            .take_while(|&(_, stop)| stop <= last_end)
            .collect()
    }
}

#[derive(serde::Deserialize)]
struct InfoFile {
    outages: Vec<(f64, f64)>,
}

impl Outages {
    /// Reads the `outages` array of a JSON file; windows must be finite, non-empty and in
    /// increasing, non-overlapping order.
    pub fn from_json_file(path: impl AsRef<Path>) -> Result<Self, EvaluationError> {
        let path = path.as_ref();
        let bad = |problem: String| EvaluationError::Outages {
            path: path.to_path_buf(),
            problem,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let info: InfoFile =
            serde_json::from_str(&text).map_err(|e| bad(format!("invalid JSON: {e}")))?;
        let mut previous_end = f64::NEG_INFINITY;
        for (k, &(start, end)) in info.outages.iter().enumerate() {
            if !(start.is_finite() && end.is_finite() && start < end) {
                return Err(bad(format!("outage {k}: invalid window [{start}, {end}]")));
            }
            if start < previous_end {
                return Err(bad(format!(
                    "outage {k}: starts before the previous one ends"
                )));
            }
            previous_end = end;
        }
        Ok(Self {
            windows: info.outages,
        })
    }

    /// The windows of both, in time order.
    pub fn merged(mut self, more: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.windows.extend(more);
        self.windows.sort_by(|a, b| a.0.total_cmp(&b.0));
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule reproduces the 11 windows of drive_0708's `info.json`: GNSS start
    /// 243258.499, first at +40 s, 15 s long, every 45 s, within the 549 s of data.
    #[test]
    fn the_schedule_gives_the_windows_of_the_rule() {
        let rule = OutageSchedule {
            first_start_s: 40.0,
            length_s: 15.0,
            period_s: 45.0,
            end_margin_s: 0.0,
        };
        let w = rule.windows(243_258.499, 243_807.499, 1000);
        assert_eq!(w.len(), 11);
        assert_eq!(w[0], (243_298.499, 243_313.499));
        assert!((w[10].0 - 243_748.499).abs() < 1e-9);
        // a margin drops the windows that end too late
        let margin = OutageSchedule {
            end_margin_s: 50.0,
            ..rule
        };
        assert_eq!(margin.windows(243_258.499, 243_807.499, 1000).len(), 10);
        // an open end takes the limit
        assert_eq!(rule.windows(0.0, f64::INFINITY, 7).len(), 7);
    }
}
