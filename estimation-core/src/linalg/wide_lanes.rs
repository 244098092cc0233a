//! Explicit 512-bit vectors of `f64` for one block of 8 rows of one column: the MWGS step
//! `x = w + c w_p`, `a += x (d x_t)` of the UD time update's sweep, and the product
//! `a += x b` of its tile products, `Φ U` and the report's `S` (`ud::mwgs`, `ud::innovation`).
//!
//! The build's own vectorizer keeps to 256-bit vectors on CPUs whose tuning prefers them, also
//! in the AVX-512 clone; these use `zmm` registers there. They compute lane by lane the
//! operations of the scalar code: a fused multiply-add when the build's arithmetic is fused
//! ([`FMA_STATIC`]), else a multiply then an add: the same bits (tested below).
//!
//! Safe by construction: an [`Avx512`] value exists only after the run-time check that the
//! CPU has AVX-512F, and every intrinsic is reached only through a method that takes one.
//! Generic code reaches these methods through [`mgs_step`](super::wide::mgs_step) and
//! [`axpy8`](super::wide::axpy8), which take them when the generic float is `f64`.

#[cfg(target_arch = "x86_64")]
use super::tiled::FMA_STATIC;
use super::wide::Avx512;

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// `x = w + c · w[pl]` (stored into `w`), `a += x · (dk · x[tl])`, for 8 lanes
    /// (`pl`, `tl` < 8).
    #[inline(always)]
    pub(crate) fn fused8(
        self,
        w: &mut [f64; 8],
        c: &[f64; 8],
        (pl, tl): (usize, usize),
        dk: f64,
        a: &mut [f64; 8],
    ) {
        let p = w[pl];
        // SAFETY: `self` exists only on a CPU with AVX-512F (`detect`); the references give
        // valid memory for 8 lanes each (unaligned access); `tl & 7` indexes a lane.
        unsafe { fused8_avx512(w, c, p, tl & 7, dk, a) }
    }

    /// `a += x · b` for 8 lanes.
    #[inline(always)]
    pub(crate) fn axpy8(self, a: &mut [f64; 8], x: &[f64; 8], b: f64) {
        // SAFETY: as in `fused8`
        unsafe { axpy8_avx512(a, x, b) }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn axpy8_avx512(a: &mut [f64; 8], x: &[f64; 8], b: f64) {
    use std::arch::x86_64::{
        _mm512_add_pd, _mm512_fmadd_pd, _mm512_loadu_pd, _mm512_mul_pd, _mm512_set1_pd,
        _mm512_storeu_pd,
    };
    // SAFETY: the pointers come from references to 8 f64 each (unaligned access)
    unsafe {
        let (av, xv, bv) = (
            _mm512_loadu_pd(a.as_ptr()),
            _mm512_loadu_pd(x.as_ptr()),
            _mm512_set1_pd(b),
        );
        let r = if FMA_STATIC {
            _mm512_fmadd_pd(xv, bv, av)
        } else {
            _mm512_add_pd(_mm512_mul_pd(xv, bv), av)
        };
        _mm512_storeu_pd(a.as_mut_ptr(), r);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn fused8_avx512(
    w: &mut [f64; 8],
    c: &[f64; 8],
    p: f64,
    tl: usize,
    dk: f64,
    a: &mut [f64; 8],
) {
    use std::arch::x86_64::{
        _mm512_add_pd, _mm512_fmadd_pd, _mm512_loadu_pd, _mm512_mul_pd, _mm512_permutexvar_pd,
        _mm512_set1_epi64, _mm512_set1_pd, _mm512_storeu_pd,
    };
    // SAFETY: the pointers come from references to 8 f64 each (unaligned access)
    unsafe {
        let (wv, cv, av) = (
            _mm512_loadu_pd(w.as_ptr()),
            _mm512_loadu_pd(c.as_ptr()),
            _mm512_loadu_pd(a.as_ptr()),
        );
        let pv = _mm512_set1_pd(p);
        let x = if FMA_STATIC {
            _mm512_fmadd_pd(cv, pv, wv)
        } else {
            _mm512_add_pd(_mm512_mul_pd(cv, pv), wv)
        };
        _mm512_storeu_pd(w.as_mut_ptr(), x);
        // dk · x[tl] in every lane (lane tl broadcast, then one product: the scalar's)
        let s = _mm512_mul_pd(
            _mm512_permutexvar_pd(_mm512_set1_epi64(tl as i64), x),
            _mm512_set1_pd(dk),
        );
        let acc = if FMA_STATIC {
            _mm512_fmadd_pd(x, s, av)
        } else {
            _mm512_add_pd(_mm512_mul_pd(x, s), av)
        };
        _mm512_storeu_pd(a.as_mut_ptr(), acc);
    }
}

/// No wide path off x86-64 (`Avx512` has no values there).
#[cfg(not(target_arch = "x86_64"))]
impl Avx512 {
    #[inline(always)]
    pub(crate) fn fused8(
        self,
        _: &mut [f64; 8],
        _: &[f64; 8],
        _: (usize, usize),
        _: f64,
        _: &mut [f64; 8],
    ) {
        match self {}
    }

    #[inline(always)]
    pub(crate) fn axpy8(self, _: &mut [f64; 8], _: &[f64; 8], _: f64) {
        match self {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::kernels::mul_add;
    use crate::random::SplitMix64;

    #[test]
    fn the_wide_update_gives_the_bits_of_the_scalar_update() {
        let Some(wide) = Avx512::detect() else {
            // (a CPU without AVX-512F never takes the wide path)
            return;
        };
        let mut rng = SplitMix64::new(99);
        for _ in 0..200 {
            let mut v = || rng.uniform() * 10.0 - 5.0;
            let (mut w, c, mut a) = (
                std::array::from_fn(|_| v()),
                std::array::from_fn(|_| v()),
                std::array::from_fn(|_| v()),
            );
            let dk = v();
            let (pl, tl) = (rng.next_u64() as usize % 8, rng.next_u64() as usize % 8);
            let (mut w2, mut a2): ([f64; 8], [f64; 8]) = (w, a);
            let p = w2[pl];
            for l in 0..8 {
                w2[l] = mul_add(c[l], p, w2[l]);
            }
            let s = dk * w2[tl];
            for l in 0..8 {
                a2[l] = mul_add(w2[l], s, a2[l]);
            }
            wide.fused8(&mut w, &c, (pl, tl), dk, &mut a);
            assert_eq!(w.map(f64::to_bits), w2.map(f64::to_bits));
            assert_eq!(a.map(f64::to_bits), a2.map(f64::to_bits));
            // a += c · p
            let mut a3 = a;
            wide.axpy8(&mut a, &c, p);
            for l in 0..8 {
                a3[l] = mul_add(c[l], p, a3[l]);
            }
            assert_eq!(a.map(f64::to_bits), a3.map(f64::to_bits));
        }
    }
}
