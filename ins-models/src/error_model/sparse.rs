//! Covariance propagation that exploits the sparsity of `F`: the IMU-rate fast path.
//!
//! With `Φ = I + A`, `A = F Δt` (the first-order series of [`SeriesOrder::First`](super::SeriesOrder)),
//!
//! $$ \Phi P \Phi^\mathsf{T} + Q_d = \Phi H + Q_d, \qquad H = P \Phi^\mathsf{T} = P + P A^\mathsf{T} $$
//!
//! is formed exactly (no term dropped) in two sparse passes of contiguous axpys: column `i`
//! of `H` is `P_{·i} + Σ_k A_ik P_{·k}` (one axpy per non-zero of row `i` of `A`); with
//! `T = Hᵀ` (one 21 × 21 transpose), row `i` of the lower triangle of `Φ H` is
//! `T_{0..=i, i} + Σ_k A_ik T_{0..=i, k}` (axpys on the contiguous prefixes of the columns
//! of `T`), mirrored into the upper one. It costs `O(nnz(F)·n)` instead of the `O(n³)` of
//! two dense products, allocates nothing, has no gathers in its inner loops, and the
//! result is exactly symmetric. The pattern of `F` ([`FSparsity`]) is found once per model
//! ([`FSparsity::of_model`]) and reused at every step; the 21-state `F` has about 80
//! non-zeros of 441.
//!
//! **Truncation.** The only approximation is `Φ ≈ I + FΔt` in place of `e^{FΔt}`: a local
//! error `F²Δt²/2` per step, hence a global error `O(Δt)` in `P` over a fixed horizon (the
//! explicit Euler method for `Ṗ = FP + PFᵀ + Q`). At 200 Hz this is measured in the book
//! (nine-state-filter chapter) against the second-order series over an hour. `Q_d` is used
//! as given (first order: `Q Δt`).

use super::{ErrorModel, NavPoint};
use crate::transport_rate::Azimuth;
use estimation_core::filter::Transition;
use nalgebra::{Const, Matrix3, Rotation3, SMatrix, SVector, Vector3};

/// The positions of the non-zeros of an `N × N` dynamics matrix `F`, row by row: the
/// fixed structure that [`propagate`](Self::propagate) exploits. Entries outside the
/// pattern are taken as zero.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FSparsity<const N: usize> {
    /// `cols[i][..count[i]]`: the columns of the non-zeros of row `i`, ascending.
    cols: [[u16; N]; N],
    count: [u16; N],
}

impl<const N: usize> FSparsity<N> {
    /// The empty pattern (`F = 0`).
    pub fn empty() -> Self {
        Self {
            cols: [[0; N]; N],
            count: [0; N],
        }
    }

    /// The non-zeros of one matrix.
    pub fn of(f: &SMatrix<f64, N, N>) -> Self {
        let mut s = Self::empty();
        s.include(f);
        s
    }

    /// Adds the non-zeros of `f` to the pattern (union).
    pub fn include(&mut self, f: &SMatrix<f64, N, N>) {
        for i in 0..N {
            let mut n = 0;
            let mut row = [0u16; N];
            for (j, slot) in (0..N).zip(0u16..) {
                if f[(i, j)] != 0.0 || self.contains(i, j) {
                    row[n] = slot;
                    n += 1;
                }
            }
            self.cols[i] = row;
            self.count[i] = n as u16;
        }
    }

    /// Whether `(i, j)` is in the pattern.
    pub fn contains(&self, i: usize, j: usize) -> bool {
        self.row(i).iter().any(|&k| usize::from(k) == j)
    }

    /// Whether every non-zero of `f` is in the pattern (so that [`propagate`](Self::propagate)
    /// sees all of `f`).
    pub fn covers(&self, f: &SMatrix<f64, N, N>) -> bool {
        (0..N).all(|i| (0..N).all(|j| f[(i, j)] == 0.0 || self.contains(i, j)))
    }

    /// Number of entries in the pattern.
    pub fn nnz(&self) -> usize {
        self.count.iter().map(|&c| usize::from(c)).sum()
    }

    fn row(&self, i: usize) -> &[u16] {
        &self.cols[i][..usize::from(self.count[i])]
    }

