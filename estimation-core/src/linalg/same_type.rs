//! Views of a generic float as the concrete `f32` or `f64` that it is: how code generic over
//! [`Real`](crate::Real) reaches the fast kernels without a bound on them.
//!
//! The fast kernels exist for `f32` and `f64` only; [`Real`](crate::Real) is open to any
//! type (a double-double, an interval type). Instead of a supertrait that every scalar would
//! have to implement, the boundary asks "is `T` the type `U`?" ([`TypeId`]) and, when it is,
//! looks at the same memory as `U`. After monomorphization the question is a constant, so the
//! branch not taken is removed and the view costs nothing.

use std::any::{Any, TypeId};

/// Whether `T` and `U` are the same type.
#[inline(always)]
pub(crate) fn is<T: 'static, U: 'static>() -> bool {
    TypeId::of::<T>() == TypeId::of::<U>()
}

/// `s` as a slice of `U`, when `T` is `U`.
#[inline(always)]
pub(crate) fn slice<T: 'static, U: 'static>(s: &[T]) -> Option<&[U]> {
    // SAFETY: `T` and `U` are the same type (checked just before), so the pointer, length,
    // alignment and lifetime of `s` describe a valid `[U]`
    is::<T, U>().then(|| unsafe { &*(s as *const [T] as *const [U]) })
}

/// `s` as a mutable slice of `U`, when `T` is `U`.
#[inline(always)]
pub(crate) fn slice_mut<T: 'static, U: 'static>(s: &mut [T]) -> Option<&mut [U]> {
    if is::<T, U>() {
        // SAFETY: as in `slice`; the borrow of `s` is moved into the result
        Some(unsafe { &mut *(s as *mut [T] as *mut [U]) })
    } else {
        None
    }
}

/// `x` as an array of `U`, when `T` is `U`: for the innermost kernels, where the type test
/// must fold to a constant at every optimization level.
#[inline(always)]
pub(crate) fn array<T: 'static, U: 'static, const L: usize>(x: &[T; L]) -> Option<&[U; L]> {
    // SAFETY: `T` and `U` are the same type, so `[T; L]` and `[U; L]` are too
    is::<T, U>().then(|| unsafe { &*(x as *const [T; L] as *const [U; L]) })
}

/// `x` as a mutable array of `U`, when `T` is `U`.
#[inline(always)]
pub(crate) fn array_mut<T: 'static, U: 'static, const L: usize>(
    x: &mut [T; L],
) -> Option<&mut [U; L]> {
    if is::<T, U>() {
        // SAFETY: as in `array`; the borrow of `x` is moved into the result
        Some(unsafe { &mut *(x as *mut [T; L] as *mut [U; L]) })
    } else {
        None
    }
}

/// `x` as a `U`, when `T` is `U`.
#[inline(always)]
pub(crate) fn value<T: Copy + 'static, U: Copy + 'static>(x: T) -> Option<U> {
    // SAFETY: `T` and `U` are the same type
    is::<T, U>().then(|| unsafe { *(&x as *const T as *const U) })
}

/// `x` as a `&B` when `A` is `B` (a matrix of `T` as a matrix of `f64`, say).
#[inline(always)]
pub(crate) fn view<A: 'static, B: 'static>(x: &A) -> Option<&B> {
    (x as &dyn Any).downcast_ref()
}

/// `x` as a `&mut B` when `A` is `B`.
#[inline(always)]
pub(crate) fn view_mut<A: 'static, B: 'static>(x: &mut A) -> Option<&mut B> {
    (x as &mut dyn Any).downcast_mut()
}

/// `x` as an `A` when `B` is `A`: the way back from a fast kernel's concrete result.
#[inline(always)]
pub(crate) fn back<A: 'static, B: 'static>(x: B) -> Option<A> {
    let mut slot = Some(x);
    view_mut::<Option<B>, Option<A>>(&mut slot).and_then(Option::take)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_only_the_same_type() {
        let mut a = [1.0f64, 2.0];
        assert_eq!(slice::<f64, f64>(&a), Some(&[1.0, 2.0][..]));
        assert!(slice::<f64, f32>(&a).is_none());
        if let Some(s) = slice_mut::<f64, f64>(&mut a) {
            s[0] = 3.0;
        }
        assert_eq!(a[0], 3.0);
        assert!(slice_mut::<f64, f32>(&mut a).is_none());
        assert_eq!(view::<f64, f64>(&2.0), Some(&2.0));
        assert!(view::<f64, f32>(&2.0).is_none());
        assert_eq!(back::<f64, f64>(4.0), Some(4.0));
        assert_eq!(value::<f64, f64>(4.0), Some(4.0));
        assert_eq!(value::<f64, f32>(4.0), None);
        let mut b = [1.0f64; 8];
        assert!(array::<f64, f32, 8>(&b).is_none());
        if let Some(v) = array_mut::<f64, f64, 8>(&mut b) {
            v[7] = 2.0;
        }
        assert_eq!(array::<f64, f64, 8>(&b).map(|v| v[7]), Some(2.0));
        assert_eq!(back::<f32, f64>(4.0), None);
    }
}
