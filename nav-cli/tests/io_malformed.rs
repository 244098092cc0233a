//! Every malformed input gives an error that names the file, the line and the field.

use std::path::PathBuf;

use nav_engine::io::IoError;
use nav_engine::io::kfgins_gnss::KfGinsGnssReader;
use nav_engine::io::kfgins_imu::KfGinsImuReader;
use nav_engine::io::kfgins_nav::NavResultReader;
use nav_engine::io::raw_imu::RawImuReader;
use nav_engine::io::rtklib_pos::PosReader;
use nav_engine::io::rtklib_tag::TagReader;

fn write(name: &str, content: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("io_malformed");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, content).unwrap();
    path
}

/// The first error of a reader over `content`, rendered, with the file's directory removed.
fn first_error<R, T>(name: &str, content: &str, open: fn(PathBuf) -> Result<R, IoError>) -> String
where
    R: Iterator<Item = Result<T, IoError>>,
{
    let path = write(name, content.as_bytes());
    let reader = open(path.clone()).unwrap();
    let mut errors = reader.filter_map(Result::err);
    let e = errors.next().expect("an error");
    assert!(
        errors.next().is_none(),
        "a reader stops after its first error"
    );
    e.to_string()
        .replace(&format!("{}/", path.parent().unwrap().display()), "")
}

fn imu(name: &str, content: &str) -> String {
    first_error(name, content, KfGinsImuReader::open)
}

const IMU_OK: &str =
    "100.00 1e-4 2e-4 3e-4 0.01 0.02 -0.098\n100.01 1e-4 2e-4 3e-4 0.01 0.02 -0.098\n";

#[test]
fn imu_bad_float_names_field_and_text() {
    let content = format!("{IMU_OK}100.02 1e-4 2e-4 3e-4 abc 0.02 -0.098\n");
    assert_eq!(
        imu("imu_kfgins.txt", &content),
        "imu_kfgins.txt:3: field 5 (dv_x): invalid float 'abc'"
    );
}

#[test]
fn imu_truncated_last_line() {
    let content = format!("{IMU_OK}100.02 1e-4 2e-4 3e-4 0.0");
    assert_eq!(
        imu("trunc.txt", &content),
        "trunc.txt:3: expected 7 fields, found 5"
    );
}

#[test]
fn imu_extra_field() {
    let content = format!("{IMU_OK}100.02 1e-4 2e-4 3e-4 0.01 0.02 -0.098 7\n");
    assert_eq!(
        imu("extra.txt", &content),
        "extra.txt:3: expected 7 fields, found 8"
    );
}

#[test]
fn imu_time_backwards_and_repeated() {
    let content = format!("{IMU_OK}100.005 1e-4 2e-4 3e-4 0.01 0.02 -0.098\n");
    assert_eq!(
        imu("back.txt", &content),
        "back.txt:3: time goes backwards: 100.005 after 100.01"
    );
    let content = format!("{IMU_OK}100.01 1e-4 2e-4 3e-4 0.01 0.02 -0.098\n");
    assert_eq!(
        imu("same.txt", &content),
        "same.txt:3: time goes backwards: 100.01 after 100.01"
    );
}

#[test]
fn imu_nan_and_infinity_are_rejected() {
    let content = format!("{IMU_OK}100.02 NaN 2e-4 3e-4 0.01 0.02 -0.098\n");
    assert_eq!(
        imu("nan.txt", &content),
        "nan.txt:3: field 2 (dtheta_x): not finite 'NaN'"
    );
    let content = format!("{IMU_OK}100.02 1e-4 2e-4 inf 0.01 0.02 -0.098\n");
    assert_eq!(
        imu("inf.txt", &content),
        "inf.txt:3: field 4 (dtheta_z): not finite 'inf'"
    );
}

#[test]
fn imu_line_numbers_count_comments_and_blank_lines() {
    let content = format!("# header\n\n{IMU_OK}x 1e-4 2e-4 3e-4 0.01 0.02 -0.098\n");
    assert_eq!(
        imu("comments.txt", &content),
        "comments.txt:5: field 1 (time): invalid float 'x'"
    );
}

#[test]
fn corrupted_gzip_is_a_read_error() {
    let path = write(
        "bad.txt.gz",
        &[0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 0xde, 0xad, 0xbe, 0xef],
    );
    let e = KfGinsImuReader::open(&path)
        .unwrap()
        .find_map(Result::err)
        .unwrap();
    assert!(matches!(e, IoError::Read { line: 1, .. }), "{e}");
}

#[test]
fn missing_file_is_an_open_error() {
    let e = KfGinsImuReader::open("/nonexistent/imu.txt").err().unwrap();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/imu.txt: cannot open"),
        "{e}"
    );
}

