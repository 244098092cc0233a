//! Φ and Q_d for one step: exact (Van Loan, via
//! [`ContinuousLinear::discretize`](estimation_core::model::ContinuousLinear::discretize))
//! and the fast truncated series for the IMU-rate loop; and the covariance propagation
//! `P = Φ P Φᵀ + Q_d`.

use super::ErrorModelError;
use estimation_core::model::ContinuousLinear;
use nalgebra::SMatrix;

/// Truncation order of the series discretization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesOrder {
    /// `Φ = I + FΔt`, `Q_d = Q Δt`.
    First,
    /// `Φ = I + FΔt + F²Δt²/2`,
    /// `Q_d = QΔt + (FQ + QFᵀ)Δt²/2 + FQFᵀΔt³/3`.
    Second,
}

/// Truncated-series `Φ`, `Q_d` of `ẋ = F x + w`, `E[w wᵀ] = Q δ(t)` over `dt`.
/// Local error `O((‖F‖Δt)^{k+1})` for order `k`.
pub fn discretize_series<const N: usize>(
    f: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
    dt: f64,
    order: SeriesOrder,
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
    let fdt = f * dt;
    match order {
        SeriesOrder::First => (SMatrix::identity() + fdt, q * dt),
        SeriesOrder::Second => {
            let phi = SMatrix::identity() + fdt + fdt * fdt * 0.5;
            let fq = f * q;
            let mut qd = q * dt
                + (fq + fq.transpose()) * (0.5 * dt * dt)
                + fq * f.transpose() * (dt * dt * dt / 3.0);
            symmetrize(&mut qd);
            (phi, qd)
        }
    }
}

/// Exact `Φ = e^{FΔt}` and `Q_d = ∫₀^Δt e^{Fs} Q e^{Fᵀs} ds` by Van Loan's method.
pub fn discretize_van_loan<const N: usize>(
    f: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
    dt: f64,
) -> Result<(SMatrix<f64, N, N>, SMatrix<f64, N, N>), ErrorModelError> {
    let sys = ContinuousLinear {
        f: *f,
        g: SMatrix::<f64, N, N>::identity(),
        qc: *q,
    };
    Ok(sys.discretize(dt)?)
}

/// `P ← Φ P Φᵀ + Q_d`, symmetrized.
pub fn propagate_covariance<const N: usize>(
    p: &SMatrix<f64, N, N>,
    phi: &SMatrix<f64, N, N>,
    qd: &SMatrix<f64, N, N>,
) -> SMatrix<f64, N, N> {
    let mut out = phi * p * phi.transpose() + qd;
    symmetrize(&mut out);
    out
}

fn symmetrize<const N: usize>(m: &mut SMatrix<f64, N, N>) {
    for i in 0..N {
        for j in 0..i {
            let a = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = a;
            m[(j, i)] = a;
        }
    }
}
