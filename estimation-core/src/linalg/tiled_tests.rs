//! The tiled kernels against the untiled ones (bit for bit: same per-element order) and
//! against their definition (fused or unfused multiply-adds), and the dispatched entry
//! points against the clone the CPU should select. Every size from 1 to 26 rows (whole
//! tiles, overlapping last tiles, short tails, and the untiled fallback) and 1 to 9
//! columns, on matrices from one seeded splitmix64 stream.

use super::dispatch;
use crate::random::SplitMix64;
use nalgebra::{DMatrix, Dyn};

/// The kernels of [`super::tiled`] behind generic wrappers that are never inlined. The
/// kernels are `#[inline(always)]` (so that they compile into each SIMD clone of
/// [`dispatch`]); called directly, every variant under test was inlined into one test
/// function, which then took minutes to compile. Here each variant is one function.
mod tiled {
    use crate::Real;
    use crate::linalg::tiled as kernel;
    pub use kernel::FMA_STATIC;

    #[inline(never)]
    pub fn congruence_plus<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
        out: &mut [T],
        tmp: &mut [T],
        phi: &[T],
        p: &[T],
        q: &[T],
        n: usize,
    ) {
        assert!(
            !WIDE || super::has_avx512f(),
            "the wide tiles need AVX-512F"
        );
        // SAFETY: AVX-512F is present when `WIDE` (asserted above)
        unsafe { kernel::congruence_plus::<T, FMA, WIDE, JB>(out, tmp, phi, p, q, n) }
    }

    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn joseph_stabilized<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
        out: &mut [T],
        m_buf: &mut [T],
        kr: &mut [T],
        w_buf: &mut [T],
        p: &[T],
        k: &[T],
        pht: &[T],
        h: &[T],
        r: &[T],
        n: usize,
        m: usize,
    ) {
        assert!(
            !WIDE || super::has_avx512f(),
            "the wide tiles need AVX-512F"
        );
        // SAFETY: AVX-512F is present when `WIDE` (asserted above)
        unsafe {
            kernel::joseph_stabilized::<T, FMA, WIDE, JB>(
                out, m_buf, kr, w_buf, p, k, pht, h, r, n, m,
            )
        }
    }

    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn gemm_nt<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
        out: &mut [T],
        init: Option<&[T]>,
        a: &[T],
        b: &[T],
        r: usize,
        k: usize,
        c: usize,
    ) {
        assert!(
            !WIDE || super::has_avx512f(),
            "the wide tiles need AVX-512F"
        );
        // SAFETY: AVX-512F is present when `WIDE` (asserted above)
        unsafe { kernel::gemm_nt::<T, FMA, WIDE, JB>(out, init, a, b, r, k, c) }
    }

    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn gemm_nn<T: Real, const FMA: bool, const WIDE: bool, const JB: usize>(
        out: &mut [T],
        init: Option<&[T]>,
        a: &[T],
        b: &[T],
        r: usize,
        k: usize,
        c: usize,
    ) {
        assert!(
            !WIDE || super::has_avx512f(),
            "the wide tiles need AVX-512F"
        );
        // SAFETY: AVX-512F is present when `WIDE` (asserted above)
        unsafe { kernel::gemm_nn::<T, FMA, WIDE, JB>(out, init, a, b, r, k, c) }
    }

    #[inline(never)]
    pub fn right_solve_cholesky<T: Real, const FMA: bool>(
        out: &mut [T],
        b: &[T],
        l: &[T],
        n: usize,
        m: usize,
    ) {
        kernel::right_solve_cholesky::<T, FMA>(out, b, l, n, m)
    }
}

/// The untiled kernels of [`super::kernels`] (the reference), each behind one wrapper that
/// is never inlined, for the same reason: inlined into the two test functions that call
/// them, they added about four minutes to the library's cold unit-test build at opt-level 1
/// (394 s against 162 s). Only `f64` is referenced.
mod reference {
    use crate::linalg::kernels as kernel;

    #[inline(never)]
    pub fn congruence_plus(
        out: &mut [f64],
        tmp: &mut [f64],
        phi: &[f64],
        p: &[f64],
        q: &[f64],
        n: usize,
    ) {
        kernel::congruence_plus(out, tmp, phi, p, q, n)
    }

    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub fn joseph_stabilized(
        out: &mut [f64],
        m_buf: &mut [f64],
        w_buf: &mut [f64],
        p: &[f64],
        k: &[f64],
        pht: &[f64],
        h: &[f64],
        r: &[f64],
        n: usize,
        m: usize,
    ) {
        kernel::joseph_stabilized(out, m_buf, w_buf, p, k, pht, h, r, n, m)
    }

