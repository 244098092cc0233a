//! `nav identify-noise PROBLEM.json`: estimate `Q` and `R` of a `nav lkf` problem from its
//! measurements by autocovariance least squares (Odelson, Rajamani & Rawlings 2006).
//!
//! The problem's `Q` and `R` are the initial tuning: they give the steady-state gain of the
//! filter whose innovations are analysed. `G = I`, so `Q` is the `n × n` process noise
//! covariance of `x_{k+1} = F x_k + B u_k + w_k`. Every step must carry a measurement.

use crate::error::CliError;
use crate::lkf::Problem;
use crate::select_sensors::{json_matrix, write_json};
use clap::ValueEnum;
use estimation_core::convex::noise::{
    NoiseModel, NoiseStructure, identify_noise, innovations, steady_state_gain,
};
use nalgebra::{DMatrix, DVector};
use serde_json::json;
use std::path::PathBuf;

/// Estimate Q and R from the innovations of a `nav lkf` problem (autocovariance least
/// squares); JSON output.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file (`nav lkf` JSON; every `z` must be present).
    pub problem: PathBuf,
    /// Number of autocovariance lags fitted.
    #[arg(long, default_value_t = 15)]
    pub lags: usize,
    /// Innovations discarded at the start (the transient from `x0`, `P0`).
    #[arg(long, default_value_t = 50)]
    pub burn_in: usize,
    /// Which entries are estimated (`full` needs the `sdp` build feature).
    #[arg(long, value_enum, default_value = "diagonal")]
    pub structure: StructureChoice,
    /// Write the JSON to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// The unknown entries on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StructureChoice {
    /// Diagonal `Q` and `R`.
    Diagonal,
    /// Full symmetric positive semidefinite `Q` and `R`.
    Full,
}

/// Runs `nav identify-noise`.
pub fn run(args: Args) -> Result<(), CliError> {
    let structure = match args.structure {
        StructureChoice::Diagonal => NoiseStructure::Diagonal,
        #[cfg(feature = "sdp")]
        StructureChoice::Full => NoiseStructure::Full,
        #[cfg(not(feature = "sdp"))]
        StructureChoice::Full => {
            return Err(CliError::Option {
                option: "--structure",
                reason: "full needs nav built with the `sdp` feature (system BLAS)".into(),
            });
        }
    };
    let problem = Problem::read(&args.problem)?;
    let z: Vec<DVector<f64>> = problem
        .z
        .iter()
        .enumerate()
        .map(|(k, zk)| {
            zk.clone().ok_or(CliError::Problem {
                key: "z",
                step: Some(k),
                reason: "identify-noise needs a measurement at every step, found null".into(),
            })
        })
        .collect::<Result<_, _>>()?;
    if args.burn_in + args.lags >= z.len() {
        return Err(CliError::Option {
            option: "--burn-in",
            reason: format!(
                "{} discarded plus {} lags leave nothing of the {} steps",
                args.burn_in,
                args.lags,
                z.len()
            ),
        });
    }
    let n = problem.f.nrows();
    let model = NoiseModel {
        f: problem.f.clone(),
        g: DMatrix::identity(n, n),
        h: problem.h.clone(),
    };
    let convex = |source| CliError::Convex {
        command: "identify-noise",
        source,
    };
    let gain = steady_state_gain(&model, &problem.q, &problem.r).map_err(convex)?;
    let input = problem.input.as_ref().map(|(b, u)| (b, u.as_slice()));
    let e = innovations(&model, &gain, &problem.x0, &z, input).map_err(convex)?;
    let estimate =
        identify_noise(&model, &gain, &e[args.burn_in..], args.lags, structure).map_err(convex)?;
    let value = json!({
        "Q": json_matrix(&estimate.q),
        "R": json_matrix(&estimate.r),
        "lags": estimate.lags,
        "samples": estimate.samples,
        "burn_in": args.burn_in,
        "unknowns": estimate.parameters,
        "residual_rms": estimate.residual,
        "gain": json_matrix(&gain),
    });
    write_json(&value, args.output.as_deref())
}
