//! The vendored drive_0708 files read completely, with the counts the data README states,
//! streaming (no file is collected into memory here).

use nav_engine::io::kfgins_gnss::KfGinsGnssReader;
use nav_engine::io::kfgins_imu::KfGinsImuReader;
use nav_engine::io::kfgins_nav::NavResultReader;
use nav_engine::io::rtklib_pos::{PosReader, Q_FIX};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/drive_0708");

/// Streams the 6.5 MB IMU file once: count, time span, and a running check of the sample
/// interval, without collecting.
#[test]
fn imu_file_streams() {
    let mut n = 0_u64;
    let mut first = None;
    let mut last = 0.0;
    let (mut min_dt, mut max_dt) = (f64::INFINITY, 0.0_f64);
    let mut angle_sum = nalgebra::Vector3::zeros();
    for s in KfGinsImuReader::open(format!("{DATA}/kf-gins-format/imu_kfgins.txt")).unwrap() {
        let s = s.unwrap();
        if first.is_some() {
            min_dt = min_dt.min(s.time - last);
            max_dt = max_dt.max(s.time - last);
        }
        first.get_or_insert(s.time);
        last = s.time;
        angle_sum += s.delta_angle;
        n += 1;
    }
    assert_eq!(n, 54_857);
    assert_eq!(first, Some(243_261.739_003));
    assert_eq!(last, 243_810.46);
    // 8–11 ms sample spacing (README), stretched by the counter scale.
    assert!(min_dt > 0.007 && max_dt < 0.0125, "{min_dt} {max_dt}");
    assert!(angle_sum.norm() > 0.0);
}

#[test]
fn gnss_files() {
    let count = |name: &str| {
        KfGinsGnssReader::open(format!("{DATA}/kf-gins-format/{name}"))
            .unwrap()
            .map(|r| {
                let r = r.unwrap();
                assert!(r.velocity.is_none());
                assert!(r.std_ned.min() > 0.0);
            })
            .count()
    };
    assert_eq!(count("gnss_kfgins_full.txt"), 2_197);
    assert_eq!(count("gnss_kfgins_outage.txt"), 1_537);
}

#[test]
fn pos_file() {
    let mut n = 0;
    let mut fixed = 0;
    let mut first = None;
    for r in PosReader::open(format!("{DATA}/raw/gnss_1934_sf.pos")).unwrap() {
        let r = r.unwrap();
        assert_eq!(r.time.week, 2374);
        assert!(r.velocity.is_some());
        first.get_or_insert(r);
        fixed += usize::from(r.quality == Q_FIX);
        n += 1;
    }
    assert_eq!((n, fixed), (2_197, 2_189));
    let first = first.unwrap();
    assert!((first.time.seconds_of_week - 243_258.499).abs() < 1e-9);
    assert_eq!(first.satellites, 21);
    let v = first.velocity.unwrap();
    // The file's vu = 0.009 m/s up is 0.009 m/s *up*, i.e. −0.009 down.
    assert_eq!(v.velocity_ned().z, -0.009);
    // The .pos and the KF-GINS GNSS file carry the same positions.
    let kf = KfGinsGnssReader::open(format!("{DATA}/kf-gins-format/gnss_kfgins_full.txt"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert!((kf.time - first.time.seconds_of_week).abs() < 1e-9);
    assert_eq!(kf.latitude_deg, first.latitude_deg);
}

#[test]
fn kfgins_navigation_results() {
    for name in ["navresult_full.nav.gz", "navresult_outage.nav.gz"] {
        let mut n = 0;
        for r in NavResultReader::open(format!("{DATA}/kf-gins-reference/{name}")).unwrap() {
            let r = r.unwrap();
            assert_eq!(r.week, 0, "KF-GINS writes week 0");
            assert!((0.0..360.0).contains(&r.yaw_deg));
            n += 1;
        }
        assert_eq!(n, 54_830, "{name}");
    }
}
