//! A/B timing of the untiled kernels against the dispatched tiled ones (minimum over
//! interleaved repeats, robust to a loaded machine).
use estimation_core::linalg::{dispatch, kernels};
use estimation_core::problems::peer_problem_static;
use nalgebra::SMatrix;
use std::hint::black_box;
use std::time::Instant;

fn min_ns(reps: usize, iters: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        for _ in 0..iters {
            f();
        }
        best = best.min(t.elapsed().as_nanos() as f64 / iters as f64);
    }
    best
}

fn case<const N: usize, const M: usize>() {
    let pr = peer_problem_static::<N, M>();
    let mut p = SMatrix::<f64, N, N>::identity();
    for _ in 0..50 {
        p = dispatch::congruence_plus(&pr.phi, &p, &pr.q);
    }
    let k = SMatrix::<f64, N, M>::from_fn(|i, j| 0.01 * (i + 2 * j) as f64);
    let pht = p * pr.h.transpose();
    let mut res = [0.0; 6];
    for _round in 0..5 {
        let a = min_ns(20, 2000, || {
            let mut out = SMatrix::<f64, N, N>::zeros();
            let mut tmp = SMatrix::<f64, N, N>::zeros();
            kernels::congruence_plus(
                out.as_mut_slice(),
                tmp.as_mut_slice(),
                black_box(&pr.phi).as_slice(),
                black_box(&p).as_slice(),
                pr.q.as_slice(),
                N,
            );
            black_box(&out);
        });
        let b = min_ns(20, 2000, || {
            black_box(dispatch::congruence_plus(
                black_box(&pr.phi),
                black_box(&p),
                &pr.q,
            ));
        });
        let c = min_ns(20, 2000, || {
            let mut out = SMatrix::<f64, N, N>::zeros();
            let mut mb = SMatrix::<f64, N, N>::zeros();
            let mut wb = SMatrix::<f64, N, M>::zeros();
            kernels::joseph_stabilized(
                out.as_mut_slice(),
                mb.as_mut_slice(),
                wb.as_mut_slice(),
                black_box(&p).as_slice(),
                k.as_slice(),
                pht.as_slice(),
                pr.h.as_slice(),
                pr.r.as_slice(),
                N,
                M,
            );
            black_box(&out);
        });
        let d = min_ns(20, 2000, || {
            black_box(dispatch::joseph_update(
                black_box(&p),
                &k,
                &pr.h,
                &pr.r,
                &pht,
            ));
        });
        let e = min_ns(20, 2000, || {
            let mut f = SMatrix::<f64, N, M>::zeros();
            kernels::gemm_nt_acc(
                f.as_mut_slice(),
                None,
                1.0,
                black_box(&p).as_slice(),
                pr.h.as_slice(),
                N,
                N,
                M,
            );
            let mut s = pr.r;
            kernels::gemm_nn_acc(s.as_mut_slice(), pr.h.as_slice(), f.as_slice(), M, N, M);
            black_box((&f, &s));
        });
        let g = min_ns(20, 2000, || {
            black_box(dispatch::innovation_terms(black_box(&p), &pr.h, &pr.r));
        });
        for (r, v) in res.iter_mut().zip([a, b, c, d, e, g]) {
            *r = if _round == 0 { v } else { r.min(v) };
        }
    }
    println!(
        "n={N} m={M}: predict old {:.0} new {:.0} | joseph old {:.0} new {:.0} | pht,s old {:.0} new {:.0} ns",
        res[0], res[1], res[2], res[3], res[4], res[5]
    );
}

fn main() {
    let z = SMatrix::<f64, 21, 21>::identity();
    black_box(pred21(black_box(&z), &z, &z));
    case::<9, 3>();
    case::<9, 6>();
    case::<15, 6>();
    case::<21, 3>();
    case::<21, 6>();
}

/// asm inspection
#[inline(never)]
pub fn pred21(
    phi: &SMatrix<f64, 21, 21>,
    p: &SMatrix<f64, 21, 21>,
    q: &SMatrix<f64, 21, 21>,
) -> SMatrix<f64, 21, 21> {
    dispatch::congruence_plus(phi, p, q)
}