    /// `a bᵀ` (`a` is `r × k`, `b` is `c × k`).
    #[inline(never)]
    pub fn gemm_nt(out: &mut [f64], a: &[f64], b: &[f64], r: usize, k: usize, c: usize) {
        kernel::gemm_nt_acc(out, None, 1.0, a, b, r, k, c)
    }

    /// `out += a b` (`a` is `r × k`, `b` is `k × c`).
    #[inline(never)]
    pub fn gemm_nn_acc(out: &mut [f64], a: &[f64], b: &[f64], r: usize, k: usize, c: usize) {
        kernel::gemm_nn_acc(out, a, b, r, k, c)
    }

    #[inline(never)]
    pub fn right_solve_cholesky(b: &mut [f64], l: &[f64], n: usize, m: usize) {
        kernel::right_solve_cholesky(b, l, n, m)
    }
}

/// Whether this CPU runs the 512-bit tiles of [`super::wide`] (the `WIDE` variants).
fn has_avx512f() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx512f");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

fn uniform(g: &mut SplitMix64, r: usize, c: usize) -> DMatrix<f64> {
    g.matrix(Dyn(r), Dyn(c))
}

fn spd(g: &mut SplitMix64, n: usize) -> DMatrix<f64> {
    g.spd(n, 0.5)
}

/// `init + a b` with each element accumulated in increasing `k` by `step(x, b, acc)`.
fn reference(
    init: &DMatrix<f64>,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    step: impl Fn(f64, f64, f64) -> f64,
) -> DMatrix<f64> {
    let mut out = init.clone();
    for i in 0..a.nrows() {
        for j in 0..b.ncols() {
            let mut acc = init[(i, j)];
            for k in 0..a.ncols() {
                acc = step(a[(i, k)], b[(k, j)], acc);
            }
            out[(i, j)] = acc;
        }
    }
    out
}

#[test]
fn tiled_kernels_match_the_untiled_kernels_bit_for_bit() {
    const S: bool = tiled::FMA_STATIC;
    let mut g = SplitMix64::new(2026);
    for n in 1..=26 {
        let (phi, p, q) = (uniform(&mut g, n, n), spd(&mut g, n), spd(&mut g, n));
        let mut old = DMatrix::zeros(n, n);
        let mut tmp = DMatrix::zeros(n, n);
        let (phi_s, p_s, q_s) = (phi.as_slice(), p.as_slice(), q.as_slice());
        reference::congruence_plus(old.as_mut_slice(), tmp.as_mut_slice(), phi_s, p_s, q_s, n);
        for jb in [4, 8] {
            let mut new = DMatrix::zeros(n, n);
            let o = new.as_mut_slice();
            match jb {
                4 => tiled::congruence_plus::<f64, S, false, 4>(
                    o,
                    tmp.as_mut_slice(),
                    phi_s,
                    p_s,
                    q_s,
                    n,
                ),
                _ => tiled::congruence_plus::<f64, S, false, 8>(
                    o,
                    tmp.as_mut_slice(),
                    phi_s,
                    p_s,
                    q_s,
                    n,
                ),
            }
            assert_eq!(new, old, "Φ P Φᵀ + Q, n = {n}, JB = {jb}");
        }
        for m in 1..=9 {
            let (k, h, r) = (uniform(&mut g, n, m), uniform(&mut g, m, n), spd(&mut g, m));
            let pht = &p * h.transpose();
            let (mut old, mut mb, mut wb) = (
                DMatrix::zeros(n, n),
                DMatrix::zeros(n, n),
                DMatrix::zeros(n, m),
            );
            let (k_s, pht_s, h_s, r_s) = (k.as_slice(), pht.as_slice(), h.as_slice(), r.as_slice());
            reference::joseph_stabilized(
                old.as_mut_slice(),
                mb.as_mut_slice(),
                wb.as_mut_slice(),
                p_s,
                k_s,
                pht_s,
                h_s,
                r_s,
                n,
                m,
            );
            let mut new = DMatrix::zeros(n, n);
            let mut kr = DMatrix::zeros(n, m);
            tiled::joseph_stabilized::<f64, S, false, 8>(
                new.as_mut_slice(),
                mb.as_mut_slice(),
                kr.as_mut_slice(),
                wb.as_mut_slice(),
                p_s,
                k_s,
                pht_s,
                h_s,
                r_s,
                n,
                m,
            );
            assert_eq!(new, old, "Joseph, n = {n}, m = {m}");
            // P Hᵀ and S = R + H (P Hᵀ)
            let mut f_old = DMatrix::zeros(n, m);
            reference::gemm_nt(f_old.as_mut_slice(), p_s, h_s, n, n, m);
            let mut f_new = DMatrix::zeros(n, m);
            tiled::gemm_nt::<f64, S, false, 4>(f_new.as_mut_slice(), None, p_s, h_s, n, n, m);
            assert_eq!(f_new, f_old, "P Hᵀ, n = {n}, m = {m}");
            let mut s_old = r.clone();
            reference::gemm_nn_acc(s_old.as_mut_slice(), h_s, f_old.as_slice(), m, n, m);
            let mut s_new = DMatrix::zeros(m, m);
            tiled::gemm_nn::<f64, S, false, 8>(
                s_new.as_mut_slice(),
                Some(r_s),
                h_s,
                f_old.as_slice(),
                m,
                n,
                m,
            );
            assert_eq!(s_new, s_old, "R + H P Hᵀ, n = {n}, m = {m}");
            // the gain K = P Hᵀ S⁻¹ from the Cholesky factor of S
            let l = s_old
                .clone()
                .cholesky()
                .expect("S is positive definite")
                .l();
            let mut k_old = f_old.clone();
            reference::right_solve_cholesky(k_old.as_mut_slice(), l.as_slice(), n, m);
            let mut k_new = DMatrix::zeros(n, m);
            tiled::right_solve_cholesky::<f64, S>(
                k_new.as_mut_slice(),
                f_old.as_slice(),
                l.as_slice(),
                n,
                m,
            );
            assert_eq!(k_new, k_old, "K = P Hᵀ S⁻¹, n = {n}, m = {m}");
            let residual = (&k_new * &s_old - &f_old).norm() / f_old.norm();
            assert!(
                residual < 1e-13,
                "K S = P Hᵀ: {residual:e}, n = {n}, m = {m}"
            );
        }
    }
}

