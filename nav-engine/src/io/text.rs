//! Line-oriented text input shared by the text readers: plain or gzip, line numbers, fields.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;

use super::IoError;

/// Opens a text file for buffered reading; gzip input (magic bytes `1f 8b`) is decompressed
/// on the fly whatever the file name.
pub fn open_text(path: impl AsRef<Path>) -> Result<Box<dyn BufRead + Send>, IoError> {
    let path = path.as_ref();
    let open_err = |source| IoError::Open {
        path: path.to_path_buf(),
        source,
    };
    let mut file = File::open(path).map_err(open_err)?;
    let mut magic = [0_u8; 2];
    let n = read_up_to(&mut file, &mut magic).map_err(open_err)?;
    let file = File::open(path).map_err(open_err)?;
    if n == 2 && magic == [0x1f, 0x8b] {
        Ok(Box::new(BufReader::with_capacity(
            1 << 16,
            MultiGzDecoder::new(file),
        )))
    } else {
        Ok(Box::new(BufReader::with_capacity(1 << 16, file)))
    }
}

fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// A text file read line by line into one reused buffer.
pub(crate) struct Lines {
    path: PathBuf,
    reader: Box<dyn BufRead + Send>,
    buffer: String,
    line: u64,
}

impl Lines {
    /// Opens `path` (plain or gzip).
    pub(crate) fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let path = path.as_ref().to_path_buf();
        let reader = open_text(&path)?;
        Ok(Self::from_reader(path, reader))
    }

    /// Wraps an already open reader; `path` is used in error messages.
    pub(crate) fn from_reader(path: PathBuf, reader: Box<dyn BufRead + Send>) -> Self {
        Self {
            path,
            reader,
            buffer: String::new(),
            line: 0,
        }
    }

    /// Reads the next raw line (comments included) with the file name, for parsing it in
    /// place; `None` at the end of the file.
    fn next_raw_located(&mut self) -> Option<Result<(&Path, u64, &str), IoError>> {
        match self.next_raw()? {
            Err(e) => Some(Err(e)),
            Ok((line, _)) => Some(Ok((
                self.path.as_path(),
                line,
                self.buffer.trim_end_matches(['\n', '\r']),
            ))),
        }
    }

    /// Reads the next raw line (comments included); `None` at the end of the file.
    pub(crate) fn next_raw(&mut self) -> Option<Result<(u64, &str), IoError>> {
        self.buffer.clear();
        match self.reader.read_line(&mut self.buffer) {
            Ok(0) => None,
            Ok(_) => {
                self.line += 1;
                Some(Ok((self.line, self.buffer.trim_end_matches(['\n', '\r']))))
            }
            Err(source) => Some(Err(IoError::Read {
                path: self.path.clone(),
                line: self.line + 1,
                source,
            })),
        }
    }
}

/// Splits a line's `parts` into `buf`: every part is counted, the first `buf.len()` are kept.
/// Returns the count (which a field-count check compares with what the format expects).
pub(crate) fn split_into<'t>(parts: impl Iterator<Item = &'t str>, buf: &mut [&'t str]) -> usize {
    let mut n = 0;
    for part in parts {
        if let Some(slot) = buf.get_mut(n) {
            *slot = part;
        }
        n += 1;
    }
    n
}

/// Parses the fields of one line against a list of field names.
pub(crate) struct Fields<'a> {
    pub(crate) path: &'a Path,
    pub(crate) line: u64,
    pub(crate) fields: &'a [&'a str],
}

impl Fields<'_> {
    /// Field `index` (0-based) as a finite float; the error names field `index + 1` and
    /// `name`.
    pub(crate) fn float(&self, index: usize, name: &'static str) -> Result<f64, IoError> {
        let text = self.fields.get(index).copied().unwrap_or("");
        let value: f64 = text
            .parse()
            .map_err(|_| self.error(index, name, "invalid float", text))?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(index, name, "not finite", text))
        }
    }

    /// Field `index` as a float read as a whole number (e.g. `1.0000000` for a quality flag)
    /// within `0..=max`.
    pub(crate) fn whole(&self, index: usize, name: &'static str, max: f64) -> Result<u32, IoError> {
        let value = self.float(index, name)?;
        if value.fract() != 0.0 || value < 0.0 || value > max {
            let text = self.fields.get(index).copied().unwrap_or("");
            return Err(self.error(index, name, "not a whole number in range", text));
        }
        Ok(value as u32)
    }

    /// A located field error.
    pub(crate) fn error(
        &self,
        index: usize,
        name: &'static str,
        problem: &'static str,
        text: &str,
    ) -> IoError {
        IoError::Field {
            path: self.path.to_path_buf(),
            line: self.line,
            field: index + 1,
            name,
            problem,
            text: text.to_string(),
        }
    }

    /// A field-count error.
    pub(crate) fn count_error(&self, expected: &'static str) -> IoError {
        IoError::FieldCount {
            path: self.path.to_path_buf(),
            line: self.line,
            expected,
            found: self.fields.len(),
        }
    }
}

