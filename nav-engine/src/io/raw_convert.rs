//! From the raw IMU CSV and its RTKLIB tag file to GPS-timed samples in the vehicle frame.
//!
//! ## Time
//!
//! The tag file gives the GPS time `t_open` at which logging started and, in its last entry,
//! the elapsed time `T` \[ms\] of the last write. The first and the last CSV rows are dropped (a
//! serial log may start or stop inside a sample); the kept rows run from counter `c₁` to `c_L`.
//! The sensor's millisecond counter is stretched linearly onto the logging interval, which
//! absorbs the drift of the sensor clock against the logging computer's clock:
//!
//! $$ t(c) = t_\text{open} + (c - c_1)\,\frac{10^{-3}\,T}{10^{-3}(c_L - c_1)} + \delta, $$
//!
//! with δ the logging delay (−0.125 s for drive_0708). This is the dataset author's
//! conversion, and the KF-GINS-format file `imu_kfgins.txt` was produced with it.
//!
//! ## Frames and units
//!
//! Rates are rotated into the vehicle frame, `ω_v = C_v^s ω_s`, `f_v = C_v^s f_s`, with
//! angular rate converted from deg/s to rad/s and specific force from g to m/s² (`g₀ =
//! 9.80665 m/s²`). Increments over `(t_{j−1}, t_j]` are the rate of row `j` times the
//! interval, `Δθ_j = ω_j (t_j − t_{j−1})`, `Δv_j = f_j (t_j − t_{j−1})` (the rectangle rule,
//! as in `imu_kfgins.txt`).

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use super::IoError;
use super::kfgins_imu::ImuIncrement;
use super::raw_imu::{DEFAULT_COUNTER_MODULUS, RawImuReader, RawImuRow};
use super::rtklib_tag::{TagReader, TagTimeSystem};
use super::time::GpsTime;

/// Standard gravity, the unit "g" of the accelerometer \[m/s²\].
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// The DCM of z-y-x Euler angles, `R_z(yaw) R_y(pitch) R_x(roll)` (the
/// z-y-x convention of KF-GINS; Titterton & Weston, *Strapdown Inertial Navigation
/// Technology*, ch. 3). For the attitude of a body it is `C_b^n`.
pub fn euler_zyx_dcm(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cp * cy,
        sr * sp * cy - cr * sy,
        cr * sp * cy + sr * sy,
        cp * sy,
        sr * sp * sy + cr * cy,
        cr * sp * sy - sr * cy,
        -sp,
        sr * cp,
        cr * cp,
    )
}

/// The sensor-to-vehicle rotation `C_v^s` of a sensor mounted at roll/pitch/yaw \[deg\] — the
/// z-y-x Euler angles of the vehicle axes seen from the sensor axes, `C_v^s = (R_z R_y R_x)ᵀ`.
///
/// For drive_0708 the mounting (180, 0, 180) and the misalignment (0, −6.79, 5.35) add up to
/// (180, −6.79, 185.35), which reproduces the matrix `C` of `info.json` exactly.
pub fn mounting_rotation(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> Matrix3<f64> {
    euler_zyx_dcm(
        roll_deg.to_radians(),
        pitch_deg.to_radians(),
        yaw_deg.to_radians(),
    )
    .transpose()
}

/// How to convert a raw log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawImuConversion {
    /// Rotation from the sensor frame to the vehicle frame.
    pub c_vehicle_sensor: Matrix3<f64>,
    /// Added to every time \[s\] (the logging delay; negative when samples are logged late).
    pub logging_delay: f64,
    /// m/s² per g.
    pub gravity: f64,
    /// Time system of the tag header.
    pub tag_time: TagTimeSystem,
    /// Counter modulus (wrap).
    pub counter_modulus: u64,
}

impl RawImuConversion {
    /// The drive_0708 set-up: mounting 180/−6.79/185.35 deg, delay −0.125 s, RTKLIB GPST tags.
    pub fn drive_0708() -> Self {
        Self {
            c_vehicle_sensor: mounting_rotation(180.0, -6.79, 185.35),
            logging_delay: -0.125,
            gravity: STANDARD_GRAVITY,
            tag_time: TagTimeSystem::Gpst,
            counter_modulus: DEFAULT_COUNTER_MODULUS,
        }
    }
}

/// One IMU sample as rates in the vehicle frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuRate {
    /// GPS time of the sample.
    pub time: GpsTime,
    /// Angular rate \[rad/s\], vehicle frame.
    pub angular_rate: Vector3<f64>,
    /// Specific force \[m/s²\], vehicle frame.
    pub specific_force: Vector3<f64>,
}

/// The linear map from the sensor counter to GPS time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CounterClock {
    /// GPS time of the first kept sample (before the logging delay).
    pub start: GpsTime,
    /// Counter of the first kept sample \[ms, unwrapped\].
    pub first_counter: u64,
    /// Counter of the last kept sample \[ms, unwrapped\].
    pub last_counter: u64,
    /// Seconds of GPS time per second of counter.
    pub scale: f64,
    /// Logging delay added to every time \[s\].
    pub delay: f64,
    /// Number of kept rows.
    pub rows: u64,
}

impl CounterClock {
    /// GPS time of a counter value.
    pub fn time(&self, counter_ms: u64) -> GpsTime {
        let elapsed = (counter_ms as f64 - self.first_counter as f64) * 1e-3 * self.scale;
        let sow = self.start.seconds_of_week + elapsed + self.delay;
        GpsTime::from_gps_seconds(i64::from(self.start.week) * 604_800, sow).unwrap_or(self.start)
    }
}

