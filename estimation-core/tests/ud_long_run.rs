//! The long-run round-off experiment, shortened to run by default in debug builds (the full
//! 10⁶-step version is `examples/roundoff_long_run.rs`, figures in the book chapter
//! "Numerical stability").

mod ud_common;

use ud_common::long_run::{System, markdown, run};

#[test]
fn ud_stays_stable_in_f32_over_a_long_run() {
    let rows = run(System::default(), 20_000, 2026);
    println!("{}", markdown(&rows));
    let ud = rows.iter().find(|r| r.form == "ud").unwrap();
    assert!(ud.failed.is_none());
    assert_eq!(ud.first_negative_diagonal, None);
    assert_eq!(ud.first_negative_eigenvalue, None);
    assert!(ud.max_relative_error < 1e-3, "{ud:?}");
}
