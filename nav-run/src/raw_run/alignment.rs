//! The initial state of a raw-file run from the data themselves: level and gyro bias from
//! the stationary start, heading from the GNSS course carried back to the start by the
//! gyros, position from the GNSS fix at the start less the lever arm.
//!
//! 1. **Stationary interval** ([`StationaryDetector`]): from the first increment, while the
//!    IMU windows stay at rest.
//! 2. **Leveling** ([`coarse_level`]): roll and pitch from the mean specific force `f̄`,
//!    `φ = atan2(−f̄_y, −f̄_z)`, `θ = atan2(f̄_x, √(f̄_y² + f̄_z²))` (FRD body; notes,
//!    Day 3 Segment 2, "Initialization: alignment").
//! 3. **Heading from course** ([`heading_from_course`]) at the first GNSS epoch (from the
//!    start on) whose horizontal speed reaches `min_course_speed`: `ψ_c = atan2(v_E, v_N)`.
//! 4. **Back to the start.** The attitude is integrated from the start to the course epoch
//!    from a trial start heading `ψ₀`, `C ← Ω_L C exp([Δθ − b Δt]×)` (body rotation by the
//!    bias-corrected increment; `Ω_L = exp(−[ω_ie^L Δt]×)` the earth rotation of the
//!    local-level frame; the transport rate, below 10⁻⁶ rad/s at these speeds, is
//!    neglected). A rotation of the start attitude about the local vertical turns every later
//!    attitude by the same angle about the vertical (up to the earth-rate term, which does
//!    not commute with it: a second-order effect), so `ψ₀ ← ψ₀ + (ψ_c − ψ(t_c))`.
//! 5. **Gyro bias**: the mean rate less the earth rate in body axes,
//!    `b = ω̄ − C_L^B ω_ie^L` (`ω_ie^L = Ω(0, cos φ, sin φ)` in ENU), which needs the heading:
//!    steps 4–5 are iterated three times from `ψ₀ = ψ_c` (the last pass moves the heading
//!    by far less than a micro-radian).
//!
//! The increments of the alignment are buffered (at most `max_alignment_time` seconds of
//! them), so memory stays bounded whatever the length of the log.

use ins_models::alignment::course::{
    CourseHeading, StationaryConfig, StationaryDetector, StationaryStart, heading_from_course,
};
use ins_models::alignment::{
    AlignmentError, ImuSample, body_to_enu, coarse_level, euler_from_body_to_enu,
};
use ins_models::earth::{earth_rate_enu, normal_gravity};
use nalgebra::{Matrix3, Rotation3, Vector3};
use nav_engine::evaluate::antenna::antenna_position;
use nav_engine::io::IoError;
use nav_engine::io::kfgins_gnss::GnssFix;
use nav_engine::io::kfgins_imu::ImuIncrement;
use nav_engine::io::kfgins_nav::NavRecord;

/// Settings of the alignment from data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignmentOptions {
    /// The stationary detector.
    pub stationary: StationaryConfig,
    /// Smallest horizontal speed for heading from course \[m/s\].
    pub min_course_speed: f64,
    /// The course must be found within this time of the start \[s\].
    pub max_alignment_time: f64,
    /// Antenna position relative to the IMU, vehicle frame (forward-right-down) \[m\].
    pub lever_arm: Vector3<f64>,
}

impl AlignmentOptions {
    /// drive_0708: default detector, course from 3 m/s (the peer's threshold: `info.json`'s
    /// `yaw_course_time` is the first epoch at or above 3 m/s), within 300 s, lever arm
    /// (0, −0.05, 0) m.
    pub fn drive_0708() -> Self {
        Self {
            stationary: StationaryConfig::default(),
            min_course_speed: 3.0,
            max_alignment_time: 300.0,
            lever_arm: Vector3::new(0.0, -0.05, 0.0),
        }
    }
}

