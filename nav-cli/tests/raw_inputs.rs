//! The raw-file run against the KF-GINS-format run of the same drive: the same GNSS stream
//! epoch by epoch, the same filter settings, and every returning fix used after an outage.
//!
//! The raw run once rejected 986 of its 1,524 non-outage fixes: its configuration had kept
//! the χ² probability gate (NIS ≤ 21.1 for 3 dof) that the KF-GINS-format configuration had
//! replaced with a fixed NIS gate for the optimistic 1 cm RTK sigmas (book chapter "The
//! raw-data run", "Accepted fixes"). The IMU streams agree to 1 µs
//! (`io_raw_convert.rs::increments_match_kfgins_file`); these tests close the rest.

use std::path::{Path, PathBuf};

use nav_engine::io::kfgins_gnss::KfGinsGnssReader;
use nav_run::raw_run::{RawInputs, RawRunConfig, initial_from_alignment};
use nav_run::run::config::RunConfig;
use nav_run::run::run_streams;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/drive_0708");

fn configs() -> (RawRunConfig, RunConfig) {
    let root = Path::new(ROOT);
    let raw = RawRunConfig::from_file(&root.join("configs/drive_0708_raw.toml")).unwrap();
    let kf = RunConfig::from_file(&root.join("configs/drive_0708_outage.toml")).unwrap();
    (raw, kf)
}

/// Every `.pos` fix (fixed and float) is the fix of `gnss_kfgins_full.txt` at the same
/// epoch, to that file's printing precision: time 3 decimals (plus the peer's +72 ns),
/// latitude/longitude 10 decimals of a degree, height and sigmas 4 decimals of a metre.
#[test]
fn pos_fixes_match_the_kfgins_gnss_file_epoch_by_epoch() {
    let run = RawInputs::drive_0708(DATA).open().unwrap();
    let peer =
        KfGinsGnssReader::open(format!("{DATA}/kf-gins-format/gnss_kfgins_full.txt")).unwrap();
    let mut n = 0;
    let mut fixes = run.fixes().unwrap();
    for theirs in peer {
        let theirs = theirs.unwrap();
        let ours = fixes
            .next()
            .expect("as many .pos fixes as peer fixes")
            .unwrap();
        assert!(
            (ours.time - theirs.time).abs() < 1e-6,
            "time {} vs {}",
            ours.time,
            theirs.time
        );
        assert!(
            (ours.latitude_deg - theirs.latitude_deg).abs() < 6e-11,
            "lat at {}",
            ours.time
        );
        assert!(
            (ours.longitude_deg - theirs.longitude_deg).abs() < 6e-11,
            "lon at {}",
            ours.time
        );
        assert!(
            (ours.height - theirs.height).abs() < 6e-5,
            "height at {}",
            ours.time
        );
        let d_sigma = (ours.std_ned - theirs.std_ned).amax();
        assert!(d_sigma < 6e-5, "sigma at {}: {d_sigma}", ours.time);
        n += 1;
    }
    assert!(fixes.next().is_none(), "more .pos fixes than peer fixes");
    assert_eq!(n, 2_197);
}

/// The raw configuration says "noise model and filter as drive_0708_outage.toml": it must
/// be so, gate included (the mismatch this test would have caught).
#[test]
fn raw_config_has_the_filter_and_noise_of_the_kfgins_config() {
    let (raw, kf) = configs();
    assert_eq!(raw.filter, kf.filter, "[filter]");
    assert_eq!(raw.imu_noise, kf.imu_noise, "[imu_noise]");
    assert_eq!(raw.initial_std, kf.initial_std, "[initial_std]");
    let aids = |a: &[nav_run::run::aid_table::AidTable]| {
        a.iter()
            .map(|t| (t.kind.clone(), t.table.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(aids(&raw.aid), aids(&kf.aid), "[[aid]]");
    assert_eq!(raw.outages, kf.outages, "[outages]");
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sextant-raw-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The raw run through the first outage (GNSS 40–55 s after its start) up to the second:
/// the gate accepts every fix, the returning ones included (before the fix, the first fix
/// after the outage had NIS 33 and was rejected, and the rejections went on).
#[test]
fn raw_run_uses_every_fix_after_the_first_outage() {
    let (raw, _) = configs();
    let run = raw.inputs().open().unwrap();
    let alignment = run
        .align(&raw.alignment_options(run.imu_rate().unwrap()))
        .unwrap();
    let mut c = raw.run_config(&initial_from_alignment(&alignment), alignment.time);
    let dir = scratch("first-outage");
    c.output.navresult = Some(dir.join("out.nav"));
    c.output.solution_csv = None;
    c.output.innovations_csv = None;
    c.evaluation = None;
    // info.json: the outages are [243298.499, 243313.499] and [243343.499, 243358.499]
    c.inputs.end_time = Some(243_343.0);
    let result = run_streams(
        &c,
        &nav_run::sensors::registry(),
        run.increments().unwrap(),
        run.fixes().unwrap(),
        &mut nav_engine::engine::Discard,
    )
    .unwrap();
    let s = result.summary;
    eprintln!(
        "used {}, rejected {}, in outage {}",
        s.aid("gnss_position").accepted,
        s.aid("gnss_position").rejected,
        s.gnss_in_outage
    );
    assert_eq!(s.aid("gnss_position").rejected, 0);
    // 4 Hz from the first fix after the IMU start (243261.749) to 243342.999: 325 epochs,
    // less the 60 skipped in the first outage
    assert_eq!(s.aid("gnss_position").accepted, 265);
    assert_eq!(s.gnss_in_outage, 60);
    std::fs::remove_dir_all(dir).ok();
}
