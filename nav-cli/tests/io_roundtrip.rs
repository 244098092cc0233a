//! Write → read round trips are exact, and a failed write leaves nothing behind.

use std::path::PathBuf;

use nalgebra::Vector3;
use nav_engine::io::IoError;
use nav_engine::io::kfgins_imu::{ImuIncrement, KfGinsImuReader, KfGinsImuWriter};
use nav_engine::io::kfgins_nav::{NavRecord, NavResultReader, NavResultWriter};
use nav_engine::io::solution_csv::SolutionCsvWriter;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("io_roundtrip");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn runner() -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases: 64,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]),
    )
}

fn nav_record() -> impl Strategy<Value = (f64, [f64; 9])> {
    (1e-6_f64..1.0, prop::array::uniform9(-1e4_f64..1e4))
}

#[test]
fn nav_result_round_trip_is_exact() {
    let path = dir().join("round.nav");
    runner()
        .run(&prop::collection::vec(nav_record(), 1..40), |records| {
            let mut t = 243_262.0;
            let mut written = Vec::new();
            let mut w = NavResultWriter::create(&path).unwrap();
            for (dt, v) in &records {
                t += dt;
                let r = NavRecord {
                    week: 2374,
                    time: t,
                    latitude_deg: v[0] / 200.0,
                    longitude_deg: v[1] / 100.0,
                    height: v[2],
                    velocity_north: v[3],
                    velocity_east: v[4],
                    velocity_down: v[5],
                    roll_deg: v[6] / 100.0,
                    pitch_deg: v[7] / 200.0,
                    yaw_deg: v[8] / 30.0,
                };
                w.write(&r).unwrap();
                written.push(r);
            }
            w.finish().unwrap();
            let read: Vec<NavRecord> = NavResultReader::open(&path)
                .unwrap()
                .map(Result::unwrap)
                .collect();
            prop_assert_eq!(read, written);
            Ok(())
        })
        .unwrap();
}

#[test]
fn imu_round_trip_is_exact() {
    let path = dir().join("round_imu.txt");
    runner()
        .run(
            &prop::collection::vec((1e-4_f64..0.1, prop::array::uniform6(-1.0_f64..1.0)), 1..60),
            |samples| {
                let mut t = 0.5;
                let mut written = Vec::new();
                let mut w = KfGinsImuWriter::create(&path).unwrap();
                for (dt, v) in &samples {
                    t += dt;
                    let s = ImuIncrement {
                        time: t,
                        delta_angle: Vector3::new(v[0], v[1], v[2]) * 1e-3,
                        delta_velocity: Vector3::new(v[3], v[4], v[5]) * 0.1,
                    };
                    w.write(&s).unwrap();
                    written.push(s);
                }
                w.finish().unwrap();
                let read: Vec<ImuIncrement> = KfGinsImuReader::open(&path)
                    .unwrap()
                    .map(Result::unwrap)
                    .collect();
                prop_assert_eq!(read, written);
                Ok(())
            },
        )
        .unwrap();
}

fn sample_record(time: f64) -> NavRecord {
    NavRecord {
        week: 0,
        time,
        latitude_deg: 40.0,
        longitude_deg: -105.0,
        height: 1600.0,
        velocity_north: 1.0,
        velocity_east: 2.0,
        velocity_down: 0.0,
        roll_deg: 0.0,
        pitch_deg: 0.0,
        yaw_deg: 90.0,
    }
}

