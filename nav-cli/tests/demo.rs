//! `nav demo`: the drive_0708 outage protocol with two filters side by side (figures
//! written), and every available filter on every built-in problem in both precisions.

use crate::common;

use common::{example_path, nav, stderr, stdout};

const FILTERS: [&str; 5] = ["conventional", "joseph", "devries", "sequential", "ud"];
const PROBLEMS: [&str; 3] = ["tracking", "ill-cond. 2-vector", "ill-cond. 2 scalars"];

/// The table rows as whitespace-separated cells, with the problem name rejoined.
fn rows(text: &str) -> Vec<(String, String, String, Vec<String>)> {
    text.lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line
                .split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .collect();
            (cells.len() >= 9 && FILTERS.contains(&cells[1])).then(|| {
                (
                    cells[0].to_string(),
                    cells[1].to_string(),
                    cells[2].to_string(),
                    cells[3..].iter().map(|c| c.to_string()).collect(),
                )
            })
        })
        .collect()
}

#[test]
fn demo_prints_a_row_for_every_available_filter_problem_and_precision() {
    let out = nav(&["demo", "--no-drive"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.lines().any(|l| l.starts_with("problem")));
    let rows = rows(&text);
    // which filters this build has is what `nav lkf` says
    let available: Vec<&str> = FILTERS
        .iter()
        .copied()
        .filter(|f| {
            nav(&["lkf", example_path().to_str().unwrap(), "--filter", f])
                .status
                .success()
        })
        .collect();
    assert!(available.len() >= 3);
    assert_eq!(rows.len(), PROBLEMS.len() * available.len() * 2, "{text}");
    for problem in PROBLEMS {
        for filter in FILTERS {
            for precision in ["f64", "f32"] {
                let n = rows
                    .iter()
                    .filter(|r| r.0.starts_with(problem) && r.1 == filter && r.2 == precision)
                    .count();
                let want = usize::from(available.contains(&filter));
                assert_eq!(n, want, "{problem} / {filter} / {precision}");
            }
        }
    }
    // on the well-conditioned tracking problem every filter runs and is consistent:
    // the mean NEES of 1000 steps is near the state dimension 4
    for row in rows.iter().filter(|r| r.0.starts_with("tracking")) {
        assert_eq!(row.3.last().unwrap(), "ok", "{row:?}");
        let nees: f64 = row.3[1].parse().unwrap();
        assert!((3.0..6.0).contains(&nees), "{row:?}");
    }
    // the simulated flight's table: one row per filter, next to the linear problems
    let flight = text
        .lines()
        .skip_while(|l| !l.starts_with("simulated flight with truth"))
        .take_while(|l| !l.is_empty())
        .collect::<Vec<_>>();
    assert_eq!(flight.len(), 4, "{text}");
    for (line, filter) in flight[2..].iter().zip(["joseph", "ud"]) {
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cells[0], filter, "{line}");
        let rms_h: f64 = cells[1].parse().unwrap();
        assert!(rms_h > 0.0 && rms_h < 1.0, "{line}");
    }
}

