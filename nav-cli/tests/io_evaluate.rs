//! `nav evaluate` on KF-GINS's own outputs reproduces the peer figures of
//! `kf-gins-reference/eval_{outage,full}.json`.

use std::path::PathBuf;

use nav_cli::evaluate_cmd::{Args, evaluate_files};
use nav_engine::evaluate::{Evaluation, EvaluationConfig, Outages, Reference, evaluate};
use nav_engine::io::kfgins_nav::NavResultReader;
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/drive_0708");

fn path(p: &str) -> PathBuf {
    PathBuf::from(format!("{DATA}/{p}"))
}

fn peer(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path(name)).unwrap()).unwrap()
}

fn run(solution: &str, outages: bool) -> Evaluation {
    evaluate_files(&Args {
        solution: path(solution),
        reference: path("raw/gnss_1934_sf.pos"),
        outages: outages.then(|| path("kf-gins-format/info.json")),
        json: false,
        lever_arm: vec![0.0, -0.05, 0.0],
        skip: 100.0,
    })
    .unwrap()
}

/// |ours − theirs| ≤ tol, with a message naming the figure.
fn close(what: &str, ours: f64, theirs: &Value, tol: f64) {
    let theirs = theirs.as_f64().unwrap_or_else(|| panic!("{what} missing"));
    assert!(
        (ours - theirs).abs() <= tol,
        "{what}: ours {ours}, peer {theirs}"
    );
}

const MM: f64 = 1e-3;

#[test]
fn outage_run_reproduces_eval_outage_json() {
    let e = run("kf-gins-reference/navresult_outage.nav.gz", true);
    let p = peer("kf-gins-reference/eval_outage.json");
    assert_eq!(e.n_nav_epochs as u64, p["n_nav_epochs"].as_u64().unwrap());
    assert_eq!(e.n_eval_gnss as u64, p["n_eval_gnss"].as_u64().unwrap());
    let a = &e.all_after_skip;
    let pa = &p["all_after100s"];
    close("rmsH", a.rms_h, &pa["rmsH"], MM);
    close("maxH", a.max_h, &pa["maxH"], MM);
    close("rmsV", a.rms_v, &pa["rmsV"], MM);
    close("maxV", a.max_v, &pa["maxV"], MM);
    close("rmsVel3", a.rms_vel3.unwrap(), &pa["rmsVel3"], MM);
    for (key, o) in [
        ("outages_all", e.outages_all.unwrap()),
        ("outages_excl_first", e.outages_excl_first.unwrap()),
    ] {
        let po = &p[key];
        assert_eq!(o.n as u64, po["n"].as_u64().unwrap());
        close("rms_of_maxH", o.rms_of_max_h, &po["rms_of_maxH"], MM);
        close("max_maxH", o.max_max_h, &po["max_maxH"], MM);
        close("rms_of_maxV", o.rms_of_max_v, &po["rms_of_maxV"], MM);
        close("max_maxV", o.max_max_v, &po["max_maxV"], MM);
        close("rmsH_in", o.rms_h_in, &po["rmsH_in"], MM);
        close("rmsV_in", o.rms_v_in, &po["rmsV_in"], MM);
        close("rmsVel3_in", o.rms_vel3_in.unwrap(), &po["rmsVel3_in"], MM);
    }
    let per = p["per_outage"].as_array().unwrap();
    assert_eq!(e.per_outage.len(), per.len());
    // The peer rounds per-outage figures to 1 mm: agree to rounding.
    for (ours, theirs) in e.per_outage.iter().zip(per) {
        let k = ours.k;
        close(
            &format!("outage {k} start"),
            ours.start,
            &theirs["start"],
            MM,
        );
        close(
            &format!("outage {k} maxH"),
            ours.max_h,
            &theirs["maxH"],
            0.5 * MM + 1e-9,
        );
        close(
            &format!("outage {k} maxV"),
            ours.max_v,
            &theirs["maxV"],
            0.5 * MM + 1e-9,
        );
        close(
            &format!("outage {k} endH"),
            ours.end_h,
            &theirs["endH"],
            0.5 * MM + 1e-9,
        );
        close(
            &format!("outage {k} dist"),
            ours.dist.unwrap(),
            &theirs["dist"],
            0.5 * MM + 1e-9,
        );
    }
    let g = e.gnss_on_after_skip.unwrap();
    close("gnss_on rmsH", g.rms_h, &p["gnss_on_after100s"]["rmsH"], MM);
    close("gnss_on rmsV", g.rms_v, &p["gnss_on_after100s"]["rmsV"], MM);
    // The headline figures, far tighter than the 1 mm asked for.
    let o = e.outages_all.unwrap();
    assert!((o.rms_of_max_h - 7.349_742_497_780_723).abs() < 1e-6);
    assert!((o.rms_of_max_v - 1.034_411_287_080_655_4).abs() < 1e-6);
}

