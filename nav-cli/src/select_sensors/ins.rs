//! The INS application of sensor selection: which aids, and when, make the error model
//! observable along a trajectory.
//!
//! The candidates are aid measurements at candidate epochs `t_k = k · every` of a simulated
//! trajectory (the cases of `nav observability`, [`InsCase`]): GNSS position and GNSS
//! velocity (antenna lever arm `l^B`), the non-holonomic constraint (NHC) and, on the legs
//! at rest, the zero-velocity update (ZUPT). Each candidate's `H` is the aid's generated
//! `H` (`aiding_models::generated`, at the epoch's true attitude, velocity, gyro rate and
//! latitude), mapped to the initial error state by the model's transition,
//! `H_i Φ(t_k, 0)` with `Φ(t_k, 0) = Φ_{k−1} ⋯ Φ_0` (no process noise: deterministic
//! observability, as in `nav observability`). A selection `S` then has the information
//! `P₀⁻¹ + Σ_{i∈S} Φᵀ H_iᵀ R_i⁻¹ H_i Φ` about `δx(0)`, and it makes the model observable
//! exactly when the stacked rows `H_i Φ(t_k, 0)`, `i ∈ S`, have full rank. Everything is
//! in prior units (`δx = S y`, `S = diag(√P0_ii)`): the information matrices then span
//! ten orders of magnitude less (gyro biases of 1 °/h against positions of 10 m), which the
//! barrier method needs, and the D-optimal choice does not depend on the scaling.

use crate::observability::{InsCase, InsModel, ObservabilityCliError, TrajectoryKind, nav_points};
use aiding_models::generated::{
    gnss_position_h15, gnss_velocity_h15, gnss_velocity_h21, nhc_h15, zupt_h15,
};
use estimation_core::StateLayout;
use estimation_core::convex::selection::Candidate;
use estimation_core::observability::{Analyzer, ObservabilityReport, StateScaling, Tolerance};
use ins_models::error_model::NavPoint;
use nalgebra::{DMatrix, SMatrix, Vector3};

/// An aid kind of the candidate schedules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AidKind {
    /// GNSS antenna position, σ = 1 m per axis.
    GnssPosition,
    /// GNSS antenna velocity, σ = 0.05 m/s per axis.
    GnssVelocity,
    /// Non-holonomic constraint (zero lateral and vertical body velocity), σ = 0.1 m/s.
    Nhc,
    /// Zero-velocity update (only on legs at rest), σ = 0.01 m/s.
    Zupt,
}

impl AidKind {
    /// Every kind, in report order.
    pub const ALL: [AidKind; 4] = [
        AidKind::GnssPosition,
        AidKind::GnssVelocity,
        AidKind::Nhc,
        AidKind::Zupt,
    ];

    /// The name used in reports (that of `aiding_models`).
    pub fn name(self) -> &'static str {
        match self {
            AidKind::GnssPosition => "gnss_position",
            AidKind::GnssVelocity => "gnss_velocity",
            AidKind::Nhc => "nhc",
            AidKind::Zupt => "zupt",
        }
    }

    /// Standard deviation of each component.
    pub fn sigma(self) -> f64 {
        match self {
            AidKind::GnssPosition => 1.0,
            AidKind::GnssVelocity => 0.05,
            AidKind::Nhc => 0.1,
            AidKind::Zupt => 0.01,
        }
    }
}

/// The GNSS antenna lever arm of the cases, body axes (front, right, down) \[m\].
pub const LEVER_ARM_B: Vector3<f64> = Vector3::new(0.8, 0.3, -1.2);

/// One candidate measurement: an aid at an epoch, mapped to the initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct AidCandidate {
    /// The aid.
    pub aid: AidKind,
    /// The epoch time \[s\].
    pub time: f64,
    /// `H Φ(t, 0) S` (prior units, see [`Schedule::candidates`]) and `R`.
    pub candidate: Candidate,
}

/// The candidate schedule of one case.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// The case (model, trajectory, transitions, prior).
    pub case: InsCase,
    /// The candidates, epoch by epoch, aids in [`AidKind::ALL`] order, in prior units
    /// (`H Φ(t, 0) S`, `S = diag(√P0_ii)`: the prior of the scaled state is `I`).
    pub candidates: Vec<AidCandidate>,
}

/// Columns `0..n` of a 15-column `H` (zero-padded past 15: the aids other than GNSS
/// velocity do not see the scale factors).
fn resize<const M: usize>(h: &SMatrix<f64, M, 15>, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(M, n, |i, j| if j < 15 { h[(i, j)] } else { 0.0 })
}

