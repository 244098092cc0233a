//! JSON forms of the observability results.

use estimation_core::observability::{NamedDirection, ObservabilityReport};
use serde_json::{Value, json};

/// A named direction: its printed name and its terms.
pub fn direction(d: &NamedDirection) -> Value {
    json!({
        "name": d.to_string(),
        "terms": d.terms.iter().map(|(s, c)| json!({"state": s, "coefficient": c})).collect::<Vec<_>>(),
    })
}

/// A finite number, or `null` (JSON has no infinity).
pub(super) fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// The report as JSON.
pub fn report(r: &ObservabilityReport) -> Value {
    json!({
        "rank": r.rank(),
        "states": r.dim(),
        "rows": r.rows,
        "scaling": r.scaling.to_string(),
        "units": r.units.iter().copied().collect::<Vec<_>>(),
        "threshold": r.threshold(),
        "singular_values": r.singular_values(),
        "unobservable": r.unobservable.iter().map(direction).collect::<Vec<_>>(),
        "weakest_observable": r.weakest_observable(3).iter().map(|d| json!({
            "relative_singular_value": d.relative,
            "direction": direction(&d.direction),
        })).collect::<Vec<_>>(),
        "per_state": r.states.iter().map(|s| json!({
            "state": s.name,
            "observable": s.is_observable(),
            "unobservable_fraction": s.unobservable_fraction,
            "information_std": finite_or_null(s.information_std),
        })).collect::<Vec<_>>(),
    })
}
