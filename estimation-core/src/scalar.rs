//! The two number traits: [`Scalar`] for model code, [`Real`] for filters.
//!
//! Model code (a process `f(x, u, dt)`, a measurement `h(x)`) is written once against
//! [`Scalar`]: arithmetic, the elementary functions and a primal [`value`](Scalar::value)
//! for branching. `f32`, `f64` and num-dual's dual numbers implement it here; the `codegen`
//! crate's symbolic scalar implements it there. The trait deliberately asks for nothing that
//! a symbol cannot provide (no ordering, no linear algebra).
//!
//! Filters use [`Real`] (`f32` or `f64`): nalgebra's `RealField` plus conversions. The two
//! traits are kept apart on purpose: both define `sqrt`, `sin`, …, and a type parameter
//! bounded by both would make every such call ambiguous.

use nalgebra::{
    ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Const, RealField,
};
use num_dual::{Dual, DualNum, DualNumFloat, DualVec, HyperDual};
use num_traits::{One, Zero};
use std::fmt::Debug;
use std::ops::Neg;

/// The scalar of model code: everything a navigation model needs, nothing a symbolic or
/// dual number cannot provide.
///
/// Matrices of a `Scalar` multiply and add with nalgebra's operators, so model code reads
/// like the equations (`c_b_l * f_b`). Constants enter through [`from_f64`](Scalar::from_f64).
pub trait Scalar:
    nalgebra::Scalar
    + Copy
    + Debug
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
{
    /// A constant.
    fn from_f64(value: f64) -> Self;
    /// The primal (real) value, for branching and reporting; derivatives are dropped.
    fn value(&self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Tangent.
    fn tan(self) -> Self;
    /// Arc sine.
    fn asin(self) -> Self;
    /// Arc cosine.
    fn acos(self) -> Self;
    /// Arc tangent.
    fn atan(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Absolute value (the derivative at 0 is taken as that of the positive branch).
    fn abs(self) -> Self;
    /// `self * self`.
    fn squared(self) -> Self {
        self * self
    }
}

macro_rules! impl_scalar_float {
    ($t:ty) => {
        impl Scalar for $t {
            #[inline]
            fn from_f64(value: f64) -> Self {
                value as $t
            }
            #[inline]
            fn value(&self) -> f64 {
                *self as f64
            }
            #[inline]
            fn sin(self) -> Self {
                <$t>::sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                <$t>::cos(self)
            }
            #[inline]
            fn tan(self) -> Self {
                <$t>::tan(self)
            }
            #[inline]
            fn asin(self) -> Self {
                <$t>::asin(self)
            }
            #[inline]
            fn acos(self) -> Self {
                <$t>::acos(self)
            }
            #[inline]
            fn atan(self) -> Self {
                <$t>::atan(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                <$t>::atan2(self, x)
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline]
            fn powi(self, n: i32) -> Self {
                <$t>::powi(self, n)
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
        }
    };
}
impl_scalar_float!(f32);
impl_scalar_float!(f64);

macro_rules! impl_scalar_dual {
    ([$($gen:tt)*] $t:ty) => {
        impl<$($gen)*> Scalar for $t {
            #[inline]
            fn from_f64(value: f64) -> Self {
                <$t as From<F>>::from(num_traits::cast::<f64, F>(value).unwrap_or_else(<F as num_traits::Float>::nan))
            }
            #[inline]
            fn value(&self) -> f64 {
                num_traits::ToPrimitive::to_f64(&self.re).unwrap_or(f64::NAN)
            }
            #[inline]
            fn sin(self) -> Self {
                DualNum::sin(&self)
            }
            #[inline]
            fn cos(self) -> Self {
                DualNum::cos(&self)
            }
            #[inline]
            fn tan(self) -> Self {
                DualNum::tan(&self)
            }
            #[inline]
            fn asin(self) -> Self {
                DualNum::asin(&self)
            }
            #[inline]
            fn acos(self) -> Self {
                DualNum::acos(&self)
            }
            #[inline]
            fn atan(self) -> Self {
                DualNum::atan(&self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                DualNum::atan2(&self, x)
            }
            #[inline]
            fn sqrt(self) -> Self {
                DualNum::sqrt(&self)
            }
            #[inline]
            fn exp(self) -> Self {
                DualNum::exp(&self)
            }
            #[inline]
            fn ln(self) -> Self {
                DualNum::ln(&self)
            }
            #[inline]
            fn powi(self, n: i32) -> Self {
                DualNum::powi(&self, n)
            }
            #[inline]
            fn abs(self) -> Self {
                if self.re < <F as num_traits::Zero>::zero() { -self } else { self }
            }
        }
    };
}
impl_scalar_dual!([F: DualNumFloat + DualNum<Primitive = F> + nalgebra::Scalar + Copy] Dual<F>);
impl_scalar_dual!([F: DualNumFloat + DualNum<Primitive = F> + nalgebra::Scalar + Copy, const N: usize] DualVec<F, Const<N>>);
impl_scalar_dual!([F: DualNumFloat + DualNum<Primitive = F> + nalgebra::Scalar + Copy] HyperDual<F>);

/// The float type of a filter: `f32`, `f64`, or a type of the user's own.
///
/// `Real` is nalgebra's [`RealField`] plus the conversions a filter needs to talk to f64
/// model parameters and reports. It is implemented here for `f32` and `f64`, and open to any
/// other `Copy` real field: a double-double or an interval type runs every filter of this
/// crate (on the plain nalgebra path, [`crate::linalg::steps`]); `f32` and `f64` run the
/// fast kernels behind the same interface.
///
/// ```
/// use estimation_core::Real;
/// fn half<T: Real>(x: T) -> T {
///     x * T::of(0.5)
/// }
/// assert_eq!(half(3.0f64), 1.5);
/// ```
pub trait Real: RealField + Copy {
    /// Converts from `f64` (rounding for `f32`).
    fn of(value: f64) -> Self;
    /// Converts to `f64`.
    fn to_f64_lossless(self) -> f64;
    /// Unit round-off: the largest `ε` with `1 + ε = 1` in this precision (half the
    /// machine epsilon).
    fn unit_roundoff() -> Self;
    /// Short name for reports ("f32", "f64").
    const NAME: &'static str;
}

impl Real for f64 {
    #[inline]
    fn of(value: f64) -> Self {
        value
    }
    #[inline]
    fn to_f64_lossless(self) -> f64 {
        self
    }
    #[inline]
    fn unit_roundoff() -> Self {
        f64::EPSILON / 2.0
    }
    const NAME: &'static str = "f64";
}

impl Real for f32 {
    #[inline]
    fn of(value: f64) -> Self {
        value as f32
    }
    #[inline]
    fn to_f64_lossless(self) -> f64 {
        self as f64
    }
    #[inline]
    fn unit_roundoff() -> Self {
        f32::EPSILON / 2.0
    }
    const NAME: &'static str = "f32";
}

/// A filter float that num-dual can differentiate through (`f32`, `f64`): the bound of the
/// automatic-differentiation Jacobians.
pub trait AutodiffReal: Real + DualNumFloat + DualNum<Primitive = Self> {}
impl<T: Real + DualNumFloat + DualNum<Primitive = T>> AutodiffReal for T {}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualSVec64;

    fn model<S: Scalar>(x: S, y: S) -> S {
        x.sin() * y + S::from_f64(2.0) * x.atan2(y) - (x * y).sqrt().ln()
    }

    #[test]
    fn dual_derivative_matches_closed_form() {
        let (x, y) = (0.7, 1.3);
        let xd = DualSVec64::<2>::from_re(x).derivative(0);
        let yd = DualSVec64::<2>::from_re(y).derivative(1);
        let f = model(xd, yd);
        let eps = f.eps.unwrap_generic(Const::<2>, Const::<1>);
        // d/dx: y cos x + 2 y/(x²+y²) − 1/(2x)
        let dx = y * x.cos() + 2.0 * y / (x * x + y * y) - 0.5 / x;
        // d/dy: sin x − 2 x/(x²+y²) − 1/(2y)
        let dy = x.sin() - 2.0 * x / (x * x + y * y) - 0.5 / y;
        assert!((f.re - model(x, y)).abs() < 1e-15);
        assert!((eps[0] - dx).abs() < 1e-14);
        assert!((eps[1] - dy).abs() < 1e-14);
    }

    #[test]
    fn f32_and_f64_agree() {
        let a = model(0.7f32, 1.3f32) as f64;
        let b = model(0.7f64, 1.3f64);
        assert!((a - b).abs() < 1e-6);
    }
}
