//! Time-varying systems: epochs `(Φ_k, H_k)`, the stacked observability matrix compressed
//! by QR as epochs arrive, and the discrete observability Gramian.
//!
//! With `x_{k+1} = Φ_k x_k` and `z_k = H_k x_k + v_k`, `v_k ~ N(0, R_k)`, the measurements
//! of a window `k = 0 … N−1` see the initial state through
//!
//! $$ \mathcal O_N = \begin{bmatrix} L_0^{-1} H_0 \\ L_1^{-1} H_1 \Phi(1,0) \\ \vdots \\
//!    L_{N-1}^{-1} H_{N-1} \Phi(N-1,0) \end{bmatrix}, \qquad
//!    \Phi(k,0) = \Phi_{k-1}\cdots\Phi_0,\quad R_k = L_k L_k^\top , $$
//!
//! and the observability Gramian is `W_N = 𝒪_Nᵀ 𝒪_N = Σ Φ(k,0)ᵀ H_kᵀ R_k⁻¹ H_k Φ(k,0)`
//! (Maybeck, *Stochastic Models, Estimation and Control*, vol. 1, §5.3; the inverse of the
//! information a filter without process noise would have about `x_0`). Forming `W`
//! squares the condition number; we keep the stack as the triangular factor of its QR
//! decomposition instead (`𝒪 = Q R` ⇒ same singular values and right singular vectors),
//! updated with each epoch's rows: memory `n × n` whatever the window length.

use super::matrix::check_pair;
use super::scaling::StateScaling;
use super::triangular::triangular_factor;
use crate::linalg::{Cholesky, ensure_shape};
use crate::{EstimationError, Result};
use nalgebra::{DMatrix, Dyn};

/// One epoch of a time-varying linear system.
#[derive(Debug, Clone, PartialEq)]
pub struct Epoch {
    /// `Φ_k`, the transition from this epoch to the next (`n × n`).
    pub phi: DMatrix<f64>,
    /// `H_k`, the measurement matrix at this epoch (`m_k × n`; `m_k = 0`: no measurement).
    pub h: DMatrix<f64>,
    /// `R_k` (`m_k × m_k`); unit noise when absent.
    pub r: Option<DMatrix<f64>>,
    /// `Q_k` (`n × n`), used by the filter-based measures; zero when absent.
    pub q: Option<DMatrix<f64>>,
}

impl Epoch {
    /// An epoch with transition `phi` and measurement matrix `h`.
    pub fn new(phi: DMatrix<f64>, h: DMatrix<f64>) -> Self {
        Self {
            phi,
            h,
            r: None,
            q: None,
        }
    }

    /// Sets the measurement noise covariance `R_k`.
    pub fn with_measurement_noise(mut self, r: DMatrix<f64>) -> Self {
        self.r = Some(r);
        self
    }

    /// Sets the process noise covariance `Q_k`.
    pub fn with_process_noise(mut self, q: DMatrix<f64>) -> Self {
        self.q = Some(q);
        self
    }

    fn check(&self) -> Result<usize> {
        let n = check_pair(&self.phi, &self.h)?;
        if let Some(r) = &self.r {
            ensure_shape("measurement noise R", r, self.h.nrows(), self.h.nrows())?;
        }
        if let Some(q) = &self.q {
            ensure_shape("process noise Q", q, n, n)?;
        }
        Ok(n)
    }
}

/// Checks every epoch and that all have the same number of states.
pub(crate) fn check_epochs(epochs: &[Epoch]) -> Result<usize> {
    let first = epochs.first().ok_or(EstimationError::InvalidParameter {
        what: "epochs",
        reason: "at least one epoch is needed",
    })?;
    let n = first.check()?;
    for e in &epochs[1..] {
        let m = e.check()?;
        if m != n {
            return Err(EstimationError::DimensionMismatch {
                what: "transition matrix Φ_k (all epochs must have the same states)",
                expected: (n, n),
                found: (m, m),
            });
        }
    }
    Ok(n)
}

/// `L⁻¹ H` with `R = L Lᵀ` (or `H` for unit noise).
fn whitened(h: &DMatrix<f64>, r: Option<&DMatrix<f64>>) -> Result<DMatrix<f64>> {
    let mut w = h.clone();
    if let Some(r) = r {
        let chol = Cholesky::<f64, Dyn>::new(r, "measurement noise R")?;
        chol.solve_lower_mut(&mut w);
    }
    Ok(w)
}

