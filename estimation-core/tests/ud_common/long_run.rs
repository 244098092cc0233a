//! The long-run round-off experiment shared by `examples/roundoff_long_run.rs` and
//! `tests/ud_long_run.rs`: f32 filters over many steps on a slowly observed system, compared
//! with an f64 Joseph reference run on the same inputs.
#![allow(dead_code)]

use super::Rng;
use estimation_core::Real;
use estimation_core::filter::{
    Conventional, DeVries, Filter, Gate, Joseph, JosephCongruence, Kalman,
};
use estimation_core::model::ContinuousLinear;
use estimation_core::ud::Ud;
use nalgebra::{Matrix1, Matrix3, RowVector3, SymmetricEigen, Vector1, Vector3};

/// The system: a horizontal INS error channel in the Schuler loop, `x = [δp, δv, b]`
/// (position error m, velocity error m/s, accelerometer bias m/s²):
/// `δṗ = δv`, `δv̇ = −ω_s² δp + b`, `ḃ = −b/τ + w` (first-order Gauss–Markov bias), with a
/// precise position fix once every `every` steps. Stationary, so the state stays bounded
/// and f32 can represent it over any run length; only the covariance arithmetic differs.
#[derive(Debug, Clone, Copy)]
pub struct System {
    /// Time step (s).
    pub dt: f64,
    /// Bias standard deviation (m/s²).
    pub sigma_b: f64,
    /// Bias correlation time (s).
    pub tau: f64,
    /// Position-fix variance (m²).
    pub r: f64,
    /// Steps between fixes.
    pub every: usize,
}

impl Default for System {
    fn default() -> Self {
        Self {
            dt: 1.0,
            sigma_b: 1e-4,
            tau: 3600.0,
            r: 1e-4,
            every: 100,
        }
    }
}

impl System {
    /// Schuler frequency `√(g/R)` (rad/s).
    pub const OMEGA_S: f64 = 1.240_6e-3;

    /// `(Φ, Q)` (f64) by Van Loan's method.
    pub fn discretize(&self) -> (Matrix3<f64>, Matrix3<f64>) {
        let w2 = Self::OMEGA_S * Self::OMEGA_S;
        let model = ContinuousLinear {
            f: Matrix3::new(0.0, 1.0, 0.0, -w2, 0.0, 1.0, 0.0, 0.0, -1.0 / self.tau),
            g: Vector3::new(0.0, 0.0, 1.0),
            qc: Matrix1::new(2.0 * self.sigma_b * self.sigma_b / self.tau),
        };
        model.discretize(self.dt).unwrap()
    }
}

/// What became of one f32 filter.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Form name.
    pub form: &'static str,
    /// First step at which an operation failed, and the error.
    pub failed: Option<(usize, String)>,
    /// First measurement epoch at which `P` had a negative diagonal element.
    pub first_negative_diagonal: Option<usize>,
    /// First measurement epoch at which the symmetric part of `P` had a negative eigenvalue.
    pub first_negative_eigenvalue: Option<usize>,
    /// Largest `‖P − P_ref‖_F / ‖P_ref‖_F` over the measurement epochs.
    pub max_relative_error: f64,
    /// `‖P − P_ref‖_F / ‖P_ref‖_F` at the last epoch reached.
    pub final_relative_error: f64,
    /// Largest `|x − x_ref|_i / σ_ref,i` over the epochs (estimate drift in reference sigmas).
    pub max_state_drift_sigma: f64,
    /// Steps completed.
    pub steps: usize,
}

trait Track {
    fn step(&mut self, phi: &Matrix3<f32>, q: &Matrix3<f32>) -> Result<(), String>;
    fn fix(&mut self, z: f32, h: &RowVector3<f32>, r: f32) -> Result<(), String>;
    fn p(&self) -> Matrix3<f32>;
    fn x(&self) -> Vector3<f32>;
}