/// The simulated flight, shortened to 0.3 of its length (about 50 s: take-off roll, climb,
/// turns), against bounds that follow from the simulated sensors. The fixes have standard
/// deviations σ_N = σ_E = 0.5 m, σ_D = 1 m, the filter's model is the model the IMU errors
/// were drawn from, and it starts from an error drawn from its initial σ (the fix σ), so:
/// - the filtered position is no worse than a raw fix: rms H ≤ √2 σ_N, rms V ≤ σ_D;
/// - no epoch is off by more than 3√2 σ_N horizontally (a raw fix exceeds it with the
///   Rayleigh tail `e^{−9}` ≈ 1e-4) or 4 σ_D vertically;
/// - the standard deviations are honest: the GNSS updates' NIS sum over `3n` degrees of
///   freedom (innovations of a consistent filter are white) lies in its central 99.9 %
///   χ² interval; the epochs' position NEES per degree of freedom (correlated in time, so
///   only a loose check) is within [0.25, 2.5] and ≥ 95 % of the epoch-axes are within 3σ;
/// - Joseph and UD, the same filter in exact arithmetic, agree to a millimetre.
#[test]
fn simulated_flight_errors_are_within_the_bounds_of_the_sensor_sigmas() {
    use estimation_core::filter::FilterKind;
    use nav_run::flight::{FlightSpec, fly};
    let spec = FlightSpec {
        time_scale: 0.3,
        ..FlightSpec::default()
    };
    let (sn, sd) = (spec.sigma_fix_ned[0], spec.sigma_fix_ned[2]);
    assert_eq!(spec.sigma_fix_ned[1], sn);
    let joseph = fly(&spec).unwrap();
    let ud = fly(&FlightSpec {
        filter: FilterKind::Ud,
        ..spec.clone()
    })
    .unwrap();
    let e = &joseph.errors;
    assert!(joseph.duration_s > 45.0, "{joseph:?}");
    assert_eq!(joseph.fixes_rejected, 0, "{joseph:?}");
    assert_eq!(
        joseph.fixes_used,
        joseph.duration_s.floor() as u64,
        "{joseph:?}"
    );
    assert_eq!(e.epochs, joseph.imu_samples + 1, "{joseph:?}");
    assert!(e.rms_h <= 2f64.sqrt() * sn, "{e:?}");
    assert!(e.rms_v <= sd, "{e:?}");
    assert!(e.max_h <= 3.0 * 2f64.sqrt() * sn, "{e:?}");
    assert!(e.max_v <= 4.0 * sd, "{e:?}");
    let dof = 3 * joseph.fixes_used as usize;
    let q = |p| estimation_core::filter::chi_square_quantile(p, dof).unwrap() / dof as f64;
    assert!((q(0.0005)..=q(0.9995)).contains(&e.nis_per_dof), "{e:?}");
    assert!((0.25..=2.5).contains(&e.nees_per_dof), "{e:?}");
    assert!(e.within_3_sigma >= 0.95, "{e:?}");
    let u = &ud.errors;
    assert!(
        (e.rms_h - u.rms_h).abs() < 1e-3 && (e.max_v - u.max_v).abs() < 1e-3,
        "{u:?}"
    );
}

#[test]
fn demo_is_deterministic_for_a_seed() {
    let strip_times = |o: std::process::Output| {
        rows(&stdout(&o))
            .into_iter()
            .map(|mut r| {
                r.3.remove(4); // the timing column
                r
            })
            .collect::<Vec<_>>()
    };
    let run = |seed| nav(&["demo", "--no-drive", "--no-flight", "--seed", seed]);
    let a = strip_times(run("7"));
    let b = strip_times(run("7"));
    let c = strip_times(run("8"));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// The drive section on the first 60 s (the first outage, 36.5–51.5 s after the start):
/// both filters run, report the outage figures, agree, and write their figures.
#[test]
fn demo_runs_the_drive_with_two_filters_and_writes_figures() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("nav-demo-drive");
    let _ = std::fs::remove_dir_all(&dir);
    let out = nav(&[
        "demo",
        "--drive-seconds",
        "60",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let figures: Vec<Vec<f64>> = ["joseph", "ud"]
        .iter()
        .map(|f| {
            let line = text
                .lines()
                .find(|l| l.split_whitespace().next() == Some(*f))
                .unwrap_or_else(|| panic!("no {f} row in\n{text}"));
            line.split_whitespace()
                .skip(1)
                .map(|c| c.parse().unwrap())
                .collect()
        })
        .collect();
    for row in &figures {
        // one outage evaluated; a drift of metres, not kilometres
        assert_eq!(row[4], 1.0, "{row:?}");
        assert!(row[0] > 0.0 && row[0] < 20.0, "{row:?}");
    }
    // Joseph and UD are the same filter in exact arithmetic: same figures to a millimetre
    assert!((figures[0][0] - figures[1][0]).abs() < 1e-3, "{figures:?}");
    for f in ["joseph", "ud"] {
        for svg in [
            "track.svg",
            "position_error.svg",
            "velocity_error.svg",
            "nis_gnss_position.svg",
        ] {
            let path = dir.join(f).join("plots").join(svg);
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
                "{}",
                path.display()
            );
        }
    }
}