#[test]
fn full_run_reproduces_eval_full_json() {
    let e = run("kf-gins-reference/navresult_full.nav.gz", false);
    let p = peer("kf-gins-reference/eval_full.json");
    assert_eq!(e.n_eval_gnss as u64, p["n_eval_gnss"].as_u64().unwrap());
    let a = &e.all_after_skip;
    let pa = &p["all_after100s"];
    close("rmsH", a.rms_h, &pa["rmsH"], 1e-6);
    close("maxH", a.max_h, &pa["maxH"], 1e-5);
    close("rmsV", a.rms_v, &pa["rmsV"], 1e-6);
    close("maxV", a.max_v, &pa["maxV"], 1e-5);
    close("rmsVel3", a.rms_vel3.unwrap(), &pa["rmsVel3"], 1e-6);
    assert!(e.outages_all.is_none() && e.per_outage.is_empty());
}

/// The lever arm matters at the centimetre level: without it the full-GNSS horizontal RMS
/// moves by more than a centimetre, so the reproduction above does test the lever-arm term.
#[test]
fn lever_arm_is_needed_to_reproduce() {
    let reference = Reference::from_file(path("raw/gnss_1934_sf.pos")).unwrap();
    let config = EvaluationConfig {
        lever_arm: nalgebra::Vector3::zeros(),
        ..EvaluationConfig::default()
    };
    let solution = NavResultReader::open(path("kf-gins-reference/navresult_full.nav.gz")).unwrap();
    let e = evaluate(solution, &reference, None, &config).unwrap();
    assert!(
        e.all_after_skip.rms_h - 0.098_093_779 > 0.01,
        "{}",
        e.all_after_skip.rms_h
    );
}

/// With the KF-GINS GNSS file as reference (no quality flag, so the 8 float epochs count,
/// and no velocity), the figures move only slightly; the peer used the `.pos` fixed epochs.
#[test]
fn kfgins_gnss_reference_differs_slightly() {
    let reference = Reference::from_file(path("kf-gins-format/gnss_kfgins_full.txt")).unwrap();
    let outages = Outages::from_json_file(path("kf-gins-format/info.json")).unwrap();
    let solution =
        NavResultReader::open(path("kf-gins-reference/navresult_outage.nav.gz")).unwrap();
    let e = evaluate(
        solution,
        &reference,
        Some(&outages),
        &EvaluationConfig::default(),
    )
    .unwrap();
    let o = e.outages_all.unwrap();
    println!(
        "KF-GINS GNSS reference: epochs {}, rmsH {:.6}, rmsV {:.6}, rms_of_maxH {:.6}, rms_of_maxV {:.6}, rmsH_in {:.6}, outage 0 maxH {:.4} ({} epochs)",
        e.n_eval_gnss,
        e.all_after_skip.rms_h,
        e.all_after_skip.rms_v,
        o.rms_of_max_h,
        o.rms_of_max_v,
        o.rms_h_in,
        e.per_outage[0].max_h,
        e.per_outage[0].n
    );
    assert_eq!(e.n_eval_gnss, 2182);
    assert!(e.all_after_skip.rms_vel3.is_none());
    assert!((o.rms_of_max_h - 7.3497).abs() < 0.1);
}

