//! [`Sym`], the symbolic scalar: a `Copy` handle into the current [`Scope`](crate::Scope)'s
//! arena that implements [`estimation_core::Scalar`], so generic model code runs on it
//! unchanged and leaves its expression graph behind.

use crate::expr::{self, Func, Id, InputInfo};
use estimation_core::Scalar;
use num_traits::{One, Zero};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A symbolic scalar: a node of the expression graph of the current scope.
///
/// Two `Sym`s are equal when they are the same node, which, by hash-consing, means the same
/// expression after simplification.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Sym(pub(crate) Id);

impl Sym {
    /// A new input symbol of the current scope.
    pub fn input(
        text: impl Into<String>,
        latex: impl Into<String>,
        rust: impl Into<String>,
        nominal: f64,
    ) -> Self {
        let info = InputInfo {
            text: text.into(),
            latex: latex.into(),
            rust: rust.into(),
            nominal,
        };
        Sym(expr::with(|a| a.new_input(info)))
    }

    /// Binds a context value to this symbol: from now on (in the current scope)
    /// `Scalar::from_f64(value)` returns `self` instead of the constant `value`.
    ///
    /// This is how model code that holds its linearization context as `f64` (an aid's INS
    /// attitude, lever arm, …) and lifts it with `S::from_f64` is traced with that context
    /// symbolic, unchanged: the generator builds the model with distinctive nominal values
    /// and binds each one to an input symbol. A context quantity the model derives in `f64`
    /// before lifting it (the earth rate of the INS latitude) is bound to the symbolic
    /// expression of the same derivation. Values the model also uses as literal constants
    /// would be captured too, so small integers and halves are refused, as are non-finite
    /// values and values already bound to another symbol.
    pub fn bind(self, value: f64) -> Result<(), BindError> {
        let trivial = value.is_finite() && (value * 2.0).fract() == 0.0 && value.abs() <= 8.0;
        if !value.is_finite() || trivial {
            return Err(BindError::Trivial(value));
        }
        expr::with(|a| match a.bindings.get(&value.to_bits()) {
            Some(&id) if id != self.0 => Err(BindError::Taken(value)),
            _ => {
                a.bindings.insert(value.to_bits(), self.0);
                Ok(())
            }
        })
    }

    /// The node handle.
    pub fn id(self) -> Id {
        self.0
    }

    /// The constant value, if this is a constant node.
    pub fn as_constant(self) -> Option<f64> {
        expr::with(|a| a.constant(self.0))
    }

    /// `true` for the constant `0` (a structural zero).
    pub fn is_structural_zero(self) -> bool {
        self.as_constant() == Some(0.0)
    }

    fn call(self, f: Func) -> Self {
        Sym(expr::with(|a| a.call(f, self.0)))
    }
}

/// Why a context value cannot be bound ([`Sym::bind`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum BindError {
    /// Non-finite, or a value model code uses as a literal (a small integer or half).
    #[error("context value {0} cannot be told from a model constant: pick another nominal value")]
    Trivial(f64),
    /// The value is already bound to another symbol.
    #[error(
        "context value {0} is already bound to another symbol: nominal values must be distinct"
    )]
    Taken(f64),
}

macro_rules! binary {
    ($tr:ident, $m:ident, $atr:ident, $am:ident, $build:ident) => {
        impl $tr for Sym {
            type Output = Sym;
            fn $m(self, rhs: Sym) -> Sym {
                Sym(expr::with(|a| a.$build(self.0, rhs.0)))
            }
        }
        impl $atr for Sym {
            fn $am(&mut self, rhs: Sym) {
                *self = $tr::$m(*self, rhs);
            }
        }
    };
}
binary!(Add, add, AddAssign, add_assign, add);
binary!(Sub, sub, SubAssign, sub_assign, sub);
binary!(Mul, mul, MulAssign, mul_assign, mul);
binary!(Div, div, DivAssign, div_assign, div);

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym(expr::with(|a| a.neg(self.0)))
    }
}

impl Zero for Sym {
    fn zero() -> Self {
        Sym::from_f64(0.0)
    }
    fn is_zero(&self) -> bool {
        self.is_structural_zero()
    }
}

impl One for Sym {
    fn one() -> Self {
        Sym::from_f64(1.0)
    }
}

impl Scalar for Sym {
    /// The constant `value`, or the symbol bound to it ([`Sym::bind`]).
    fn from_f64(value: f64) -> Self {
        Sym(expr::with(|a| match a.bindings.get(&value.to_bits()) {
            Some(&id) => id,
            None => a.constant_node(value),
        }))
    }
    /// The value at the nominal inputs. Reading the value of a non-constant node fixes a
    /// branch of the model at tracing time; the scope counts these
    /// ([`Derivation::branches`](crate::Derivation::branches)).
    fn value(&self) -> f64 {
        expr::with(|a| {
            if a.constant(self.0).is_none() {
                a.branches += 1;
            }
            a.value(self.0)
        })
    }
    fn sin(self) -> Self {
        self.call(Func::Sin)
    }
    fn cos(self) -> Self {
        self.call(Func::Cos)
    }
    fn tan(self) -> Self {
        self.call(Func::Tan)
    }
    fn asin(self) -> Self {
        self.call(Func::Asin)
    }
    fn acos(self) -> Self {
        self.call(Func::Acos)
    }
    fn atan(self) -> Self {
        self.call(Func::Atan)
    }
    fn atan2(self, x: Self) -> Self {
        Sym(expr::with(|a| a.atan2(self.0, x.0)))
    }
    fn sqrt(self) -> Self {
        self.call(Func::Sqrt)
    }
    fn exp(self) -> Self {
        self.call(Func::Exp)
    }
    fn ln(self) -> Self {
        self.call(Func::Ln)
    }
    fn powi(self, n: i32) -> Self {
        Sym(expr::with(|a| a.powi(self.0, n)))
    }
    fn abs(self) -> Self {
        self.call(Func::Abs)
    }
}
