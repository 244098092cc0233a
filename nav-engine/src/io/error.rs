//! The error type of every reader and writer.

use std::path::PathBuf;

/// What went wrong while reading or writing a data file, and where.
///
/// Line numbers are 1-based and count every physical line of the file (comments included);
/// field numbers are 1-based and count whitespace- or comma-separated fields.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be opened or created.
    #[error("{}: cannot open: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// Reading failed (I/O error, bad gzip stream, invalid UTF-8).
    #[error("{}:{line}: read error: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The line being read.
        line: u64,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line has the wrong number of fields (this is also how a truncated line shows up).
    #[error("{}:{line}: expected {expected} fields, found {found}", path.display())]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// What the format allows, e.g. `"7"` or `"7 or 13"`.
        expected: &'static str,
        /// How many fields the line has.
        found: usize,
    },
    /// One field could not be parsed or is out of range.
    #[error("{}:{line}: field {field} ({name}): {problem} '{text}'", path.display())]
    Field {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The 1-based field number.
        field: usize,
        /// The field name, as in the format description.
        name: &'static str,
        /// What is wrong, e.g. `"invalid float"`, `"not finite"`.
        problem: &'static str,
        /// The offending text.
        text: String,
    },
    /// A record's time is earlier than (or, where strictly increasing times are required,
    /// equal to) the previous record's time.
    #[error("{}:{line}: time goes backwards: {current} after {previous}", path.display())]
    TimeBackwards {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The previous record's time \[s\].
        previous: f64,
        /// This record's time \[s\].
        current: f64,
    },
    /// The file's header is missing or not what the format requires.
    #[error("{}:{line}: bad header: {problem}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// The line (1 for binary headers).
        line: u64,
        /// What is wrong.
        problem: String,
    },
    /// A binary file is malformed at a byte offset.
    #[error("{}: byte {offset}: {problem}", path.display())]
    Binary {
        /// The file.
        path: PathBuf,
        /// Byte offset of the problem.
        offset: u64,
        /// What is wrong.
        problem: String,
    },
    /// Writing or renaming the output failed; the target file was not created or replaced.
    #[error("{}: write error: {source}", path.display())]
    Write {
        /// The target file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A value handed to a writer cannot be written (e.g. NaN, time going backwards).
    #[error("{}: record {record}: {problem}", path.display())]
    BadRecord {
        /// The target file.
        path: PathBuf,
        /// The 1-based record number.
        record: u64,
        /// What is wrong.
        problem: String,
    },
    /// The CSV encoder failed.
    #[error("{}: csv error: {source}", path.display())]
    Csv {
        /// The target file.
        path: PathBuf,
        /// The underlying error.
        source: csv::Error,
    },
}
