//! RTKLIB time-tag (`.tag`) file, written beside a logged stream by RTKLIB's `str2str` /
//! `rtknavi` with the "time tag" option.
//!
//! Layout (little endian):
//!
//! | bytes | content |
//! |---|---|
//! | 0–59 | text `TIMETAG RTKLIB <version>`, NUL padded |
//! | 60–63 | `u32` tick of the logging computer's millisecond clock when the file was opened |
//! | 64–67 | `u32` whole seconds of the open time, RTKLIB `gtime_t` (seconds since 1970 in GPST) |
//! | 68–75 | `f64` fraction of a second of the open time |
//! | 76– | pairs (`u32` ms since open, `u32` byte offset in the logged file after the write) |
//!
//! RTKLIB stamps the open time with `utc2gpst(timeget())`, so the header time is GPST (see
//! [`super::time`]); [`TagTimeSystem::Utc`] exists for loggers that write true Unix time.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::IoError;
use super::time::GpsTime;

/// Length of the header text field.
pub const TAG_TEXT_LEN: usize = 60;
/// Offset of the first (tick, offset) pair.
pub const TAG_HEADER_LEN: u64 = 76;
const MAGIC: &[u8] = b"TIMETAG RTKLIB";

/// How to read the header time of a tag file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TagTimeSystem {
    /// RTKLIB convention: seconds since 1970 counted in GPST (no leap seconds to add).
    #[default]
    Gpst,
    /// True Unix time (UTC): GPS − UTC = 18 s is added.
    Utc,
}

/// The header of a tag file.
#[derive(Debug, Clone, PartialEq)]
pub struct TagHeader {
    /// The header text, e.g. `TIMETAG RTKLIB demo5`.
    pub text: String,
    /// The logger's millisecond tick at open.
    pub tick_at_open: u32,
    /// Whole seconds of the open time as stored.
    pub open_seconds: u32,
    /// Fraction of a second of the open time.
    pub open_fraction: f64,
}

impl TagHeader {
    /// The open time as GPS time.
    pub fn open_time(&self, system: TagTimeSystem) -> Option<GpsTime> {
        match system {
            TagTimeSystem::Gpst => {
                GpsTime::from_rtklib_gpst(i64::from(self.open_seconds), self.open_fraction)
            }
            TagTimeSystem::Utc => {
                GpsTime::from_unix_utc(i64::from(self.open_seconds), self.open_fraction)
            }
        }
    }
}

/// One time tag: `elapsed_ms` after opening, the logged file had `offset` bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TagEntry {
    /// Milliseconds since the file was opened (unwrapped past 2³² ms).
    pub elapsed_ms: u64,
    /// Byte offset in the logged file.
    pub offset: u64,
}

/// Streaming reader of a tag file: the header, then the entries in order. Entries must not go
/// backwards in time or offset; the millisecond tick is unwrapped past 2³².
pub struct TagReader {
    path: PathBuf,
    header: TagHeader,
    reader: BufReader<File>,
    position: u64,
    length: u64,
    previous: Option<TagEntry>,
    wraps: u64,
    failed: bool,
}

