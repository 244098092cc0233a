//! `Dd`, a double-double real (about 32 significant digits, unit round-off 2⁻¹⁰⁶ ≈ 1.2e-32):
//! a scalar type of the user's own, written outside `estimation-core`, that runs every filter
//! of the crate through the open [`Real`] trait.
//!
//! The arithmetic is the `twofloat` crate's (Dekker's and Knuth's error-free transformations);
//! this file only wraps it in the number traits that nalgebra's `RealField` asks for. Those are
//! what any user's scalar must provide: arithmetic, comparisons, the elementary functions,
//! constants, conversions from `f32`/`f64`, and the one-lane SIMD view.

use estimation_core::Real;
use nalgebra::{ComplexField, Field, RealField, SimdValue};
use simba::scalar::SubsetOf;
use std::fmt;
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};
use twofloat::TwoFloat;

/// A double-double real.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Dd(pub TwoFloat);

impl fmt::Display for Dd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:e} + {:e}", self.0.hi(), self.0.lo())
    }
}

macro_rules! binary_ops {
    ($($tr:ident $f:ident $tra:ident $fa:ident),*) => {$(
        impl $tr for Dd {
            type Output = Dd;
            #[inline]
            fn $f(self, rhs: Dd) -> Dd {
                Dd($tr::$f(self.0, rhs.0))
            }
        }
        impl $tra for Dd {
            #[inline]
            fn $fa(&mut self, rhs: Dd) {
                *self = $tr::$f(*self, rhs);
            }
        }
    )*};
}
binary_ops!(Add add AddAssign add_assign, Sub sub SubAssign sub_assign, Mul mul MulAssign mul_assign,
    Rem rem RemAssign rem_assign);

/// Long division to double-double precision (Bailey's `dd_real` accurate division): three
/// quotient digits `q1 + q2 + q3`, each from the remainder of the last. `twofloat`'s own
/// division forms its first residual `1 − b·(1/b)` without a fused multiply-add and is
/// accurate to about 1e-17 only (`1/3 · 3 − 1 = −5.6e-17`), which would make this scalar no
/// better than `f64` in the gain of a filter.
impl Div for Dd {
    type Output = Dd;
    #[inline]
    fn div(self, rhs: Dd) -> Dd {
        let (a, b) = (self.0, rhs.0);
        let q1 = a.hi() / b.hi();
        let r = a - b * q1;
        let q2 = r.hi() / b.hi();
        let r = r - b * q2;
        let q3 = r.hi() / b.hi();
        Dd(TwoFloat::new_add(q1, q2) + q3)
    }
}

impl DivAssign for Dd {
    #[inline]
    fn div_assign(&mut self, rhs: Dd) {
        *self = *self / rhs;
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd(-self.0)
    }
}

impl num_traits::Zero for Dd {
    fn zero() -> Self {
        Dd(TwoFloat::from(0.0))
    }
    fn is_zero(&self) -> bool {
        self.0.hi() == 0.0
    }
}

impl num_traits::One for Dd {
    fn one() -> Self {
        Dd(TwoFloat::from(1.0))
    }
}

impl num_traits::Num for Dd {
    type FromStrRadixErr = <TwoFloat as num_traits::Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        <TwoFloat as num_traits::Num>::from_str_radix(s, radix).map(Dd)
    }
}

impl num_traits::Signed for Dd {
    fn abs(&self) -> Self {
        Dd(self.0.abs())
    }
    fn abs_sub(&self, other: &Self) -> Self {
        if self > other {
            *self - *other
        } else {
            Dd::of(0.0)
        }
    }
    fn signum(&self) -> Self {
        Dd(self.0.signum())
    }
    fn is_positive(&self) -> bool {
        self.0.hi() > 0.0
    }
    fn is_negative(&self) -> bool {
        self.0.hi() < 0.0
    }
}

