//! Alignment from the vendored raw drive_0708 files against the peer's values in
//! `kf-gins-format/info.json` (roll, pitch, yaw from course, stationary gyro mean) and its
//! KF-GINS start attitude (`cfg_outage.yaml`: yaw 354.9234 deg at 243262.0 s).

use nav_run::raw_run::{AlignmentOptions, RawInputs};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/drive_0708");

fn info() -> serde_json::Value {
    let text = std::fs::read_to_string(format!("{DATA}/kf-gins-format/info.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

#[test]
fn alignment_from_the_raw_files_matches_the_peer() {
    let info = info();
    let run = RawInputs::drive_0708(DATA).open().unwrap();
    let a = run.align(&AlignmentOptions::drive_0708()).unwrap();
    let s = &a.stationary;
    eprintln!(
        "stationary {} samples, {:.2} s; roll {:.5} pitch {:.5} deg; course {:.6} deg at {:.3} s ({:.3} m/s, sigma {:.3} deg); \
         heading change {:.4} deg; start yaw {:.4} deg; mean rate {:?} deg/h; bias {:?} deg/h",
        s.samples,
        s.duration,
        a.roll.to_degrees(),
        a.pitch.to_degrees(),
        a.course.heading.to_degrees(),
        a.course_time,
        a.course.speed,
        a.course.sigma.to_degrees(),
        a.heading_change.to_degrees(),
        a.yaw.to_degrees(),
        (s.mean_angular_rate * 3600.0)
            .map(f64::to_degrees)
            .as_slice(),
        (a.gyro_bias * 3600.0).map(f64::to_degrees).as_slice(),
    );
    // the vehicle is at rest until it pulls away 35 s after the start; the detector ends
    // the interval at the first disturbed window, well inside that
    assert!(s.duration > 10.0 && s.duration < 35.0, "{}", s.duration);
    // heading from course: the same epoch (first at >= 3 m/s) and the same course
    assert!((a.course_time - info["yaw_course_time"].as_f64().unwrap()).abs() < 1e-3);
    assert!(
        (a.course.heading.to_degrees() - info["yaw_from_course"].as_f64().unwrap()).abs() < 1e-9
    );
    // leveling: the standard error of a mean specific force over the interval, as a tilt,
    // bounds the difference to the peer's (different) averaging window
    let n = s.samples as f64;
    let g = 9.80;
    let tilt_se = (s.specific_force_std.x.max(s.specific_force_std.y) / n.sqrt() / g).to_degrees();
    let droll = a.roll.to_degrees() - info["roll"].as_f64().unwrap();
    let dpitch = a.pitch.to_degrees() - info["pitch"].as_f64().unwrap();
    eprintln!(
        "roll - peer {droll:.2e} deg, pitch - peer {dpitch:.2e} deg (3 SE {:.2e} deg)",
        3.0 * tilt_se
    );
    assert!(droll.abs() < 3.0 * tilt_se && dpitch.abs() < 3.0 * tilt_se);
    // the peer's gyro "bias" is the stationary mean rate (earth rate included): ours agrees
    // within 3 standard errors of the mean on every axis
    for i in 0..3 {
        let peer = info["gyro_bias_degph"][i].as_f64().unwrap();
        let ours = (s.mean_angular_rate[i] * 3600.0).to_degrees();
        let se = (s.angular_rate_std[i] / n.sqrt() * 3600.0).to_degrees();
        eprintln!(
            "gyro {i}: ours {ours:.2} peer {peer:.2} deg/h (3 SE {:.2})",
            3.0 * se
        );
        assert!((ours - peer).abs() < 3.0 * se, "axis {i}");
        // the bias differs from the mean rate by the earth rate in body axes (< 15.05 deg/h)
        let earth = ((s.mean_angular_rate[i] - a.gyro_bias[i]) * 3600.0).to_degrees();
        assert!(earth.abs() < 15.05);
    }
    let earth = ((s.mean_angular_rate - a.gyro_bias).norm() * 3600.0).to_degrees();
    assert!((earth - 15.041).abs() < 0.01, "{earth}");
    // the start heading: course carried back by the gyros; KF-GINS was started 0.26 s later
    // with 354.9234 deg (cfg_outage.yaml), from the same course and its own integration
    let peer_start = 354.9234;
    eprintln!(
        "start yaw - KF-GINS initatt {:.3} deg",
        wrap_deg(a.yaw.to_degrees() - peer_start)
    );
    assert!(wrap_deg(a.yaw.to_degrees() - peer_start).abs() < 0.5);
    // position: the IMU 5 cm left of the antenna (lever arm (0, -0.05, 0) m)
    let init = &info["init_pos"];
    assert!((a.latitude_deg - init[0].as_f64().unwrap()).abs() < 2e-6);
    assert!((a.longitude_deg - init[1].as_f64().unwrap()).abs() < 2e-6);
    assert!((a.height - init[2].as_f64().unwrap()).abs() < 0.05);
}

#[test]
fn the_raw_streams_are_time_ordered_and_aligned() {
    let run = RawInputs::drive_0708(DATA).open().unwrap();
    let fixes: Vec<_> = run.fixes().unwrap().map(Result::unwrap).collect();
    assert_eq!(fixes.len(), 2197, "fixed and float epochs");
    assert!(
        (fixes[0].time - 243_258.499).abs() < 1e-9,
        "exact seconds of week"
    );
    let v = fixes[100].velocity.unwrap();
    assert!(v.std_ned.iter().all(|s| *s > 0.0));
    let fixed = RawInputs {
        max_quality: 1,
        ..RawInputs::drive_0708(DATA)
    }
    .open()
    .unwrap();
    assert_eq!(fixed.fixes().unwrap().count(), 2189);
    let mut n = 0;
    let mut previous = f64::NEG_INFINITY;
    for inc in run.increments().unwrap() {
        let inc = inc.unwrap();
        assert!(inc.time > previous);
        previous = inc.time;
        n += 1;
    }
    assert_eq!(n, 54_857);
}
