//! One line of `nav lkf` output.

use crate::health::Health;
use estimation_core::Real;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::io::Write;

/// The state after step `k` (prediction, then update when a measurement is present).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepRecord {
    /// Step index (0-based, the index into `z`).
    pub k: usize,
    /// The estimate `x̂(+)`.
    pub x: Vec<f64>,
    /// The covariance `P(+)`, row major.
    #[serde(rename = "P")]
    pub p: Vec<Vec<f64>>,
    /// The normalized innovation squared, `null` on a predict-only step.
    pub nis: Option<f64>,
    /// Whether the gate rejected the measurement (the step is then a prediction only).
    pub gated: bool,
    /// Health of `P(+)`.
    pub health: Health,
}

impl StepRecord {
    /// A record from the filter's belief (values widened to `f64`).
    pub fn new<T: Real>(
        k: usize,
        x: &DVector<T>,
        p: &DMatrix<T>,
        nis: Option<f64>,
        gated: bool,
        health: Health,
    ) -> Self {
        let rows = (0..p.nrows())
            .map(|i| p.row(i).iter().map(|v| v.to_f64_lossless()).collect())
            .collect();
        Self {
            k,
            x: x.iter().map(|v| v.to_f64_lossless()).collect(),
            p: rows,
            nis,
            gated,
            health,
        }
    }

    /// Writes the record as one line of JSON.
    pub fn write_line(&self, out: &mut impl Write) -> std::io::Result<()> {
        serde_json::to_writer(&mut *out, self)?;
        out.write_all(b"\n")
    }
}