impl num_traits::FromPrimitive for Dd {
    fn from_i64(n: i64) -> Option<Self> {
        <TwoFloat as num_traits::FromPrimitive>::from_i64(n).map(Dd)
    }
    fn from_u64(n: u64) -> Option<Self> {
        <TwoFloat as num_traits::FromPrimitive>::from_u64(n).map(Dd)
    }
    fn from_f64(n: f64) -> Option<Self> {
        Some(Dd(TwoFloat::from(n)))
    }
}

impl approx::AbsDiffEq for Dd {
    type Epsilon = Dd;
    fn default_epsilon() -> Dd {
        Dd(TwoFloat::EPSILON)
    }
    fn abs_diff_eq(&self, other: &Dd, epsilon: Dd) -> bool {
        (*self - *other).0.abs() <= epsilon.0
    }
}

impl approx::RelativeEq for Dd {
    fn default_max_relative() -> Dd {
        Dd(TwoFloat::EPSILON)
    }
    fn relative_eq(&self, other: &Dd, epsilon: Dd, max_relative: Dd) -> bool {
        let diff = (*self - *other).0.abs();
        diff <= epsilon.0 || diff <= self.0.abs().max(other.0.abs()) * max_relative.0
    }
}

impl approx::UlpsEq for Dd {
    fn default_max_ulps() -> u32 {
        4
    }
    fn ulps_eq(&self, other: &Dd, epsilon: Dd, max_ulps: u32) -> bool {
        approx::RelativeEq::relative_eq(
            self,
            other,
            epsilon,
            Dd(TwoFloat::EPSILON * f64::from(max_ulps)),
        )
    }
}

impl SimdValue for Dd {
    const LANES: usize = 1;
    type Element = Dd;
    type SimdBool = bool;
    fn splat(val: Dd) -> Dd {
        val
    }
    fn extract(&self, _: usize) -> Dd {
        *self
    }
    unsafe fn extract_unchecked(&self, _: usize) -> Dd {
        *self
    }
    fn replace(&mut self, _: usize, val: Dd) {
        *self = val;
    }
    unsafe fn replace_unchecked(&mut self, _: usize, val: Dd) {
        *self = val;
    }
    fn select(self, cond: bool, other: Dd) -> Dd {
        if cond { self } else { other }
    }
}

impl Field for Dd {}

impl SubsetOf<Dd> for Dd {
    fn to_superset(&self) -> Dd {
        *self
    }
    fn from_superset_unchecked(element: &Dd) -> Dd {
        *element
    }
    fn is_in_subset(_: &Dd) -> bool {
        true
    }
}

macro_rules! float_subset {
    ($($t:ty),*) => {$(
        impl SubsetOf<Dd> for $t {
            fn to_superset(&self) -> Dd {
                Dd(TwoFloat::from(f64::from(*self)))
            }
            fn from_superset_unchecked(element: &Dd) -> $t {
                element.0.hi() as $t
            }
            fn is_in_subset(element: &Dd) -> bool {
                element.0.lo() == 0.0 && element.0.hi() as $t as f64 == element.0.hi()
            }
        }
    )*};
}
float_subset!(f32, f64);

/// Forwards unary functions to `twofloat`.
macro_rules! forward {
    ($($f:ident),*) => {$(
        #[inline]
        fn $f(self) -> Self {
            Dd(self.0.$f())
        }
    )*};
}