/// A raw log with its clock, ready to stream samples (two passes over the CSV: the first
/// validates every row and finds the counter range, so a malformed line is reported before
/// any sample is produced).
#[derive(Debug, Clone)]
pub struct RawImuLog {
    csv: PathBuf,
    conversion: RawImuConversion,
    clock: CounterClock,
}

impl RawImuLog {
    /// Reads the tag file and scans the CSV.
    pub fn open(
        csv: impl AsRef<Path>,
        tag: impl AsRef<Path>,
        conversion: RawImuConversion,
    ) -> Result<Self, IoError> {
        let csv = csv.as_ref().to_path_buf();
        let tag = tag.as_ref();
        let header = TagReader::open(tag)?.header().clone();
        let start = header
            .open_time(conversion.tag_time)
            .ok_or_else(|| IoError::Binary {
                path: tag.to_path_buf(),
                offset: 64,
                problem: "open time not representable as GPS time".into(),
            })?;
        let (last_tick, _) = TagReader::last_entry_raw(tag)?.ok_or_else(|| IoError::Binary {
            path: tag.to_path_buf(),
            offset: 76,
            problem: "no time tags".into(),
        })?;
        // Elapsed time of the last tag, unwrapped against the entries before it.
        let mut last_elapsed = u64::from(last_tick);
        for entry in TagReader::open(tag)? {
            last_elapsed = entry?.elapsed_ms;
        }
        let mut rows = 0_u64;
        let mut first = None;
        let mut second_last = None;
        let mut last = None;
        for row in RawImuReader::open_with_modulus(&csv, conversion.counter_modulus)? {
            let row = row?;
            if rows == 1 {
                first = Some(row.counter_ms);
            }
            second_last = last;
            last = Some(row.counter_ms);
            rows += 1;
        }
        let (Some(first_counter), Some(last_counter)) = (first, second_last) else {
            return Err(IoError::Header {
                path: csv.clone(),
                line: rows,
                problem: "fewer than 4 samples".into(),
            });
        };
        if rows < 4 || last_counter <= first_counter {
            return Err(IoError::Header {
                path: csv.clone(),
                line: rows,
                problem: "fewer than 4 samples".into(),
            });
        }
        let scale = last_elapsed as f64 / (last_counter - first_counter) as f64;
        if !(0.9..1.1).contains(&scale) {
            return Err(IoError::Header {
                path: csv.clone(),
                line: rows,
                problem: format!(
                    "counter span {} ms does not match tag span {} ms",
                    last_counter - first_counter,
                    last_elapsed
                ),
            });
        }
        Ok(Self {
            csv,
            conversion,
            clock: CounterClock {
                start,
                first_counter,
                last_counter,
                scale,
                delay: conversion.logging_delay,
                rows: rows - 2,
            },
        })
    }

    /// The counter-to-time map.
    pub fn clock(&self) -> &CounterClock {
        &self.clock
    }

    /// Streams the kept samples as rates (second to second-last row).
    pub fn rates(&self) -> Result<RateIter, IoError> {
        let mut reader =
            RawImuReader::open_with_modulus(&self.csv, self.conversion.counter_modulus)?;
        // Drop the first row (possibly partial); its errors were reported by `open`.
        let pending = match reader.next() {
            Some(Err(e)) => return Err(e),
            _ => match reader.next() {
                Some(r) => Some(r?),
                None => None,
            },
        };
        Ok(RateIter {
            reader,
            pending,
            conversion: self.conversion,
            clock: self.clock,
        })
    }

    /// Streams the kept samples (from the third row) as increments over the interval since the
    /// previous kept sample, with GPS seconds of week as time.
    pub fn increments(&self) -> Result<IncrementIter, IoError> {
        let mut rates = self.rates()?;
        let previous = match rates.next() {
            Some(r) => Some(r?),
            None => None,
        };
        Ok(IncrementIter { rates, previous })
    }
}

/// Iterator of [`ImuRate`], see [`RawImuLog::rates`].
pub struct RateIter {
    reader: RawImuReader,
    pending: Option<RawImuRow>,
    conversion: RawImuConversion,
    clock: CounterClock,
}

impl Iterator for RateIter {
    type Item = Result<ImuRate, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        let row = self.pending.take()?;
        match self.reader.next() {
            // The row after `row` exists, so `row` is not the (dropped) last row.
            Some(Ok(next)) => self.pending = Some(next),
            Some(Err(e)) => return Some(Err(e)),
            None => return None,
        }
        let c = &self.conversion;
        Some(Ok(ImuRate {
            time: self.clock.time(row.counter_ms),
            angular_rate: c.c_vehicle_sensor * row.gyro_deg_s.map(f64::to_radians),
            specific_force: c.c_vehicle_sensor * (row.accel_g * c.gravity),
        }))
    }
}

/// Iterator of [`ImuIncrement`], see [`RawImuLog::increments`].
pub struct IncrementIter {
    rates: RateIter,
    previous: Option<ImuRate>,
}

impl Iterator for IncrementIter {
    type Item = Result<ImuIncrement, IoError>;

    fn next(&mut self) -> Option<Self::Item> {
        let previous = self.previous?;
        let current = match self.rates.next()? {
            Ok(r) => r,
            Err(e) => {
                self.previous = None;
                return Some(Err(e));
            }
        };
        self.previous = Some(current);
        // Seconds-of-week difference (full precision), plus whole weeks across a rollover.
        let weeks = f64::from(current.time.week) - f64::from(previous.time.week);
        let dt = weeks * 604_800.0 + (current.time.seconds_of_week - previous.time.seconds_of_week);
        Some(Ok(ImuIncrement {
            time: current.time.seconds_of_week,
            delta_angle: current.angular_rate * dt,
            delta_velocity: current.specific_force * dt,
        }))
    }
}
