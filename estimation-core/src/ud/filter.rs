//! The UD filter: Bierman measurement update, Thornton time update, one `Filter` trait.

use super::bierman::{padded, scalar_update, scratch_len};
use super::columns::{pad_columns, unpad_columns};
use super::decorrelate::{FactoredNoise, decorrelate_rows};
use super::thornton::{ThorntonWorkspace, check_predicted_factors, first_negative};
use super::{UdFactors, agee_turner_update, factor::reconstruct};
use crate::filter::validate::{
    ensure_finite_fast, same_elements, same_matrix, validate_covariance,
    validate_measurement_operands,
};
use crate::filter::{Filter, Gate, Gaussian, UpdateReport};
use crate::linalg::{ensure_finite, ensure_shape, kernels};
use crate::{EstimationError, Real, Result};
use nalgebra::{DefaultAllocator, Dim, OMatrix, OVector, U1, allocator::Allocator};

/// The Kalman filter in UD form (Bierman–Thornton): the estimate `x̂` and the factors of
/// `P = U D Uᵀ` (U unit upper triangular, D diagonal and non-negative).
///
/// - Measurement update: [`bierman_update`](super::bierman_update) on each scalar measurement; a vector
///   measurement with correlated `R = L Lᵀ` is first decorrelated (`L⁻¹ z`, `L⁻¹ H`, unit
///   noise) by triangular solves with [`Cholesky`](crate::linalg::Cholesky). No matrix is inverted.
///   A constant `R` is checked and factored once (the last `R` that passed is kept with
///   its factor), and a constant `H` decorrelated once (the rows of the last `H̃`).
/// - Time update: [`thornton_update`](super::thornton_update) (MWGS) of `Φ U D Uᵀ Φᵀ + G Q Gᵀ`; through the
///   [`Filter`] trait a full `Q` is UD-factored first (once
///   for a constant `Q`: the factors of the last `Q` are kept), [`Ud::propagate_diagonal`] takes
///   `G` and a diagonal `Q` directly.
///
/// `D ≥ 0` holds by construction in every step, whatever the round-off; `P` is only formed
/// when asked for ([`Filter::covariance`]).
///
/// ## Requirements on the problem
/// `R` positive definite (each scalar update divides by `α ≥ r`); `P0` and `Q` positive
/// semi-definite.
///
/// ## Reference
/// Bierman (1977), *Factorization Methods for Discrete Sequential Estimation*; Thornton
/// (1976), *Triangular covariance factorizations for Kalman filtering*; Grewal & Andrews,
/// *Kalman Filtering: Theory and Practice*, ch. 6; the seed's Day 3, Segment 1.
#[derive(Debug)]
pub struct Ud<T: Real, N: Dim>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    x: OVector<T, N>,
    u: OMatrix<T, N, N>,
    d: OVector<T, N>,
    /// The last full `Q` given to [`Filter::propagate`] and its UD factors: a constant `Q`
    /// (the usual case) is validated and factored once, not at every step. Not part of the
    /// belief (ignored by `==`).
    q_cache: Option<CachedNoise<T, N>>,
    /// Scratch reused by every step (no allocation per step). Not part of the belief.
    work: Box<UdWorkspace<T>>,
}

/// The scratch of the filter's steps, kept between them so that a step does not allocate:
/// the time update's (a [`ThorntonWorkspace`]: the sweep's `W` and vectors, the next
/// factors), the measurement update's working factors (`mu`:
/// the columns of `U` padded to [`padded`]`(n)` rows; `md`) and state change `dx`, the rows
/// of `H̃` (padded columns of `H̃ᵀ`) and the `n` and `H` they were formed from (under the
/// kept `R`), Bierman's and the innovation covariance's scratch, and the last checked `R`. A clone starts with an empty one (it is resized on first use);
/// `==` ignores it.
struct UdWorkspace<T> {
    thornton: ThorntonWorkspace<T>,
    mu: Vec<T>,
    md: Vec<T>,
    dx: Vec<T>,
    h_rows: Vec<T>,
    h_key: Option<(usize, Vec<T>)>,
    bierman: Vec<T>,
    innovation: Vec<T>,
    noise: FactoredNoise<T>,
}