#[test]
fn the_arithmetic_flag_is_fused_or_unfused_as_defined() {
    let mut g = SplitMix64::new(7);
    for (r, inner, c) in [(3, 5, 2), (8, 8, 8), (13, 21, 6), (21, 21, 21), (24, 3, 9)] {
        let (a, b, init) = (
            uniform(&mut g, r, inner),
            uniform(&mut g, inner, c),
            uniform(&mut g, r, c),
        );
        let fused = reference(&init, &a, &b, |x, y, acc| x.mul_add(y, acc));
        let unfused = reference(&init, &a, &b, |x, y, acc| x * y + acc);
        let mut out = DMatrix::zeros(r, c);
        let (a_s, b_s, i_s) = (a.as_slice(), b.as_slice(), init.as_slice());
        tiled::gemm_nn::<f64, true, false, 8>(out.as_mut_slice(), Some(i_s), a_s, b_s, r, inner, c);
        assert_eq!(out, fused, "fused {r}×{inner}×{c}");
        tiled::gemm_nn::<f64, false, false, 4>(
            out.as_mut_slice(),
            Some(i_s),
            a_s,
            b_s,
            r,
            inner,
            c,
        );
        assert_eq!(out, unfused, "unfused {r}×{inner}×{c}");
        // f32 through the same kernels (8 rows are one 256-bit vector there)
        let (a32, b32, i32_) = (
            a.map(|v| v as f32),
            b.map(|v| v as f32),
            init.map(|v| v as f32),
        );
        let fused32 = {
            let mut o = i32_.clone();
            for i in 0..r {
                for j in 0..c {
                    let mut acc = i32_[(i, j)];
                    for k in 0..inner {
                        acc = a32[(i, k)].mul_add(b32[(k, j)], acc);
                    }
                    o[(i, j)] = acc;
                }
            }
            o
        };
        let mut out32 = DMatrix::<f32>::zeros(r, c);
        tiled::gemm_nn::<f32, true, false, 8>(
            out32.as_mut_slice(),
            Some(i32_.as_slice()),
            a32.as_slice(),
            b32.as_slice(),
            r,
            inner,
            c,
        );
        assert_eq!(out32, fused32, "fused f32 {r}×{inner}×{c}");
        // the 512-bit f64 tiles, each arithmetic (on a CPU with AVX-512F)
        if has_avx512f() {
            tiled::gemm_nn::<f64, true, true, 8>(
                out.as_mut_slice(),
                Some(i_s),
                a_s,
                b_s,
                r,
                inner,
                c,
            );
            assert_eq!(out, fused, "wide fused {r}×{inner}×{c}");
            tiled::gemm_nn::<f64, false, true, 8>(
                out.as_mut_slice(),
                Some(i_s),
                a_s,
                b_s,
                r,
                inner,
                c,
            );
            assert_eq!(out, unfused, "wide unfused {r}×{inner}×{c}");
        }
    }
}

