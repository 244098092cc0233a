//! Inverse mechanization closes the loop: a perfect IMU through the mechanization
//! reproduces the truth; instrument errors give the textbook error growth.

use super::*;
use crate::imu_errors::{ImuErrorModel, ImuGrade};
use crate::mechanization::{Strapdown, VerticalChannel};
use crate::transport_rate::Azimuth;

fn manoeuvres() -> Vec<Segment> {
    vec![
        Segment::Static { duration_s: 30.0 },
        Segment::Accelerate {
            duration_s: 20.0,
            speed_change_m_s: 80.0,
        },
        Segment::Climb {
            duration_s: 10.0,
            flight_path_change_deg: 8.0,
        },
        Segment::Cruise { duration_s: 30.0 },
        Segment::Climb {
            duration_s: 10.0,
            flight_path_change_deg: -8.0,
        },
        Segment::Turn {
            duration_s: 40.0,
            heading_change_deg: 270.0,
        },
        Segment::Cruise { duration_s: 20.0 },
        Segment::Turn {
            duration_s: 20.0,
            heading_change_deg: -120.0,
        },
        Segment::Accelerate {
            duration_s: 20.0,
            speed_change_m_s: -80.0,
        },
        Segment::Static { duration_s: 20.0 },
    ]
}

fn initial(lat_deg: f64) -> InitialState {
    InitialState {
        lat_deg,
        lon_deg: 114.3,
        height_m: 20.0,
        speed_m_s: 0.0,
        heading_deg: 30.0,
        flight_path_deg: 0.0,
    }
}

/// Runs a perfect IMU through the mechanization; returns the worst (horizontal position,
/// height, velocity, attitude) error along the run. With `damped`, the vertical channel is
/// held by a third-order loop (τ = 100 s) on the true height.
fn perfect_run_detail(
    traj: Trajectory,
    rate_hz: f64,
    substeps: usize,
    mode: Azimuth,
    alpha0: f64,
    damped: bool,
) -> [f64; 4] {
    let mut sim = ImuSimulator::new(traj, 1.0 / rate_hz, substeps).unwrap();
    let t0 = sim.truth();
    let vertical = if damped {
        VerticalChannel::third_order_with_time_constant(100.0)
    } else {
        VerticalChannel::Undamped
    };
    let mut ins = Strapdown::new(t0.nav_state(alpha0), mode).with_vertical_channel(vertical);
    let mut worst = [0.0f64; 4];
    let mut h_aid = t0.h;
    for _ in 0..sim.len() {
        let (imu, truth) = sim.advance();
        ins.step(&imu, Some(h_aid)).unwrap();
        h_aid = truth.h;
        let t = truth.nav_state(0.0);
        let dp = ins.state.position_error_enu(&t);
        worst[0] = worst[0].max(dp.xy().norm());
        worst[1] = worst[1].max(dp[2].abs());
        worst[2] = worst[2].max((ins.state.v_enu() - t.v_enu()).norm());
        worst[3] = worst[3].max(ins.state.attitude_error_enu(&t).norm());
    }
    worst
}

/// As [`perfect_run_detail`], undamped, with (3-D position, velocity, attitude).
fn perfect_run(
    traj: Trajectory,
    rate_hz: f64,
    substeps: usize,
    mode: Azimuth,
    alpha0: f64,
) -> (f64, f64, f64) {
    let w = perfect_run_detail(traj, rate_hz, substeps, mode, alpha0, false);
    ((w[0] * w[0] + w[1] * w[1]).sqrt(), w[2], w[3])
}

fn hour_segments() -> Vec<Segment> {
    let mut segs = manoeuvres();
    segs.push(Segment::Accelerate {
        duration_s: 20.0,
        speed_change_m_s: 100.0,
    });
    for _ in 0..10 {
        segs.push(Segment::Turn {
            duration_s: 60.0,
            heading_change_deg: 90.0,
        });
        segs.push(Segment::Cruise { duration_s: 276.0 });
    }
    segs
}

#[test]
fn perfect_imu_reproduces_a_manoeuvring_truth_in_every_azimuth_mode() {
    for (mode, alpha) in [
        (Azimuth::Geographic, 0.0),
        (Azimuth::WanderAzimuth, 0.5),
        (Azimuth::FreeAzimuth, -1.0),
    ] {
        let traj = Trajectory::new(initial(45.0), &manoeuvres()).unwrap();
        let (dp, dv, da) = perfect_run(traj, 100.0, 4, mode, alpha);
        println!("{mode:?} 100 Hz, 220 s of manoeuvres: {dp:.2e} m, {dv:.2e} m/s, {da:.2e} rad");
        assert!(
            dp < 1e-3 && dv < 1e-5 && da < 1e-8,
            "{mode:?}: {dp} {dv} {da}"
        );
    }
}

