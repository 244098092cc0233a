//! The autocovariance least-squares problem: the linear map from `(Q, R)` to the innovation
//! autocovariances, their estimate from data, and the constrained fit.

use super::{NoiseEstimate, NoiseModel, NoiseStructure};
use crate::convex::ConvexError;
use crate::convex::conic::{Cone, ConicProgram};
use crate::linalg::{ensure_finite, ensure_shape};
use nalgebra::{DMatrix, DVector};

/// The closed loop `F̄ = F − F L H` and the factored Lyapunov operator `I − F̄ ⊗ F̄`.
struct ClosedLoop<'a> {
    model: &'a NoiseModel,
    gain: &'a DMatrix<f64>,
    f_bar: DMatrix<f64>,
    lyapunov: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl<'a> ClosedLoop<'a> {
    fn new(model: &'a NoiseModel, gain: &'a DMatrix<f64>) -> Result<Self, ConvexError> {
        let (n, p) = (model.f.nrows(), model.h.nrows());
        ensure_shape("transition matrix F", &model.f, n, n)?;
        ensure_shape("measurement matrix H", &model.h, p, n)?;
        ensure_shape("noise input matrix G", &model.g, n, model.g.ncols())?;
        ensure_shape("gain L", gain, n, p)?;
        ensure_finite("gain L", gain)?;
        let f_bar = &model.f - &model.f * gain * &model.h;
        let radius = f_bar
            .complex_eigenvalues()
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        if radius.is_nan() || radius >= 1.0 {
            return Err(crate::EstimationError::InvalidParameter {
                what: "gain L",
                reason: "the closed loop F − F L H is not stable (spectral radius ≥ 1)",
            }
            .into());
        }
        let kron = DMatrix::identity(n * n, n * n) - f_bar.kronecker(&f_bar);
        Ok(Self {
            model,
            gain,
            f_bar,
            lyapunov: kron.lu(),
        })
    }

    /// `C_0 … C_{lags−1}` for the noise covariances `q`, `r` (ORR 2006, eqs. 10–12).
    fn autocovariances(
        &self,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        lags: usize,
    ) -> Vec<DMatrix<f64>> {
        let (f, g, h) = (&self.model.f, &self.model.g, &self.model.h);
        let n = f.nrows();
        let flr = f * self.gain * r;
        let m = g * q * g.transpose() + &flr * self.gain.transpose() * f.transpose();
        let vec_pi = self
            .lyapunov
            .solve(&DVector::from_column_slice(m.as_slice()))
            .unwrap_or_else(|| DVector::zeros(n * n)); // nonsingular: F̄ is stable
        let pi = DMatrix::from_column_slice(n, n, vec_pi.as_slice());
        let mut out = Vec::with_capacity(lags);
        out.push(h * &pi * h.transpose() + r);
        // power = F̄^{j−1}
        let mut power = DMatrix::identity(n, n);
        for _ in 1..lags {
            out.push(h * &power * (&self.f_bar * &pi * h.transpose() - &flr));
            power = &self.f_bar * power;
        }
        out
    }
}

/// The autocovariances `C_0 … C_{lags−1}` of the innovations of the filter with gain `L`
/// when the true noise covariances are `q` and `r` (ORR 2006, eqs. 10–12).
pub fn predicted_autocovariances(
    model: &NoiseModel,
    gain: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    lags: usize,
) -> Result<Vec<DMatrix<f64>>, ConvexError> {
    let closed = ClosedLoop::new(model, gain)?;
    ensure_shape("process noise Q", q, model.g.ncols(), model.g.ncols())?;
    ensure_shape("measurement noise R", r, model.h.nrows(), model.h.nrows())?;
    Ok(closed.autocovariances(q, r, lags))
}

/// The sample autocovariances `Ĉ_j = (T − j)⁻¹ Σ_k e_{k+j} e_kᵀ`, `j = 0 … lags−1`.
pub fn empirical_autocovariances(innovations: &[DVector<f64>], lags: usize) -> Vec<DMatrix<f64>> {
    let t = innovations.len();
    (0..lags.min(t))
        .map(|j| {
            let p = innovations[0].len();
            let mut c = DMatrix::zeros(p, p);
            for k in 0..t - j {
                c += &innovations[k + j] * innovations[k].transpose();
            }
            c / (t - j) as f64
        })
        .collect()
}

/// The unknowns: `(Q basis, R basis)` pairs, one per entry of `θ`.
fn basis(structure: NoiseStructure, g: usize, p: usize) -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
    let symmetric = |d: usize, i: usize, j: usize| {
        let mut e = DMatrix::zeros(d, d);
        e[(i, j)] = 1.0;
        e[(j, i)] = 1.0;
        e
    };
    let mut out = Vec::new();
    let pairs = |d: usize| -> Vec<(usize, usize)> {
        match structure {
            NoiseStructure::Diagonal => (0..d).map(|i| (i, i)).collect(),
            #[cfg(feature = "sdp")]
            NoiseStructure::Full => (0..d).flat_map(|j| (0..=j).map(move |i| (i, j))).collect(),
        }
    };
    for (i, j) in pairs(g) {
        out.push((symmetric(g, i, j), DMatrix::zeros(p, p)));
    }
    for (i, j) in pairs(p) {
        out.push((DMatrix::zeros(g, g), symmetric(p, i, j)));
    }
    out
}

