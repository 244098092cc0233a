//! The raw IMU log + RTKLIB tag file, converted by `RawImuLog`, against the KF-GINS-format
//! file that the dataset's peer made from the same raw data.

use nav_engine::io::kfgins_imu::KfGinsImuReader;
use nav_engine::io::raw_convert::{RawImuConversion, RawImuLog, mounting_rotation};
use nav_engine::io::rtklib_tag::{TagReader, TagTimeSystem};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/drive_0708");

fn log(conversion: RawImuConversion) -> RawImuLog {
    RawImuLog::open(
        format!("{DATA}/raw/imu_1934.csv"),
        format!("{DATA}/raw/imu_1934.csv.tag"),
        conversion,
    )
    .unwrap()
}

#[test]
fn mounting_rotation_matches_info_json() {
    let text = std::fs::read_to_string(format!("{DATA}/kf-gins-format/info.json")).unwrap();
    let info: serde_json::Value = serde_json::from_str(&text).unwrap();
    let c = mounting_rotation(180.0, -6.79, 185.35);
    for i in 0..3 {
        for j in 0..3 {
            let expected = info["C"][i][j].as_f64().unwrap();
            assert!((c[(i, j)] - expected).abs() < 1e-15, "C[{i}][{j}]");
        }
    }
}

#[test]
fn tag_header_is_gpst_start_of_log() {
    let tag = TagReader::open(format!("{DATA}/raw/imu_1934.csv.tag")).unwrap();
    let h = tag.header().clone();
    assert_eq!(h.text, "TIMETAG RTKLIB demo5");
    let t = h.open_time(TagTimeSystem::Gpst).unwrap();
    assert_eq!(t.week, 2374);
    assert!((t.seconds_of_week - 243_261.854).abs() < 1e-6);
    let entries: Vec<_> = tag.map(Result::unwrap).collect();
    assert_eq!(entries.len(), 37_632);
    assert_eq!(entries.last().unwrap().elapsed_ms, 548_731);
}

/// Every converted increment matches `imu_kfgins.txt` to the file's printing precision:
/// times to 1 µs (printed with 6 decimals), increments to 11 significant digits.
#[test]
fn increments_match_kfgins_file() {
    let log = log(RawImuConversion::drive_0708());
    let clock = *log.clock();
    assert_eq!(clock.rows, 54_858);
    let mut n = 0;
    let (mut max_dt, mut max_da, mut max_dv) = (0.0_f64, 0.0_f64, 0.0_f64);
    let reference = KfGinsImuReader::open(format!("{DATA}/kf-gins-format/imu_kfgins.txt")).unwrap();
    for (ours, theirs) in log.increments().unwrap().zip(reference) {
        let (ours, theirs) = (ours.unwrap(), theirs.unwrap());
        max_dt = max_dt.max((ours.time - theirs.time).abs());
        max_da = max_da.max((ours.delta_angle - theirs.delta_angle).amax());
        max_dv = max_dv.max((ours.delta_velocity - theirs.delta_velocity).amax());
        n += 1;
    }
    println!(
        "samples {n}: max |Δt| {max_dt:e} s, max |Δθ diff| {max_da:e} rad, max |Δv diff| {max_dv:e} m/s"
    );
    assert_eq!(n, 54_857);
    // 0.5 µs of printing (6 decimals) plus the peer's round-off of an f64 count of seconds
    // since 1970 (2.4e-7 s resolution).
    assert!(max_dt < 1e-6, "time {max_dt}");
    assert!(max_da < 1e-10, "angle {max_da}");
    assert!(max_dv < 1e-9, "velocity {max_dv}");
    // The counter runs fast against the logging computer by 292 ppm.
    assert!(
        (clock.scale - 1.000_291_7).abs() < 1e-7,
        "scale {}",
        clock.scale
    );
}

/// Reading the tag time as UTC (adding 18 leap seconds) would put every sample 18 s late.
#[test]
fn utc_reading_of_the_tag_is_18_s_off() {
    let mut conversion = RawImuConversion::drive_0708();
    conversion.tag_time = TagTimeSystem::Utc;
    let first = log(conversion)
        .increments()
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let reference = KfGinsImuReader::open(format!("{DATA}/kf-gins-format/imu_kfgins.txt"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    assert!((first.time - reference.time - 18.0).abs() < 1e-6);
}

#[test]
fn rates_are_in_vehicle_frame_and_si_units() {
    let log = log(RawImuConversion::drive_0708());
    // Stationary start: the vehicle-frame specific force points up (−z in FRD), |f| ≈ g.
    let mut sum = nalgebra::Vector3::zeros();
    let mut n = 0.0;
    for r in log.rates().unwrap().take(200) {
        sum += r.unwrap().specific_force;
        n += 1.0;
    }
    let mean = sum / n;
    assert!(mean.z < -9.7 && mean.z > -10.0, "{mean:?}");
    assert!(mean.x.abs() < 0.3 && mean.y.abs() < 0.3, "{mean:?}");
}
