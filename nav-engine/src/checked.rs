//! Numbers of a configuration checked where they are read: `#[serde(deserialize_with =
//! "…")]` functions that reject a value outside its range with a message naming the range,
//! so the configuration's error names file, line, column and key like any other (a
//! negative σ is rejected when the file is read, not when a filter fails on it later).
//!
//! ```ignore
//! #[derive(serde::Deserialize)]
//! struct Settings {
//!     #[serde(deserialize_with = "nav_engine::checked::positive")]
//!     sigma: f64,
//! }
//! ```

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

fn check<'de, D: Deserializer<'de>>(x: f64, ok: bool, what: &str) -> Result<f64, D::Error> {
    if ok {
        Ok(x)
    } else {
        Err(D::Error::custom(format!("{x} is not {what}")))
    }
}

/// A finite number above zero (a standard deviation, a time constant).
pub fn positive<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let x = f64::deserialize(d)?;
    check::<D>(x, is_positive(x), POSITIVE)
}

/// A finite number, zero or above (a floor, an interval, a speed threshold).
pub fn non_negative<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let x = f64::deserialize(d)?;
    check::<D>(x, is_non_negative(x), NON_NEGATIVE)
}

/// A finite number.
pub fn finite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let x = f64::deserialize(d)?;
    check::<D>(x, x.is_finite(), "a finite number")
}

/// A probability in `[0, 1)` (0: off).
pub fn probability<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    let x = Option::<f64>::deserialize(d)?;
    match x {
        None => Ok(None),
        Some(p) => check::<D>(p, (0.0..1.0).contains(&p), "a probability in [0, 1)").map(Some),
    }
}

/// An optional [`positive`].
pub fn positive_option<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    match Option::<f64>::deserialize(d)? {
        None => Ok(None),
        Some(x) => check::<D>(x, is_positive(x), POSITIVE).map(Some),
    }
}

fn each<E: serde::de::Error>(v: &[f64], ok: fn(f64) -> bool, what: &str) -> Result<(), E> {
    match v.iter().find(|x| !ok(**x)) {
        None => Ok(()),
        Some(x) => Err(E::custom(format!("{x} is not {what}"))),
    }
}

fn is_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn is_non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

const POSITIVE: &str = "a finite number above zero";
const NON_NEGATIVE: &str = "a finite number, zero or above";

/// Three [`positive`] numbers.
pub fn positive3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    each::<D::Error>(&v, is_positive, POSITIVE).map(|_| v)
}

/// Two [`positive`] numbers.
pub fn positive2<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = <[f64; 2]>::deserialize(d)?;
    each::<D::Error>(&v, is_positive, POSITIVE).map(|_| v)
}

/// Three [`non_negative`] numbers.
pub fn non_negative3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    each::<D::Error>(&v, is_non_negative, NON_NEGATIVE).map(|_| v)
}

/// Three [`finite`] numbers.
pub fn finite3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = <[f64; 3]>::deserialize(d)?;
    each::<D::Error>(&v, f64::is_finite, "a finite number").map(|_| v)
}
