//! The analysis a navigation engineer reads: rank, singular values, and the unobservable
//! and weakest directions in state names.

use super::basis::{NamedDirection, readable_basis};
use super::degree::{DirectionObservability, StateObservability, svd_measures};
use super::matrix::{observability_matrix, to_dynamic};
use super::rank::{SvdRank, Tolerance};
use super::scaling::{ScalingKind, StateScaling};
use crate::{EstimationError, Result, StateLayout};
use nalgebra::{DMatrix, DVector, Dim, Matrix, RawStorage};

/// What to analyse with: state names, state scaling, rank tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Analyzer {
    layout: StateLayout,
    scaling: StateScaling,
    tolerance: Tolerance,
}

impl Analyzer {
    /// An analyzer for the states of `layout`, unscaled, with the default tolerance.
    pub fn new(layout: StateLayout) -> Self {
        Self {
            layout,
            scaling: StateScaling::none(),
            tolerance: Tolerance::Default,
        }
    }

    /// Sets the state scaling (it must fit the layout's dimension).
    pub fn with_scaling(mut self, scaling: StateScaling) -> Result<Self> {
        scaling.check_dim(self.layout.dim())?;
        self.scaling = scaling;
        Ok(self)
    }

    /// Sets the rank tolerance.
    pub fn with_tolerance(mut self, tolerance: Tolerance) -> Result<Self> {
        tolerance.validate()?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// The state scaling.
    pub fn scaling(&self) -> &StateScaling {
        &self.scaling
    }

    /// The rank tolerance.
    pub fn tolerance(&self) -> Tolerance {
        self.tolerance
    }

    fn check_states(&self, n: usize) -> Result<()> {
        if n != self.layout.dim() {
            return Err(EstimationError::DimensionMismatch {
                what: "observability matrix columns vs. state layout",
                expected: (self.layout.dim(), self.layout.dim()),
                found: (n, n),
            });
        }
        Ok(())
    }

    /// Analyses the time-invariant pair `(Φ, H)` through `𝒪 = [H; HΦ; …; HΦⁿ⁻¹]`.
    pub fn analyze_pair<R1: Dim, C1: Dim, S1, R2: Dim, C2: Dim, S2>(
        &self,
        phi: &Matrix<f64, R1, C1, S1>,
        h: &Matrix<f64, R2, C2, S2>,
    ) -> Result<ObservabilityReport>
    where
        S1: RawStorage<f64, R1, C1>,
        S2: RawStorage<f64, R2, C2>,
    {
        self.analyze_matrix(&observability_matrix(phi, h)?)
    }

    /// Analyses any observability-type matrix (rows: measurements of the initial state;
    /// columns: the states in state units).
    pub fn analyze_matrix<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &self,
        o: &Matrix<f64, R, C, S>,
    ) -> Result<ObservabilityReport> {
        let mut o = to_dynamic(o);
        let rows = o.nrows();
        self.analyze_scaled_owned(&mut o, rows)
    }

    /// Analyses a matrix already scaled by the analyzer's units (`𝒪 S`) that stands for a
    /// stack of `stacked_rows` rows (e.g. its QR-compressed triangular factor).
    pub fn analyze_scaled(
        &self,
        scaled: &DMatrix<f64>,
        stacked_rows: usize,
    ) -> Result<ObservabilityReport> {
        self.check_states(scaled.ncols())?;
        let svd = SvdRank::with_row_count(scaled, stacked_rows, self.tolerance)?;
        Ok(self.report(svd, stacked_rows))
    }

    fn analyze_scaled_owned(
        &self,
        o: &mut DMatrix<f64>,
        rows: usize,
    ) -> Result<ObservabilityReport> {
        self.check_states(o.ncols())?;
        self.scaling.scale_columns(o)?;
        let svd = SvdRank::with_row_count(o, rows, self.tolerance)?;
        Ok(self.report(svd, rows))
    }