/// The book's drift figure, fast version: an hour at 10 Hz alternating manoeuvres and
/// 100 m/s cruise with 90° turns. The 200 Hz hour is the ignored test below.
#[test]
fn perfect_imu_one_hour_drift_10_hz() {
    let traj = Trajectory::new(initial(45.0), &hour_segments()).unwrap();
    assert!(
        (traj.duration() - 3600.0).abs() < 1e-9,
        "{}",
        traj.duration()
    );
    for damped in [false, true] {
        let w = perfect_run_detail(traj.clone(), 10.0, 4, Azimuth::WanderAzimuth, 0.0, damped);
        println!(
            "1 h at 10 Hz, perfect IMU, damped vertical {damped}: max horizontal {:.3e} m, height {:.3e} m, velocity {:.3e} m/s, attitude {:.3e} rad",
            w[0], w[1], w[2], w[3]
        );
        if damped {
            assert!(
                w[0] < 10.0 && w[1] < 0.01 && w[2] < 0.01 && w[3] < 1e-6,
                "{w:?}"
            );
        } else {
            assert!(w[0] < 10.0 && w[1] < 20.0, "{w:?}");
        }
    }
}

#[test]
#[ignore = "200 Hz hour: about a minute in the test profile; the 10 Hz hour runs by default"]
fn perfect_imu_one_hour_drift_200_hz() {
    let traj = Trajectory::new(initial(45.0), &hour_segments()).unwrap();
    for damped in [false, true] {
        let w = perfect_run_detail(traj.clone(), 200.0, 2, Azimuth::WanderAzimuth, 0.0, damped);
        println!(
            "1 h at 200 Hz, perfect IMU, damped vertical {damped}: max horizontal {:.3e} m, height {:.3e} m, velocity {:.3e} m/s, attitude {:.3e} rad",
            w[0], w[1], w[2], w[3]
        );
        // measured: horizontal 4.7e-4 m, height 9.4e-4 m (undamped), attitude 6.6e-11 rad
        assert!(w[0] < 2e-3 && w[1] < 5e-3 && w[3] < 1e-9, "{w:?}");
    }
}

#[test]
fn static_truth_has_the_expected_ideal_imu() {
    let traj = Trajectory::new(initial(45.0), &[Segment::Static { duration_s: 1.0 }]).unwrap();
    let mut sim = ImuSimulator::new(traj, 0.01, 2).unwrap();
    let (imu, truth) = sim.advance();
    // at rest: |ω| = Ω_e, |f| = γ
    let w = imu.dtheta.norm() / 0.01;
    let f = imu.dv.norm() / 0.01;
    assert!((w - crate::earth::EARTH_RATE).abs() < 1e-15);
    let g = crate::earth::normal_gravity(truth.lat, truth.h);
    assert!((f - g).abs() < 1e-12);
    // level, heading 30°: specific force along body −z (up)
    assert!((imu.dv[2] / 0.01 + g).abs() < 1e-12);
}

#[test]
fn scenario_toml_example_parses_and_runs() {
    let text = include_str!("../../../examples/scenarios/tactical_flight.toml");
    let mut sc = Scenario::from_toml(text).unwrap();
    assert_eq!(sc.imu.grade, ImuGrade::Tactical);
    assert_eq!(sc.azimuth, Azimuth::WanderAzimuth);
    assert!((sc.trajectory().unwrap().duration() - 600.0).abs() < 1e-9);
    // a cheap run: 10 Hz
    sc.imu_rate_hz = 10.0;
    let a = free_inertial_run(&sc, 3, |_, _, _, _| {}).unwrap();
    let b = free_inertial_run(&sc, 3, |_, _, _, _| {}).unwrap();
    assert_eq!(a, b, "seeded runs repeat");
    let c = free_inertial_run(&sc, 4, |_, _, _, _| {}).unwrap();
    assert_ne!(a.horizontal_error_m, c.horizontal_error_m);
    // tactical grade for 10 minutes: hundreds of metres to a few km
    assert!(
        a.horizontal_error_m > 10.0 && a.horizontal_error_m < 1e4,
        "{a:?}"
    );
    assert!(Scenario::from_toml("name = 3").is_err());
}

