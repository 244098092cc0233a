//! Covariance propagation that exploits the sparsity of `F`: the IMU-rate fast path.
//!
//! With `Φ = I + A`, `A = F Δt` (the first-order series of [`SeriesOrder::First`](super::SeriesOrder)),
//!
//! $$ \Phi P \Phi^\mathsf{T} + Q_d = P + A P + P A^\mathsf{T} + A P A^\mathsf{T} + Q_d $$
//!
//! is formed exactly (no term dropped) from `B = P Aᵀ` (column `i` of `B` is
//! `Σ_k A_ik P_{·k}`, one axpy per non-zero of `A`) and `A B`, so it costs `O(nnz(F)·n)`
//! instead of the `O(n³)` of two dense products. The 21-state `F` has about 90 non-zeros of
//! 441.
//!
//! **Truncation.** The only approximation is `Φ ≈ I + FΔt` in place of `e^{FΔt}`: a local
//! error `F²Δt²/2` per step, hence a global error `O(Δt)` in `P` over a fixed horizon (the
//! explicit Euler method for `Ṗ = FP + PFᵀ + Q`). At 200 Hz this is measured in the book
//! (nine-state-filter chapter) against the second-order series over an hour. `Q_d` is used
//! as given (first order: `Q Δt`).

use nalgebra::SMatrix;

/// `P ← Φ P Φᵀ + Q_d` for `Φ = I + F Δt`, exploiting the zeros of `F`; `P` is assumed
/// symmetric (a covariance) and the result is exactly symmetric. Equal to
/// [`propagate_covariance`](super::propagate_covariance) with `Φ = I + FΔt` up to round-off.
pub fn propagate_covariance_sparse<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, N, N>,
    q_d: &SMatrix<f64, N, N>,
    dt: f64,
) {
    // rows of A = F Δt as (column, value) lists
    let mut cols = [[0usize; N]; N];
    let mut vals = [[0.0f64; N]; N];
    let mut count = [0usize; N];
    let fs = f.as_slice();
    for k in 0..N {
        for i in 0..N {
            let a = fs[i + k * N];
            if a != 0.0 {
                let n = count[i];
                cols[i][n] = k;
                vals[i][n] = a * dt;
                count[i] = n + 1;
            }
        }
    }
    // B = P Aᵀ: column i of B = Σ_k A_ik P[:, k]
    let mut b = SMatrix::<f64, N, N>::zeros();
    {
        let ps = p.as_slice();
        let bs = b.as_mut_slice();
        for i in 0..N {
            let bi = &mut bs[i * N..(i + 1) * N];
            for (&k, &a) in cols[i][..count[i]].iter().zip(&vals[i][..count[i]]) {
                let pk = &ps[k * N..(k + 1) * N];
                for (x, y) in bi.iter_mut().zip(pk) {
                    *x += a * y;
                }
            }
        }
    }
    // out_ij = P_ij + B_ij + B_ji + (A B)_ij + Q_ij for j ≤ i, mirrored
    let bs = b.as_slice();
    let qs = q_d.as_slice();
    let ps = p.as_mut_slice();
    for i in 0..N {
        for j in 0..=i {
            let ab: f64 = cols[i][..count[i]]
                .iter()
                .zip(&vals[i][..count[i]])
                .map(|(&k, &a)| a * bs[k + j * N])
                .sum();
            let lower = ps[i + j * N] + bs[i + j * N] + bs[j + i * N] + ab + qs[i + j * N];
            let upper = ps[j + i * N] + bs[j + i * N] + bs[i + j * N] + ab + qs[j + i * N];
            let v = 0.5 * (lower + upper);
            ps[i + j * N] = v;
            ps[j + i * N] = v;
        }
    }
}