impl<T> Clone for UdWorkspace<T> {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl<T> Default for UdWorkspace<T> {
    fn default() -> Self {
        Self {
            thornton: ThorntonWorkspace::default(),
            mu: Vec::new(),
            md: Vec::new(),
            dx: Vec::new(),
            h_rows: Vec::new(),
            h_key: None,
            bierman: Vec::new(),
            innovation: Vec::new(),
            noise: FactoredNoise::default(),
        }
    }
}

impl<T> std::fmt::Debug for UdWorkspace<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UdWorkspace").finish_non_exhaustive()
    }
}

impl<T: Real> UdWorkspace<T> {
    /// Sizes the measurement update's buffers for `n` states and `m` scalars (the padding
    /// rows zero when a size changes: they are never written) and copies the factors into
    /// the working ones.
    fn start_correct(&mut self, u: &[T], d: &[T], m: usize) {
        let (n, ld) = (d.len(), padded(d.len()));
        if self.h_rows.len() != ld * m {
            self.h_key = None;
        }
        for (buf, len) in [(&mut self.mu, ld * n), (&mut self.h_rows, ld * m)] {
            if buf.len() != len {
                buf.clear();
                buf.resize(len, T::zero());
            }
        }
        pad_columns(&mut self.mu, u, n, ld);
        self.md.clear();
        self.md.extend_from_slice(d);
        self.dx.clear();
        self.dx.resize(ld, T::zero());
        self.bierman.resize(scratch_len(n), T::zero());
    }

    /// The factors of `Φ U D Uᵀ Φᵀ + G diag(q) Gᵀ` into the kept ones of `self.thornton`
    /// (the operands checked by the caller).
    #[allow(clippy::too_many_arguments)] // one time update's operands
    fn time_update(&mut self, phi: &[T], u: &[T], d: &[T], g: &[T], q: &[T], g_upper: bool) {
        self.thornton.sweep_unchecked(phi, u, d, g, q, g_upper);
    }
}

/// A clone of the belief and the `Q` cache; the workspace is not cloned (a clone starts with
/// an empty one, and `clone_from` keeps the target's, so a filter reset from a saved copy
/// does not allocate).
impl<T: Real, N: Dim> Clone for Ud<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn clone(&self) -> Self {
        Self {
            x: self.x.clone(),
            u: self.u.clone(),
            d: self.d.clone(),
            q_cache: self.q_cache.clone(),
            work: Box::default(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.x.clone_from(&source.x);
        self.u.clone_from(&source.u);
        self.d.clone_from(&source.d);
        self.q_cache.clone_from(&source.q_cache);
    }
}

/// A process noise matrix `Q` and its UD factors.
type CachedNoise<T, N> = (OMatrix<T, N, N>, UdFactors<T, N>);

/// Two UD filters are equal when their beliefs (estimate and factors) are; the cached factor
/// of the process noise is not compared.
impl<T: Real, N: Dim> PartialEq for Ud<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn eq(&self, other: &Self) -> bool {
        self.x == other.x && self.u == other.u && self.d == other.d
    }
}

