//! The demo's built-in problems, simulated with truth.

use estimation_core::random::SplitMix64;
use nalgebra::{DMatrix, DVector};

/// One measurement update applied at every step: `z = H x + v`, `v ~ N(0, R)`.
#[derive(Debug, Clone)]
pub struct Update {
    /// Measurement matrix.
    pub h: DMatrix<f64>,
    /// Measurement noise covariance.
    pub r: DMatrix<f64>,
}

/// One simulated run: the truth after each step and the measurements of each update.
#[derive(Debug, Clone)]
pub struct Run {
    /// The true state after step `k`.
    pub truth: Vec<DVector<f64>>,
    /// `z[k][j]`: the measurement of update `j` at step `k`.
    pub z: Vec<Vec<DVector<f64>>>,
}

/// A linear problem with simulated runs; the filter restarts from `(x0, P0)` for each run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name in the table.
    pub name: String,
    /// Transition matrix.
    pub f: DMatrix<f64>,
    /// Process noise covariance.
    pub q: DMatrix<f64>,
    /// Initial estimate.
    pub x0: DVector<f64>,
    /// Initial covariance.
    pub p0: DMatrix<f64>,
    /// The updates of each step, applied in order after the prediction.
    pub updates: Vec<Update>,
    /// The simulated runs.
    pub runs: Vec<Run>,
}

/// A sample of `N(0, cov)` through the lower Cholesky factor `l` of `cov`.
fn sample(rng: &mut SplitMix64, l: &DMatrix<f64>) -> DVector<f64> {
    let w = DVector::from_fn(l.nrows(), |_, _| rng.normal());
    l * w
}