#[test]
fn monte_carlo_accelerometer_bias_matches_the_schuler_closed_form() {
    // Only random-constant accelerometer biases σ: stationary, started at the truth.
    // Horizontal error per axis: b (1 − cos ω_s t)/ω_s² (Titterton & Weston Table 12.1), so
    // the RMS of the horizontal error norm is √2 σ (1 − cos ω_s t)/ω_s².
    let sigma = 1e-3;
    let mut model = ImuErrorModel::default();
    model.accel.bias.random_constant = sigma;
    let sc = Scenario {
        name: "mc".into(),
        imu_rate_hz: 1.0,
        substeps: 1,
        seed: 100,
        monte_carlo_runs: 40,
        gps_week: 0,
        start_seconds_of_week: 0.0,
        azimuth: Azimuth::WanderAzimuth,
        vertical_channel: VerticalChannel::third_order_with_time_constant(100.0),
        initial: initial(0.0),
        imu: ImuSpec {
            grade: ImuGrade::Perfect,
            model: Some(model),
        },
        segments: vec![Segment::Static { duration_s: 1800.0 }],
        waypoints: vec![],
        waypoint_options: WaypointOptions::default(),
    };
    let runs = monte_carlo(&sc).unwrap();
    let rms = rms_horizontal(&runs);
    let ws =
        (crate::earth::normal_gravity(0.0, 20.0) / (crate::earth::SEMI_MAJOR_AXIS + 20.0)).sqrt();
    let t = 1800.0;
    let expected = 2f64.sqrt() * sigma * (1.0 - (ws * t).cos()) / (ws * ws);
    println!("MC accelerometer bias: RMS {rms:.1} m, closed form {expected:.1} m");
    // 80 degrees of freedom: the RMS is within ±25 % with high probability
    assert!((rms / expected - 1.0).abs() < 0.25, "{rms} {expected}");
}

/// The convergence table of the book: maximum errors of a perfect IMU against the rate.
#[test]
fn mechanization_error_converges_with_the_imu_rate() {
    let cases = [
        (
            "accelerate + cruise",
            vec![
                Segment::Accelerate {
                    duration_s: 20.0,
                    speed_change_m_s: 80.0,
                },
                Segment::Cruise { duration_s: 100.0 },
            ],
        ),
        (
            "accelerate + 270° turn",
            vec![
                Segment::Accelerate {
                    duration_s: 20.0,
                    speed_change_m_s: 80.0,
                },
                Segment::Turn {
                    duration_s: 40.0,
                    heading_change_deg: 270.0,
                },
            ],
        ),
    ];
    println!("| trajectory | rate [Hz] | position [m] | velocity [m/s] | attitude [rad] |");
    println!("|---|---|---|---|---|");
    for (name, segs) in cases {
        let mut last: Option<(f64, f64)> = None;
        for rate in [25.0, 50.0, 100.0, 200.0] {
            let traj = Trajectory::new(initial(45.0), &segs).unwrap();
            let (dp, dv, da) = perfect_run(traj, rate, 4, Azimuth::WanderAzimuth, 0.0);
            println!("| {name} | {rate} | {dp:.2e} | {dv:.2e} | {da:.2e} |");
            if let Some((p, v)) = last {
                // at least second order: doubling the rate divides the errors by ≥ 3.5
                assert!(
                    p / dp > 3.5 && v / dv > 3.5,
                    "{name} {rate}: {p}/{dp}, {v}/{dv}"
                );
            }
            last = Some((dp, dv));
        }
    }
}

fn waypoint_route() -> (InitialState, Vec<Waypoint>) {
    let mut start = initial(30.0);
    start.speed_m_s = 80.0;
    start.height_m = 500.0;
    let wp = |lat_deg, lon_deg, height_m, speed_m_s| Waypoint {
        lat_deg,
        lon_deg,
        height_m,
        speed_m_s,
    };
    // north-east, then a sharp right turn with a climb, then back west and down
    let route = vec![
        wp(30.06, 114.36, 500.0, 100.0),
        wp(30.00, 114.47, 900.0, 120.0),
        wp(30.07, 114.40, 600.0, 90.0),
    ];
    (start, route)
}