/// Whichever clone the CPU selects (AVX-512 with the 512-bit `f64` tiles of
/// [`super::wide`], AVX2 or baseline), the dispatched functions compute with the build's
/// arithmetic ([`tiled::FMA_STATIC`]) in the untiled kernels' order: the same bits as
/// [`super::kernels`] on every x86-64 CPU, for every size up to 26 (n ≥ 8: whole tiles,
/// overlapping last blocks, narrow outputs of 1–7 columns) in `Φ P Φᵀ + Q`, `P Hᵀ`,
/// `R + H P Hᵀ` and the Joseph update. (The dispatched kernels are the ones compiled anyway;
/// testing the wide tiles through them adds no instantiation to this binary.)
#[test]
fn dispatch_gives_the_untiled_kernels_bits_on_any_cpu() {
    use dispatch::by_type;
    if has_avx512f() {
        eprintln!("AVX-512F: the dispatched f64 kernels run the 512-bit tiles here");
    }
    let mut g = SplitMix64::new(11);
    for n in 1..=26 {
        let (phi, p, q) = (uniform(&mut g, n, n), spd(&mut g, n), spd(&mut g, n));
        let mut want = DMatrix::zeros(n, n);
        let mut tmp = DMatrix::zeros(n, n);
        let (o, t) = (want.as_mut_slice(), tmp.as_mut_slice());
        let (phi_s, p_s, q_s) = (phi.as_slice(), p.as_slice(), q.as_slice());
        reference::congruence_plus(o, t, phi_s, p_s, q_s, n);
        assert_eq!(by_type::congruence_plus(&phi, &p, &q), want, "n = {n}");
        let exact = &phi * &p * phi.transpose() + &q;
        assert!((&want - &exact).norm() < 1e-13 * exact.norm());
        for m in 1..=9 {
            let (k, h, r) = (uniform(&mut g, n, m), uniform(&mut g, m, n), spd(&mut g, m));
            let (h_s, r_s) = (h.as_slice(), r.as_slice());
            let mut f_old = DMatrix::zeros(n, m);
            reference::gemm_nt(f_old.as_mut_slice(), p_s, h_s, n, n, m);
            let mut s_old = r.clone();
            reference::gemm_nn_acc(s_old.as_mut_slice(), h_s, f_old.as_slice(), m, n, m);
            let (pht, s) = by_type::innovation_terms(&p, &h, &r);
            assert_eq!(pht, f_old, "P Hᵀ, n = {n}, m = {m}");
            assert_eq!(s, s_old, "R + H P Hᵀ, n = {n}, m = {m}");
            let (mut old, mut mb, mut wb) = (
                DMatrix::zeros(n, n),
                DMatrix::zeros(n, n),
                DMatrix::zeros(n, m),
            );
            reference::joseph_stabilized(
                old.as_mut_slice(),
                mb.as_mut_slice(),
                wb.as_mut_slice(),
                p_s,
                k.as_slice(),
                pht.as_slice(),
                h_s,
                r_s,
                n,
                m,
            );
            let joseph = by_type::joseph_update(&p, &k, &h, &r, &pht);
            assert_eq!(joseph, old, "Joseph, n = {n}, m = {m}");
        }
    }
}

/// The two compilations of the dispatched kernels on the same inputs. `by_size` is
/// instantiated here for `Dyn` only: a `Const` size would compile the fully unrolled tiles
/// once more (minutes in the test profile), and Rust never reassociates or contracts float
/// operations, so constant sizes change the machine code, not the operations.
#[test]
fn the_per_size_and_the_per_type_compilations_give_the_same_bits() {
    use dispatch::{by_size, by_type};
    let mut g = SplitMix64::new(13);
    for (n, m) in [(5, 2), (9, 3), (21, 6), (26, 9)] {
        let (phi, p, q) = (uniform(&mut g, n, n), spd(&mut g, n), spd(&mut g, n));
        let (h, r) = (uniform(&mut g, m, n), spd(&mut g, m));
        let sized = by_size::congruence_plus(&phi, &p, &q);
        assert_eq!(sized, by_type::congruence_plus(&phi, &p, &q), "n = {n}");
        let (pht, s) = by_size::innovation_terms(&p, &h, &r);
        let (pht_t, s_t) = by_type::innovation_terms(&p, &h, &r);
        assert_eq!((&pht, &s), (&pht_t, &s_t), "n = {n}, m = {m}");
        let l = s.clone().cholesky().expect("S is positive definite").l();
        let k = by_size::cholesky_gain(&pht, &l);
        assert_eq!(k, by_type::cholesky_gain(&pht, &l), "n = {n}, m = {m}");
        let joseph = by_size::joseph_update(&p, &k, &h, &r, &pht);
        assert_eq!(joseph, by_type::joseph_update(&p, &k, &h, &r, &pht));
    }
}