impl ComplexField for Dd {
    type RealField = Dd;
    fn from_real(re: Dd) -> Dd {
        re
    }
    fn real(self) -> Dd {
        self
    }
    fn imaginary(self) -> Dd {
        Dd::of(0.0)
    }
    fn modulus(self) -> Dd {
        Dd(self.0.abs())
    }
    fn modulus_squared(self) -> Dd {
        self * self
    }
    fn argument(self) -> Dd {
        if self.0.hi() >= 0.0 {
            Dd::of(0.0)
        } else {
            Dd(twofloat::consts::PI)
        }
    }
    fn norm1(self) -> Dd {
        Dd(self.0.abs())
    }
    fn scale(self, factor: Dd) -> Dd {
        self * factor
    }
    fn unscale(self, factor: Dd) -> Dd {
        self / factor
    }
    fn mul_add(self, a: Dd, b: Dd) -> Dd {
        self * a + b
    }
    fn abs(self) -> Dd {
        Dd(self.0.abs())
    }
    fn hypot(self, other: Dd) -> Dd {
        Dd(self.0.hypot(other.0))
    }
    fn conjugate(self) -> Dd {
        self
    }
    fn sin_cos(self) -> (Dd, Dd) {
        let (s, c) = self.0.sin_cos();
        (Dd(s), Dd(c))
    }
    fn log(self, base: Dd) -> Dd {
        Dd(self.0.log(base.0))
    }
    fn powi(self, n: i32) -> Dd {
        Dd(self.0.powi(n))
    }
    fn powf(self, n: Dd) -> Dd {
        Dd(self.0.powf(n.0))
    }
    fn powc(self, n: Dd) -> Dd {
        Dd(self.0.powf(n.0))
    }
    fn is_finite(&self) -> bool {
        self.0.hi().is_finite() && self.0.lo().is_finite()
    }
    fn try_sqrt(self) -> Option<Dd> {
        (self.0.hi() >= 0.0).then(|| Dd(self.0.sqrt()))
    }
    fn recip(self) -> Dd {
        Dd::of(1.0) / self
    }
    forward!(
        floor, ceil, round, trunc, fract, sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, asinh,
        acosh, atanh, log2, log10, ln, ln_1p, sqrt, exp, exp2, exp_m1, cbrt
    );
}

/// Constants of `twofloat`, to double-double precision.
macro_rules! constants {
    ($($f:ident = $c:ident),*) => {$(
        fn $f() -> Dd {
            Dd(twofloat::consts::$c)
        }
    )*};
}

impl RealField for Dd {
    fn is_sign_positive(&self) -> bool {
        self.0.is_sign_positive()
    }
    fn is_sign_negative(&self) -> bool {
        self.0.is_sign_negative()
    }
    fn copysign(self, sign: Dd) -> Dd {
        Dd(self.0.copysign(&sign.0))
    }
    fn max(self, other: Dd) -> Dd {
        Dd(self.0.max(other.0))
    }
    fn min(self, other: Dd) -> Dd {
        Dd(self.0.min(other.0))
    }
    fn clamp(self, min: Dd, max: Dd) -> Dd {
        RealField::max(RealField::min(self, max), min)
    }
    fn atan2(self, other: Dd) -> Dd {
        Dd(self.0.atan2(other.0))
    }
    fn min_value() -> Option<Dd> {
        Some(Dd(TwoFloat::MIN))
    }
    fn max_value() -> Option<Dd> {
        Some(Dd(TwoFloat::MAX))
    }
    fn two_pi() -> Dd {
        Dd(twofloat::consts::TAU)
    }
    constants!(
        pi = PI,
        frac_pi_2 = FRAC_PI_2,
        frac_pi_3 = FRAC_PI_3,
        frac_pi_4 = FRAC_PI_4,
        frac_pi_6 = FRAC_PI_6,
        frac_pi_8 = FRAC_PI_8,
        frac_1_pi = FRAC_1_PI,
        frac_2_pi = FRAC_2_PI,
        frac_2_sqrt_pi = FRAC_2_SQRT_PI,
        e = E,
        log2_e = LOG2_E,
        log10_e = LOG10_E,
        ln_2 = LN_2,
        ln_10 = LN_10
    );
}

impl Real for Dd {
    fn of(value: f64) -> Dd {
        Dd(TwoFloat::from(value))
    }
    fn to_f64_lossless(self) -> f64 {
        self.0.hi() + self.0.lo()
    }
    fn unit_roundoff() -> Dd {
        // 2⁻¹⁰⁶: two 53-bit significands
        Dd(TwoFloat::from(2f64.powi(-106)))
    }
    const NAME: &'static str = "double-double";
}