impl<T: Real, N: Dim> Ud<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    /// A filter with initial belief `N(x0, P0)`; `P0` is UD-factored (it must be symmetric
    /// positive semi-definite; a negative pivot is reported with its index).
    pub fn new(x0: OVector<T, N>, p0: OMatrix<T, N, N>) -> Result<Self> {
        let n = x0.nrows();
        ensure_finite("initial state x0", &x0)?;
        validate_covariance("initial covariance P0", &p0, n)?;
        let f = UdFactors::factor(&p0, "initial covariance P0")?;
        Ok(Self {
            x: x0,
            u: f.u,
            d: f.d,
            q_cache: None,
            work: Box::default(),
        })
    }

    /// A filter from an estimate and given factors.
    pub fn from_factors(x0: OVector<T, N>, factors: UdFactors<T, N>) -> Result<Self> {
        ensure_finite("initial state x0", &x0)?;
        ensure_shape("factor D", &factors.d, x0.nrows(), 1)?;
        let f = UdFactors::new(factors.u, factors.d)?;
        Ok(Self {
            x: x0,
            u: f.u,
            d: f.d,
            q_cache: None,
            work: Box::default(),
        })
    }

    /// A filter from a covariance belief (`P` is UD-factored).
    pub fn from_gaussian(belief: &Gaussian<T, N>) -> Result<Self> {
        Self::new(belief.x.clone(), belief.p.clone())
    }

    /// The unit upper triangular factor `U`.
    pub fn u(&self) -> &OMatrix<T, N, N> {
        &self.u
    }

    /// The diagonal of `D`.
    pub fn d(&self) -> &OVector<T, N> {
        &self.d
    }

    /// A copy of the factors.
    pub fn factors(&self) -> UdFactors<T, N> {
        UdFactors {
            u: self.u.clone(),
            d: self.d.clone(),
        }
    }

    fn check_prediction(&self, x_pred: &OVector<T, N>, phi: &OMatrix<T, N, N>) -> Result<()> {
        let n = self.x.nrows();
        ensure_shape("predicted state", x_pred, n, 1)?;
        ensure_shape("transition matrix Φ", phi, n, n)?;
        ensure_finite_fast("predicted state", x_pred)?;
        ensure_finite_fast("transition matrix Φ", phi)
    }

    /// Takes the workspace's new factors (checked finite) and `x` as the belief.
    fn commit_work(&mut self, x: OVector<T, N>) -> Result<()> {
        let (nn, _) = self.u.shape_generic();
        let (u, d) = self.work.thornton.kept();
        check_predicted_factors::<T, N>(nn, u, d)?;
        self.x = x;
        self.u.as_mut_slice().copy_from_slice(u);
        self.d.as_mut_slice().copy_from_slice(d);
        Ok(())
    }

    /// Takes `x`, `u`, `d` as the belief after checking the factors finite (else an error
    /// and nothing changed).
    pub(super) fn commit(
        &mut self,
        x: OVector<T, N>,
        u: OMatrix<T, N, N>,
        d: OVector<T, N>,
    ) -> Result<()> {
        ensure_finite_fast("predicted factor U", &u)?;
        ensure_finite_fast("predicted factor D", &d)?;
        self.x = x;
        self.u = u;
        self.d = d;
        Ok(())
    }

    /// Time update with process noise `G diag(q) Gᵀ` (`q ≥ 0`): `x̂(−) = x_pred`,
    /// `P(−) = Φ P Φᵀ + G diag(q) Gᵀ` by Thornton's MWGS, no factorization of `Q` needed.
    pub fn propagate_diagonal<P: Dim>(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        g: &OMatrix<T, N, P>,
        q: &OVector<T, P>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<N, P> + Allocator<P>,
    {
        self.check_prediction(&x_pred, phi)?;
        ensure_shape("noise input matrix G", g, self.x.nrows(), q.nrows())?;
        ensure_finite("noise input matrix G", g)?;
        ensure_finite("process noise q", q)?;
        first_negative("process noise q", q.as_slice())?;
        self.work.time_update(
            phi.as_slice(),
            self.u.as_slice(),
            self.d.as_slice(),
            g.as_slice(),
            q.as_slice(),
            false,
        );
        self.commit_work(x_pred)
    }

    /// Time update with process noise `G Q Gᵀ`, `Q = U_q D_q U_qᵀ` given in UD form.
    pub fn propagate_factored<P: Dim>(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        g: &OMatrix<T, N, P>,
        q: &UdFactors<T, P>,
    ) -> Result<()>
    where
        DefaultAllocator: Allocator<N, P> + Allocator<P> + Allocator<P, P>,
    {
        ensure_shape("noise input matrix G", g, self.x.nrows(), q.dim())?;
        let q = UdFactors::new(q.u.clone(), q.d.clone())?;
        let g_uq = g * &q.u;
        self.propagate_diagonal(x_pred, phi, &g_uq, &q.d)
    }

    /// Adds `c a aᵀ` (`c ≥ 0`) to `P` by the Agee–Turner rank-one update.
    pub fn add_rank_one(&mut self, c: T, a: &OVector<T, N>) -> Result<()> {
        let (mut u, mut d) = (self.u.clone(), self.d.clone());
        agee_turner_update(&mut u, &mut d, c, a)?;
        let x = self.x.clone();
        self.commit(x, u, d)
    }

    /// Adds diagonal process noise `diag(q)` to `P` (`q ≥ 0`), one Agee–Turner rank-one
    /// update (`a = e_i`, `c = q_i`) per non-zero component. Together with a noise-free
    /// [`Ud::propagate_diagonal`] (an `n × 0` `G`) it is a second route to
    /// `Φ P Φᵀ + diag(q)`.
    pub fn add_diagonal_noise(&mut self, q: &OVector<T, N>) -> Result<()> {
        let n = self.x.nrows();
        ensure_shape("process noise q", q, n, 1)?;
        ensure_finite("process noise q", q)?;
        let (mut u, mut d) = (self.u.clone(), self.d.clone());
        let (nn, _) = self.u.shape_generic();
        for i in 0..n {
            if q[i] < T::zero() {
                return Err(EstimationError::NotPositiveDefinite {
                    what: "process noise q",
                    index: i,
                    pivot: q[i].to_f64_lossless(),
                });
            }
            if q[i] > T::zero() {
                let mut e = OVector::<T, N>::zeros_generic(nn, nalgebra::Const::<1>);
                e[i] = T::one();
                agee_turner_update(&mut u, &mut d, q[i], &e)?;
            }
        }
        let x = self.x.clone();
        self.commit(x, u, d)
    }
}