#[test]
fn failed_write_leaves_no_file_and_keeps_the_old_one() {
    let path = dir().join("atomic.nav");
    std::fs::write(&path, "previous contents\n").unwrap();
    {
        let mut w = NavResultWriter::create(&path).unwrap();
        w.write(&sample_record(1.0)).unwrap();
        let mut bad = sample_record(2.0);
        bad.height = f64::NAN;
        let e = w.write(&bad).unwrap_err();
        assert!(matches!(e, IoError::BadRecord { record: 2, .. }), "{e}");
        let e = w.write(&sample_record(0.5)).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("record 2: time 0.5 does not follow 1"),
            "{e}"
        );
        // Dropped without finish: abandoned.
    }
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "previous contents\n"
    );
    let leftovers = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("atomic.nav.") && name.ends_with(".partial")
        })
        .count();
    assert_eq!(leftovers, 0);
    // Only finish makes the new file appear.
    let mut w = NavResultWriter::create(&path).unwrap();
    w.write(&sample_record(1.0)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "previous contents\n"
    );
    w.finish().unwrap();
    assert_eq!(NavResultReader::open(&path).unwrap().count(), 1);
}

#[test]
fn writer_into_missing_directory_fails_cleanly() {
    let e = NavResultWriter::create("/nonexistent/dir/out.nav")
        .err()
        .unwrap();
    assert!(matches!(e, IoError::Open { .. }), "{e}");
}

#[test]
fn csv_writer_writes_header_and_rows() {
    let path = dir().join("solution.csv");
    let mut w = SolutionCsvWriter::create(&path).unwrap();
    w.write(&sample_record(1.0)).unwrap();
    w.write(&sample_record(1.01)).unwrap();
    assert_eq!(w.records(), 2);
    w.finish().unwrap();
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let headers: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_string)
        .collect();
    assert_eq!(headers[..3], ["week", "time", "latitude_deg"]);
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1][1].parse::<f64>().unwrap(), 1.01);
    assert_eq!(rows[1][10].parse::<f64>().unwrap(), 90.0);
}

#[test]
fn gzip_solution_reads_like_plain() {
    use std::io::Write;
    let plain = dir().join("plain.nav");
    let mut w = NavResultWriter::create(&plain).unwrap();
    for k in 0..5 {
        w.write(&sample_record(f64::from(k))).unwrap();
    }
    w.finish().unwrap();
    let gz = dir().join("plain.nav.gz");
    let mut e = flate2::write::GzEncoder::new(
        std::fs::File::create(&gz).unwrap(),
        flate2::Compression::default(),
    );
    e.write_all(&std::fs::read(&plain).unwrap()).unwrap();
    e.finish().unwrap();
    let a: Vec<_> = NavResultReader::open(&plain)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let b: Vec<_> = NavResultReader::open(&gz)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(a, b);
}

#[test]
fn gnss_round_trip_is_exact_with_and_without_velocity() {
    use nav_engine::io::kfgins_gnss::{GnssFix, GnssVelocity, KfGinsGnssReader, KfGinsGnssWriter};
    let source = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/drive_0708/kf-gins-format/gnss_kfgins_outage.txt"
    );
    for with_velocity in [false, true] {
        let path = dir().join(format!("gnss_{with_velocity}.txt"));
        let mut w = KfGinsGnssWriter::create(&path).unwrap();
        let mut written: Vec<GnssFix> = Vec::new();
        for g in KfGinsGnssReader::open(source).unwrap().take(300) {
            let mut g = g.unwrap();
            if with_velocity {
                g.velocity = Some(GnssVelocity {
                    velocity_ned: Vector3::new(g.time.sin(), 0.1, -0.2),
                    std_ned: Vector3::new(0.05, 0.05, 0.1),
                });
            }
            w.write(&g).unwrap();
            written.push(g);
        }
        // Mixing the 7- and 13-column layouts is refused.
        let mut mixed = *written.last().unwrap();
        mixed.time += 1.0;
        mixed.velocity = if with_velocity {
            None
        } else {
            written[0].velocity.or(Some(GnssVelocity {
                velocity_ned: Vector3::zeros(),
                std_ned: Vector3::zeros(),
            }))
        };
        assert!(w.write(&mixed).is_err());
        w.finish().unwrap();
        let read: Vec<GnssFix> = KfGinsGnssReader::open(&path)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(read, written);
    }
}
