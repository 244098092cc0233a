//! `nav observability --model …`: the INS cases through the binary (JSON and text), and
//! its usage errors. The analytic subspaces themselves are checked in the binary's unit
//! tests (`observability::classic_tests`).

use crate::common;

use common::{nav, stderr, stdout};
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let mut all = vec!["observability"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = nav(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    serde_json::from_str(&stdout(&out)).expect("one JSON object")
}

fn names(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|d| d["name"].as_str().unwrap().to_string())
        .collect()
}

/// Stationary, position aiding: rank 12 of 15, the three tilt/heading–bias balances, and
/// every bias state touched by one of them.
#[test]
fn stationary_position_aiding_leaves_three_directions() {
    let j = json(&[
        "--model",
        "ins15",
        "--aid",
        "gnss-position",
        "--interval",
        "5",
    ]);
    assert_eq!(j["whole_run"]["rank"], 12);
    let unobservable = names(&j["whole_run"]["unobservable"]);
    assert_eq!(unobservable.len(), 3, "{unobservable:?}");
    let all = unobservable.join(" ");
    for state in ["ψ_E", "ψ_N", "ψ_U", "ΔB_ax", "ΔB_ay", "ΔB_gy"] {
        assert!(all.contains(state), "{state} missing from {all}");
    }
    // position, velocity and the vertical accelerometer bias are observable
    for s in j["degree_of_observability"].as_array().unwrap() {
        let name = s["state"].as_str().unwrap();
        let observable = s["unobservable_fraction"].as_f64().unwrap() < 1e-6;
        let expected = name.starts_with("ΔR") || name.starts_with("δv") || name == "ΔB_az";
        assert_eq!(observable, expected, "{name}");
    }
    // the single static leg: stripped = total
    let legs = j["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 1);
    assert_eq!(legs[0]["stripped_rank"], 12);
    assert_eq!(legs[0]["total_rank"], 12);
}

/// Velocity aiding at rest: six directions (the three above and the position errors).
#[test]
fn stationary_velocity_aiding_leaves_six_directions() {
    let j = json(&[
        "--model",
        "ins15",
        "--aid",
        "gnss-velocity",
        "--interval",
        "5",
    ]);
    assert_eq!(j["whole_run"]["rank"], 9);
    assert_eq!(j["whole_run"]["unobservable"].as_array().unwrap().len(), 6);
}

/// Accelerating and turning recovers full rank with position aiding; the rank grows in the
/// accelerate and turn legs, not while static.
#[test]
fn turns_make_the_fifteen_states_observable() {
    let j = json(&[
        "--model",
        "ins15",
        "--trajectory",
        "turns",
        "--interval",
        "2",
    ]);
    assert_eq!(j["whole_run"]["rank"], 15);
    assert_eq!(j["whole_run"]["unobservable"].as_array().unwrap().len(), 0);
    let changes = j["rank_changes"].as_array().unwrap();
    let static_rank = changes
        .iter()
        .filter(|c| c["leg_kind"] == "static")
        .map(|c| c["rank"].as_u64().unwrap())
        .max()
        .unwrap();
    assert_eq!(static_rank, 12);
    let full = changes.iter().find(|c| c["rank"] == 15).unwrap();
    assert_ne!(full["leg_kind"], "static");
    let legs = j["legs"].as_array().unwrap();
    assert_eq!(legs[0]["stripped_rank"], 12);
    assert_eq!(legs.last().unwrap()["stripped_rank"], 15);
}

/// The text report names the directions and prints both degree-of-observability measures.
#[test]
fn text_report() {
    let out = nav(&["observability", "--model", "ins9", "--aid", "gnss-velocity"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("rank 8 of 9"), "{text}");
    assert!(text.contains("unobservable: "), "{text}");
    assert!(text.contains("P/P̄"), "{text}");
}

/// Usage errors: no problem and no model, INS options without a model, a bad interval.
#[test]
fn usage_errors() {
    let out = nav(&["observability"]);
    assert_eq!(out.status.code(), Some(2));
    let out = nav(&["observability", "--aid", "gnss-velocity"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = nav(&["observability", "--model", "ins15", "--interval", "0"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("--interval"), "{}", stderr(&out));
}
