//! Observability benchmarks: rank and null space of the 21-state observability matrix
//! (63×21 for m = 3, 126×21 for m = 6) and of the stack over 1,000 epochs, on the peers'
//! seeded problem (`../shared/peers/common.py`), for comparison with numpy's SVD
//! (`scripts/obs_vs_numpy.sh` runs both in the same run).
//!
//! Run: `cargo bench -p estimation-core --bench observability`.

use criterion::{Criterion, criterion_group, criterion_main};
use estimation_core::StateLayout;
use estimation_core::observability::{
    Analyzer, Epoch, StackedObservability, StateScaling, SvdRank, Tolerance, numerical_rank,
    observability_matrix, singular_values, stacked_observability_matrix, triangular_factor,
};
use nalgebra::DMatrix;
use std::hint::black_box;

use estimation_core::random::SplitMix64;

/// An `r × c` matrix of uniforms in `[−1, 1)`, drawn row by row (numpy's order).
fn mat(g: &mut SplitMix64, r: usize, c: usize) -> DMatrix<f64> {
    g.matrix(nalgebra::Dyn(r), nalgebra::Dyn(c))
}

/// `common.py`'s `problem(n, m)`, the `F` and `H` part: `F = 0.95 I + (0.02/√n) A`.
fn peer_problem(n: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut g = SplitMix64::new(12345 + 1000 * n as u64 + m as u64);
    let a = mat(&mut g, n, n);
    let _b = mat(&mut g, n, n); // Q's factor, drawn to keep the stream aligned
    let h = mat(&mut g, m, n);
    let f = DMatrix::<f64>::identity(n, n) * 0.95 + a * (0.02 / (n as f64).sqrt());
    (f, h)
}

/// Rank by faer's SVD of the whole (tall) matrix, singular values only: the route before the
/// Householder compression.
fn faer_direct_rank(a: &DMatrix<f64>) -> usize {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::svd::{ComputeSvdVectors, svd, svd_scratch};
    let (m, n) = a.shape();
    let mut s = faer::diag::Diag::<f64>::zeros(m.min(n));
    let par = faer::Par::Seq;
    let mut buf = MemBuffer::new(svd_scratch::<f64>(
        m,
        n,
        ComputeSvdVectors::No,
        ComputeSvdVectors::No,
        par,
        Default::default(),
    ));
    let view = faer::MatRef::from_column_major_slice(a.as_slice(), m, n);
    svd(
        view,
        s.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .unwrap();
    let sv: Vec<f64> = s.column_vector().iter().copied().collect();
    let tau = m.max(n) as f64 * f64::EPSILON * sv[0];
    sv.iter().filter(|&&v| v > tau).count()
}

fn bench(c: &mut Criterion) {
    let n = 21;
    for m in [3usize, 6] {
        let (f, h) = peer_problem(n, m);
        let o = observability_matrix(&f, &h).unwrap();
        let (rank, s) = numerical_rank(&o, Tolerance::Default).unwrap();
        eprintln!(
            "# obsv {}x{}: rank {rank}, sigma_max {:.6e}, sigma_min {:.6e}, sum(O) {:.12e}",
            o.nrows(),
            o.ncols(),
            s[0],
            s[s.len() - 1],
            o.sum()
        );
        let tag = format!("{}x{}", m * n, n);
        c.bench_function(&format!("obsv_build/{tag}"), |b| {
            b.iter(|| observability_matrix(black_box(&f), black_box(&h)).unwrap())
        });
        c.bench_function(&format!("obsv_svd_rank/{tag}"), |b| {
            b.iter(|| numerical_rank(black_box(&o), Tolerance::Default).unwrap().0)
        });
        // the two parts of the rank route: the Householder factor R, then the SVD of R
        c.bench_function(&format!("obsv_qr_factor/{tag}"), |b| {
            b.iter(|| triangular_factor(black_box(&o)))
        });
        let r_factor = triangular_factor(&o);
        c.bench_function(&format!("obsv_r_singular_values/{tag}"), |b| {
            b.iter(|| singular_values(black_box(&r_factor)).unwrap())
        });
        c.bench_function(&format!("obsv_r_singular_values_nalgebra/{tag}"), |b| {
            b.iter(|| black_box(&r_factor).singular_values_unordered())
        });
        // the previous route, for comparison: faer's SVD of the tall matrix itself
        c.bench_function(&format!("obsv_svd_rank_faer_direct/{tag}"), |b| {
            b.iter(|| faer_direct_rank(black_box(&o)))
        });
        c.bench_function(&format!("obsv_build+svd_rank/{tag}"), |b| {
            b.iter(|| {
                let o = observability_matrix(black_box(&f), black_box(&h)).unwrap();
                numerical_rank(&o, Tolerance::Default).unwrap().0
            })
        });
        c.bench_function(&format!("obsv_build+null_space/{tag}"), |b| {
            b.iter(|| {
                let o = observability_matrix(black_box(&f), black_box(&h)).unwrap();
                SvdRank::new(&o, Tolerance::Default).unwrap().null_space()
            })
        });
        let analyzer = Analyzer::new(StateLayout::numbered(n));
        c.bench_function(&format!("obsv_analyze_named/{tag}"), |b| {
            b.iter(|| {
                analyzer
                    .analyze_pair(black_box(&f), black_box(&h))
                    .unwrap()
                    .rank()
            })
        });
        // the stack over 1,000 epochs of the same pair: [H; HF; …; HF^999]
        let epochs: Vec<Epoch> = (0..1000)
            .map(|_| Epoch::new(f.clone(), h.clone()))
            .collect();
        let stacked = stacked_observability_matrix(&epochs).unwrap();
        let (rank, s) = numerical_rank(&stacked, Tolerance::Default).unwrap();
        eprintln!(
            "# stack 1000 epochs {}x{}: rank {rank}, sigma_max {:.6e}, sigma_min {:.6e}",
            stacked.nrows(),
            n,
            s[0],
            s[s.len() - 1]
        );
        let tag = format!("{}x{}", 1000 * m, n);
        c.bench_function(&format!("stack1000_svd_rank/{tag}"), |b| {
            b.iter(|| {
                numerical_rank(black_box(&stacked), Tolerance::Default)
                    .unwrap()
                    .0
            })
        });
        c.bench_function(&format!("stack1000_build+svd_rank/{tag}"), |b| {
            b.iter(|| {
                let o = stacked_observability_matrix(black_box(&epochs)).unwrap();
                numerical_rank(&o, Tolerance::Default).unwrap().0
            })
        });
        c.bench_function(&format!("stack1000_build+null_space/{tag}"), |b| {
            b.iter(|| {
                let o = stacked_observability_matrix(black_box(&epochs)).unwrap();
                SvdRank::new(&o, Tolerance::Default).unwrap().null_space()
            })
        });
        c.bench_function(&format!("stack1000_incremental_qr/{tag}"), |b| {
            b.iter(|| {
                let mut s = StackedObservability::new(n, StateScaling::none()).unwrap();
                for e in black_box(&epochs) {
                    s.push(e).unwrap();
                }
                SvdRank::with_row_count(s.factor(), s.stacked_rows(), Tolerance::Default)
                    .unwrap()
                    .rank()
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