#[test]
fn gnss_cases() {
    let gnss = |name: &str, content: &str| first_error(name, content, KfGinsGnssReader::open);
    let ok = "10.0 40.0 -105.0 1600.0 0.01 0.01 0.02\n";
    assert_eq!(
        gnss(
            "g1.txt",
            &format!("{ok}10.25 40.0 -105.0 1600.0 0.01 0.01\n")
        ),
        "g1.txt:2: expected 7 fields, found 6"
    );
    assert_eq!(
        gnss(
            "g2.txt",
            &format!("{ok}10.25 40.0 -105.0 1600.0 0.01 -0.01 0.02\n")
        ),
        "g2.txt:2: field 6 (std_e): negative standard deviation '-0.01'"
    );
    assert_eq!(
        gnss(
            "g3.txt",
            &format!("{ok}10.25 95.0 -105.0 1600.0 0.01 0.01 0.02\n")
        ),
        "g3.txt:2: field 2 (lat): latitude out of range '95.0'"
    );
    assert_eq!(
        gnss(
            "g4.txt",
            &format!("{ok}9.75 40.0 -105.0 1600.0 0.01 0.01 0.02\n")
        ),
        "g4.txt:2: time goes backwards: 9.75 after 10"
    );
    // A 13-column file must stay 13 columns.
    let v = "10.0 40.0 -105.0 1600.0 0.01 0.01 0.02 1 2 3 0.1 0.1 0.1\n";
    assert_eq!(
        gnss("g5.txt", &format!("{v}{}", ok.replace("10.0", "10.25"))),
        "g5.txt:2: expected 13 fields, found 7"
    );
    assert_eq!(
        gnss("g6.txt", &v.replace(" 2 ", " 2x ")),
        "g6.txt:1: field 9 (v_e): invalid float '2x'"
    );
}

#[test]
fn nav_cases() {
    let nav = |name: &str, content: &str| first_error(name, content, NavResultReader::open);
    let ok = "0 10.0 40.0 -105.0 1600.0 1 2 3 0.1 0.2 350.0\n";
    assert_eq!(
        nav(
            "n1.nav",
            &format!("{ok}0.5 10.01 40.0 -105.0 1600.0 1 2 3 0.1 0.2 350.0\n")
        ),
        "n1.nav:2: field 1 (week): not a whole number in range '0.5'"
    );
    assert_eq!(
        nav(
            "n2.nav",
            &format!("{ok}0 10.01 40.0 -105.0 1600.0 1 2 3 0.1 0.2\n")
        ),
        "n2.nav:2: expected 11 fields, found 10"
    );
    assert_eq!(
        nav(
            "n3.nav",
            &format!("{ok}0 10.01 40.0 -105.0 1600.0 1 2 3 0.1 --0.2 350\n")
        ),
        "n3.nav:2: field 10 (pitch): invalid float '--0.2'"
    );
    assert_eq!(
        nav("n4.nav", &format!("{ok}{ok}")),
        "n4.nav:2: time goes backwards: 10 after 10"
    );
}

const POS_HEADER: &str = "% program   : RTKPOST\n%  GPST            latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m) sdne(m) sdeu(m) sdun(m) age(s) ratio vn(m/s) ve(m/s) vu(m/s) sdvn sdve sdvu sdvne sdveu sdvun\n";
const POS_LINE: &str = "2025/07/08 19:34:18.499 40.0966268 -105.1474483 1601.4740000 1.0000000 21.0000000 0.0098995 0.0098995 0.0100000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 0.0100000 -0.0020000 0.0090000 0.0586899 0.0586899 0.0586899 0.0000000 0.0000000 0.0000000\n";

#[test]
fn pos_cases() {
    let pos = |name: &str, content: &str| first_error(name, content, PosReader::open);
    let next = POS_LINE.replace("18.499", "18.749");
    assert_eq!(
        pos("p1.pos", &format!("{POS_HEADER}{POS_LINE}{}", &next[..60])),
        "p1.pos:4: expected 24 fields, found 5"
    );
    assert_eq!(
        pos(
            "p2.pos",
            &format!(
                "{POS_HEADER}{POS_LINE}{}",
                next.replace("19:34:18", "19:34:1x")
            )
        ),
        "p2.pos:4: field 2 (time): invalid time hh:mm:ss.sss '19:34:1x.749'"
    );
    assert_eq!(
        pos(
            "p3.pos",
            &format!(
                "{POS_HEADER}{POS_LINE}{}",
                next.replace("2025/07/08", "2025/13/08")
            )
        ),
        "p3.pos:4: field 1 (date/week): invalid date yyyy/mm/dd '2025/13/08'"
    );
    assert_eq!(
        pos(
            "p4.pos",
            &format!(
                "{POS_HEADER}{POS_LINE}{}",
                next.replace(" 1.0000000 21", " 1.5000000 21")
            )
        ),
        "p4.pos:4: field 6 (Q): not a whole number in range '1.5000000'"
    );
    assert_eq!(
        pos("p5.pos", &format!("{POS_HEADER}{POS_LINE}{POS_LINE}")),
        "p5.pos:4: time goes backwards: 1436038458.499 after 1436038458.499"
    );
    let ecef = "%  GPST  x-ecef(m) y-ecef(m) z-ecef(m) Q ns sdx(m) sdy(m) sdz(m) sdxy(m) sdyz(m) sdzx(m) age(s) ratio\n";
    assert_eq!(
        pos("p6.pos", &format!("{ecef}{POS_LINE}")),
        "p6.pos:1: bad header: only geodetic (latitude/longitude/height) output is supported"
    );
}

