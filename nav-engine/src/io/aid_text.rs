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

use std::path::Path;

use super::text::Fields;
use super::{IoError, RecordFormat, Records};

/// The format of a file of `C` numeric columns named `names`, time first (a
/// [`RecordFormat`]).
#[derive(Debug, Clone, Copy)]
pub struct Columns<const C: usize> {
    names: [&'static str; C],
    expected: &'static str,
    strict: bool,
}

/// A streaming reader of a file of `C` numeric columns.
pub type ColumnReader<const C: usize> = Records<Columns<C>>;

/// Column counts as text, for the errors of a line with the wrong count.
const COUNTS: [&str; 17] = [
    "0", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11", "12", "13", "14", "15", "16",
];

impl<const C: usize> ColumnReader<C> {
    /// Opens `path` (plain or gzip); `strict` requires strictly increasing times (else
    /// non-decreasing).
    pub fn open(
        path: impl AsRef<Path>,
        names: [&'static str; C],
        strict: bool,
    ) -> Result<Self, IoError> {
        let format = Columns {
            names,
            expected: COUNTS.get(C).copied().unwrap_or("as many as the names"),
            strict,
        };
        Records::read(path, format)
    }
}

impl<const C: usize> RecordFormat for Columns<C> {
    type Record = [f64; C];

    /// The `C` floats of one line.
    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<[f64; C], IoError> {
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
            return Err(fields.count_error(self.expected));
        }
        let mut v = [0.0; C];
        for (i, name) in self.names.iter().enumerate() {
            v[i] = fields.float(i, name)?;
        }
        Ok(v)
    }

    fn time(record: &[f64; C]) -> Option<f64> {
        Some(record[0])
    }

    fn strictly_increasing(&self) -> bool {
        self.strict
    }
}