impl TagReader {
    /// Opens `path` and reads its header.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, IoError> {
        let path = path.as_ref().to_path_buf();
        let open_err = |source| IoError::Open {
            path: path.clone(),
            source,
        };
        let mut file = File::open(&path).map_err(open_err)?;
        let length = file.metadata().map_err(open_err)?.len();
        let binary = |offset: u64, problem: &str| IoError::Binary {
            path: path.clone(),
            offset,
            problem: problem.to_string(),
        };
        if length < TAG_HEADER_LEN {
            return Err(binary(length, "truncated header (shorter than 76 bytes)"));
        }
        let mut head = [0_u8; TAG_HEADER_LEN as usize];
        file.read_exact(&mut head).map_err(|source| IoError::Read {
            path: path.clone(),
            line: 1,
            source,
        })?;
        if !head.starts_with(MAGIC) {
            return Err(binary(
                0,
                "not an RTKLIB time-tag file (no 'TIMETAG RTKLIB')",
            ));
        }
        let text_end = head[..TAG_TEXT_LEN]
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(TAG_TEXT_LEN);
        let text = String::from_utf8_lossy(&head[..text_end]).into_owned();
        let u32_at =
            |i: usize| u32::from_le_bytes([head[i], head[i + 1], head[i + 2], head[i + 3]]);
        let mut frac = [0_u8; 8];
        frac.copy_from_slice(&head[68..76]);
        let open_fraction = f64::from_le_bytes(frac);
        if !(0.0..1.0).contains(&open_fraction) {
            return Err(binary(68, "open-time fraction not in [0, 1)"));
        }
        let header = TagHeader {
            text,
            tick_at_open: u32_at(60),
            open_seconds: u32_at(64),
            open_fraction,
        };
        Ok(Self {
            path,
            header,
            reader: BufReader::with_capacity(1 << 16, file),
            position: TAG_HEADER_LEN,
            length,
            previous: None,
            wraps: 0,
            failed: false,
        })
    }

    /// The header.
    pub fn header(&self) -> &TagHeader {
        &self.header
    }

    /// The raw last entry, read by seeking (does not move this reader); `None` if there are no
    /// entries. Errors if the file ends inside an entry.
    pub fn last_entry_raw(path: impl AsRef<Path>) -> Result<Option<(u32, u32)>, IoError> {
        let path = path.as_ref();
        let open_err = |source| IoError::Open {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(open_err)?;
        let length = file.metadata().map_err(open_err)?.len();
        if length < TAG_HEADER_LEN {
            return Err(IoError::Binary {
                path: path.to_path_buf(),
                offset: length,
                problem: "truncated header (shorter than 76 bytes)".into(),
            });
        }
        let body = length - TAG_HEADER_LEN;
        if !body.is_multiple_of(8) {
            return Err(IoError::Binary {
                path: path.to_path_buf(),
                offset: length - body % 8,
                problem: format!("truncated entry ({} of 8 bytes)", body % 8),
            });
        }
        if body == 0 {
            return Ok(None);
        }
        let read_err = |source| IoError::Read {
            path: path.to_path_buf(),
            line: 1,
            source,
        };
        file.seek(SeekFrom::Start(length - 8)).map_err(read_err)?;
        let mut b = [0_u8; 8];
        file.read_exact(&mut b).map_err(read_err)?;
        Ok(Some((
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            u32::from_le_bytes([b[4], b[5], b[6], b[7]]),
        )))
    }
}

impl Iterator for TagReader {
    type Item = Result<TagEntry, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.position >= self.length {
            return None;
        }
        let offset = self.position;
        let fail = |this: &mut Self, problem: String| {
            this.failed = true;
            Some(Err(IoError::Binary {
                path: this.path.clone(),
                offset,
                problem,
            }))
        };
        if self.length - self.position < 8 {
            let have = self.length - self.position;
            return fail(self, format!("truncated entry ({have} of 8 bytes)"));
        }
        let mut b = [0_u8; 8];
        if let Err(e) = self.reader.read_exact(&mut b) {
            return fail(self, format!("read error: {e}"));
        }
        self.position += 8;
        let tick = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let file_offset = u64::from(u32::from_le_bytes([b[4], b[5], b[6], b[7]]));
        let mut elapsed = self.wraps * (1_u64 << 32) + u64::from(tick);
        if let Some(p) = self.previous {
            if elapsed < p.elapsed_ms {
                if p.elapsed_ms - elapsed > 1 << 31 {
                    self.wraps += 1;
                    elapsed += 1 << 32;
                } else {
                    return fail(
                        self,
                        format!(
                            "time goes backwards: {} ms after {} ms",
                            elapsed, p.elapsed_ms
                        ),
                    );
                }
            }
            if file_offset < p.offset {
                return fail(
                    self,
                    format!(
                        "file offset goes backwards: {} after {}",
                        file_offset, p.offset
                    ),
                );
            }
        }
        let entry = TagEntry {
            elapsed_ms: elapsed,
            offset: file_offset,
        };
        self.previous = Some(entry);
        Some(Ok(entry))
    }
}
