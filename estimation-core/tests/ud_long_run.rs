//! The long-run round-off experiment, shortened to 20 000 steps so it runs by default in
//! debug builds (the 10⁶-step version is `examples/roundoff_long_run.rs`; figures in the
//! book chapter "Numerical stability"). The assertions record the behaviour observed.

use crate::ud_common;

use ud_common::long_run::{Summary, System, markdown, run};

fn form<'a>(rows: &'a [Summary], name: &str) -> &'a Summary {
    rows.iter().find(|r| r.form == name).unwrap()
}

#[test]
fn f32_forms_over_a_slowly_observed_long_run() {
    let rows = run(System::default(), 20_000, 2026);
    println!("{}", markdown(&rows));
    // conventional: the first fix (P/r ≈ 10⁶ > 1/ε of f32) already leaves a negative
    // variance and an indefinite P; it survives the 20 000 steps but is 10 % off the
    // f64 reference at its worst
    let conv = form(&rows, "conventional");
    assert_eq!(conv.first_negative_diagonal, Some(100));
    assert_eq!(conv.first_negative_eigenvalue, Some(100));
    assert!(conv.max_relative_error > 5e-2, "{conv:?}");
    // De Vries: exactly symmetric and never indefinite here, but about 1 % off at its worst
    let dv = form(&rows, "devries");
    assert!(dv.failed.is_none());
    assert_eq!(dv.first_negative_eigenvalue, None);
    assert!(dv.max_relative_error > 1e-3, "{dv:?}");
    // Joseph: positive semi-definite throughout, error ~1e-4 relative
    let jo = form(&rows, "joseph");
    assert!(jo.failed.is_none());
    assert_eq!(jo.first_negative_eigenvalue, None);
    // the explicit congruence: the same here (both 1.7e−4 at worst when measured)
    let jc = form(&rows, "joseph-congruence");
    assert!(jc.failed.is_none());
    assert_eq!(jc.first_negative_eigenvalue, None);
    assert!(
        (jc.max_relative_error - jo.max_relative_error).abs() < 0.1 * jo.max_relative_error,
        "{jc:?} {jo:?}"
    );
    // UD: never fails, never indefinite, and more than ten times closer to the f64
    // reference than Joseph
    let ud = form(&rows, "ud");
    assert!(ud.failed.is_none());
    assert_eq!(ud.first_negative_diagonal, None);
    assert_eq!(ud.first_negative_eigenvalue, None);
    assert!(ud.max_relative_error < 1e-5, "{ud:?}");
    assert!(
        ud.max_relative_error * 10.0 < jo.max_relative_error,
        "{ud:?} {jo:?}"
    );
    assert!(ud.max_state_drift_sigma < 0.5, "{ud:?}");
}
