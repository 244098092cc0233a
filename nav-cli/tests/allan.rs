//! `nav allan` on the standing start of drive_0708: six curves, the white-noise terms in the
//! units of `[imu_noise]`, and the table the shipped `drive_0708_outage_allan.toml` carries.

use nav_cli::allan_cmd::{Args, analyse, report};
use std::path::Path;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

#[test]
fn the_standing_start_gives_the_noise_of_the_allan_config() {
    let args = Args {
        imu: Path::new(ROOT).join("data/drive_0708/kf-gins-format/imu_kfgins.txt"),
        start: None,
        end: Some(243_290.0),
        plot: None,
    };
    let a = analyse(&args).unwrap();
    assert_eq!(a.axes.len(), 6);
    assert!((1.0 / a.dt - 99.97).abs() < 0.01, "{}", 1.0 / a.dt);
    assert!(
        a.axes
            .iter()
            .all(|x| x.curve.len() > 15 && x.terms.is_some())
    );
    let text = report(&a);
    // the values of configs/drive_0708_outage_allan.toml come from here
    assert!(text.contains("arw = 4.2747"), "{text}");
    assert!(text.contains("vrw = 1.7265"), "{text}");
    let config =
        std::fs::read_to_string(Path::new(ROOT).join("configs/drive_0708_outage_allan.toml"))
            .unwrap();
    assert!(config.contains("arw = 4.2747") && config.contains("vrw = 1.7265"));
    // a span without samples is an error
    let empty = Args {
        end: Some(0.0),
        ..args
    };
    assert!(analyse(&empty).is_err());
}
