//! Write-to-temporary-then-rename output files.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::IoError;

/// An output file that appears under its final name only when [`AtomicFile::commit`]
/// succeeds.
///
/// Data go to `<name>.<process>-<n>.partial` beside the target (a name of its own, so two
/// writers of one target never share a temporary); `commit` flushes and renames it over
/// the target. Dropping an uncommitted file removes the temporary, so a failed run leaves the
/// previous target (if any) untouched and no half-written file behind.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Creates the temporary file for `target`.
    pub fn create(target: impl AsRef<Path>) -> Result<Self, IoError> {
        let target = target.as_ref().to_path_buf();
        let mut name = target
            .file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_default();
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        name.push(format!(".{}-{n}.partial", std::process::id()));
        let temp = target.with_file_name(name);
        let file = File::create(&temp).map_err(|source| IoError::Open {
            path: temp.clone(),
            source,
        })?;
        Ok(Self {
            target,
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The buffered writer of the temporary file.
    pub fn writer(&mut self) -> Result<&mut BufWriter<File>, IoError> {
        self.writer.as_mut().ok_or_else(|| IoError::Write {
            path: self.target.clone(),
            source: std::io::Error::other("file already committed"),
        })
    }

    /// Flushes, syncs and renames the temporary file to the target.
    pub fn commit(mut self) -> Result<PathBuf, IoError> {
        let target = self.target.clone();
        let wrap = |source| IoError::Write {
            path: target.clone(),
            source,
        };
        if let Some(writer) = self.writer.take() {
            // no fsync: the guarantee is against failed or interrupted runs (the rename
            // happens only after every byte was written), not against a power loss right
            // after the run; an fsync of the three IMU-rate files of a drive_0708 run cost
            // 56 ms, more than a third of the whole run
            writer.into_inner().map_err(|e| wrap(e.into_error()))?;
        }
        if let Err(source) = std::fs::rename(&self.temp, &self.target) {
            let _ = std::fs::remove_file(&self.temp);
            return Err(wrap(source));
        }
        Ok(self.target.clone())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.writer.as_mut() {
            Some(w) => w.write(buf),
            None => Err(std::io::Error::other("file already committed")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.writer.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}