/// The stacked observability matrix of a growing window, kept as its QR factor `R̃`
/// (scaled: `R̃ᵀR̃ = S W S`).
#[derive(Debug, Clone, PartialEq)]
pub struct StackedObservability {
    scaling: StateScaling,
    units: nalgebra::DVector<f64>,
    factor: DMatrix<f64>,
    transition: DMatrix<f64>,
    rows: usize,
    epochs: usize,
}

impl StackedObservability {
    /// An empty window over `n` states, analysed in the units of `scaling`.
    pub fn new(n: usize, scaling: StateScaling) -> Result<Self> {
        scaling.check_dim(n)?;
        Ok(Self {
            units: scaling.units(n),
            scaling,
            factor: DMatrix::zeros(0, n),
            transition: DMatrix::identity(n, n),
            rows: 0,
            epochs: 0,
        })
    }

    /// Adds epoch `k`: the rows `L_k⁻¹ H_k Φ(k,0) S`, then `Φ(k+1,0) = Φ_k Φ(k,0)`.
    /// A failed push leaves the window as it was.
    pub fn push(&mut self, epoch: &Epoch) -> Result<()> {
        let n = epoch.check()?;
        if n != self.transition.nrows() {
            return Err(EstimationError::DimensionMismatch {
                what: "epoch states vs. window",
                expected: (self.transition.nrows(), self.transition.nrows()),
                found: (n, n),
            });
        }
        let mut rows = whitened(&epoch.h, epoch.r.as_ref())? * &self.transition;
        self.scaling.scale_columns(&mut rows)?;
        let next = &epoch.phi * &self.transition;
        crate::linalg::ensure_finite("state transition Φ(k,0)", &next)?;
        if rows.nrows() > 0 {
            let old = self.factor.nrows();
            let mut stack = DMatrix::zeros(old + rows.nrows(), n);
            stack.view_mut((0, 0), (old, n)).copy_from(&self.factor);
            stack.view_mut((old, 0), (rows.nrows(), n)).copy_from(&rows);
            self.factor = triangular_factor(&stack);
        }
        self.rows += epoch.h.nrows();
        self.epochs += 1;
        self.transition = next;
        Ok(())
    }

    /// The triangular factor `R̃` (at most `n × n`) with the singular values and right
    /// singular vectors of the scaled stack.
    pub fn factor(&self) -> &DMatrix<f64> {
        &self.factor
    }

    /// Rows of the stack it stands for.
    pub fn stacked_rows(&self) -> usize {
        self.rows
    }

    /// Epochs pushed.
    pub fn epochs(&self) -> usize {
        self.epochs
    }

    /// `Φ(k,0)` for the next epoch `k`.
    pub fn transition(&self) -> &DMatrix<f64> {
        &self.transition
    }

    /// The Gramian in state units, `S⁻¹ R̃ᵀ R̃ S⁻¹`.
    pub fn gramian(&self) -> DMatrix<f64> {
        let mut w = self.factor.transpose() * &self.factor;
        let n = w.nrows();
        for i in 0..n {
            for j in 0..n {
                w[(i, j)] /= self.units[i] * self.units[j];
            }
        }
        w
    }
}

/// The discrete observability Gramian `W = Σ_k Φ(k,0)ᵀ H_kᵀ R_k⁻¹ H_k Φ(k,0)` over the
/// window `epochs`, summed directly (state units).
pub fn observability_gramian(epochs: &[Epoch]) -> Result<DMatrix<f64>> {
    let n = check_epochs(epochs)?;
    let mut w = DMatrix::<f64>::zeros(n, n);
    let mut transition = DMatrix::<f64>::identity(n, n);
    for e in epochs {
        let a = whitened(&e.h, e.r.as_ref())? * &transition;
        w += a.transpose() * &a;
        transition = &e.phi * transition;
    }
    crate::linalg::ensure_finite("observability Gramian", &w)?;
    Ok(w)
}

/// The full stacked matrix `𝒪_N` (state units, whitened): for comparisons and small
/// windows; [`StackedObservability`] does the same in `n × n` memory.
pub fn stacked_observability_matrix(epochs: &[Epoch]) -> Result<DMatrix<f64>> {
    let n = check_epochs(epochs)?;
    let total: usize = epochs.iter().map(|e| e.h.nrows()).sum();
    let mut o = DMatrix::<f64>::zeros(total, n);
    let mut transition = DMatrix::<f64>::identity(n, n);
    let mut row = 0;
    for e in epochs {
        let m = e.h.nrows();
        let a = whitened(&e.h, e.r.as_ref())? * &transition;
        o.view_mut((row, 0), (m, n)).copy_from(&a);
        row += m;
        transition = &e.phi * transition;
    }
    crate::linalg::ensure_finite("stacked observability matrix", &o)?;
    Ok(o)
}
