//! `nav lkf`: run a linear Kalman filter problem from a JSON file.
//!
//! Each step `k` is a prediction `x̂ = F x̂ + B u_k`, `P = F P Fᵀ + Q` followed, when `z_k` is
//! not `null`, by the measurement update with `H`, `R` and the chosen filter. One JSON object
//! per step is written per line (JSON Lines). The formats are documented in
//! `book/src/lkf-format.md`.

mod json_text;
mod problem;
mod step_record;

pub use problem::Problem;

use crate::error::CliError;
use crate::filters::{FilterKindParser, Precision, build_consider};
use crate::health::Health;
use estimation_core::Real;
use estimation_core::filter::FilterKind;
use estimation_core::filter::{Gate, chi_square_quantile};
use estimation_core::linalg::Cholesky;
use nalgebra::{DMatrix, DVector};
use std::io::Write;
use std::path::PathBuf;
use step_record::StepRecord;

/// Run a linear Kalman filter on a problem file; one JSON object per step and line.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file (JSON with keys F, Q, H, R, x0, P0, z and optionally B, u).
    pub problem: PathBuf,
    /// The filter (the covariance update form, or a factored filter).
    #[arg(long, value_parser = FilterKindParser, default_value = "joseph")]
    pub filter: FilterKind,
    /// The working precision of the filter.
    #[arg(long, value_enum, default_value = "f64")]
    pub precision: Precision,
    /// Reject a measurement whose NIS exceeds the chi-square quantile of this probability.
    #[arg(long, value_name = "PROB")]
    pub gate: Option<f64>,
    /// Consider these states (0-based indices, comma separated): a Schmidt–Kalman filter that
    /// propagates them and lets their uncertainty enter every gain, but never updates them.
    /// With `--filter joseph` (covariance form) or `--filter ud` (UD form).
    #[arg(long, value_name = "I,J,...", value_delimiter = ',')]
    pub consider: Vec<usize>,
    /// Write the steps to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `nav lkf`.
pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(p) = args.gate {
        // validated here so that a bad value fails before any output
        chi_square_quantile(p, 1).map_err(|e| CliError::Option {
            option: "--gate",
            reason: format!("{p}: {e} (a probability such as 0.999)"),
        })?;
    }
    let problem = Problem::read(&args.problem)?;
    let (target, sink): (String, Box<dyn Write>) = match &args.output {
        Some(path) => {
            let file = std::fs::File::create(path).map_err(|source| CliError::Write {
                target: format!("`{}`", path.display()),
                source,
            })?;
            (format!("`{}`", path.display()), Box::new(file))
        }
        None => (
            "standard output".to_string(),
            Box::new(std::io::stdout().lock()),
        ),
    };
    let mut out = std::io::BufWriter::new(sink);
    let result = match args.precision {
        Precision::F64 => run_steps::<f64>(&problem, &args, &mut out, &target),
        Precision::F32 => run_steps::<f32>(&problem, &args, &mut out, &target),
    }
    .and_then(|()| {
        out.flush().map_err(|source| CliError::Write {
            target: target.clone(),
            source,
        })
    });
    match result {
        // a closed pipe (`nav lkf p.json | head`) ends the output, as for other Unix tools
        Err(CliError::Write { source, .. })
            if args.output.is_none() && source.kind() == std::io::ErrorKind::BrokenPipe =>
        {
            Ok(())
        }
        other => other,
    }
}

/// Converts to the working precision, failing where an `f64` value overflows `T`.
fn narrow<T: Real>(
    key: &'static str,
    step: Option<usize>,
    m: &DMatrix<f64>,
) -> Result<DMatrix<T>, CliError> {
    let out = m.map(T::of);
    match out.iter().position(|v| !v.is_finite()) {
        None => Ok(out),
        Some(i) => Err(CliError::Problem {
            key,
            step,
            reason: format!(
                "row {}, column {} ({:e}) overflows {}",
                i % m.nrows(),
                i / m.nrows(),
                m[i],
                T::NAME
            ),
        }),
    }
}

/// A matrix positive definite in `f64` may lose it when rounded to `f32`.
fn positive_definite_in<T: Real>(key: &'static str, m: &DMatrix<T>) -> Result<(), CliError> {
    Cholesky::new(m, key)
        .map(|_| ())
        .map_err(|e| CliError::Problem {
            key,
            step: None,
            reason: format!("is not positive definite once rounded to {} ({e})", T::NAME),
        })
}

fn narrow_vector<T: Real>(
    key: &'static str,
    step: Option<usize>,
    v: &DVector<f64>,
) -> Result<DVector<T>, CliError> {
    let m = narrow::<T>(
        key,
        step,
        &DMatrix::from_column_slice(v.len(), 1, v.as_slice()),
    )?;
    Ok(DVector::from_column_slice(m.as_slice()))
}

/// Runs every step of `problem` in precision `T` and writes one record per step.
fn run_steps<T: Real>(
    problem: &Problem,
    args: &Args,
    out: &mut impl Write,
    target: &str,
) -> Result<(), CliError> {
    let f = narrow::<T>("F", None, &problem.f)?;
    let q = narrow::<T>("Q", None, &problem.q)?;
    let h = narrow::<T>("H", None, &problem.h)?;
    let r = narrow::<T>("R", None, &problem.r)?;
    let p0 = narrow::<T>("P0", None, &problem.p0)?;
    positive_definite_in::<T>("P0", &p0)?;
    positive_definite_in::<T>("R", &r)?;
    let x0 = narrow_vector::<T>("x0", None, &problem.x0)?;
    let b = match &problem.input {
        Some((b, _)) => Some(narrow::<T>("B", None, b)?),
        None => None,
    };
    let gate = args
        .gate
        .map_or(Gate::None, |p| Gate::Probability(T::of(p)));
    let mut filter = build_consider::<T>(args.filter, x0, p0, &args.consider)?;
    for (k, zk) in problem.z.iter().enumerate() {
        let step_error = |stage| {
            move |source| CliError::Step {
                step: k,
                stage,
                source,
            }
        };
        let mut x_pred = &f * filter.estimate();
        if let (Some(b), Some((_, u))) = (&b, &problem.input) {
            x_pred += b * narrow_vector::<T>("u", Some(k), &u[k])?;
        }
        filter
            .time_update(x_pred, &f, &q)
            .map_err(step_error("predict"))?;
        let (mut nis, mut gated) = (None, false);
        if let Some(z) = zk {
            let z = narrow_vector::<T>("z", Some(k), z)?;
            let innovation = z - &h * filter.estimate();
            let report = filter
                .measurement_update(&innovation, &h, &r, gate)
                .map_err(step_error("update"))?;
            nis = Some(report.nis.to_f64_lossless());
            gated = !report.accepted;
        }
        let p = filter.covariance_matrix();
        let record = StepRecord::new(k, filter.estimate(), &p, nis, gated, Health::of(&p));
        record.write_line(out).map_err(|source| CliError::Write {
            target: target.to_string(),
            source,
        })?;
    }
    Ok(())
}