/// `S = H U D Uᵀ Hᵀ + R` (for the report), by the dispatched kernel of the private
/// `innovation` module.
pub(super) fn innovation_covariance<T: Real, N: Dim, M: Dim>(
    u: &OMatrix<T, N, N>,
    d: &OVector<T, N>,
    h: &OMatrix<T, M, N>,
    r: &OMatrix<T, M, M>,
    buf: &mut Vec<T>,
    same_h: bool,
) -> OMatrix<T, M, M>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N> + Allocator<M, N> + Allocator<M, M>,
{
    let mut s = r.clone();
    super::innovation::innovation_covariance(
        u.as_slice(),
        d.as_slice(),
        h.as_slice(),
        r.as_slice(),
        s.as_mut_slice(),
        buf,
        same_h,
    );
    s
}

impl<T: Real, N: Dim> Filter<T, N> for Ud<T, N>
where
    DefaultAllocator: Allocator<N, N> + Allocator<N>,
{
    fn state(&self) -> &OVector<T, N> {
        &self.x
    }

    fn covariance(&self) -> OMatrix<T, N, N> {
        reconstruct(&self.u, &self.d)
    }

    fn set_state(&mut self, x: OVector<T, N>) -> Result<()> {
        ensure_shape("state x", &x, self.x.nrows(), 1)?;
        ensure_finite("state x", &x)?;
        self.x = x;
        Ok(())
    }

    fn propagate(
        &mut self,
        x_pred: OVector<T, N>,
        phi: &OMatrix<T, N, N>,
        q: &OMatrix<T, N, N>,
    ) -> Result<()> {
        self.check_prediction(&x_pred, phi)?;
        // a Q equal to the cached one (which passed validation) reuses its factors, read in
        // place (moving the cache out and back in would copy three n × n matrices per step)
        let qf = match &self.q_cache {
            Some((q_old, qf)) if same_matrix(q_old, q) => qf,
            _ => {
                validate_covariance("process noise Q", q, self.x.nrows())?;
                let qf = UdFactors::factor(q, "process noise Q")?;
                &self.q_cache.insert((q.clone(), qf)).1
            }
        };
        // G = U_q is unit upper triangular: the sweep skips its zeros without a scan
        self.work.time_update(
            phi.as_slice(),
            self.u.as_slice(),
            self.d.as_slice(),
            qf.u.as_slice(),
            qf.d.as_slice(),
            true,
        );
        self.commit_work(x_pred)
    }

    fn correct<M: Dim>(
        &mut self,
        innovation: &OVector<T, M>,
        h: &OMatrix<T, M, N>,
        r: &OMatrix<T, M, M>,
        gate: Gate<T>,
    ) -> Result<UpdateReport<T, M>>
    where
        DefaultAllocator: Allocator<M> + Allocator<M, M> + Allocator<M, N> + Allocator<N, M>,
    {
        let n = self.x.nrows();
        let m = innovation.nrows();
        // the checks of `validate_correct_inputs` in its order, then R positive definite;
        // an R equal to the kept one passed them all and is not checked or factored again
        validate_measurement_operands(innovation, h, n)?;
        let known_r = self.work.noise.holds(r.as_slice());
        if !known_r {
            validate_covariance("measurement noise R", r, m)?;
        }
        let threshold = gate.threshold(m)?;
        if !known_r {
            self.work.h_key = None;
            self.work.noise.factor(r)?;
        }
        // an H equal to the last one (under the same R) reuses its copies: the padded H of
        // `S` and the decorrelated rows H̃
        let known_h = matches!(&self.work.h_key, Some((kn, kh)) if *kn == n && same_elements(kh, h.as_slice()));
        let s = innovation_covariance(&self.u, &self.d, h, r, &mut self.work.innovation, known_h);
        self.work
            .start_correct(self.u.as_slice(), self.d.as_slice(), m);
        let ld = padded(n);
        let UdWorkspace {
            mu,
            md,
            dx,
            h_rows,
            h_key,
            bierman,
            noise,
            ..
        } = &mut *self.work;
        // decorrelate: R = L Lᵀ, z̃ = L⁻¹ z, H̃ = L⁻¹ H, R̃ = I; a diagonal R is used as is
        if !known_h {
            // the rows of H as the padded columns of Hᵀ (ld × m)
            if m > 0 {
                for (c, hc) in h.as_slice().chunks_exact(m).enumerate() {
                    for (i, &v) in hc.iter().enumerate() {
                        h_rows[i * ld + c] = v;
                    }
                }
            }
            if !noise.diagonal {
                decorrelate_rows(h_rows, &noise.l, ld, m);
            }
            match h_key {
                Some((kn, kh)) => {
                    *kn = n;
                    kh.clear();
                    kh.extend_from_slice(h.as_slice());
                }
                None => *h_key = Some((n, h.as_slice().to_vec())),
            }
        }
        let mut nu_w = innovation.clone();
        if !noise.diagonal {
            decorrelate_rows(nu_w.as_mut_slice(), &noise.l, 1, m);
        }
        let mut nis = T::zero();
        for i in 0..m {
            let h_row = &h_rows[i * ld..(i + 1) * ld];
            // innovation of the i-th decorrelated scalar given the updates so far
            let nu_i = nu_w[i] - kernels::dot(&h_row[..n], &dx[..n]);
            // the body of `bierman_update`, with one scratch for all m scalars
            let alpha = scalar_update(dx, mu, md, h_row, noise.variance(i, m), nu_i, bierman);
            // νᵀ S⁻¹ ν = Σ ν_i² / α_i (the decorrelated sequential innovations are independent)
            nis += nu_i * nu_i / alpha;
        }
        let report = UpdateReport::decide(innovation, s, nis, threshold);
        if report.accepted {
            let (nn, _) = self.u.shape_generic();
            let x = OVector::<T, N>::from_fn_generic(nn, U1, |i, _| self.x[i] + dx[i]);
            ensure_finite_fast("updated state", &x)?;
            if !kernels::all_finite(mu) {
                let mut u = self.u.clone();
                unpad_columns(u.as_mut_slice(), mu, n, ld);
                ensure_finite("updated factor U", &u)?;
            }
            if !kernels::all_finite(md) {
                let d = OVector::<T, N>::from_column_slice_generic(nn, U1, md);
                ensure_finite("updated factor D", &d)?;
            }
            self.x = x;
            unpad_columns(self.u.as_mut_slice(), mu, n, ld);
            self.d.as_mut_slice().copy_from_slice(md);
        }
        Ok(report)
    }
}
