//! The three ways of computing `F` and the aids' `H` in the engine (generated, written out,
//! num-dual; `H` is generated for the first, num-dual for the other two) give the same
//! solution (GNSS position and NHC updates) on a short drive_0708 run, and the evaluation from the epochs kept
//! during the run equals the evaluation of the written file.

use std::path::{Path, PathBuf};

use ins_models::error_model::JacobianMethod;
use nalgebra::Vector3;
use nav_engine::evaluate::{EvaluationConfig, Outages, Reference, evaluate};
use nav_engine::io::kfgins_nav::NavResultReader;
use nav_run::run::config::RunConfig;
use nav_run::run::run_config;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sextant-jac-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn config(file: &str, seconds: f64, dir: &Path) -> RunConfig {
    let mut c = RunConfig::from_file(&Path::new(ROOT).join(file)).expect("shipped config");
    c.inputs.end_time = Some(c.inputs.start_time + seconds);
    c.output.navresult = Some(dir.join("out.nav"));
    c.output.solution_csv = Some(dir.join("out.csv"));
    c.output.innovations_csv = None;
    c
}

fn lines(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|f| f.parse().unwrap()).collect())
        .collect()
}

#[test]
fn every_jacobian_method_gives_the_same_solution() {
    let run = |m: JacobianMethod| {
        let dir = scratch(m.name());
        let mut c = config("configs/drive_0708_full.toml", 40.0, &dir);
        c.evaluation = None;
        c.filter.jacobian = m;
        run_config(&c).unwrap();
        lines(&dir.join("out.nav"))
    };
    let generated = run(JacobianMethod::Generated);
    assert!(generated.len() > 1000, "{} epochs", generated.len());
    for m in [JacobianMethod::WrittenOut, JacobianMethod::NumDual] {
        let other = run(m);
        assert_eq!(other.len(), generated.len());
        let mut worst: f64 = 0.0;
        for (a, b) in generated.iter().zip(&other) {
            // latitude, longitude [deg] to metres; height, velocity, attitude as they are
            worst = worst.max((a[2] - b[2]).abs() * 1.1e5);
            worst = worst.max((a[3] - b[3]).abs() * 1.1e5);
            for k in 4..11 {
                worst = worst.max((a[k] - b[k]).abs());
            }
        }
        assert!(worst < 1e-9, "{}: {worst:e} from generated", m.name());
    }
}

#[test]
fn the_evaluation_of_the_kept_epochs_equals_that_of_the_written_file() {
    let dir = scratch("tap");
    let c = config("configs/drive_0708_outage.toml", 120.0, &dir);
    let result = run_config(&c).unwrap();
    let during = result.evaluation.expect("evaluation configured");
    let e = c.evaluation.as_ref().unwrap();
    let reference = Reference::from_file(&e.reference).unwrap();
    let outages = e
        .outages
        .as_ref()
        .map(|o| Outages::from_json_file(o).unwrap());
    let f = c.filter.lever_arm;
    let config = EvaluationConfig {
        lever_arm: Vector3::new(f[0], f[1], f[2]),
        skip: e.skip,
    };
    let from_file = evaluate(
        NavResultReader::open(dir.join("out.nav")).unwrap(),
        &reference,
        outages.as_ref(),
        &config,
    )
    .unwrap();
    assert!(from_file.n_eval_gnss > 100);
    // the navigation file has no σ: its figures are those of the run without the 3σ ones
    let mut during = during;
    assert!(during.all_after_skip.inside_3sigma_h.is_some());
    during.all_after_skip.inside_3sigma_h = None;
    for s in [&mut during.outages_all, &mut during.outages_excl_first]
        .into_iter()
        .flatten()
    {
        s.inside_3sigma_h_in = None;
        s.max_h_over_3sigma = None;
    }
    for o in &mut during.per_outage {
        o.max_h_over_3sigma = None;
        o.inside_3sigma_h = None;
    }
    if let Some(g) = &mut during.gnss_on_after_skip {
        g.inside_3sigma_h = None;
    }
    assert_eq!(during, from_file);
}
