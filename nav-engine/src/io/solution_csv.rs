//! CSV output of solutions: any `serde::Serialize` record type, one row per record, the
//! header from its field names (the `csv` crate), written atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{AtomicFile, IoError};

/// Streaming CSV writer; the file appears only after [`finish`](Self::finish).
pub struct SolutionCsvWriter {
    path: PathBuf,
    writer: csv::Writer<AtomicFile>,
    records: u64,
}

impl SolutionCsvWriter {
    /// Starts writing `path` (through a temporary file).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let file = AtomicFile::create(&path)?;
        Ok(Self {
            path: path.as_ref().to_path_buf(),
            writer: csv::WriterBuilder::new()
                .has_headers(true)
                .from_writer(file),
            records: 0,
        })
    }

    /// Appends one record (the first one also writes the header row).
    pub fn write<T: Serialize>(&mut self, record: &T) -> Result<(), IoError> {
        self.writer
            .serialize(record)
            .map_err(|source| IoError::Csv {
                path: self.path.clone(),
                source,
            })?;
        self.records += 1;
        Ok(())
    }

    /// Number of records written.
    pub fn records(&self) -> u64 {
        self.records
    }

    /// Flushes and moves the file to its final name.
    pub fn finish(self) -> Result<PathBuf, IoError> {
        let path = self.path.clone();
        let file = self.writer.into_inner().map_err(|e| IoError::Write {
            path: path.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        file.commit()
    }
}

/// A record written as one CSV row of floats: the fast path of the IMU-rate solution file
/// (shortest round-trip text by `zmij`, no per-field serde dispatch).
pub trait FloatRow<const K: usize> {
    /// The column names (the header row).
    const HEADER: [&'static str; K];
    /// The values, in header order.
    fn values(&self) -> [f64; K];
}

/// Streaming CSV writer of [`FloatRow`] records; the file appears only after
/// [`finish`](Self::finish). The text is what [`SolutionCsvWriter`] writes for the same
/// record up to the float spelling (both read back to the same `f64`).
pub struct FloatCsvWriter {
    file: AtomicFile,
    line: Vec<u8>,
    records: u64,
}

impl FloatCsvWriter {
    /// Starts writing `path` (through a temporary file).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, IoError> {
        Ok(Self {
            file: AtomicFile::create(path)?,
            line: Vec::with_capacity(1024),
            records: 0,
        })
    }

    /// Appends one record (the first one also writes the header row).
    pub fn write<const K: usize, T: FloatRow<K>>(&mut self, record: &T) -> Result<(), IoError> {
        self.line.clear();
        if self.records == 0 {
            self.line.extend_from_slice(T::HEADER.join(",").as_bytes());
            self.line.push(b'\n');
        }
        let mut text = zmij::Buffer::new();
        for (i, x) in record.values().into_iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            self.line.extend_from_slice(text.format(x).as_bytes());
        }
        self.line.push(b'\n');
        let line = &self.line;
        if let Err(source) = self.file.writer()?.write_all(line) {
            return Err(IoError::Write {
                path: self.file.target().to_path_buf(),
                source,
            });
        }
        self.records += 1;
        Ok(())
    }

    /// Number of records written.
    pub fn records(&self) -> u64 {
        self.records
    }

    /// Flushes and moves the file to its final name.
    pub fn finish(self) -> Result<PathBuf, IoError> {
        self.file.commit()
    }
}