/// Checks that times increase: `strict` rejects equal times too.
pub(crate) fn check_time(
    path: &Path,
    line: u64,
    previous: Option<f64>,
    current: f64,
    strict: bool,
) -> Result<(), IoError> {
    if let Some(previous) = previous
        && (current < previous || (strict && current == previous))
    {
        return Err(IoError::TimeBackwards {
            path: path.to_path_buf(),
            line,
            previous,
            current,
        });
    }
    Ok(())
}

/// Formats a float for a writer, refusing NaN and infinities.
pub(crate) fn finite(path: &Path, record: u64, name: &str, value: f64) -> Result<f64, IoError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(IoError::BadRecord {
            path: path.to_path_buf(),
            record,
            problem: format!("{name} is not finite ({value})"),
        })
    }
}

/// A line-oriented text format of records: what a data line becomes. [`Records`] does the
/// rest for every format (lines, comments, located errors, increasing times, stopping at
/// the first error), so a reader of a new text format is its field parser.
pub trait RecordFormat {
    /// One parsed line.
    type Record;

    /// The characters that start a comment (or header) line, after leading blanks.
    const COMMENTS: &'static [char] = &['#', '%'];

    /// A comment line (trimmed): ignored unless the format reads a header from it.
    fn comment(&mut self, path: &Path, line: u64, text: &str) -> Result<(), IoError> {
        let _ = (path, line, text);
        Ok(())
    }

    /// Parses one data line (trimmed, not blank).
    fn parse(&mut self, path: &Path, line: u64, text: &str) -> Result<Self::Record, IoError>;

    /// The record's time, which must increase from line to line (`None`: the format orders
    /// its records itself).
    fn time(record: &Self::Record) -> Option<f64>;

    /// Whether equal times on consecutive lines are an error (the default) or allowed (a
    /// file with several lines per epoch).
    fn strictly_increasing(&self) -> bool {
        true
    }
}

/// The records of a text file of one [`RecordFormat`], in file order; after the first error
/// (which names the file and line) the iterator ends.
pub struct Records<F> {
    lines: Lines,
    format: F,
    previous: Option<f64>,
    failed: bool,
}

impl<F: RecordFormat> Records<F> {
    /// Opens `path` (plain or gzip) to read it as `format`.
    pub fn read(path: impl AsRef<Path>, format: F) -> Result<Self, IoError> {
        Ok(Self {
            lines: Lines::open(path)?,
            format,
            previous: None,
            failed: false,
        })
    }

    fn next_record(&mut self) -> Option<Result<F::Record, IoError>> {
        loop {
            let (path, line, text) = match self.lines.next_raw_located()? {
                Err(e) => return Some(Err(e)),
                Ok((path, line, text)) => (path, line, text.trim()),
            };
            if text.is_empty() {
                continue;
            }
            if text.starts_with(F::COMMENTS) {
                match self.format.comment(path, line, text) {
                    Ok(()) => continue,
                    Err(e) => return Some(Err(e)),
                }
            }
            let strict = self.format.strictly_increasing();
            let record = self.format.parse(path, line, text).and_then(|r| {
                if let Some(t) = F::time(&r) {
                    check_time(path, line, self.previous, t, strict)?;
                    self.previous = Some(t);
                }
                Ok(r)
            });
            return Some(record);
        }
    }
}

impl<F: RecordFormat> Iterator for Records<F> {
    type Item = Result<F::Record, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let record = self.next_record()?;
        self.failed = record.is_err();
        Some(record)
    }
}
