//! State scaling: making metres, metres per second and radians comparable.
//!
//! The singular values of `𝒪` change when a state is expressed in other units: a column
//! in millimetres is a thousand times longer than the same column in metres, so "small
//! singular value" means nothing until the units are chosen. We analyse the scaled matrix
//!
//! $$ \tilde{\mathcal O} = \mathcal O\, S, \qquad S = \operatorname{diag}(s_1, \dots, s_n),
//!    \qquad x = S \tilde x, $$
//!
//! where `s_i` is a natural unit of state `i`: its prior standard deviation `√P0_ii`
//! (the default of the `nav observability` command) or a unit the user gives. A direction
//! `x̃` of the scaled analysis is reported in these units ("0.71·ψ_E + 0.71·b_aN" means one
//! prior σ of each); [`StateScaling::to_physical`] maps it back to state units.

use crate::{EstimationError, Result};
use nalgebra::{DMatrix, DVector};

/// Where the unit of each state comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalingKind {
    /// No scaling: the states' own units.
    None,
    /// `s_i = √P0_ii`, the prior standard deviations.
    PriorStd,
    /// User-given units.
    Units,
}

impl std::fmt::Display for ScalingKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ScalingKind::None => "state units (no scaling)",
            ScalingKind::PriorStd => "prior standard deviations",
            ScalingKind::Units => "user-given units",
        })
    }
}

/// The diagonal state scaling `x = S x̃`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateScaling {
    kind: ScalingKind,
    scale: Option<DVector<f64>>,
}

impl StateScaling {
    /// No scaling.
    pub fn none() -> Self {
        Self {
            kind: ScalingKind::None,
            scale: None,
        }
    }

    /// Scaling by the prior standard deviations `√P0_ii`. Every diagonal entry must be
    /// finite and positive (a zero-variance state has no natural unit).
    pub fn from_prior_covariance(p0: &DMatrix<f64>) -> Result<Self> {
        if p0.nrows() != p0.ncols() {
            return Err(EstimationError::DimensionMismatch {
                what: "prior covariance P0",
                expected: (p0.nrows(), p0.nrows()),
                found: p0.shape(),
            });
        }
        let d: Vec<f64> = (0..p0.nrows()).map(|i| p0[(i, i)]).collect();
        for (i, &v) in d.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) {
                return Err(EstimationError::NotPositiveDefinite {
                    what: "prior covariance P0 (diagonal, for the state scaling)",
                    index: i,
                    pivot: v,
                });
            }
        }
        Ok(Self {
            kind: ScalingKind::PriorStd,
            scale: Some(DVector::from_iterator(d.len(), d.iter().map(|v| v.sqrt()))),
        })
    }

    /// Scaling by user-given units `s_i` (finite, positive), e.g. `[1 m, 0.1 m/s, 1 mrad]`.
    pub fn from_units(units: &[f64]) -> Result<Self> {
        if let Some((i, &v)) = units
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(EstimationError::NotFinite {
                what: "state unit (must be finite and positive)",
                index: i,
                value: v,
            });
        }
        Ok(Self {
            kind: ScalingKind::Units,
            scale: Some(DVector::from_column_slice(units)),
        })
    }

    /// Where the units come from.
    pub fn kind(&self) -> ScalingKind {
        self.kind
    }

    /// The units `s_i` (all ones without scaling) for `n` states.
    pub fn units(&self, n: usize) -> DVector<f64> {
        self.scale
            .clone()
            .unwrap_or_else(|| DVector::from_element(n, 1.0))
    }

    /// Checks that the scaling fits `n` states.
    pub fn check_dim(&self, n: usize) -> Result<()> {
        match &self.scale {
            Some(s) if s.len() != n => Err(EstimationError::DimensionMismatch {
                what: "state scaling",
                expected: (n, 1),
                found: (s.len(), 1),
            }),
            _ => Ok(()),
        }
    }

    /// `𝒪 S`: column `j` of `o` multiplied by `s_j`, in place.
    pub fn scale_columns(&self, o: &mut DMatrix<f64>) -> Result<()> {
        self.check_dim(o.ncols())?;
        if let Some(s) = &self.scale {
            for (j, mut col) in o.column_iter_mut().enumerate() {
                col *= s[j];
            }
        }
        Ok(())
    }

    /// `S x̃`: a scaled direction in state units.
    pub fn to_physical(&self, scaled: &DVector<f64>) -> DVector<f64> {
        match &self.scale {
            Some(s) => scaled.component_mul(s),
            None => scaled.clone(),
        }
    }
}