/// The truth passes through every waypoint (within the shooting tolerance, 1 cm, plus
/// the RK4 difference between the 1-s legs and the 100 Hz truth), and the attitude is the
/// consistent one: a perfect IMU through the mechanization reproduces the truth.
#[test]
fn waypoint_truth_passes_through_the_waypoints_and_closes_the_loop() {
    let (start, route) = waypoint_route();
    let traj = Trajectory::from_waypoints(start, &route, &WaypointOptions::default()).unwrap();
    let times = traj.waypoint_times().to_vec();
    assert_eq!(times.len(), route.len());
    let dt = 0.01;
    let mut sim = ImuSimulator::new(traj.clone(), dt, 2).unwrap();
    let mut prev = sim.truth();
    let mut next = 0;
    let mut worst: f64 = 0.0;
    let mut max_turn: f64 = 0.0;
    // two samples past the end (the vehicle cruises on) to bracket the last waypoint
    for _ in 0..sim.len() + 2 {
        let (_, t) = sim.advance();
        max_turn = max_turn.max(traj.profile(t.t).heading[1].abs());
        while next < times.len() && t.t >= times[next] {
            // linear interpolation between the bracketing samples
            let s = (times[next] - prev.t) / (t.t - prev.t);
            let w = &route[next];
            let (lat, lon) = (w.lat_deg.to_radians(), w.lon_deg.to_radians());
            let at = |x: &TruthSample| {
                crate::earth::geodetic_to_ecef(x.lat, x.lon, x.h)
                    - crate::earth::geodetic_to_ecef(lat, lon, w.height_m)
            };
            let miss = (at(&prev) * (1.0 - s) + at(&t) * s).norm();
            let speed = t.v_enu.norm();
            println!(
                "waypoint {next}: t = {:.2} s, miss {miss:.2e} m, speed {speed:.2} m/s",
                times[next]
            );
            assert!((speed - w.speed_m_s).abs() < 1e-6, "{speed}");
            worst = worst.max(miss);
            next += 1;
        }
        prev = t;
    }
    assert_eq!(next, route.len(), "every waypoint reached");
    assert!(worst < 0.05, "{worst}");
    // standard-rate turns: the mean rate is 3°/s, the raised-cosine peak twice that, plus
    // what the shooting adds to the heading change after fixing the duration (measured 6.55°/s)
    assert!(max_turn.to_degrees() < 7.0, "{}", max_turn.to_degrees());
    // perfect IMU through the mechanization reproduces the waypoint truth
    let (dp, dv, da) = perfect_run(traj, 100.0, 4, Azimuth::WanderAzimuth, 0.3);
    println!("waypoints, 100 Hz: {dp:.2e} m, {dv:.2e} m/s, {da:.2e} rad");
    assert!(dp < 1e-2 && dv < 1e-4 && da < 1e-7, "{dp} {dv} {da}");
}

#[test]
fn waypoint_scenario_from_toml_and_its_errors() {
    let text = r#"
        imu_rate_hz = 10.0
        [initial]
        lat_deg = 30.0
        lon_deg = 114.3
        height_m = 500.0
        speed_m_s = 80.0
        [waypoint_options]
        turn_rate_deg_s = 2.0
        [[waypoints]]
        lat_deg = 30.03
        lon_deg = 114.33
        height_m = 500.0
        speed_m_s = 100.0
    "#;
    let sc = Scenario::from_toml(text).unwrap();
    assert_eq!(sc.waypoint_options.turn_rate_deg_s, 2.0);
    let traj = sc.trajectory().unwrap();
    assert_eq!(traj.waypoint_times().len(), 1);
    // both segments and waypoints: rejected
    let both = format!("{text}\n[[segments]]\nkind = \"cruise\"\nduration_s = 1.0\n");
    assert!(Scenario::from_toml(&both).unwrap().trajectory().is_err());
    // a waypoint too close for the transition, a zero speed: rejected with the index
    let (start, mut route) = waypoint_route();
    route[1].lat_deg = route[0].lat_deg + 1e-5;
    route[1].lon_deg = route[0].lon_deg;
    let e = Trajectory::from_waypoints(start, &route, &WaypointOptions::default()).unwrap_err();
    assert!(e.to_string().contains("waypoint 1"), "{e}");
    let (start, mut route) = waypoint_route();
    route[2].speed_m_s = 0.0;
    let e = Trajectory::from_waypoints(start, &route, &WaypointOptions::default()).unwrap_err();
    assert!(e.to_string().contains("waypoint 2"), "{e}");
}
