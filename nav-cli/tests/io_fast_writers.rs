//! The fast IMU-rate writers against the reference implementations: the float-row CSV
//! writer gives the csv crate's header and values that read back to the same `f64`s, and
//! the read-ahead reader yields the records and the error of the plain reader, in order.

use nav_engine::engine::Solution;
use nav_engine::io::kfgins_imu::KfGinsImuReader;
use nav_engine::io::read_ahead::ReadAhead;
use nav_engine::io::solution_csv::{FloatCsvWriter, SolutionCsvWriter};

fn solution(k: usize) -> Solution {
    let x = |i: usize| ((k * 31 + i) as f64 * 0.6137).sin() * 10f64.powi((i % 9) as i32 - 4);
    Solution {
        time: 243262.0 + k as f64 * 0.01,
        latitude_deg: 40.0966268 + x(1),
        longitude_deg: -105.1474483 + x(2),
        height: 1601.475 + x(3),
        velocity_north: x(4),
        velocity_east: x(5),
        velocity_down: x(6),
        roll_deg: x(7),
        pitch_deg: x(8),
        yaw_deg: 354.9234 + x(9),
        sd_north: x(10).abs(),
        sd_east: x(11).abs(),
        sd_down: x(12).abs(),
        sd_velocity_north: x(13).abs(),
        sd_velocity_east: x(14).abs(),
        sd_velocity_down: x(15).abs(),
        sd_tilt_north_deg: x(16).abs(),
        sd_tilt_east_deg: x(17).abs(),
        sd_heading_deg: x(18).abs(),
        gyro_bias_x_dph: x(19),
        gyro_bias_y_dph: x(20),
        gyro_bias_z_dph: x(21),
        accel_bias_x: x(22),
        accel_bias_y: x(23),
        accel_bias_z: x(24),
        gyro_scale_x_ppm: x(25),
        gyro_scale_y_ppm: x(26),
        gyro_scale_z_ppm: x(27),
        accel_scale_x_ppm: x(28),
        accel_scale_y_ppm: 0.0,
        accel_scale_z_ppm: -1e-300,
    }
}

fn rows(text: &str) -> (String, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let values = lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, values)
}

#[test]
fn float_rows_equal_the_csv_crate_output() {
    let dir = std::env::temp_dir().join(format!("sextant-fastcsv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut fast = FloatCsvWriter::create(dir.join("fast.csv")).unwrap();
    let mut slow = SolutionCsvWriter::create(dir.join("slow.csv")).unwrap();
    for k in 0..200 {
        fast.write(&solution(k)).unwrap();
        slow.write(&solution(k)).unwrap();
    }
    assert_eq!(fast.records(), 200);
    let fast = std::fs::read_to_string(fast.finish().unwrap()).unwrap();
    let slow = std::fs::read_to_string(slow.finish().unwrap()).unwrap();
    let (fh, fv) = rows(&fast);
    let (sh, sv) = rows(&slow);
    assert_eq!(fh, sh);
    assert_eq!(fv.len(), 200);
    // bit-exact: both are shortest round-trip spellings of the same f64
    assert_eq!(fv, sv);
}

#[test]
fn read_ahead_yields_the_plain_reader_records_and_its_error() {
    let dir = std::env::temp_dir().join(format!("sextant-readahead-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("imu.txt");
    let mut text = String::new();
    for k in 0..3000 {
        text.push_str(&format!(
            "{} 1e-5 -2e-5 3e-5 0.01 0.02 -0.098\n",
            100.0 + k as f64 * 0.01
        ));
    }
    text.push_str("130.5 1e-5 oops 3e-5 0.01 0.02 -0.098\n");
    text.push_str("130.6 1e-5 -2e-5 3e-5 0.01 0.02 -0.098\n");
    std::fs::write(&path, text).unwrap();
    let plain: Vec<_> = KfGinsImuReader::open(&path)
        .unwrap()
        .map(|r| r.map_err(|e| e.to_string()))
        .collect();
    let ahead: Vec<_> = ReadAhead::new(KfGinsImuReader::open(&path).unwrap())
        .map(|r| r.map_err(|e| e.to_string()))
        .collect();
    assert_eq!(plain.len(), 3001);
    assert_eq!(ahead, plain);
    assert!(ahead[3000].as_ref().unwrap_err().contains(":3001:"));
}