fn stack(c: &[DMatrix<f64>]) -> DVector<f64> {
    DVector::from_iterator(
        c.iter().map(|m| m.len()).sum(),
        c.iter().flat_map(|m| m.iter().copied()),
    )
}

/// Estimates `Q` and `R` from `innovations` of the filter with gain `L` on `model`, fitting
/// `lags` autocovariances under the constraint `Q ⪰ 0`, `R ⪰ 0`.
///
/// Fails when the closed loop is unstable, the data are too short (`T ≤ lags`), or the
/// unknowns are not identifiable from these lags ([`ConvexError::NotIdentifiable`]).
pub fn identify_noise(
    model: &NoiseModel,
    gain: &DMatrix<f64>,
    innovations: &[DVector<f64>],
    lags: usize,
    structure: NoiseStructure,
) -> Result<NoiseEstimate, ConvexError> {
    let closed = ClosedLoop::new(model, gain)?;
    let (g, p) = (model.g.ncols(), model.h.nrows());
    if lags == 0 || innovations.len() <= lags {
        return Err(crate::EstimationError::InvalidParameter {
            what: "number of lags",
            reason: "must be at least 1 and smaller than the number of innovations",
        }
        .into());
    }
    for e in innovations {
        ensure_shape("innovation", e, p, 1)?;
        ensure_finite("innovation", e)?;
    }
    let data = stack(&empirical_autocovariances(innovations, lags));
    let unknowns = basis(structure, g, p);
    let columns: Vec<DVector<f64>> = unknowns
        .iter()
        .map(|(qb, rb)| stack(&closed.autocovariances(qb, rb, lags)))
        .collect();
    let design = DMatrix::from_columns(&columns);
    // scale the columns and the data to unit norm: the program is then well conditioned
    let column_scale: Vec<f64> = columns
        .iter()
        .map(|c| 1.0 / c.norm().max(f64::MIN_POSITIVE))
        .collect();
    let data_scale = data.norm().max(f64::MIN_POSITIVE);
    let scaled = DMatrix::from_fn(design.nrows(), design.ncols(), |i, j| {
        design[(i, j)] * column_scale[j]
    });
    let singular = scaled.clone().singular_values();
    let rank = singular
        .iter()
        .filter(|&&s| s > 1e-9 * singular.max())
        .count();
    let parameters = unknowns.len();
    if rank < parameters {
        return Err(ConvexError::NotIdentifiable {
            what: "the noise covariances",
            parameters,
            rank,
        });
    }
    let b = &data / data_scale;
    let (a, cone_b, cones) = constraints(structure, &unknowns, &column_scale, g, p);
    let program = ConicProgram {
        p: Some(scaled.transpose() * &scaled),
        q: -(scaled.transpose() * &b),
        a,
        b: cone_b,
        cones,
    };
    let solution = program.solve("autocovariance least squares")?;
    let theta = DVector::from_fn(parameters, |j, _| {
        solution.x[j] * column_scale[j] * data_scale
    });
    let (mut q, mut r) = (DMatrix::zeros(g, g), DMatrix::zeros(p, p));
    for ((qb, rb), &t) in unknowns.iter().zip(theta.iter()) {
        // the basis has ones at (i, j) and (j, i): the entry is θ itself
        q += qb * t;
        r += rb * t;
    }
    let residual = (&design * &theta - &data).norm() / (data.len() as f64).sqrt();
    Ok(NoiseEstimate {
        q,
        r,
        residual,
        parameters,
        lags,
        samples: innovations.len(),
    })
}

/// The cone constraints making `Q(θ)` and `R(θ)` positive semidefinite.
#[cfg_attr(not(feature = "sdp"), allow(unused_variables))]
fn constraints(
    structure: NoiseStructure,
    unknowns: &[(DMatrix<f64>, DMatrix<f64>)],
    column_scale: &[f64],
    g: usize,
    p: usize,
) -> (DMatrix<f64>, DVector<f64>, Vec<Cone>) {
    let parameters = unknowns.len();
    match structure {
        NoiseStructure::Diagonal => {
            // θ_j ≥ 0: −θ_j + s = 0, s ≥ 0
            (
                -DMatrix::identity(parameters, parameters),
                DVector::zeros(parameters),
                vec![Cone::Nonnegative(parameters)],
            )
        }
        #[cfg(feature = "sdp")]
        NoiseStructure::Full => {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let q_terms: Vec<(usize, DMatrix<f64>)> = (0..parameters)
                .map(|j| (j, &unknowns[j].0 * column_scale[j]))
                .collect();
            crate::convex::conic::psd_rows(
                &mut a,
                &mut b,
                &DMatrix::zeros(g, g),
                &q_terms,
                parameters,
            );
            let r_terms: Vec<(usize, DMatrix<f64>)> = (0..parameters)
                .map(|j| (j, &unknowns[j].1 * column_scale[j]))
                .collect();
            crate::convex::conic::psd_rows(
                &mut a,
                &mut b,
                &DMatrix::zeros(p, p),
                &r_terms,
                parameters,
            );
            (
                DMatrix::from_fn(a.len(), parameters, |i, j| a[i][j]),
                DVector::from_vec(b),
                vec![Cone::PositiveSemidefinite(g), Cone::PositiveSemidefinite(p)],
            )
        }
    }
}
