//! `nav demo`: every available filter on every built-in problem in both precisions.

mod common;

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
    let out = nav(&["demo"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.lines().next().unwrap().starts_with("problem"));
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
    let a = strip_times(nav(&["demo", "--seed", "7"]));
    let b = strip_times(nav(&["demo", "--seed", "7"]));
    let c = strip_times(nav(&["demo", "--seed", "8"]));
    assert_eq!(a, b);
    assert_ne!(a, c);
}