/// The initial state found by [`align`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialAlignment {
    /// GPS seconds of week of the first increment: the state holds at this time.
    pub time: f64,
    /// IMU latitude \[deg\].
    pub latitude_deg: f64,
    /// IMU longitude \[deg\].
    pub longitude_deg: f64,
    /// IMU ellipsoidal height \[m\].
    pub height: f64,
    /// Velocity north/east/down \[m/s\] (zero: the start is stationary).
    pub velocity_ned: Vector3<f64>,
    /// Roll \[rad\].
    pub roll: f64,
    /// Pitch \[rad\].
    pub pitch: f64,
    /// Yaw (heading from north, clockwise) at the start, in `[0, 2π)` \[rad\].
    pub yaw: f64,
    /// `C_B^L`, body (vehicle FRD) to local level ENU.
    pub c_b_l: Matrix3<f64>,
    /// Gyro bias, vehicle frame \[rad/s\]: mean stationary rate less the earth rate.
    pub gyro_bias: Vector3<f64>,
    /// The stationary interval (means, spreads, duration).
    pub stationary: StationaryStart,
    /// The course heading and its epoch.
    pub course: CourseHeading,
    /// GPS seconds of week of the course epoch.
    pub course_time: f64,
    /// Yaw change from the start to the course epoch integrated from the gyros \[rad\].
    pub heading_change: f64,
}

/// Why the alignment failed.
#[derive(Debug, thiserror::Error)]
pub enum AlignFromDataError {
    /// Reading an input failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// An alignment step failed.
    #[error("alignment: {0}")]
    Alignment(#[from] AlignmentError),
    /// No GNSS epoch reached the course speed in time.
    #[error(
        "alignment: no GNSS epoch with velocity reached {min_speed} m/s within {max_time} s of the start ({start} s)"
    )]
    NoCourse {
        /// The speed threshold \[m/s\].
        min_speed: f64,
        /// The time limit \[s\].
        max_time: f64,
        /// Start of the IMU data \[s\].
        start: f64,
    },
    /// No GNSS fix near the start for the initial position.
    #[error("alignment: no GNSS fix within the stationary interval [{start}, {end}] s")]
    NoStartFix {
        /// Start \[s\].
        start: f64,
        /// End of the stationary interval \[s\].
        end: f64,
    },
}

