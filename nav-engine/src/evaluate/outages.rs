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
}
