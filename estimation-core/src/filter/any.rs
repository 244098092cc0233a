//! A filter chosen at run time (`nav lkf --filter …`).
//!
//! Adding a filter takes one line in each of: the [`FilterKind`] enum,
//! [`FilterKind::ALL`], [`FilterKind::name`], the [`AnyFilter`] enum, [`AnyFilter::new`],
//! [`AnyFilter::kind`] and the `dispatch!` macro. The parser and its error message follow
//! from `ALL`.

use super::{CovarianceForm, Filter, Gate, Kalman, Sequential, UpdateReport};
use crate::ud::Ud;
use crate::{Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, allocator::Allocator};
use std::fmt;
use std::str::FromStr;

/// Applies one expression to whichever filter an [`AnyFilter`] holds: one line per variant,
/// so a new filter is one line here and one variant below.
macro_rules! dispatch {
    ($self:expr, $f:ident => $body:expr) => {
        match $self {
            AnyFilter::Kalman($f) => $body,
            AnyFilter::Sequential($f) => $body,
            AnyFilter::Ud($f) => $body,
        }
    };
}

/// The filter variants selectable by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FilterKind {
    /// Batch update, `P(+) = (I − KH) P(−)`.
    Conventional,
    /// Batch update, Joseph form.
    Joseph,
    /// Batch update, De Vries mechanization of the Joseph form (seed eqs. (1)–(3)).
    DeVries,
    /// Sequential scalar processing (Joseph form per scalar), decorrelating a non-diagonal R.
    Sequential,
    /// The Bierman–Thornton UD factorization filter ([`Ud`]).
    Ud,
}

impl FilterKind {
    /// Every kind, in the order reports list them.
    pub const ALL: [FilterKind; 5] = [
        FilterKind::Conventional,
        FilterKind::Joseph,
        FilterKind::DeVries,
        FilterKind::Sequential,
        FilterKind::Ud,
    ];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            FilterKind::Conventional => "conventional",
            FilterKind::Joseph => "joseph",
            FilterKind::DeVries => "devries",
            FilterKind::Sequential => "sequential",
            FilterKind::Ud => "ud",
        }
    }
}

impl fmt::Display for FilterKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A filter name that [`FilterKind::from_str`] does not know.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown filter `{name}`: expected one of {expected}")]
pub struct UnknownFilterKind {
    /// The name given.
    pub name: String,
    /// The known names, comma separated.
    pub expected: String,
}

impl FromStr for FilterKind {
    type Err = UnknownFilterKind;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        FilterKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownFilterKind {
                name: s.to_owned(),
                expected: FilterKind::ALL.map(FilterKind::name).join(", "),
            })
    }
}

/// One of the filters, chosen at run time; implements [`Filter`] by delegation.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyFilter<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A batch covariance-form filter (conventional, Joseph or De Vries).
    Kalman(Kalman<T, N, CovarianceForm>),
    /// Sequential scalar processing.
    Sequential(Sequential<T, N, CovarianceForm>),
    /// The UD factorization filter.
    Ud(Ud<T, N>),
}

impl<T: Real, N: Dim> AnyFilter<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter of kind `kind` with initial belief `N(x0, P0)`.
    pub fn new(kind: FilterKind, x0: OVector<T, N>, p0: OMatrix<T, N, N>) -> Result<Self> {
        Ok(match kind {
            FilterKind::Conventional => {
                Self::Kalman(Kalman::new(x0, p0, CovarianceForm::Conventional)?)
            }
            FilterKind::Joseph => Self::Kalman(Kalman::new(x0, p0, CovarianceForm::Joseph)?),
            FilterKind::DeVries => Self::Kalman(Kalman::new(x0, p0, CovarianceForm::DeVries)?),
            FilterKind::Sequential => {
                Self::Sequential(Sequential::new(x0, p0, CovarianceForm::Joseph)?)
            }
            FilterKind::Ud => Self::Ud(Ud::new(x0, p0)?),
        })
    }

    /// Which kind this is.
    pub fn kind(&self) -> FilterKind {
        match self {
            AnyFilter::Kalman(f) => match f.form() {
                CovarianceForm::Conventional => FilterKind::Conventional,
                CovarianceForm::Joseph => FilterKind::Joseph,
                CovarianceForm::DeVries => FilterKind::DeVries,
            },
            AnyFilter::Sequential(_) => FilterKind::Sequential,
            AnyFilter::Ud(_) => FilterKind::Ud,
        }
    }
}

impl<T: Real, N: Dim> Filter<T, N> for AnyFilter<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<U1, N>,
{
    fn state(&self) -> &OVector<T, N> {
        dispatch!(self, f => f.state())
    }

    fn covariance(&self) -> OMatrix<T, N, N> {
        dispatch!(self, f => f.covariance())
    }

    fn set_state(&mut self, x: OVector<T, N>) -> Result<()> {
        dispatch!(self, f => f.set_state(x))
    }

    fn propagate(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
    ) -> Result<()> {
        dispatch!(self, f => f.propagate(x_pred, phi, q))
    }

    fn propagate_by<S: super::Transition<T, N>>(&mut self, t: &S) -> Result<()> {
        dispatch!(self, f => f.propagate_by(t))
    }

    fn correct<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        dispatch!(self, f => f.correct(innovation, h, r, gate))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn names_round_trip_and_unknown_names_are_reported() {
        for k in FilterKind::ALL {
            assert_eq!(k.to_string().parse::<FilterKind>(), Ok(k));
            let f = AnyFilter::new(k, DVector::<f64>::zeros(2), DMatrix::identity(2, 2)).unwrap();
            assert_eq!(f.kind(), k);
        }
        let err = "kalman".parse::<FilterKind>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown filter `kalman`: expected one of conventional, joseph, devries, sequential, ud"
        );
    }
}