/// Aligns from the increments (vehicle frame, GPS time) and the GNSS fixes (with
/// velocity). Reads the increments only up to the course epoch and the fixes up to it.
pub fn align<I, G>(
    increments: I,
    fixes: G,
    options: &AlignmentOptions,
) -> Result<InitialAlignment, AlignFromDataError>
where
    I: IntoIterator<Item = Result<ImuIncrement, IoError>>,
    G: IntoIterator<Item = Result<GnssFix, IoError>>,
{
    let mut increments = increments.into_iter();
    // the first increment only fixes the start time (its interval precedes it)
    let first = increments
        .next()
        .ok_or(AlignmentError::NoSamples { what: "IMU" })??;
    let start = first.time;
    let mut detector = StationaryDetector::new(options.stationary)?;
    let mut buffer = vec![first];
    let mut previous = first.time;
    // stationary interval: stream until a window fails
    for increment in increments.by_ref() {
        let increment = increment?;
        if increment.time > start + options.max_alignment_time {
            break;
        }
        let dt = increment.time - previous;
        previous = increment.time;
        buffer.push(increment);
        if !detector.push(&sample(&increment, dt)) {
            break;
        }
    }
    let stationary = detector.interval()?;
    let stationary_end = start + stationary.duration;
    // the course epoch, and the fix at the start for the position
    let mut start_fix = None;
    let mut course = None;
    for fix in fixes {
        let fix = fix?;
        if fix.time > start + options.max_alignment_time {
            break;
        }
        if start_fix.is_none() && fix.time >= start - 0.5 && fix.time <= stationary_end {
            start_fix = Some(fix);
        }
        if fix.time < start {
            continue;
        }
        if let Some(v) = fix.velocity {
            let speed = v.velocity_ned.x.hypot(v.velocity_ned.y);
            if speed >= options.min_course_speed {
                let (n, e) = (v.velocity_ned.x, v.velocity_ned.y);
                course = Some((
                    fix.time,
                    heading_from_course(n, e, v.std_ned.x, v.std_ned.y, options.min_course_speed)?,
                ));
                break;
            }
        }
    }
    let Some((course_time, course)) = course else {
        return Err(AlignFromDataError::NoCourse {
            min_speed: options.min_course_speed,
            max_time: options.max_alignment_time,
            start,
        });
    };
    let start_fix = start_fix.ok_or(AlignFromDataError::NoStartFix {
        start,
        end: stationary_end,
    })?;
    // buffer the increments up to the course epoch
    if previous < course_time {
        for increment in increments {
            let increment = increment?;
            buffer.push(increment);
            if increment.time >= course_time {
                break;
            }
        }
    }
    let latitude = start_fix.latitude_deg.to_radians();
    let gravity = normal_gravity(latitude, start_fix.height);
    let level = coarse_level(&stationary.mean_specific_force, gravity)?;
    let omega_ie_l = earth_rate_enu(latitude);
    // one pass of steps 4-5 from a trial start heading: (bias, heading change, new heading)
    let pass = |yaw: f64| {
        let c_b_l = body_to_enu(level.roll, level.pitch, yaw);
        let bias = stationary.mean_angular_rate - c_b_l.transpose() * omega_ie_l;
        let at_course = integrated_yaw(
            &buffer,
            course_time,
            (level.roll, level.pitch, yaw),
            &bias,
            &omega_ie_l,
        );
        let next = (yaw + wrap_pi(course.heading - at_course)).rem_euclid(std::f64::consts::TAU);
        (bias, wrap_pi(at_course - yaw), next)
    };
    let (_, _, yaw) = pass(course.heading);
    let (_, _, yaw) = pass(yaw);
    let (gyro_bias, heading_change, yaw) = pass(yaw);
    let c_b_l = body_to_enu(level.roll, level.pitch, yaw);
    // the IMU is at the antenna less the lever arm
    let antenna = NavRecord {
        week: 0,
        time: start_fix.time,
        latitude_deg: start_fix.latitude_deg,
        longitude_deg: start_fix.longitude_deg,
        height: start_fix.height,
        velocity_north: 0.0,
        velocity_east: 0.0,
        velocity_down: 0.0,
        roll_deg: level.roll.to_degrees(),
        pitch_deg: level.pitch.to_degrees(),
        yaw_deg: yaw.to_degrees(),
    };
    let imu = antenna_position(&antenna, &(-options.lever_arm));
    Ok(InitialAlignment {
        time: start,
        latitude_deg: imu.latitude.to_degrees(),
        longitude_deg: imu.longitude.to_degrees(),
        height: imu.height,
        velocity_ned: Vector3::zeros(),
        roll: level.roll,
        pitch: level.pitch,
        yaw,
        c_b_l,
        gyro_bias,
        stationary,
        course,
        course_time,
        heading_change,
    })
}

fn sample(increment: &ImuIncrement, dt: f64) -> ImuSample {
    ImuSample {
        angular_rate_b: increment.delta_angle / dt,
        specific_force_b: increment.delta_velocity / dt,
        dt,
    }
}

/// An angle in `(−π, π]`.
fn wrap_pi(angle: f64) -> f64 {
    let a = angle.rem_euclid(std::f64::consts::TAU);
    if a > std::f64::consts::PI {
        a - std::f64::consts::TAU
    } else {
        a
    }
}

/// Yaw at `until` of the attitude integrated from `(roll, pitch, yaw)` at the first
/// increment's time (module doc, step 4).
fn integrated_yaw(
    increments: &[ImuIncrement],
    until: f64,
    (roll, pitch, yaw): (f64, f64, f64),
    gyro_bias: &Vector3<f64>,
    omega_ie_l: &Vector3<f64>,
) -> f64 {
    let mut c_b_l = Rotation3::from_matrix_unchecked(body_to_enu(roll, pitch, yaw));
    let mut previous = increments.first().map_or(until, |i| i.time);
    for increment in increments.iter().skip(1) {
        if increment.time > until + 1e-9 {
            break;
        }
        let dt = increment.time - previous;
        previous = increment.time;
        let body = Rotation3::new(increment.delta_angle - gyro_bias * dt);
        let earth = Rotation3::new(-omega_ie_l * dt);
        c_b_l = earth * c_b_l * body;
    }
    let (_, _, yaw) = euler_from_body_to_enu(c_b_l.matrix());
    yaw
}
