//! `nav run` on the vendored drive_0708 data: accuracy on a short stretch, filter variants
//! agreeing, gated GNSS outliers, and located errors for bad inputs and configurations.

use std::path::{Path, PathBuf};

use estimation_core::filter::FilterKind;
use nav_run::run::config::RunConfig;
use nav_run::run::{RunError, run_config};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sextant-run-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The full-GNSS configuration, cut to `seconds` of data, writing into `dir`.
fn config(seconds: f64, dir: &Path) -> RunConfig {
    let mut c = RunConfig::from_file(&Path::new(ROOT).join("configs/drive_0708_full.toml"))
        .expect("the shipped configuration parses");
    c.inputs.end_time = Some(c.inputs.start_time + seconds);
    c.output.navresult = Some(dir.join("out.nav"));
    c.output.solution_csv = Some(dir.join("out.csv"));
    c.output.innovations_csv = Some(dir.join("innovations.csv"));
    if let Some(e) = &mut c.evaluation {
        e.skip = 20.0;
    }
    c
}

fn last_line(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .last()
        .unwrap()
        .split_whitespace()
        .map(|f| f.parse().unwrap())
        .collect()
}

/// Horizontal distance between the positions of two KF-GINS result lines \[m\].
fn horizontal_distance(a: &[f64], b: &[f64]) -> f64 {
    let dn = (a[2] - b[2]).to_radians() * 6.36e6;
    let de = (a[3] - b[3]).to_radians() * 6.36e6 * a[2].to_radians().cos();
    dn.hypot(de)
}

#[test]
fn a_short_full_gnss_run_follows_the_rtk_reference() {
    let dir = scratch("short");
    let result = run_config(&config(90.0, &dir)).unwrap();
    let e = result.evaluation.expect("evaluation configured");
    assert!(e.all_after_skip.n > 200, "{}", e.all_after_skip.n);
    // 70 s after a 20 s skip, including the start of motion with a 13° initial heading
    // error: observed 0.055 m
    assert!(
        e.all_after_skip.rms_h < 0.08,
        "rms H {}",
        e.all_after_skip.rms_h
    );
    assert!(
        e.all_after_skip.rms_v < 0.05,
        "rms V {}",
        e.all_after_skip.rms_v
    );
    assert_eq!(result.summary.aid("gnss_position").rejected, 0);
    assert_eq!(result.files.len(), 3);
    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap();
    assert!(csv.starts_with("time,latitude_deg,longitude_deg,height,"));
    let innovations = std::fs::read_to_string(dir.join("innovations.csv")).unwrap();
    assert!(
        innovations
            .lines()
            .any(|l| l.contains(",gnss_position,true,"))
    );
    assert!(innovations.lines().any(|l| l.contains(",nhc,true,")));
}

#[test]
fn every_filter_form_gives_the_same_solution() {
    let reference_dir = scratch("forms-joseph");
    let mut reference = config(40.0, &reference_dir);
    reference.evaluation = None;
    run_config(&reference).unwrap();
    let expected = last_line(&reference_dir.join("out.nav"));
    for kind in FilterKind::ALL {
        let dir = scratch(kind.name());
        let mut c = config(40.0, &dir);
        c.evaluation = None;
        c.filter.kind = kind;
        run_config(&c).unwrap();
        let got = last_line(&dir.join("out.nav"));
        let d = horizontal_distance(&got, &expected);
        assert!(d < 1e-5, "{}: {d} m from Joseph", kind.name());
        assert!((got[4] - expected[4]).abs() < 1e-5);
    }
}

