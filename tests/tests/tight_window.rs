//! Tightly coupled GNSS/INS, simulated (consumer-grade IMU, TCXO receiver clock,
//! pseudorange σ 2 m, rate σ 5 cm/s; the loosely coupled filter gets 2 m fixes while four or
//! more satellites are tracked): with only two or three satellites for 60 s the tightly
//! coupled position error stays bounded where the loosely coupled filter, without any
//! position fix, coasts free-inertially; the receiver clock states track the simulated
//! truth within 3σ.

use scenario_tests::tight_scenario::{TightScenario, WindowReport, run, run_21};

fn check_start(r: &WindowReport, satellites: usize) {
    // full tracking before the window, the chosen few in it
    assert!(r.satellites.0 >= 6, "{:?}", r.satellites);
    assert_eq!(r.satellites.1, satellites);
    // both filters enter the window within a few metres (2 m fixes / pseudoranges)
    assert!(r.at_start.0 < 3.0 && r.at_start.1 < 4.0, "{:?}", r.at_start);
    assert_eq!(r.rejected, 0);
}

#[test]
fn three_satellites_for_sixty_seconds_bound_the_tight_error_while_the_loose_filter_drifts() {
    let r = run(&TightScenario::default());
    println!("{r:#?}");
    check_start(&r, 3);
    // tight: bounded at the level of the pseudorange noise; loose: free-inertial drift
    assert!(r.tight_max < 6.0, "tight {}", r.tight_max);
    assert!(r.loose_max > 10.0, "loose {}", r.loose_max);
    assert!(
        r.loose_max > 4.0 * r.tight_max,
        "loose {} tight {}",
        r.loose_max,
        r.tight_max
    );
    assert!(
        r.loose_end > 4.0 * r.tight_end,
        "loose {} tight {}",
        r.loose_end,
        r.tight_end
    );
}

#[test]
fn two_satellites_still_hold_the_tight_error_below_the_free_inertial_drift() {
    let r = run(&TightScenario {
        window_satellites: 2,
        ..TightScenario::default()
    });
    println!("{r:#?}");
    check_start(&r, 2);
    assert!(r.tight_max < 12.0, "tight {}", r.tight_max);
    assert!(
        r.loose_max > 2.5 * r.tight_max,
        "loose {} tight {}",
        r.loose_max,
        r.tight_max
    );
}

#[test]
fn clock_bias_and_drift_converge_to_the_simulated_truth_within_three_sigma() {
    let r = run(&TightScenario::default());
    // started at 0 ± 10 km and 0 ± 10 m/s against a true 3000 m and 1.5 m/s; after 120 s
    // of full tracking: σ from 10 km to about a metre, from 10 m/s to centimetres per second
    let ((eb, sb), (ed, sd)) = (r.clock_bias_before, r.clock_drift_before);
    assert!(eb.abs() < 3.0 * sb, "bias error {eb} vs σ {sb}");
    assert!(ed.abs() < 3.0 * sd, "drift error {ed} vs σ {sd}");
    assert!(sb < 2.0 && sd < 0.1, "σ {sb} m, {sd} m/s");
    // at the end of the three-satellite window: still inside 3σ, σ grown but bounded
    let ((eb, sb), (ed, sd)) = (r.clock_bias_end, r.clock_drift_end);
    assert!(eb.abs() < 3.0 * sb, "bias error {eb} vs σ {sb}");
    assert!(ed.abs() < 3.0 * sd, "drift error {ed} vs σ {sd}");
    assert!(sb < 30.0 && sd < 1.0, "σ {sb} m, {sd} m/s");
    // and inside 3σ at (nearly) every epoch after the first 10 s
    assert!(r.clock_within_3_sigma > 0.95, "{}", r.clock_within_3_sigma);
}

#[test]
fn the_twenty_one_state_tight_filter_holds_three_satellites_too() {
    let r = run_21(&TightScenario::default());
    println!("{r:#?}");
    check_start(&r, 3);
    assert!(
        r.loose_max > 3.0 * r.tight_max,
        "loose {} tight {}",
        r.loose_max,
        r.tight_max
    );
    let (eb, sb) = r.clock_bias_before;
    assert!(eb.abs() < 3.0 * sb, "bias error {eb} vs σ {sb}");
}

/// The same experiment through `nav run`: the files of the scenario and two configurations
/// that differ only in `[filter] coupling`. With three satellites in the window, the
/// tightly coupled run stays bounded where the loosely coupled one drifts.
#[test]
fn nav_run_with_coupling_tight_beats_loose_in_the_three_satellite_window() {
    use scenario_tests::tight_run::{max_horizontal_error, write};
    let dir = std::env::temp_dir().join(format!("sextant-tight-run-{}", std::process::id()));
    let s = TightScenario::default();
    let files = write(&s, &dir);
    let run = |path: &std::path::Path| {
        let c = nav_run::run::config::RunConfig::from_file(path).unwrap();
        nav_run::run::run_config(&c).unwrap()
    };
    let loose = run(&files.loose);
    let tight = run(&files.tight);
    assert!(
        loose.summary.aid("gnss_position").accepted > 100,
        "{:?}",
        loose.summary
    );
    assert_eq!(loose.summary.aid("pseudorange").accepted, 0);
    assert_eq!(tight.summary.aid("gnss_position").accepted, 0);
    assert!(
        tight.summary.aid("pseudorange").accepted > 1000,
        "{:?}",
        tight.summary
    );
    let names: Vec<&str> = tight.appended.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["clock_bias", "clock_drift"]);
    let from = s.window_start;
    let e_loose = max_horizontal_error(&dir.join("loose.nav"), &files.truth, from);
    let e_tight = max_horizontal_error(&dir.join("tight.nav"), &files.truth, from);
    println!(
        "nav run, max horizontal error in the window: tight {e_tight:.2} m, loose {e_loose:.2} m"
    );
    assert!(e_tight < 6.0, "tight {e_tight}");
    assert!(e_loose > 4.0 * e_tight, "loose {e_loose} tight {e_tight}");
    let _ = std::fs::remove_dir_all(&dir);
}