    /// The structural pattern of the written-out `F` of `model`: the union of its non-zeros
    /// at generic points (no coordinate, rate or angle zero) in every azimuth mode, so it
    /// holds for any nav point of any mode.
    pub fn of_model(model: &ErrorModel<N>) -> Self {
        let mut s = Self::empty();
        for (k, azimuth) in [
            Azimuth::Geographic,
            Azimuth::WanderAzimuth,
            Azimuth::FreeAzimuth,
        ]
        .into_iter()
        .enumerate()
        {
            for scale in [1.0, -0.7] {
                let x = scale * (1.0 + 0.1 * k as f64);
                let c: Matrix3<f64> =
                    *Rotation3::from_euler_angles(0.3 * x, -0.2 * x, 1.1 * x).matrix();
                let mut nav = NavPoint::wgs84(
                    0.6 * x,
                    120.0 * x,
                    Vector3::new(3.0, -7.0, 0.5) * x,
                    c,
                    Vector3::new(0.4, -0.3, -9.7) * x,
                    Vector3::new(0.01, -0.02, 0.03) * x,
                );
                nav.azimuth = azimuth;
                if azimuth != Azimuth::Geographic {
                    nav.wander_angle = 0.4 * x;
                }
                s.include(&model.dynamics_matrix_written_out(&nav));
            }
        }
        s
    }

    /// `P ← Φ P Φᵀ + Q_d` for `Φ = I + F Δt`, reading only the entries of `f` in the
    /// pattern; `P` and `Q_d` are assumed symmetric (covariances: `Q_d`'s lower triangle is
    /// used) and the result is exactly symmetric. Equal to
    /// [`propagate_covariance`](super::propagate_covariance) with `Φ = I + FΔt` up to
    /// round-off when the pattern [`covers`](Self::covers) `f`.
    ///
    /// Both passes are contiguous axpys (vectorizable, no gathers): `H = P Φᵀ` column by
    /// column, then its transpose `T = Hᵀ`, whose column `i` is row `i` of `H`, so that
    /// row `i` of the lower triangle of `Φ H`, `(Φ H)_{i,0..=i} = T_{0..=i,i} + Σ_k A_ik
    /// T_{0..=i,k}`, is again a sum of contiguous prefixes. The rows of `F` with many
    /// non-zeros (velocity and attitude, rows 3–8) are the short prefixes, so the second
    /// pass costs a fraction of the first.
    pub fn propagate(
        &self,
        p: &mut SMatrix<f64, N, N>,
        f: &SMatrix<f64, N, N>,
        q_d: &SMatrix<f64, N, N>,
        dt: f64,
    ) {
        // values of A = F Δt, row by row in the pattern's order
        let mut vals = [[0.0f64; N]; N];
        for (i, row) in vals.iter_mut().enumerate() {
            for (v, &k) in row.iter_mut().zip(self.row(i)) {
                *v = f[(i, usize::from(k))] * dt;
            }
        }
        // H = P Φᵀ: column i of H = P[:, i] + Σ_k A_ik P[:, k]
        let mut h = *p;
        {
            let ps = p.as_slice();
            let hs = h.as_mut_slice();
            for (i, hi) in hs.chunks_exact_mut(N).enumerate() {
                for (&k, &a) in self.row(i).iter().zip(&vals[i]) {
                    let k = usize::from(k);
                    let pk = &ps[k * N..(k + 1) * N];
                    for (x, y) in hi.iter_mut().zip(pk) {
                        *x += a * y;
                    }
                }
            }
        }
        // T = Hᵀ: column k of T is row k of H
        let t = h.transpose();
        let ts = t.as_slice();
        let qs = q_d.as_slice();
        let ps = p.as_mut_slice();
        // row i of the lower triangle of Φ H + Q_d, written into column i (upper triangle)
        for i in 0..N {
            let out = &mut ps[i * N..i * N + i + 1];
            out.copy_from_slice(&ts[i * N..i * N + i + 1]);
            for (&k, &a) in self.row(i).iter().zip(&vals[i]) {
                let k = usize::from(k);
                let tk = &ts[k * N..k * N + i + 1];
                for (x, y) in out.iter_mut().zip(tk) {
                    *x += a * y;
                }
            }
            for (j, x) in out.iter_mut().enumerate() {
                *x += qs[i + j * N];
            }
        }
        // mirror the upper triangle into the lower one
        for j in 0..N {
            for i in j + 1..N {
                ps[i + j * N] = ps[j + i * N];
            }
        }
    }
}