fn dynamic<const M: usize, const N: usize>(h: &SMatrix<f64, M, N>) -> DMatrix<f64> {
    DMatrix::from_column_slice(M, N, h.as_slice())
}

/// `H` of `aid` at the nav point `nav` for an `n`-state model (the generated `H`).
pub fn aid_h(aid: AidKind, nav: &NavPoint<f64>, n: usize) -> DMatrix<f64> {
    let (c, l) = (&nav.c_b_l, &LEVER_ARM_B);
    match aid {
        AidKind::GnssPosition => resize(&gnss_position_h15(c, l), n),
        AidKind::GnssVelocity if n == 21 => {
            dynamic(&gnss_velocity_h21(nav.latitude, c, &nav.angular_rate_b, l))
        }
        AidKind::GnssVelocity => resize(
            &gnss_velocity_h15(nav.latitude, c, &nav.angular_rate_b, l),
            n,
        ),
        AidKind::Nhc => resize(&nhc_h15(&nav.velocity_l, c), n),
        AidKind::Zupt => resize(&zupt_h15(), n),
    }
}

impl Schedule {
    /// The candidates of `model` along `trajectory`: every aid at `t = 0, every, 2·every, …`
    /// (ZUPT only where the vehicle is at rest); transitions over `interval` seconds.
    pub fn new(
        model: InsModel,
        trajectory: TrajectoryKind,
        interval: f64,
        every: f64,
    ) -> Result<Self, ObservabilityCliError> {
        let case = InsCase::new(
            model,
            crate::observability::Aid::GnssPosition,
            trajectory,
            interval,
        )?;
        let stride = (every / interval).round();
        if !(stride >= 1.0 && (stride * interval - every).abs() < 1e-9 * every) {
            return Err(ObservabilityCliError::Option {
                option: "every",
                reason: format!(
                    "{every} s: must be a positive multiple of --interval ({interval} s)"
                ),
            });
        }
        let stride = stride as usize;
        let n = case.layout.dim();
        let points = nav_points(&case.legs, interval, case.epochs.len())?;
        // prior units: δx = S y with S = diag(√P0_ii), so that y has the prior I
        let scale = DMatrix::from_diagonal(&case.p0.diagonal().map(f64::sqrt));
        let mut phi = DMatrix::<f64>::identity(n, n);
        let mut candidates = vec![];
        for (k, epoch) in case.epochs.iter().enumerate() {
            if k % stride == 0 {
                let nav = &points[k];
                for aid in AidKind::ALL {
                    let at_rest = crate::observability::leg_name(&case.legs[case.leg_of_epoch[k]])
                        .0
                        == "static";
                    if aid == AidKind::Zupt && !at_rest {
                        continue;
                    }
                    let h = aid_h(aid, nav, n);
                    let s2 = aid.sigma() * aid.sigma();
                    candidates.push(AidCandidate {
                        aid,
                        time: case.times[k],
                        candidate: Candidate {
                            r: DMatrix::identity(h.nrows(), h.nrows()) * s2,
                            h: h * &phi * &scale,
                        },
                    });
                }
            }
            phi = &epoch.phi * phi;
        }
        Ok(Self { case, candidates })
    }

    /// The candidates as the selection problem sees them.
    pub fn selection_candidates(&self) -> Vec<Candidate> {
        self.candidates
            .iter()
            .map(|c| c.candidate.clone())
            .collect()
    }

    /// The prior covariance of the scaled state: `I`.
    pub fn scaled_prior(&self) -> DMatrix<f64> {
        let n = self.case.layout.dim();
        DMatrix::identity(n, n)
    }

    /// The observability of the candidates `chosen` (their stacked rows `H Φ(t, 0) S`), in
    /// the units of the prior standard deviations.
    pub fn observability(
        &self,
        chosen: &[usize],
        tolerance: Tolerance,
    ) -> Result<ObservabilityReport, ObservabilityCliError> {
        let layout: &StateLayout = &self.case.layout;
        let n = layout.dim();
        let rows: usize = chosen
            .iter()
            .map(|&i| self.candidates[i].candidate.h.nrows())
            .sum();
        let mut o = DMatrix::zeros(rows, n);
        let mut r = 0;
        for &i in chosen {
            let h = &self.candidates[i].candidate.h;
            o.view_mut((r, 0), (h.nrows(), n)).copy_from(h);
            r += h.nrows();
        }
        let analyzer = Analyzer::new(layout.clone())
            .with_scaling(StateScaling::none())?
            .with_tolerance(tolerance)?;
        Ok(analyzer.analyze_matrix(&o)?)
    }

    /// The candidates of one aid kind.
    pub fn of_kind(&self, aid: AidKind) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&i| self.candidates[i].aid == aid)
            .collect()
    }
}
