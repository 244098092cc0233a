//! The steady-state gain and the innovation sequence of the filter that ALS observes.

use super::NoiseModel;
use crate::convex::ConvexError;
use crate::linalg::{Cholesky, ensure_finite, ensure_shape, symmetrize};
use nalgebra::{DMatrix, DVector, Dyn};

const RICCATI_ITERATIONS: usize = 100_000;

/// The steady-state Kalman gain `L = Π Hᵀ (H Π Hᵀ + R)⁻¹` for the guesses `Q`, `R`, with `Π`
/// the fixed point of the prediction Riccati recursion
/// `Π ← F (Π − Π Hᵀ(HΠHᵀ+R)⁻¹HΠ) Fᵀ + G Q Gᵀ`, iterated from `G Q Gᵀ + I`.
pub fn steady_state_gain(
    model: &NoiseModel,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ConvexError> {
    let (n, g, p) = (model.f.nrows(), model.g.ncols(), model.h.nrows());
    ensure_shape("transition matrix F", &model.f, n, n)?;
    ensure_shape("noise input matrix G", &model.g, n, g)?;
    ensure_shape("measurement matrix H", &model.h, p, n)?;
    ensure_shape("process noise Q", q, g, g)?;
    ensure_shape("measurement noise R", r, p, p)?;
    for (what, m) in [
        ("transition matrix F", &model.f),
        ("noise input matrix G", &model.g),
        ("measurement matrix H", &model.h),
        ("process noise Q", q),
        ("measurement noise R", r),
    ] {
        ensure_finite(what, m)?;
    }
    let gqg = &model.g * q * model.g.transpose();
    let mut pi = &gqg + DMatrix::identity(n, n);
    let mut change = f64::INFINITY;
    for _ in 0..RICCATI_ITERATIONS {
        let s = &model.h * &pi * model.h.transpose() + r;
        let chol = Cholesky::<f64, Dyn>::new(&s, "innovation covariance H Π Hᵀ + R")?;
        let mut gain_t = &model.h * &pi; // becomes (HΠHᵀ+R)⁻¹ H Π = Lᵀ
        chol.solve_mut(&mut gain_t);
        let filtered = &pi - &pi * model.h.transpose() * &gain_t;
        let mut next = &model.f * filtered * model.f.transpose() + &gqg;
        symmetrize(&mut next);
        change = (&next - &pi).norm() / next.norm().max(f64::MIN_POSITIVE);
        pi = next;
        if change < 1e-13 {
            let s = &model.h * &pi * model.h.transpose() + r;
            let chol = Cholesky::<f64, Dyn>::new(&s, "innovation covariance H Π Hᵀ + R")?;
            let mut gain_t = &model.h * &pi;
            chol.solve_mut(&mut gain_t);
            return Ok(gain_t.transpose());
        }
        if !change.is_finite() {
            break;
        }
    }
    Err(ConvexError::NotConverged {
        method: "steady-state Riccati iteration",
        iterations: RICCATI_ITERATIONS,
        residual: change,
    })
}

/// The innovations `e_k = z_k − H x̂⁻_k` of the fixed-gain filter started at `x0`: per step
/// (the `nav lkf` order) `x̂⁻ = F x̂ + B u_k`, `e_k = z_k − H x̂⁻`, `x̂ = x̂⁻ + L e_k`.
pub fn innovations(
    model: &NoiseModel,
    gain: &DMatrix<f64>,
    x0: &DVector<f64>,
    z: &[DVector<f64>],
    input: Option<(&DMatrix<f64>, &[DVector<f64>])>,
) -> Result<Vec<DVector<f64>>, ConvexError> {
    let (n, p) = (model.f.nrows(), model.h.nrows());
    ensure_shape("gain L", gain, n, p)?;
    ensure_shape("initial state x0", x0, n, 1)?;
    let mut x = x0.clone();
    let mut out = Vec::with_capacity(z.len());
    for (k, zk) in z.iter().enumerate() {
        ensure_shape("measurement z", zk, p, 1)?;
        ensure_finite("measurement z", zk)?;
        let mut x_pred = &model.f * &x;
        if let Some((b, u)) = input {
            let uk = u.get(k).ok_or(crate::EstimationError::DimensionMismatch {
                what: "inputs u (one per measurement)",
                expected: (z.len(), 1),
                found: (u.len(), 1),
            })?;
            x_pred += b * uk;
        }
        let e = zk - &model.h * &x_pred;
        x = x_pred + gain * &e;
        out.push(e);
    }
    Ok(out)
}