/// One time step `Φ = I + A` (`A` zero outside `pattern`) with its `Q_d`, as a
/// [`Transition`] of the core filters: `Φ P Φᵀ + Q_d` by [`FSparsity::propagate`], `Φ x` as
/// `x + A x`, and the dense `Φ` for the factored filters.
#[derive(Debug, Clone, Copy)]
pub struct SparseStep<'a, const N: usize> {
    /// The pattern of `A`.
    pub pattern: &'a FSparsity<N>,
    /// `A = Φ − I`.
    pub step: &'a SMatrix<f64, N, N>,
    /// `Q_d`.
    pub qd: &'a SMatrix<f64, N, N>,
}

impl<const N: usize> Transition<f64, Const<N>> for SparseStep<'_, N> {
    fn phi(&self) -> SMatrix<f64, N, N> {
        SMatrix::<f64, N, N>::identity() + self.step
    }

    fn noise(&self) -> &SMatrix<f64, N, N> {
        self.qd
    }

    fn state(&self, x: &SVector<f64, N>) -> SVector<f64, N> {
        x + self.step * x
    }

    fn covariance(&self, p: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut p = *p;
        self.pattern.propagate(&mut p, self.step, self.qd, 1.0);
        p
    }
}

impl<const N: usize> FSparsity<N> {
    /// The pattern of `A + A²` for `A` of this pattern (the pattern of `Φ − I` of the
    /// second-order series `Φ = I + FΔt + F²Δt²/2`).
    pub fn with_square(&self) -> Self {
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for &k in self.row(i) {
                let k = usize::from(k);
                m[(i, k)] = 1.0;
                for &j in self.row(k) {
                    m[(i, usize::from(j))] = 1.0;
                }
            }
        }
        Self::of(&m)
    }

    /// `A + A²/2` for `A = F Δt` of this pattern, the `Φ − I` of the second-order series
    /// (dense storage, zero outside [`with_square`](Self::with_square)'s pattern).
    pub fn second_order_step(&self, f: &SMatrix<f64, N, N>, dt: f64) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for &k in self.row(i) {
                let k = usize::from(k);
                let a_ik = f[(i, k)] * dt;
                m[(i, k)] += a_ik;
                for &j in self.row(k) {
                    let j = usize::from(j);
                    m[(i, j)] += 0.5 * a_ik * f[(k, j)] * dt;
                }
            }
        }
        m
    }

    /// The second-order `Q_d = QΔt + (FQ + QFᵀ)Δt²/2 + FQFᵀΔt³/3` of
    /// [`discretize_series`](super::discretize_series), from `B = Q Aᵀ` (`A = FΔt`) as
    /// `Δt [Q + (B + Bᵀ)/2 + A B/3]`, lower triangle mirrored: exactly symmetric.
    pub fn second_order_noise(
        &self,
        f: &SMatrix<f64, N, N>,
        q: &SMatrix<f64, N, N>,
        dt: f64,
    ) -> SMatrix<f64, N, N> {
        // B = Q Aᵀ: column i of B = Σ_k A_ik Q[:, k]
        let mut b = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            for &k in self.row(i) {
                let k = usize::from(k);
                let a = f[(i, k)] * dt;
                let mut bi = b.column_mut(i);
                bi.axpy(a, &q.column(k), 1.0);
            }
        }
        let mut out = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            for i in j..N {
                let ab: f64 = self
                    .row(i)
                    .iter()
                    .map(|&k| f[(i, usize::from(k))] * dt * b[(usize::from(k), j)])
                    .sum();
                let v = dt * (q[(i, j)] + 0.5 * (b[(i, j)] + b[(j, i)]) + ab / 3.0);
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
        out
    }
}

/// `P ← Φ P Φᵀ + Q_d` for `Φ = I + F Δt`, exploiting the zeros of `F` (found in this call:
/// for a loop, find them once with [`FSparsity::of_model`] and call
/// [`FSparsity::propagate`]); `P` and `Q_d` are assumed symmetric (covariances) and the
/// result is exactly symmetric. Equal to
/// [`propagate_covariance`](super::propagate_covariance) with `Φ = I + FΔt` up to round-off.
pub fn propagate_covariance_sparse<const N: usize>(
    p: &mut SMatrix<f64, N, N>,
    f: &SMatrix<f64, N, N>,
    q_d: &SMatrix<f64, N, N>,
    dt: f64,
) {
    FSparsity::of(f).propagate(p, f, q_d, dt);
}
