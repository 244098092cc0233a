//! Jacobians of generic model code: exact from num-dual, and central finite differences for
//! checking.
//!
//! A model written against [`Scalar`](crate::Scalar) is evaluated with
//! `DualVec<T, Const<N>>` (forward mode, one pass carrying all `N` directional derivatives),
//! which gives the Jacobian to round-off. [`central_difference`] is the independent check.

use crate::model::{Measurement, Process};
use crate::scalar::AutodiffReal;
use nalgebra::{Const, SMatrix, SVector};
use num_dual::DualVec;

/// The dual number type used to differentiate an `N`-dimensional model in precision `T`.
pub type Dual<T, const N: usize> = DualVec<T, Const<N>>;

/// Value and Jacobian of `f` at `x`, exact (forward-mode automatic differentiation).
pub fn jacobian<T: AutodiffReal, const N: usize, const M: usize>(
    f: impl FnOnce(SVector<Dual<T, N>, N>) -> SVector<Dual<T, N>, M>,
    x: &SVector<T, N>,
) -> (SVector<T, M>, SMatrix<T, M, N>) {
    num_dual::jacobian(f, x)
}

/// Value and Jacobian `Φ = ∂f/∂x` of a process model at `x`.
pub fn process_jacobian<T: AutodiffReal, P: Process<N, U>, const N: usize, const U: usize>(
    process: &P,
    x: &SVector<T, N>,
    u: &SVector<f64, U>,
    dt: f64,
) -> (SVector<T, N>, SMatrix<T, N, N>) {
    jacobian(|xd| process.transition(&xd, u, dt), x)
}

/// Value and Jacobian `H = ∂h/∂x` of a measurement model at `x`.
pub fn measurement_jacobian<
    T: AutodiffReal,
    H: Measurement<N, M>,
    const N: usize,
    const M: usize,
>(
    measurement: &H,
    x: &SVector<T, N>,
) -> (SVector<T, M>, SMatrix<T, M, N>) {
    jacobian(|xd| measurement.predict(&xd), x)
}

/// Central finite-difference Jacobian, `(f(x + h e_j) − f(x − h e_j)) / 2h`, with a per-state
/// step `h_j = step · max(1, |x_j|)`. Truncation error is `O(h²)`, round-off `O(ε/h)`:
/// `step ≈ ε^{1/3}` (about 6e-6 in f64) balances the two.
pub fn central_difference<const N: usize, const M: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, M>,
    x: &SVector<f64, N>,
    step: f64,
) -> SMatrix<f64, M, N> {
    let mut jac = SMatrix::<f64, M, N>::zeros();
    for j in 0..N {
        let h = step * x[j].abs().max(1.0);
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += h;
        xm[j] -= h;
        let d = (f(&xp) - f(&xm)) / (2.0 * h);
        jac.set_column(j, &d);
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scalar;
    use nalgebra::{Matrix2, Vector2};

    /// A pendulum step (explicit Euler), a nonlinear process with a known Jacobian.
    struct Pendulum {
        g_over_l: f64,
    }
    impl Process<2, 0> for Pendulum {
        fn transition<S: Scalar>(
            &self,
            x: &SVector<S, 2>,
            _u: &SVector<f64, 0>,
            dt: f64,
        ) -> SVector<S, 2> {
            let dt = S::from_f64(dt);
            let k = S::from_f64(self.g_over_l);
            Vector2::new(x[0] + dt * x[1], x[1] - dt * k * x[0].sin())
        }
        fn process_noise(
            &self,
            _x: &SVector<f64, 2>,
            _u: &SVector<f64, 0>,
            dt: f64,
        ) -> SMatrix<f64, 2, 2> {
            Matrix2::new(0.0, 0.0, 0.0, 1e-4 * dt)
        }
    }

    #[test]
    fn dual_jacobian_is_exact_and_matches_finite_differences() {
        let p = Pendulum { g_over_l: 9.81 };
        let x = Vector2::new(0.4, -0.2);
        let dt = 0.01;
        let (fx, phi) = process_jacobian(&p, &x, &SVector::<f64, 0>::zeros(), dt);
        let exact = Matrix2::new(1.0, dt, -dt * 9.81 * 0.4f64.cos(), 1.0);
        assert!((phi - exact).norm() < 1e-15);
        assert!((fx - p.transition(&x, &SVector::<f64, 0>::zeros(), dt)).norm() < 1e-15);
        let fd = central_difference(
            |x| p.transition(x, &SVector::<f64, 0>::zeros(), dt),
            &x,
            6e-6,
        );
        assert!((fd - exact).norm() < 1e-9);
        // f32 through the same model
        let (_, phi32) = process_jacobian(
            &p,
            &Vector2::new(0.4f32, -0.2),
            &SVector::<f64, 0>::zeros(),
            dt,
        );
        assert!((phi32.cast::<f64>() - exact).norm() < 1e-6);
    }
}
