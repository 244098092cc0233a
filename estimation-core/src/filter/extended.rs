//! Extended and linearized filtering: nonlinear models driven through any [`Filter`].
//!
//! The seed distinguishes the two by where the Jacobians are taken:
//!
//! - **extended** ([`Extended`]): at the current estimate `x̂`,
//!   `x̂(−) = f(x̂)`, `Φ = ∂f/∂x|_{x̂}`, `ν = z − h(x̂(−))`, `H = ∂h/∂x|_{x̂(−)}`;
//! - **linearized** ([`Linearized`]): along a nominal trajectory `x_nom` the caller supplies,
//!   `x̂(−) = f(x_nom) + Φ (x̂ − x_nom)` with `Φ = ∂f/∂x|_{x_nom}`, and
//!   `ν = z − h(x_nom) − H (x̂(−) − x_nom)` with `H = ∂h/∂x|_{x_nom}`.
//!
//! Both compute the Jacobians exactly with num-dual ([`process_jacobian`],
//! [`measurement_jacobian`]), take the innovation `z − h` through
//! [`Measurement::residual`] (so angles are wrapped), and hand `Φ`, `Q`, `ν`, `H`, `R` to the
//! wrapped filter's [`Filter::propagate`] and [`Filter::correct`]. Any covariance or factored
//! filter can therefore be made extended or linearized. For a linear model the two coincide.

use super::{Filter, Gate, UpdateReport};
use crate::jacobian::{measurement_jacobian, process_jacobian};
use crate::model::{Measurement, Process};
use crate::{AutodiffReal, Result};
use nalgebra::{Const, SMatrix, SVector};

fn to_f64<T: AutodiffReal, const R: usize, const C: usize>(
    m: &SMatrix<T, R, C>,
) -> SMatrix<f64, R, C> {
    m.map(|v| v.to_f64_lossless())
}

fn from_f64<T: AutodiffReal, const R: usize, const C: usize>(
    m: &SMatrix<f64, R, C>,
) -> SMatrix<T, R, C> {
    m.map(T::of)
}

/// The extended Kalman filter: Jacobians at the current estimate, wrapped around any
/// [`Filter`] `F`.
///
/// ## Requirements on the problem
/// `f` and `h` are differentiable near the estimate; the linearization error over one
/// step is small against the noise (otherwise consider an iterated or unscented filter).
///
/// ## Reference
/// Gelb (ed.), *Applied Optimal Estimation* (1974), § 6.1; the seed, Day 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Extended<F> {
    filter: F,
}

impl<F> Extended<F> {
    /// Wraps `filter`.
    pub fn new(filter: F) -> Self {
        Self { filter }
    }

    /// The wrapped filter.
    pub fn filter(&self) -> &F {
        &self.filter
    }

    /// The wrapped filter, mutably (e.g. for closed-loop feedback).
    pub fn filter_mut(&mut self) -> &mut F {
        &mut self.filter
    }

    /// Unwraps the filter.
    pub fn into_inner(self) -> F {
        self.filter
    }

    /// Time update: `x̂(−) = f(x̂, u, Δt)`, `P(−) = Φ P Φᵀ + Q_d(x̂)` with `Φ = ∂f/∂x` at `x̂`.
    pub fn predict<T, P, const N: usize, const U: usize>(
        &mut self,
        process: &P,
        u: &SVector<f64, U>,
        dt: f64,
    ) -> Result<()>
    where
        T: AutodiffReal,
        F: Filter<T, Const<N>>,
        P: Process<N, U>,
    {
        let x = *self.filter.state();
        let (fx, phi) = process_jacobian(process, &x, u, dt);
        let q = from_f64(&process.process_noise(&to_f64(&x), u, dt));
        self.filter.propagate(fx, &phi, &q)
    }

    /// Measurement update with `ν = residual(z, h(x̂))`, `H = ∂h/∂x` at `x̂`.
    pub fn update<T, H, const N: usize, const M: usize>(
        &mut self,
        measurement: &H,
        z: &SVector<f64, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, Const<M>>>
    where
        T: AutodiffReal,
        F: Filter<T, Const<N>>,
        H: Measurement<N, M>,
    {
        let x = *self.filter.state();
        let (hx, h) = measurement_jacobian(measurement, &x);
        let nu = from_f64(&measurement.residual(z, &to_f64(&hx)));
        let r = from_f64(&measurement.noise_covariance());
        self.filter.correct(&nu, &h, &r, gate)
    }
}

/// The linearized Kalman filter: Jacobians along a nominal trajectory supplied by the
/// caller, wrapped around any [`Filter`] `F`. The filter's state remains the total state
/// `x̂` (not the deviation from the nominal).
///
/// ## Requirements on the problem
/// The nominal trajectory stays close to the truth (the linearization error is second
/// order in `x − x_nom`); it is computed in advance or from an outside reference.
///
/// ## Reference
/// Gelb (ed.), *Applied Optimal Estimation* (1974), § 6.1; Grewal & Andrews, ch. 7
/// ("linearized Kalman filter").
#[derive(Debug, Clone, PartialEq)]
pub struct Linearized<F> {
    filter: F,
}

impl<F> Linearized<F> {
    /// Wraps `filter`.
    pub fn new(filter: F) -> Self {
        Self { filter }
    }

    /// The wrapped filter.
    pub fn filter(&self) -> &F {
        &self.filter
    }

    /// The wrapped filter, mutably.
    pub fn filter_mut(&mut self) -> &mut F {
        &mut self.filter
    }

    /// Unwraps the filter.
    pub fn into_inner(self) -> F {
        self.filter
    }

    /// Time update about the nominal `x_nom` at the start of the step:
    /// `x̂(−) = f(x_nom) + Φ (x̂ − x_nom)`, `P(−) = Φ P Φᵀ + Q_d(x_nom)`, `Φ = ∂f/∂x|_{x_nom}`.
    pub fn predict<T, P, const N: usize, const U: usize>(
        &mut self,
        process: &P,
        x_nom: &SVector<T, N>,
        u: &SVector<f64, U>,
        dt: f64,
    ) -> Result<()>
    where
        T: AutodiffReal,
        F: Filter<T, Const<N>>,
        P: Process<N, U>,
    {
        crate::linalg::ensure_finite("nominal state", x_nom)?;
        let (f_nom, phi) = process_jacobian(process, x_nom, u, dt);
        let x_pred = f_nom + phi * (self.filter.state() - x_nom);
        let q = from_f64(&process.process_noise(&to_f64(x_nom), u, dt));
        self.filter.propagate(x_pred, &phi, &q)
    }

    /// Measurement update about the nominal `x_nom` at the measurement time:
    /// `ν = residual(z, h(x_nom)) − H (x̂ − x_nom)`, `H = ∂h/∂x|_{x_nom}`.
    pub fn update<T, H, const N: usize, const M: usize>(
        &mut self,
        measurement: &H,
        x_nom: &SVector<T, N>,
        z: &SVector<f64, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, Const<M>>>
    where
        T: AutodiffReal,
        F: Filter<T, Const<N>>,
        H: Measurement<N, M>,
    {
        crate::linalg::ensure_finite("nominal state", x_nom)?;
        let (h_nom, h) = measurement_jacobian(measurement, x_nom);
        let nu_nom: SVector<T, M> = from_f64(&measurement.residual(z, &to_f64(&h_nom)));
        let nu = nu_nom - h * (self.filter.state() - x_nom);
        let r = from_f64(&measurement.noise_covariance());
        self.filter.correct(&nu, &h, &r, gate)
    }
}
