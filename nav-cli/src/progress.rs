//! A progress bar for long runs, on standard error, by bytes of the IMU file.
//!
//! Hidden when standard error is not a terminal (a pipe, a file, a test harness) or when the
//! `CI` environment variable is set, so logs and captured output stay clean. The IMU readers
//! stream lines without exposing file offsets; a run that knows the time span of its IMU
//! data maps each sample's time to bytes proportionally ([`Progress::set_time`]), which is
//! exact to the line for a constant-rate log.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;

/// Whether a bar should be drawn: stderr is a terminal and `CI` is not set.
pub fn should_show(stderr_is_terminal: bool, ci: Option<std::ffi::OsString>) -> bool {
    stderr_is_terminal && ci.is_none()
}

/// A byte-counting progress bar (or a hidden one that does nothing).
#[derive(Debug, Clone)]
pub struct Progress {
    bar: ProgressBar,
    span: Option<(f64, f64)>,
}

impl Progress {
    /// A bar over `total` bytes labelled `label`, shown only where [`should_show`] says so.
    pub fn bytes(total: u64, label: &str) -> Self {
        let show = should_show(std::io::stderr().is_terminal(), std::env::var_os("CI"));
        Self::with_visibility(total, label, show)
    }

    /// A bar over the size of `path` (0 when it cannot be read: the bar still counts).
    pub fn for_file(path: impl AsRef<Path>, label: &str) -> Self {
        let total = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        Self::bytes(total, label)
    }

    /// A bar that is drawn on stderr when `show`, hidden otherwise.
    pub fn with_visibility(total: u64, label: &str, show: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(total),
            if show {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        // the template is a constant: a failure would be a programming error, fall back
        let style = ProgressStyle::with_template(
            "{msg} [{bar:40}] {bytes}/{total_bytes} {bytes_per_sec} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(label.to_string());
        Self { bar, span: None }
    }

    /// A bar that draws nothing.
    pub fn hidden() -> Self {
        Self::with_visibility(0, "", false)
    }

    /// Whether nothing is drawn.
    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }

    /// Sets the bytes done.
    pub fn set_position(&self, bytes: u64) {
        self.bar.set_position(bytes);
    }

    /// The bytes done.
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// The total bytes.
    pub fn total(&self) -> u64 {
        self.bar.length().unwrap_or(0)
    }

    /// Declares the time span `[first, last]` of the IMU data for [`Progress::set_time`].
    pub fn with_time_span(mut self, first: f64, last: f64) -> Self {
        self.span = (last > first).then_some((first, last));
        self
    }

    /// Sets the position to the share of the file that the samples up to `time` take.
    pub fn set_time(&self, time: f64) {
        if let Some((first, last)) = self.span {
            let share = ((time - first) / (last - first)).clamp(0.0, 1.0);
            self.set_position((share * self.total() as f64).round() as u64);
        }
    }

    /// Completes the bar and clears it from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hidden_without_a_terminal_or_under_ci() {
        assert!(should_show(true, None));
        assert!(!should_show(false, None));
        assert!(!should_show(true, Some("true".into())));
        assert!(!should_show(true, Some("".into())));
        // the public constructor follows the rule for this process's stderr and environment
        let show = should_show(std::io::stderr().is_terminal(), std::env::var_os("CI"));
        if !show {
            assert!(Progress::bytes(100, "imu").is_hidden());
        }
        assert!(Progress::hidden().is_hidden());
    }

    #[test]
    fn a_hidden_bar_still_counts_bytes_and_maps_time() {
        let p = Progress::with_visibility(6_500_000, "imu_kfgins.txt", false)
            .with_time_span(243_261.739, 243_810.46);
        assert!(p.is_hidden());
        p.set_time(243_261.739);
        assert_eq!(p.position(), 0);
        p.set_time(0.5 * (243_261.739 + 243_810.46));
        assert_eq!(p.position(), 3_250_000);
        p.set_time(1e9);
        assert_eq!(p.position(), 6_500_000);
        p.set_position(42);
        assert_eq!(p.position(), 42);
        p.finish();
        let file = Progress::for_file(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"), "x");
        assert!(file.total() > 0);
    }
}
