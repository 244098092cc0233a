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
    let a = strip_times(nav(&["demo", "--no-drive", "--seed", "7"]));
    let b = strip_times(nav(&["demo", "--no-drive", "--seed", "7"]));
    let c = strip_times(nav(&["demo", "--no-drive", "--seed", "8"]));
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
