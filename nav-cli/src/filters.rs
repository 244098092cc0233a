//! The filters the command line can run, chosen by name at run time.
//!
//! The names are the core's [`FilterKind`] (the one filter choice of the project, shared
//! with the engine's `[filter] kind`); [`FilterKindParser`] reads them for `--filter` and
//! lists them in the help. [`build`] turns a kind and an initial belief into a boxed
//! [`RuntimeFilter`]. Any type implementing
//! [`Filter<T, Dyn>`](estimation_core::filter::Filter) is a [`RuntimeFilter`] (blanket
//! implementation); [`build`] makes the library's [`AnyFilter`], so a new kind in the core
//! appears in `nav lkf` and `nav demo` with no edit here.

use crate::error::CliError;
use clap::ValueEnum;
use clap::builder::{PossibleValue, TypedValueParser};
use estimation_core::filter::{AnyFilter, Consider, Filter, FilterKind, Gate, UpdateReport};
use estimation_core::ud::UdConsider;
use estimation_core::{EstimationError, Real};
use nalgebra::{DMatrix, DVector, Dyn};
use std::ffi::OsStr;

/// What each filter is, for `--help`.
fn describe(kind: FilterKind) -> &'static str {
    match kind {
        FilterKind::Conventional => "Covariance form, conventional update P(+) = (I − KH) P(−)",
        FilterKind::Joseph => "Covariance form, Joseph update (I − KH) P (I − KH)ᵀ + K R Kᵀ",
        FilterKind::DeVries => "Covariance form, De Vries mechanization of the Joseph update",
        FilterKind::Sequential => "Sequential scalar processing of the measurement components",
        FilterKind::Ud => "Bierman–Thornton UD factorization",
    }
}

/// Reads `--filter NAME` as a [`FilterKind`], with every name and its meaning in `--help`.
#[derive(Debug, Clone, Copy, Default)]
pub struct FilterKindParser;

impl TypedValueParser for FilterKindParser {
    type Value = FilterKind;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<FilterKind, clap::Error> {
        let name = value.to_string_lossy();
        name.parse::<FilterKind>().map_err(|e| {
            let mut err = clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd);
            if let Some(arg) = arg {
                err.insert(
                    clap::error::ContextKind::InvalidArg,
                    clap::error::ContextValue::String(arg.to_string()),
                );
            }
            err.insert(
                clap::error::ContextKind::InvalidValue,
                clap::error::ContextValue::String(e.name.clone()),
            );
            err.insert(
                clap::error::ContextKind::ValidValue,
                clap::error::ContextValue::Strings(
                    FilterKind::ALL
                        .iter()
                        .map(|k| k.name().to_owned())
                        .collect(),
                ),
            );
            err
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            FilterKind::ALL
                .into_iter()
                .map(|k| PossibleValue::new(k.name()).help(describe(k))),
        ))
    }
}

/// The working precision (`--precision`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum Precision {
    /// IEEE double precision.
    #[default]
    F64,
    /// IEEE single precision.
    F32,
}

/// A filter on a state whose dimension is known only at run time, behind a trait object.
///
/// This is [`Filter<T, Dyn>`](Filter) with the measurement dimension fixed to `Dyn`, which
/// makes it object safe.
pub trait RuntimeFilter<T: Real> {
    /// The state estimate.
    fn estimate(&self) -> &DVector<T>;
    /// The covariance.
    fn covariance_matrix(&self) -> DMatrix<T>;
    /// Time update `x̂(−) = x_pred`, `P(−) = Φ P Φᵀ + Q`.
    fn time_update(
        &mut self,
        x_pred: DVector<T>,
        phi: &DMatrix<T>,
        q: &DMatrix<T>,
    ) -> Result<(), EstimationError>;
    /// Measurement update with innovation `ν`, sensitivity `H`, noise `R` and a gate.
    fn measurement_update(
        &mut self,
        innovation: &DVector<T>,
        h: &DMatrix<T>,
        r: &DMatrix<T>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, Dyn>, EstimationError>;
}

impl<T: Real, F: Filter<T, Dyn>> RuntimeFilter<T> for F {
    fn estimate(&self) -> &DVector<T> {
        self.state()
    }
    fn covariance_matrix(&self) -> DMatrix<T> {
        self.covariance()
    }
    fn time_update(
        &mut self,
        x_pred: DVector<T>,
        phi: &DMatrix<T>,
        q: &DMatrix<T>,
    ) -> Result<(), EstimationError> {
        self.propagate(x_pred, phi, q)
    }
    fn measurement_update(
        &mut self,
        innovation: &DVector<T>,
        h: &DMatrix<T>,
        r: &DMatrix<T>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, Dyn>, EstimationError> {
        self.correct(innovation, h, r, gate)
    }
}

/// Builds the filter `choice` with initial belief `N(x0, P0)`.
///
/// Fails with [`CliError::FilterStart`] when the filter rejects the initial belief.
pub fn build<T: Real>(
    choice: FilterKind,
    x0: DVector<T>,
    p0: DMatrix<T>,
) -> Result<Box<dyn RuntimeFilter<T>>, CliError> {
    let start = |source| CliError::FilterStart {
        filter: choice.name(),
        source,
    };
    let filter = AnyFilter::new(choice, x0, p0).map_err(start)?;
    Ok(Box::new(filter))
}

/// Builds the Schmidt–Kalman (consider) form of `choice`, in which the states with the
/// indices in `considered` are modelled but never updated: [`Consider`] (covariance, Joseph
/// form) for `joseph`, [`UdConsider`] for `ud`. With no considered state it is [`build`].
///
/// Fails with [`CliError::Option`] (`--consider`) for an index out of range or another
/// filter, and with [`CliError::FilterStart`] for a rejected initial belief.
pub fn build_consider<T: Real>(
    choice: FilterKind,
    x0: DVector<T>,
    p0: DMatrix<T>,
    considered: &[usize],
) -> Result<Box<dyn RuntimeFilter<T>>, CliError> {
    if considered.is_empty() {
        return build(choice, x0, p0);
    }
    if let Some(i) = considered.iter().find(|&&i| i >= x0.len()) {
        return Err(CliError::Option {
            option: "--consider",
            reason: format!(
                "state index {i} is out of range: the state has {} components, indexed from 0",
                x0.len()
            ),
        });
    }
    let start = |source| CliError::FilterStart {
        filter: choice.name(),
        source,
    };
    match choice {
        FilterKind::Joseph => Ok(Box::new(Consider::new(x0, p0, considered).map_err(start)?)),
        FilterKind::Ud => Ok(Box::new(
            UdConsider::new(x0, p0, considered).map_err(start)?,
        )),
        other => Err(CliError::Option {
            option: "--consider",
            reason: format!(
                "the consider (Schmidt–Kalman) filter exists for --filter joseph and --filter ud, not {}",
                other.name()
            ),
        }),
    }
}