#[test]
fn outage_file_errors_are_reported() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let bad = dir.join("bad_info.json");
    std::fs::write(&bad, r#"{"outages": [[10, 5]]}"#).unwrap();
    let e = Outages::from_json_file(&bad).unwrap_err().to_string();
    assert!(e.ends_with("outage 0: invalid window [10, 5]"), "{e}");
    std::fs::write(&bad, r#"{"outages": [[1, 5], [4, 8]]}"#).unwrap();
    let e = Outages::from_json_file(&bad).unwrap_err().to_string();
    assert!(
        e.ends_with("outage 1: starts before the previous one ends"),
        "{e}"
    );
}

/// The 3σ figures of a solution with σ: with a constant σ `s` on both axes, each outage's
/// largest ratio lies between its largest horizontal error over `3√2 s` and over `3 s`
/// (`max(|δN|, |δE|)` between `H/√2` and `H`); a σ far above every error puts every epoch
/// inside, one far below none.
#[test]
fn three_sigma_figures_follow_the_solution_sigma() {
    use nav_engine::evaluate::SolutionEpoch;
    let reference = Reference::from_file(path("raw/gnss_1934_sf.pos")).unwrap();
    let outages = Outages::from_json_file(path("kf-gins-format/info.json")).unwrap();
    let with_sigma = |s: f64| {
        let solution =
            NavResultReader::open(path("kf-gins-reference/navresult_outage.nav.gz")).unwrap();
        let epochs = solution.map(move |r| {
            r.map(|record| SolutionEpoch {
                record,
                sigma_ned: Some(nalgebra::Vector3::repeat(s)),
            })
        });
        evaluate(
            epochs,
            &reference,
            Some(&outages),
            &EvaluationConfig::default(),
        )
        .unwrap()
    };
    let s = 1.0;
    let e = with_sigma(s);
    for o in &e.per_outage {
        let r = o.max_h_over_3sigma.unwrap();
        let upper = o.max_h / (3.0 * s);
        assert!(
            r <= upper + 1e-12 && r >= upper / 2f64.sqrt() - 1e-12,
            "{o:?}"
        );
        let inside = o.inside_3sigma_h.unwrap();
        assert!((0.0..=1.0).contains(&inside));
        if r <= 1.0 {
            assert_eq!(inside, 1.0);
        }
    }
    let wide = with_sigma(1e3);
    assert_eq!(wide.outages_all.unwrap().inside_3sigma_h_in, Some(1.0));
    assert_eq!(wide.all_after_skip.inside_3sigma_h, Some(1.0));
    let narrow = with_sigma(1e-6);
    assert_eq!(narrow.outages_all.unwrap().inside_3sigma_h_in, Some(0.0));
    // a navigation file has no σ: no 3σ figures
    let plain = run("kf-gins-reference/navresult_outage.nav.gz", true);
    assert!(plain.all_after_skip.inside_3sigma_h.is_none());
    assert!(
        plain
            .per_outage
            .iter()
            .all(|o| o.max_h_over_3sigma.is_none())
    );
}

/// The JSON keys of the all-epoch figures name the skip used: `all_after100s` for the
/// protocol's 100 s (the peer files' key), `all_after30s` for 30 s.
#[test]
fn json_keys_name_the_skip_used() {
    let e = run("kf-gins-reference/navresult_outage.nav.gz", true);
    let j = e.to_json(100.0);
    assert!(j.get("all_after100s").is_some() && j.get("gnss_on_after100s").is_some());
    let j = e.to_json(30.0);
    assert!(j.get("all_after30s").is_some() && j.get("gnss_on_after30s").is_some());
    assert!(j.get("all_after100s").is_none());
    assert_eq!(
        j["all_after30s"]["rmsH"].as_f64(),
        Some(e.all_after_skip.rms_h)
    );
}
