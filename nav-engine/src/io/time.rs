//! GPS time: calendar dates, Unix time, leap seconds, week and seconds of week.
//!
//! GPS time (GPST) counts SI seconds from 1980-01-06 00:00:00 UTC without leap seconds;
//! since 2017-01-01 it is ahead of UTC by 18 s. RTKLIB's `gtime_t` (and the time in a `.tag`
//! header) is a Unix-style count of seconds since 1970-01-01 but already expressed *in GPST*
//! (RTKLIB writes `utc2gpst(timeget())`), so it only needs the epoch shift, not the leap
//! seconds; a true Unix (UTC) time needs both.

/// Seconds in a GPS week.
pub const SECONDS_PER_WEEK: f64 = 604_800.0;

/// Unix time of the GPS epoch 1980-01-06 00:00:00 (UTC = GPST at that instant).
pub const GPS_EPOCH_UNIX: i64 = 315_964_800;

/// GPS − UTC \[s\] from 2017-01-01 until the next leap second (none announced as of 2025).
pub const GPS_MINUS_UTC_SINCE_2017: i64 = 18;

/// Unix time of 2017-01-01 00:00:00 UTC, when GPS − UTC became 18 s.
const LEAP_2017_UNIX: i64 = 1_483_228_800;

/// A GPS time as week number and seconds of week.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GpsTime {
    /// GPS week (not rolled over at 1024).
    pub week: u32,
    /// Seconds of week, `0 <= seconds_of_week < 604800`.
    pub seconds_of_week: f64,
}

impl GpsTime {
    /// From whole and fractional seconds since the GPS epoch (kept apart so the fraction does
    /// not lose precision against the ~1.4e9 s of the whole part).
    pub fn from_gps_seconds(whole: i64, fraction: f64) -> Option<Self> {
        let extra = fraction.floor();
        let whole = whole.checked_add(extra as i64)?;
        let fraction = fraction - extra;
        if whole < 0 {
            return None;
        }
        let week = whole / 604_800;
        let sow = (whole % 604_800) as f64 + fraction;
        Some(Self {
            week: u32::try_from(week).ok()?,
            seconds_of_week: sow,
        })
    }

    /// From a time in RTKLIB's `gtime_t` convention (seconds since 1970 counted in GPST).
    pub fn from_rtklib_gpst(unix_like: i64, fraction: f64) -> Option<Self> {
        Self::from_gps_seconds(unix_like - GPS_EPOCH_UNIX, fraction)
    }

    /// From a true Unix (UTC) time; valid from 2017-01-01 (GPS − UTC = 18 s).
    pub fn from_unix_utc(unix: i64, fraction: f64) -> Option<Self> {
        if unix < LEAP_2017_UNIX {
            return None;
        }
        Self::from_gps_seconds(unix - GPS_EPOCH_UNIX + GPS_MINUS_UTC_SINCE_2017, fraction)
    }

    /// From a calendar date and time of day given in GPST.
    pub fn from_calendar(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Option<Self> {
        if !(1..=12).contains(&month) || day == 0 || day > 31 || hour > 23 || minute > 59 {
            return None;
        }
        if !(0.0..61.0).contains(&second) {
            return None;
        }
        let days = days_from_civil(year, month, day) - days_from_civil(1980, 1, 6);
        let whole = days * 86_400 + i64::from(hour) * 3_600 + i64::from(minute) * 60;
        Self::from_gps_seconds(whole, second)
    }

    /// Seconds since the GPS epoch, as one float (≈ 0.2 µs resolution today).
    pub fn total_seconds(&self) -> f64 {
        f64::from(self.week) * SECONDS_PER_WEEK + self.seconds_of_week
    }
}

/// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
pub fn days_from_civil(year: i32, month: u32, day: u32) -> i64 {
    let y = i64::from(year) - i64::from(month <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gps_epoch_is_week_zero() {
        let t = GpsTime::from_calendar(1980, 1, 6, 0, 0, 0.0).unwrap();
        assert_eq!((t.week, t.seconds_of_week), (0, 0.0));
        assert_eq!(days_from_civil(1980, 1, 6) * 86_400, GPS_EPOCH_UNIX);
    }

    #[test]
    fn drive_0708_start_is_week_2374() {
        // 2025-07-08 was a Tuesday: 2 days + 19:34:18.499 into week 2374.
        let t = GpsTime::from_calendar(2025, 7, 8, 19, 34, 18.499).unwrap();
        assert_eq!(t.week, 2374);
        assert!(
            (t.seconds_of_week - (2.0 * 86_400.0 + 19.0 * 3600.0 + 34.0 * 60.0 + 18.499)).abs()
                < 1e-9
        );
        assert!((t.seconds_of_week - 243_258.499).abs() < 1e-9);
    }

    #[test]
    fn utc_and_gpst_differ_by_18_s() {
        let unix = 1_752_003_261;
        let g = GpsTime::from_rtklib_gpst(unix, 0.854).unwrap();
        let u = GpsTime::from_unix_utc(unix, 0.854).unwrap();
        assert!((u.total_seconds() - g.total_seconds() - 18.0).abs() < 1e-6);
        assert!(GpsTime::from_unix_utc(1_000_000_000, 0.0).is_none());
    }

    #[test]
    fn fraction_carries_into_whole_seconds() {
        let t = GpsTime::from_gps_seconds(604_799, 1.5).unwrap();
        assert_eq!(t.week, 1);
        assert!((t.seconds_of_week - 0.5).abs() < 1e-12);
    }
}
