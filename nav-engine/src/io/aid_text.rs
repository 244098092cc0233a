//! Text files of the aiding sensors: one reading per line, whitespace- or comma-separated,
//! `#` and `%` start comment lines, GPS seconds of week first, times strictly increasing.
//!
//! | sensor | columns |
//! |---|---|
//! | Doppler velocity | `sow  v_x v_y v_z` — velocity over the ground in the sensor axes \[m/s\] |
//! | barometer | `sow  height` — height of the pressure port \[m\] (ellipsoidal, or the datum of the INS height) |
//! | heading | `sow  heading_deg` — heading of the body x axis, clockwise from north \[deg\] |
//! | GNSS pseudoranges | `sow  satellite pseudorange pseudorange_rate` — one satellite per line \[–, m, m/s\]; the lines of one epoch share `sow` |
//!
//! The pseudorange file is the only one whose times repeat (one line per satellite); its
//! reader groups the lines of an epoch.

use std::path::{Path, PathBuf};

use super::IoError;
use super::text::{Fields, Lines, check_time};

/// A streaming reader of a file of `C` numeric columns named `names`.
pub struct ColumnReader<const C: usize> {
    lines: Lines,
    names: [&'static str; C],
    expected: &'static str,
    previous: Option<f64>,
    strict: bool,
    failed: bool,
}

impl<const C: usize> ColumnReader<C> {
    /// Opens `path` (plain or gzip); `expected` is the column count as text for errors;
    /// `strict` requires strictly increasing times (else non-decreasing).
    pub fn open(
        path: impl AsRef<Path>,
        names: [&'static str; C],
        expected: &'static str,
        strict: bool,
    ) -> Result<Self, IoError> {
        Ok(Self {
            lines: Lines::open(path)?,
            names,
            expected,
            previous: None,
            strict,
            failed: false,
        })
    }
}

/// The `C` floats of one line.
fn parse<const C: usize>(
    names: &[&'static str; C],
    expected: &'static str,
    path: &Path,
    line: u64,
    text: &str,
) -> Result<[f64; C], IoError> {
    let split: Vec<&str> = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|f| !f.is_empty())
        .collect();
    let fields = Fields {
        path,
        line,
        fields: &split,
    };
    if split.len() != C {
        return Err(fields.count_error(expected));
    }
    let mut v = [0.0; C];
    for (i, name) in names.iter().enumerate() {
        v[i] = fields.float(i, name)?;
    }
    Ok(v)
}

impl<const C: usize> Iterator for ColumnReader<C> {
    type Item = Result<[f64; C], IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let path: PathBuf = self.lines.path().to_path_buf();
        let names = self.names;
        let expected = self.expected;
        let result = match self.lines.next_data(&['#', '%'])? {
            Err(e) => Err(e),
            Ok((line, text)) => parse(&names, expected, &path, line, text).and_then(|v| {
                check_time(&path, line, self.previous, v[0], self.strict)?;
                Ok(v)
            }),
        };
        match &result {
            Ok(v) => self.previous = Some(v[0]),
            Err(_) => self.failed = true,
        }
        Some(result)
    }
}