#[test]
fn raw_imu_cases() {
    let raw = |name: &str, content: &str| {
        first_error(name, content, |p| {
            RawImuReader::open_with_modulus(p, 1 << 16)
        })
    };
    let ok =
        "0.119,0.027,1.013,-0.671,3.082,0.198,61906\n0.116,0.031,0.985,-0.359,0.946,0.168,61916\n";
    assert_eq!(
        raw("r1.csv", &format!("{ok}0.116,0.031,0.985,-0.359,0.9")),
        "r1.csv:3: expected 7 fields, found 5"
    );
    assert_eq!(
        raw(
            "r2.csv",
            &format!("{ok}0.116,0.031,0.985,-0.359,0.946,0.168,61916\n")
        ),
        "r2.csv:3: time goes backwards: 61.916 after 61.916"
    );
    assert_eq!(
        raw(
            "r3.csv",
            &format!("{ok}0.116,0.031,0.985,-0.359,0.946,0.168,6.5\n")
        ),
        "r3.csv:3: field 7 (counter): invalid unsigned integer '6.5'"
    );
    assert_eq!(
        raw(
            "r4.csv",
            &format!("{ok}0.116,0.031,0.985,-0.359,0.946,0.168,70000\n")
        ),
        "r4.csv:3: field 7 (counter): counter not below its modulus '70000'"
    );
    assert_eq!(
        raw(
            "r5.csv",
            &format!("{ok}0.116,,0.985,-0.359,0.946,0.168,61926\n")
        ),
        "r5.csv:3: field 2 (accel_y): invalid float ''"
    );
}

#[test]
fn raw_imu_counter_wrap_is_unwrapped() {
    let content = "0,0,1,0,0,0,65530\n0,0,1,0,0,0,4\n0,0,1,0,0,0,14\n";
    let path = write("wrap.csv", content.as_bytes());
    let counters: Vec<u64> = RawImuReader::open_with_modulus(&path, 1 << 16)
        .unwrap()
        .map(|r| r.unwrap().counter_ms)
        .collect();
    assert_eq!(counters, vec![65_530, 65_540, 65_550]);
}

fn tag_bytes(entries: &[(u32, u32)]) -> Vec<u8> {
    let mut b = vec![0_u8; 60];
    b[..20].copy_from_slice(b"TIMETAG RTKLIB demo5");
    b.extend_from_slice(&1000_u32.to_le_bytes());
    b.extend_from_slice(&1_752_003_261_u32.to_le_bytes());
    b.extend_from_slice(&0.854_f64.to_le_bytes());
    for (t, o) in entries {
        b.extend_from_slice(&t.to_le_bytes());
        b.extend_from_slice(&o.to_le_bytes());
    }
    b
}

#[test]
fn tag_cases() {
    let mut bytes = tag_bytes(&[(10, 40), (20, 80)]);
    bytes.extend_from_slice(&[1, 2, 3]);
    let p = write("t1.tag", &bytes);
    let e = TagReader::open(&p).unwrap().find_map(Result::err).unwrap();
    assert_eq!(
        e.to_string(),
        format!("{}: byte 92: truncated entry (3 of 8 bytes)", p.display())
    );

    let p = write("t2.tag", &tag_bytes(&[(10, 40), (5, 80)]));
    let e = TagReader::open(&p).unwrap().find_map(Result::err).unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: byte 84: time goes backwards: 5 ms after 10 ms",
            p.display()
        )
    );

    let p = write("t3.tag", &tag_bytes(&[(10, 40), (20, 30)]));
    let e = TagReader::open(&p).unwrap().find_map(Result::err).unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: byte 84: file offset goes backwards: 30 after 40",
            p.display()
        )
    );

    let mut bytes = tag_bytes(&[]);
    bytes[0] = b'X';
    let p = write("t4.tag", &bytes);
    let e = TagReader::open(&p).err().unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: byte 0: not an RTKLIB time-tag file (no 'TIMETAG RTKLIB')",
            p.display()
        )
    );

    let p = write("t5.tag", &tag_bytes(&[])[..50]);
    let e = TagReader::open(&p).err().unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: byte 50: truncated header (shorter than 76 bytes)",
            p.display()
        )
    );

    // The millisecond tick wraps at 2^32.
    let p = write("t6.tag", &tag_bytes(&[(u32::MAX - 5, 40), (4, 80)]));
    let ticks: Vec<u64> = TagReader::open(&p)
        .unwrap()
        .map(|e| e.unwrap().elapsed_ms)
        .collect();
    assert_eq!(ticks, vec![u64::from(u32::MAX) - 5, (1_u64 << 32) + 4]);
}
