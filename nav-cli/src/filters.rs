//! The filters the command line can run, chosen by name at run time.
//!
//! [`FilterChoice`] lists every name the command line accepts; [`build`] turns a name and an
//! initial belief into a boxed [`RuntimeFilter`]. Any type implementing
//! [`Filter<T, Dyn>`](estimation_core::filter::Filter) is a [`RuntimeFilter`] (blanket
//! implementation); [`build`] makes the library's [`AnyFilter`] of the
//! [`FilterKind`] a name maps to, so a new kind is one arm of [`FilterChoice::kind`]. `nav lkf` and
//! `nav demo` both go through [`build`], so a filter wired in here appears in both.

use crate::error::CliError;
use clap::ValueEnum;
use estimation_core::filter::{AnyFilter, Consider, Filter, FilterKind, Gate, UpdateReport};
use estimation_core::ud::UdConsider;
use estimation_core::{EstimationError, Real};
use nalgebra::{DMatrix, DVector, Dyn};

/// A filter selectable on the command line (`--filter NAME`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FilterChoice {
    /// Covariance form, conventional update `P(+) = (I − KH) P(−)`.
    Conventional,
    /// Covariance form, Joseph update `(I − KH) P (I − KH)ᵀ + K R Kᵀ`.
    Joseph,
    /// Covariance form, De Vries mechanization of the Joseph update (seed eqs. (1)–(3)).
    Devries,
    /// Sequential scalar processing of the measurement components.
    Sequential,
    /// Bierman–Thornton UD factorization.
    Ud,
}

impl FilterChoice {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            FilterChoice::Conventional => "conventional",
            FilterChoice::Joseph => "joseph",
            FilterChoice::Devries => "devries",
            FilterChoice::Sequential => "sequential",
            FilterChoice::Ud => "ud",
        }
    }

    /// The library's run-time filter kind for this name.
    pub fn kind(self) -> FilterKind {
        match self {
            FilterChoice::Conventional => FilterKind::Conventional,
            FilterChoice::Joseph => FilterKind::Joseph,
            FilterChoice::Devries => FilterKind::DeVries,
            FilterChoice::Sequential => FilterKind::Sequential,
            FilterChoice::Ud => FilterKind::Ud,
        }
    }

    /// Every filter name, in the order of the `--filter` help.
    pub fn all() -> &'static [FilterChoice] {
        FilterChoice::value_variants()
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
    choice: FilterChoice,
    x0: DVector<T>,
    p0: DMatrix<T>,
) -> Result<Box<dyn RuntimeFilter<T>>, CliError> {
    let start = |source| CliError::FilterStart {
        filter: choice.name(),
        source,
    };
    let filter = AnyFilter::new(choice.kind(), x0, p0).map_err(start)?;
    Ok(Box::new(filter))
}

/// Builds the Schmidt–Kalman (consider) form of `choice`, in which the states with the
/// indices in `considered` are modelled but never updated: [`Consider`] (covariance, Joseph
/// form) for `joseph`, [`UdConsider`] for `ud`. With no considered state it is [`build`].
///
/// Fails with [`CliError::Option`] (`--consider`) for an index out of range or another
/// filter, and with [`CliError::FilterStart`] for a rejected initial belief.
pub fn build_consider<T: Real>(
    choice: FilterChoice,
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
        FilterChoice::Joseph => Ok(Box::new(Consider::new(x0, p0, considered).map_err(start)?)),
        FilterChoice::Ud => Ok(Box::new(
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
