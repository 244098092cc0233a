//! Piecewise-constant systems: the total and the stripped observability matrices
//! (Goshen-Meskin & Bar-Itzhack, "Observability analysis of piece-wise constant systems",
//! IEEE Trans. AES 28(4), 1992, Part I).
//!
//! Segment `j = 1 … r` holds `Φ_j` and `H_j` constant for `N_j` steps; `𝒪_j` is its
//! observability matrix ([`observability_matrix`](super::observability_matrix)). The
//! **total observability matrix** relates all measurements to the initial state,
//!
//! $$ \mathcal O_T = \begin{bmatrix} \mathcal O_1 \\ \mathcal O_2 \Phi_1^{N_1} \\ \vdots \\
//!    \mathcal O_r \Phi_{r-1}^{N_{r-1}} \cdots \Phi_1^{N_1} \end{bmatrix}, $$
//!
//! the **stripped observability matrix** drops the transitions,
//! `𝒪_S = [𝒪_1; 𝒪_2; …; 𝒪_r]`. Their theorem: if `null(𝒪_j) ⊆ null(Φ_j − I)` for every
//! segment (in continuous time `null(𝒪_j) ⊆ null(F_j)`: the unobservable states of a
//! segment are constant there), then `null(𝒪_T) = null(𝒪_S)`, so the simpler `𝒪_S`
//! gives the rank and the unobservable subspace. [`stripping_condition`] checks the premise.

use super::matrix::{check_pair, observability_matrix};
use super::rank::{SvdRank, Tolerance};
use crate::{EstimationError, Result};
use nalgebra::DMatrix;

/// A segment of a piecewise-constant system.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The per-step transition matrix `Φ_j` (`n × n`).
    pub phi: DMatrix<f64>,
    /// The measurement matrix `H_j` (`m_j × n`).
    pub h: DMatrix<f64>,
    /// Number of steps `N_j` the segment lasts (the transition to the next segment is
    /// `Φ_j^{N_j}`).
    pub steps: usize,
}

fn check_segments(segments: &[Segment]) -> Result<usize> {
    let first = segments.first().ok_or(EstimationError::InvalidParameter {
        what: "segments",
        reason: "at least one segment is needed",
    })?;
    let n = check_pair(&first.phi, &first.h)?;
    for s in segments {
        let m = check_pair(&s.phi, &s.h)?;
        if m != n {
            return Err(EstimationError::DimensionMismatch {
                what: "segment Φ_j (all segments must have the same states)",
                expected: (n, n),
                found: (m, m),
            });
        }
    }
    Ok(n)
}

/// `a^p` by repeated squaring.
fn power(a: &DMatrix<f64>, mut p: usize) -> DMatrix<f64> {
    let mut result = DMatrix::identity(a.nrows(), a.ncols());
    let mut base = a.clone();
    while p > 0 {
        if p & 1 == 1 {
            result = &result * &base;
        }
        p >>= 1;
        if p > 0 {
            base = &base * &base;
        }
    }
    result
}

fn stack(segments: &[Segment], with_transitions: bool) -> Result<DMatrix<f64>> {
    let n = check_segments(segments)?;
    let blocks: Vec<DMatrix<f64>> = segments
        .iter()
        .map(|s| observability_matrix(&s.phi, &s.h))
        .collect::<Result<_>>()?;
    let rows: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut o = DMatrix::zeros(rows, n);
    let mut transition = DMatrix::<f64>::identity(n, n);
    let mut row = 0;
    for (s, b) in segments.iter().zip(&blocks) {
        let block = if with_transitions {
            b * &transition
        } else {
            b.clone()
        };
        o.view_mut((row, 0), (b.nrows(), n)).copy_from(&block);
        row += b.nrows();
        if with_transitions {
            transition = power(&s.phi, s.steps) * transition;
        }
    }
    crate::linalg::ensure_finite("piecewise observability matrix", &o)?;
    Ok(o)
}

/// The total observability matrix `𝒪_T` of the segments.
pub fn total_observability_matrix(segments: &[Segment]) -> Result<DMatrix<f64>> {
    stack(segments, true)
}

/// The stripped observability matrix `𝒪_S = [𝒪_1; …; 𝒪_r]`.
pub fn stripped_observability_matrix(segments: &[Segment]) -> Result<DMatrix<f64>> {
    stack(segments, false)
}

/// The premise of the stripping theorem for one segment.
#[derive(Debug, Clone, PartialEq)]
pub struct StrippingCheck {
    /// Segment index (0-based).
    pub segment: usize,
    /// Dimension of the segment's unobservable subspace `null(𝒪_j)`.
    pub null_dimension: usize,
    /// `‖(Φ_j − I) N_j‖₂` for an orthonormal basis `N_j` of `null(𝒪_j)`, relative to
    /// `max(1, ‖Φ_j‖_F)`: zero when the unobservable states are constant in the segment.
    pub residual: f64,
}

impl StrippingCheck {
    /// Whether the premise holds to `tolerance` (e.g. `1e-9`).
    pub fn holds(&self, tolerance: f64) -> bool {
        self.residual <= tolerance
    }
}

/// Checks `null(𝒪_j) ⊆ null(Φ_j − I)` for every segment (rank of `𝒪_j` by `tolerance`).
pub fn stripping_condition(
    segments: &[Segment],
    tolerance: Tolerance,
) -> Result<Vec<StrippingCheck>> {
    check_segments(segments)?;
    segments
        .iter()
        .enumerate()
        .map(|(j, s)| {
            let svd = SvdRank::new(&observability_matrix(&s.phi, &s.h)?, tolerance)?;
            let null = svd.null_space();
            let n = s.phi.nrows();
            let residual = if null.ncols() == 0 {
                0.0
            } else {
                let d = (&s.phi - DMatrix::<f64>::identity(n, n)) * &null;
                let norm = super::rank::singular_values(&d)?
                    .first()
                    .copied()
                    .unwrap_or(0.0);
                norm / s.phi.norm().max(1.0)
            };
            Ok(StrippingCheck {
                segment: j,
                null_dimension: null.ncols(),
                residual,
            })
        })
        .collect()
}