#[test]
fn injected_gnss_outliers_are_gated_and_leave_the_solution_unchanged() {
    // 10 to 100 m jumps north, east or up at every 23rd epoch after the first 40 s; the
    // reference run has those epochs removed, so a gated outlier must change nothing
    let dir = scratch("outliers");
    let base = config(60.0, &dir);
    let text = std::fs::read_to_string(&base.inputs.gnss).unwrap();
    let mut injected = 0;
    let mut removed: Vec<&str> = Vec::new();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(k, line)| {
            let mut f: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            if k > 160 && k % 23 == 0 && f[0] < base.inputs.start_time + 60.0 {
                let jump = 10.0 + 90.0 * ((k * 7919) % 100) as f64 / 99.0;
                match k % 3 {
                    0 => f[1] += jump / 111_000.0,
                    1 => f[2] += jump / 85_000.0,
                    _ => f[3] += jump,
                }
                injected += 1;
            } else {
                removed.push(line);
            }
            f.iter()
                .map(|x| format!("{x}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    let clean_dir = scratch("clean");
    let mut clean = config(60.0, &clean_dir);
    clean.evaluation = None;
    clean.inputs.gnss = clean_dir.join("gnss_without.txt");
    std::fs::write(&clean.inputs.gnss, removed.join("\n") + "\n").unwrap();
    run_config(&clean).unwrap();
    let gnss = dir.join("gnss_outliers.txt");
    std::fs::write(&gnss, lines.join("\n") + "\n").unwrap();
    let mut c = config(60.0, &dir);
    c.evaluation = None;
    c.inputs.gnss = gnss;
    let result = run_config(&c).unwrap();
    assert!(injected >= 4, "{injected}");
    assert_eq!(result.summary.aid("gnss_position").rejected, injected);
    let d = horizontal_distance(
        &last_line(&dir.join("out.nav")),
        &last_line(&clean_dir.join("out.nav")),
    );
    // not bit-identical: a fix, even a rejected one, splits the IMU increment at its time
    // and ends a covariance interval there (observed 16 µm)
    assert!(d < 1e-4, "outliers moved the solution by {d} m");
}

fn error_text(e: &RunError) -> String {
    let mut s = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(c) = source {
        s.push_str(" | ");
        s.push_str(&c.to_string());
        source = c.source();
    }
    s
}

#[test]
fn a_corrupted_or_truncated_imu_line_gives_a_located_error_and_no_output() {
    let dir = scratch("corrupt");
    let text = std::fs::read_to_string(
        Path::new(ROOT).join("data/drive_0708/kf-gins-format/imu_kfgins.txt"),
    )
    .unwrap();
    let mut lines: Vec<String> = text.lines().take(2000).map(str::to_owned).collect();
    let good = lines[1200].clone();
    lines[1200] = good.replacen("e-0", "x-0", 1);
    let bad = dir.join("imu_bad.txt");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let mut c = config(30.0, &dir);
    c.inputs.imu = bad.clone();
    let e = run_config(&c).unwrap_err();
    let msg = error_text(&e);
    assert!(msg.contains("imu_bad.txt:1201: field"), "{msg}");
    assert!(!dir.join("out.nav").exists(), "no half-written output");
    // truncated last line
    lines[1200] = good;
    lines.truncate(1500);
    let cut = lines[1499].len() / 2;
    lines[1499].truncate(cut);
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let msg = error_text(&run_config(&c).unwrap_err());
    assert!(msg.contains("imu_bad.txt:1500: expected 7 fields"), "{msg}");
}

#[test]
fn gnss_time_going_backwards_is_an_error() {
    let dir = scratch("backwards");
    let c0 = config(30.0, &dir);
    let text = std::fs::read_to_string(&c0.inputs.gnss).unwrap();
    let mut lines: Vec<&str> = text.lines().take(200).collect();
    lines.swap(50, 51);
    let bad = dir.join("gnss_back.txt");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let mut c = c0;
    c.inputs.gnss = bad;
    let msg = error_text(&run_config(&c).unwrap_err());
    assert!(
        msg.contains("gnss_back.txt:52: time goes backwards"),
        "{msg}"
    );
}

#[test]
fn configuration_errors_name_file_line_and_key() {
    let base =
        std::fs::read_to_string(Path::new(ROOT).join("configs/drive_0708_full.toml")).unwrap();
    let typo = base.replace("min_speed = 0.5", "min_sped = 0.5");
    let e = RunConfig::parse(&typo, Path::new("typo.toml")).unwrap_err();
    let line = typo
        .lines()
        .position(|l| l.starts_with("min_sped"))
        .unwrap()
        + 1;
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("typo.toml:{line}:")), "{msg}");
    assert!(msg.contains("min_sped"), "{msg}");
    let bad_kind = base.replace("kind = \"joseph\"", "kind = \"kalman\"");
    let msg = RunConfig::parse(&bad_kind, Path::new("k.toml"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("kalman") && msg.contains("joseph"), "{msg}");
}

/// A run that fails after its outputs were opened — here in the evaluation, an end before
/// the start leaving fewer than two epochs — leaves the files of the earlier run exactly as
/// they were, and no temporary file behind.
#[test]
fn a_failed_run_leaves_the_earlier_outputs_untouched() {
    let dir = scratch("untouched");
    let good = config(30.0, &dir);
    run_config(&good).unwrap();
    let names = ["out.nav", "out.csv", "innovations.csv"];
    let before: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).unwrap())
        .collect();
    assert!(before.iter().all(|b| !b.is_empty()));
    let mut bad = good.clone();
    bad.inputs.end_time = Some(bad.inputs.start_time - 100.0);
    assert!(run_config(&bad).is_err());
    for (n, b) in names.iter().zip(&before) {
        assert_eq!(&std::fs::read(dir.join(n)).unwrap(), b, "{n}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// An outage schedule of 40 s, 15 s and 45 s from the first GNSS epoch, in `[outages]` and
/// `[evaluation]`, is the rule of `info.json`'s windows: the same run and the same figures as
/// the file's windows.
#[test]
fn an_outage_schedule_reproduces_the_windows_of_info_json() {
    use nav_engine::evaluate::OutageSchedule;
    use nav_run::run::config::OutageConfig;
    let dir = scratch("schedule");
    let mut by_file = config(300.0, &dir);
    let info = by_file
        .evaluation
        .as_ref()
        .and_then(|e| e.outages.clone())
        .expect("the evaluation's info.json");
    by_file.outages = Some(OutageConfig {
        file: Some(info),
        windows: Vec::new(),
        schedule: None,
    });
    let rule = OutageSchedule {
        first_start_s: 40.0,
        length_s: 15.0,
        period_s: 45.0,
        end_margin_s: 0.0,
    };
    let mut by_rule = by_file.clone();
    by_rule.outages = Some(OutageConfig {
        file: None,
        windows: Vec::new(),
        schedule: Some(rule),
    });
    if let Some(e) = &mut by_rule.evaluation {
        e.outages = None;
        e.outage_schedule = Some(rule);
    }
    let a = run_config(&by_file).unwrap();
    let b = run_config(&by_rule).unwrap();
    assert_eq!(a.summary, b.summary);
    assert!(a.summary.gnss_in_outage > 100, "{:?}", a.summary);
    let (ea, eb) = (a.evaluation.unwrap(), b.evaluation.unwrap());
    assert_eq!(ea.per_outage.len(), eb.per_outage.len());
    assert!(ea.per_outage.len() >= 5);
    for (x, y) in ea.per_outage.iter().zip(&eb.per_outage) {
        assert_eq!((x.n, x.max_h, x.max_v), (y.n, y.max_h, y.max_v));
        assert!((x.start - y.start).abs() < 1e-6);
    }
}

/// A 5 s hole in the IMU samples, 150 s into the drive: by default a located error; bridged,
/// a run that reports the gap and whose solution after it is closer to the reference than
/// that of a run told the hole is no gap (the old behaviour: one sample's increment
/// mechanized over 5 s).
#[test]
fn an_imu_gap_is_an_error_or_is_bridged_and_reported() {
    use nav_engine::engine::{Discard, EngineError};
    use nav_engine::io::kfgins_gnss::KfGinsGnssReader;
    use nav_engine::io::kfgins_imu::KfGinsImuReader;
    use nav_run::run::config::{GapBridgeConfig, ImuGapConfig};
    use nav_run::run::run_streams;
    let dir = scratch("gap");
    let base = config(200.0, &dir);
    let hole = (
        base.inputs.start_time + 150.0,
        base.inputs.start_time + 155.0,
    );
    let run = |c: &RunConfig| {
        let imu = KfGinsImuReader::open(&c.inputs.imu)
            .unwrap()
            .filter(move |s| {
                s.as_ref()
                    .map_or(true, |s| s.time <= hole.0 || s.time > hole.1)
            });
        let gnss = KfGinsGnssReader::open(&c.inputs.gnss).unwrap();
        run_streams(c, &nav_run::sensors::registry(), imu, gnss, &mut Discard)
    };
    match run(&base) {
        Err(RunError::Engine(EngineError::ImuGap {
            time,
            previous,
            max,
        })) => {
            assert!((time - previous - 5.0).abs() < 0.02, "{time} {previous}");
            assert!(max < 0.06, "{max}");
        }
        other => panic!("not a gap error: {:?}", other.map(|r| r.summary)),
    }
    let mut bridged = base.clone();
    bridged.filter.imu_gap = Some(ImuGapConfig {
        max_s: None,
        bridge: Some(GapBridgeConfig {
            accel_sigma: 0.05,
            gyro_sigma_dps: 0.02,
        }),
    });
    let mut ignored = base.clone();
    ignored.filter.imu_gap = Some(ImuGapConfig {
        max_s: Some(10.0),
        bridge: None,
    });
    let b = run(&bridged).unwrap();
    let i = run(&ignored).unwrap();
    assert_eq!(b.summary.imu_gaps.len(), 1);
    let (t, gap) = b.summary.imu_gaps[0];
    assert!((gap - 5.0).abs() < 0.02 && t > hole.1, "{t} {gap}");
    assert!(i.summary.imu_gaps.is_empty());
    let (eb, ei) = (b.evaluation.unwrap(), i.evaluation.unwrap());
    println!(
        "after a 5 s IMU hole: max H {:.3} m bridged, {:.3} m mechanized as one sample",
        eb.all_after_skip.max_h, ei.all_after_skip.max_h
    );
    assert!(eb.all_after_skip.max_h < ei.all_after_skip.max_h);
}

/// A sustained GNSS fault — every fix 50 m north for 15 s — must not drag the solution:
/// the first faulty fix jumps against the INS displacement since the previous fix, so the
/// gate stays closed through the fault instead of reopening after a run of rejections, and
/// the largest horizontal error is within 2 m of that of the run without those fixes (an
/// outage of the same 15 s).
#[test]
fn a_sustained_gnss_fault_does_not_drag_the_solution() {
    let dir = scratch("fault");
    let mut clean = config(200.0, &dir);
    let text = std::fs::read_to_string(&clean.inputs.gnss).unwrap();
    let fault = (
        clean.inputs.start_time + 100.0,
        clean.inputs.start_time + 115.0,
    );
    let without: Vec<&str> = text
        .lines()
        .filter(|l| {
            let t: f64 = l.split_whitespace().next().unwrap().parse().unwrap();
            t < fault.0 || t >= fault.1
        })
        .collect();
    let lines: Vec<String> = text
        .lines()
        .map(|line| {
            let mut f: Vec<f64> = line
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            if f[0] >= fault.0 && f[0] < fault.1 {
                f[1] += 50.0 / 111_000.0;
            }
            f.iter()
                .map(|x| format!("{x}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    let mut faulty = clean.clone();
    faulty.inputs.gnss = dir.join("gnss_fault.txt");
    std::fs::write(&faulty.inputs.gnss, lines.join("\n") + "\n").unwrap();
    clean.inputs.gnss = dir.join("gnss_without.txt");
    std::fs::write(&clean.inputs.gnss, without.join("\n") + "\n").unwrap();
    let a = run_config(&clean).unwrap();
    let b = run_config(&faulty).unwrap();
    let (ea, eb) = (a.evaluation.unwrap(), b.evaluation.unwrap());
    println!(
        "max H: without the faulty fixes {:.3} m, with them {:.3} m; fixes rejected {}",
        ea.all_after_skip.max_h,
        eb.all_after_skip.max_h,
        b.summary.aid("gnss_position").rejected
    );
    assert!(b.summary.aid("gnss_position").rejected >= 55);
    assert!(eb.all_after_skip.max_h - ea.all_after_skip.max_h <= 2.0);
}