/// The lower Cholesky factor of a positive semi-definite matrix (`0` columns where the
/// matrix is singular, as for a zero process noise).
fn factor(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut l = DMatrix::zeros(n, n);
    for j in 0..n {
        let d = a[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if d <= 0.0 {
            continue;
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in j + 1..n {
            let s = a[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>();
            l[(i, j)] = s / djj;
        }
    }
    l
}

impl Scenario {
    /// Simulates `runs` runs of `steps` steps: the truth starts from `N(x0, P0)` and
    /// follows `x_{k+1} = F x_k + w_k`; each update measures `H x + v`.
    fn simulate(mut self, runs: usize, steps: usize, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let (l_p0, l_q) = (factor(&self.p0), factor(&self.q));
        let l_r: Vec<_> = self.updates.iter().map(|u| factor(&u.r)).collect();
        self.runs = (0..runs)
            .map(|_| {
                let mut x = &self.x0 + sample(&mut rng, &l_p0);
                let mut run = Run {
                    truth: Vec::with_capacity(steps),
                    z: Vec::with_capacity(steps),
                };
                for _ in 0..steps {
                    x = &self.f * &x + sample(&mut rng, &l_q);
                    let z = self
                        .updates
                        .iter()
                        .zip(&l_r)
                        .map(|(u, l)| &u.h * &x + sample(&mut rng, l))
                        .collect();
                    run.truth.push(x.clone());
                    run.z.push(z);
                }
                run
            })
            .collect();
        self
    }

    /// A constant-velocity target in the plane, state `[east, north, v_east, v_north]`
    /// (m, m/s), `dt = 1 s`, white-noise acceleration of spectral density `0.05 m²/s³`
    /// (Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to Tracking and
    /// Navigation*, sec. 6.3.2), position fixes with 3 m standard deviation: 20 runs of
    /// 50 steps.
    pub fn tracking(seed: u64) -> Self {
        let (dt, q) = (1.0f64, 0.05);
        #[rustfmt::skip]
        let f = DMatrix::from_row_slice(4, 4, &[
            1.0, 0.0, dt, 0.0,
            0.0, 1.0, 0.0, dt,
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
        ]);
        let (q11, q12, q22) = (q * dt.powi(3) / 3.0, q * dt.powi(2) / 2.0, q * dt);
        #[rustfmt::skip]
        let qd = DMatrix::from_row_slice(4, 4, &[
            q11, 0.0, q12, 0.0,
            0.0, q11, 0.0, q12,
            q12, 0.0, q22, 0.0,
            0.0, q12, 0.0, q22,
        ]);
        let h = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let scenario = Self {
            name: "tracking, n=4 m=2".to_string(),
            f,
            q: qd,
            x0: DVector::from_vec(vec![0.0, 0.0, 10.0, 5.0]),
            p0: DMatrix::from_diagonal(&DVector::from_vec(vec![100.0, 100.0, 4.0, 4.0])),
            updates: vec![Update {
                h,
                r: DMatrix::identity(2, 2) * 9.0,
            }],
            runs: Vec::new(),
        };
        scenario.simulate(20, 50, seed)
    }

    /// The classic ill-conditioned measurement problem (Grewal & Andrews, *Kalman
    /// Filtering: Theory and Practice*, sec. 6.2): `P0 = I₃`,
    /// `H = [[1, 1, 1], [1, 1, 1 + δ]]`, `R = δ² I`, with `δ` so small that `1 + δ² = 1` in
    /// the working precision. `batch`: one 2-vector update; otherwise the two rows as two
    /// scalar updates, one after the other. 200 runs of one step (`F = I`, `Q = 0`).
    pub fn ill_conditioned(delta: f64, batch: bool, seed: u64) -> Self {
        let rows = [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0 + delta]];
        let updates = if batch {
            vec![Update {
                h: DMatrix::from_fn(2, 3, |i, j| rows[i][j]),
                r: DMatrix::identity(2, 2) * (delta * delta),
            }]
        } else {
            rows.iter()
                .map(|row| Update {
                    h: DMatrix::from_row_slice(1, 3, row),
                    r: DMatrix::from_element(1, 1, delta * delta),
                })
                .collect()
        };
        let name = format!(
            "ill-cond. {}, δ={delta:.1e}",
            if batch { "2-vector" } else { "2 scalars" }
        );
        let scenario = Self {
            name,
            f: DMatrix::identity(3, 3),
            q: DMatrix::zeros(3, 3),
            x0: DVector::zeros(3),
            p0: DMatrix::identity(3, 3),
            updates,
            runs: Vec::new(),
        };
        scenario.simulate(200, 1, seed)
    }
}

/// The `δ` of the ill-conditioned problem for unit round-off `u`: `δ = √u / 2`, so that
/// `δ² = u/4 < u` and `1 + δ²` rounds to `1`, while `1 + δ` is still distinct from `1`.
pub fn ill_conditioning_delta(unit_roundoff: f64) -> f64 {
    unit_roundoff.sqrt() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use estimation_core::Real;

    fn check_delta<T: Real>() {
        let delta = ill_conditioning_delta(T::unit_roundoff().to_f64_lossless());
        let d = T::of(delta);
        assert_eq!(T::one() + d * d, T::one(), "{}", T::NAME);
        assert_ne!(T::one() + d, T::one(), "{}", T::NAME);
    }

    #[test]
    fn delta_is_lost_squared_but_not_alone() {
        check_delta::<f64>();
        check_delta::<f32>();
    }

    #[test]
    fn simulation_is_seeded_and_has_the_stated_noise() {
        let a = Scenario::tracking(3);
        let b = Scenario::tracking(3);
        assert_eq!(a.runs[7].z[9][0], b.runs[7].z[9][0]);
        assert_ne!(a.runs[7].z[9][0], Scenario::tracking(4).runs[7].z[9][0]);
        // measurement residuals against the truth: variance 9 m² per axis
        let res: Vec<f64> = a
            .runs
            .iter()
            .flat_map(|r| r.truth.iter().zip(&r.z))
            .flat_map(|(x, z)| {
                (&z[0] - &a.updates[0].h * x)
                    .iter()
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let var = res.iter().map(|e| e * e).sum::<f64>() / res.len() as f64;
        // 2000 samples: 5 standard errors of a variance estimate (σ² √(2/N))
        assert!(
            (var - 9.0).abs() < 5.0 * 9.0 * (2.0 / res.len() as f64).sqrt(),
            "{var}"
        );
    }
}
