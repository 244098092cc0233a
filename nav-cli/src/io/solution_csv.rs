//! CSV output of solutions: any `serde::Serialize` record type, one row per record, the
//! header from its field names (the `csv` crate), written atomically.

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