impl<F: Filter<f32, nalgebra::U3>> Track for F {
    fn step(&mut self, phi: &Matrix3<f32>, q: &Matrix3<f32>) -> Result<(), String> {
        let xp = phi * self.state();
        self.propagate(xp, phi, q).map_err(|e| e.to_string())
    }
    fn fix(&mut self, z: f32, h: &RowVector3<f32>, r: f32) -> Result<(), String> {
        let nu = Vector1::new(z - (h * self.state())[0]);
        self.correct(&nu, h, &Matrix1::new(r), Gate::None)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
    fn p(&self) -> Matrix3<f32> {
        self.covariance()
    }
    fn x(&self) -> Vector3<f32> {
        *self.state()
    }
}

/// Runs the experiment for `steps` steps with measurement noise drawn from a seeded
/// generator; returns one summary per f32 form (conventional, Joseph, Joseph as the explicit
/// congruence, De Vries, UD).
pub fn run(sys: System, steps: usize, seed: u64) -> Vec<Summary> {
    let mut rng = Rng::new(seed);
    let (phi, q) = sys.discretize();
    let (phi32, q32) = (phi.map(|v| v as f32), q.map(|v| v as f32));
    let h = RowVector3::new(1.0, 0.0, 0.0);
    let h32 = h.map(|v| v as f32);
    let p0 = Matrix3::from_diagonal(&Vector3::new(100.0, 1.0, sys.sigma_b * sys.sigma_b));
    let p0_32 = p0.map(|v| v as f32);
    let mut reference = Kalman::new(Vector3::zeros(), p0, Joseph).unwrap();
    let mut filters: Vec<(&'static str, Box<dyn Track>)> = vec![
        (
            "conventional",
            Box::new(Kalman::new(Vector3::zeros(), p0_32, Conventional).unwrap()),
        ),
        (
            "joseph",
            Box::new(Kalman::new(Vector3::zeros(), p0_32, Joseph).unwrap()),
        ),
        (
            "joseph-congruence",
            Box::new(Kalman::new(Vector3::zeros(), p0_32, JosephCongruence).unwrap()),
        ),
        (
            "devries",
            Box::new(Kalman::new(Vector3::zeros(), p0_32, DeVries).unwrap()),
        ),
        ("ud", Box::new(Ud::new(Vector3::zeros(), p0_32).unwrap())),
    ];
    let mut out: Vec<Summary> = filters
        .iter()
        .map(|(form, _)| Summary {
            form,
            ..Summary::default()
        })
        .collect();
    let chol_q = q.cholesky().map(|c| c.l()).unwrap_or(Matrix3::zeros());
    let mut truth = Vector3::new(3.0, 0.1, sys.sigma_b);
    for k in 1..=steps {
        let w = Vector3::new(rng.normal(), rng.normal(), rng.normal());
        truth = phi * truth + chol_q * w;
        let xp = phi * reference.state();
        reference.propagate(xp, &phi, &q).unwrap();
        for ((_, f), s) in filters.iter_mut().zip(out.iter_mut()) {
            if s.failed.is_none()
                && let Err(e) = f.step(&phi32, &q32)
            {
                s.failed = Some((k, e));
            }
        }
        if k % sys.every != 0 {
            continue;
        }
        let z = (h * truth)[0] + sys.r.sqrt() * rng.normal();
        let nu = Vector1::new(z - (h * reference.state())[0]);
        reference
            .correct(&nu, &h, &Matrix1::new(sys.r), Gate::None)
            .unwrap();
        let p_ref = reference.covariance();
        for ((_, f), s) in filters.iter_mut().zip(out.iter_mut()) {
            if s.failed.is_some() {
                continue;
            }
            if let Err(e) = f.fix(z as f32, &h32, sys.r as f32) {
                s.failed = Some((k, e));
                continue;
            }
            s.steps = k;
            let p = f.p().map(|v| v.to_f64_lossless());
            let sym = (p + p.transpose()) * 0.5;
            if s.first_negative_diagonal.is_none() && p.diagonal().min() < 0.0 {
                s.first_negative_diagonal = Some(k);
            }
            if s.first_negative_eigenvalue.is_none()
                && SymmetricEigen::new(sym).eigenvalues.min() < 0.0
            {
                s.first_negative_eigenvalue = Some(k);
            }
            let e = (p - p_ref).norm() / p_ref.norm();
            s.max_relative_error = s.max_relative_error.max(e);
            s.final_relative_error = e;
            let dx = f.x().map(|v| v as f64) - reference.state();
            for i in 0..3 {
                s.max_state_drift_sigma = s
                    .max_state_drift_sigma
                    .max(dx[i].abs() / p_ref[(i, i)].sqrt());
            }
        }
    }
    for s in &mut out {
        if s.failed.is_none() {
            s.steps = steps;
        }
    }
    out
}

/// The summaries as a Markdown table.
pub fn markdown(rows: &[Summary]) -> String {
    let mut s = String::from(
        "| form (f32) | failed | first P_ii < 0 | first λ_min < 0 | max ‖P−P_ref‖/‖P_ref‖ | final | max drift (σ_ref) |\n|---|---|---|---|---|---|---|\n",
    );
    let opt = |v: Option<usize>| v.map_or("never".to_string(), |k| format!("step {k}"));
    for r in rows {
        let failed = r
            .failed
            .as_ref()
            .map_or("no".to_string(), |(k, e)| format!("step {k}: {e}"));
        s += &format!(
            "| {} | {} | {} | {} | {:.2e} | {:.2e} | {:.2e} |\n",
            r.form,
            failed,
            opt(r.first_negative_diagonal),
            opt(r.first_negative_eigenvalue),
            r.max_relative_error,
            r.final_relative_error,
            r.max_state_drift_sigma
        );
    }
    s
}
