//! Noise identification by autocovariance least squares (ALS): estimate the process and
//! measurement noise covariances `Q` and `R` from the innovations of a running filter.
//!
//! For the model `x_{k+1} = F x_k + G w_k`, `z_k = H x_k + v_k` (`w ~ N(0, Q)`,
//! `v ~ N(0, R)`) and any stable steady-state gain `L` (filter update
//! `x̂⁺ = x̂⁻ + L e`, prediction `x̂⁻ = F x̂⁺`), the prediction error `ε_k = x_k − x̂⁻_k` and
//! the innovation `e_k = H ε_k + v_k` obey (Odelson, Rajamani & Rawlings 2006, eqs. 7–12)
//! $$ \varepsilon_{k+1} = \bar F \varepsilon_k + G w_k - F L v_k, \qquad \bar F = F - F L H, $$
//! $$ \Pi = \bar F \Pi \bar F^\top + G Q G^\top + F L R L^\top F^\top , $$
//! $$ \mathcal C_0 = E[e_k e_k^\top] = H \Pi H^\top + R, \qquad
//!    \mathcal C_j = E[e_{k+j} e_k^\top] = H \bar F^{\,j} \Pi H^\top - H \bar F^{\,j-1} F L R \quad (j \ge 1). $$
//! These are linear in the entries of `Q` and `R`. Stacking `C_0 … C_{N−1}` estimated from
//! the data gives the least-squares problem `min ‖𝒜 θ − ĉ‖²` over the unknown entries `θ`,
//! constrained to positive semidefinite `Q` and `R`; if the gain is optimal, every
//! `C_j` with `j ≥ 1` is zero.
//!
//! The covariance `Q` is that of `w`, entering through `G` (`G = I` for a full `n × n`
//! `Q`). Identifiability (full column rank of `𝒜`) is checked; ORR 2006 §3 gives the
//! conditions.
//!
//! ## Reference
//! B. J. Odelson, M. R. Rajamani, J. B. Rawlings, "A new autocovariance least-squares method
//! for estimating noise covariances", Automatica 42(2), 2006.

mod als;
mod innovations;

pub use als::{empirical_autocovariances, identify_noise, predicted_autocovariances};
pub use innovations::{innovations, steady_state_gain};

use nalgebra::DMatrix;

/// The linear model whose noise is identified.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    /// Transition matrix `F` (`n × n`).
    pub f: DMatrix<f64>,
    /// Noise input matrix `G` (`n × g`).
    pub g: DMatrix<f64>,
    /// Measurement matrix `H` (`p × n`).
    pub h: DMatrix<f64>,
}

/// Which entries of `Q` and `R` are unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseStructure {
    /// Diagonal `Q` and `R`; positive semidefiniteness is nonnegativity (a quadratic
    /// program with nonnegative cones: the default build).
    Diagonal,
    /// Full symmetric `Q` and `R`, constrained positive semidefinite (feature `sdp`).
    #[cfg(feature = "sdp")]
    Full,
}

/// Identified noise covariances.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseEstimate {
    /// Process noise covariance `Q` (`g × g`).
    pub q: DMatrix<f64>,
    /// Measurement noise covariance `R` (`p × p`).
    pub r: DMatrix<f64>,
    /// Root-mean-square residual of the autocovariance fit.
    pub residual: f64,
    /// Number of unknowns (the rank of the design matrix equals it).
    pub parameters: usize,
    /// Number of lags `N` used.
    pub lags: usize,
    /// Number of innovations used.
    pub samples: usize,
}

#[cfg(test)]
mod tests;