    fn report(&self, svd: SvdRank, rows: usize) -> ObservabilityReport {
        let n = self.layout.dim();
        let unobservable = readable_basis(&svd.null_space())
            .column_iter()
            .map(|c| NamedDirection::new(&c.into_owned(), &self.layout))
            .collect();
        let (states, directions) = svd_measures(&svd, &self.layout);
        ObservabilityReport {
            layout: self.layout.clone(),
            scaling: self.scaling.kind(),
            units: self.scaling.units(n),
            rows,
            tolerance: self.tolerance,
            unobservable,
            states,
            directions,
            svd,
        }
    }
}

/// The result of an observability analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct ObservabilityReport {
    /// The state names.
    pub layout: StateLayout,
    /// Which units the analysis used.
    pub scaling: ScalingKind,
    /// The units `s_i` (ones without scaling).
    pub units: DVector<f64>,
    /// Rows of the (stacked) observability matrix.
    pub rows: usize,
    /// The tolerance rule.
    pub tolerance: Tolerance,
    /// A readable basis of the unobservable subspace (scaled coordinates), sparsest first.
    pub unobservable: Vec<NamedDirection>,
    /// Per-state measures from the singular values.
    pub states: Vec<StateObservability>,
    /// Every right singular direction with its singular value, weakest first.
    pub directions: Vec<DirectionObservability>,
    svd: SvdRank,
}

impl ObservabilityReport {
    /// The numerical rank.
    pub fn rank(&self) -> usize {
        self.svd.rank()
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.units.len()
    }

    /// Whether every state is observable.
    pub fn is_observable(&self) -> bool {
        self.rank() == self.dim()
    }

    /// Singular values of the scaled matrix, descending.
    pub fn singular_values(&self) -> &[f64] {
        self.svd.singular_values()
    }

    /// The rank threshold `τ` applied to the singular values.
    pub fn threshold(&self) -> f64 {
        self.svd.threshold()
    }

    /// Orthonormal basis of the unobservable subspace in scaled coordinates `x̃`.
    pub fn null_space_scaled(&self) -> DMatrix<f64> {
        self.svd.null_space()
    }

    /// A basis of the unobservable subspace in state units, `S · null_space_scaled()`.
    pub fn null_space(&self) -> DMatrix<f64> {
        let mut z = self.svd.null_space();
        for (i, mut row) in z.row_iter_mut().enumerate() {
            row *= self.units[i];
        }
        z
    }

    /// The observable directions with the smallest singular values (at most `count`).
    pub fn weakest_observable(&self, count: usize) -> Vec<&DirectionObservability> {
        self.directions
            .iter()
            .filter(|d| d.singular_value > self.threshold())
            .take(count)
            .collect()
    }

    /// The SVD behind the report.
    pub fn svd(&self) -> &SvdRank {
        &self.svd
    }
}

fn tolerance_rule(t: Tolerance) -> String {
    match t {
        Tolerance::Default => "max(rows, cols)·ε·σ_max".to_string(),
        Tolerance::Relative(r) => format!("{r:e}·σ_max"),
        Tolerance::Absolute(a) => format!("absolute {a:e}"),
    }
}

impl std::fmt::Display for ObservabilityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.dim();
        writeln!(
            f,
            "rank {} of {} ({}×{} observability matrix, states in {})",
            self.rank(),
            n,
            self.rows,
            n,
            self.scaling
        )?;
        writeln!(
            f,
            "threshold τ = {:.3e} ({})",
            self.threshold(),
            tolerance_rule(self.tolerance)
        )?;
        let sv: Vec<String> = self
            .singular_values()
            .iter()
            .map(|s| format!("{s:.3e}"))
            .collect();
        writeln!(f, "singular values: {}", sv.join(" "))?;
        if self.unobservable.is_empty() {
            writeln!(f, "unobservable: none")?;
        } else {
            for d in &self.unobservable {
                writeln!(f, "unobservable: {d}")?;
            }
        }
        for d in self.weakest_observable(3) {
            writeln!(
                f,
                "weakest observable: σ/σ_max = {:.3e}: {}",
                d.relative, d.direction
            )?;
        }
        Ok(())
    }
}
