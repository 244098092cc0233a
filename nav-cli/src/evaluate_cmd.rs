//! `nav evaluate`: a navigation solution against RTK-fixed GNSS, with the drive_0708
//! protocol (see [`nav_engine::evaluate`]).

use std::path::PathBuf;

use nalgebra::Vector3;

use nav_engine::evaluate::{
    Evaluation, EvaluationConfig, EvaluationError, Outages, Reference, evaluate,
};
use nav_engine::io::kfgins_nav::NavResultReader;

/// Evaluate a navigation solution against a reference (the drive_0708 protocol)
///
/// Horizontal and vertical RMS over all epochs, and the maxima inside each GNSS outage.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Navigation solution in the KF-GINS result format (plain or .gz).
    #[arg(long)]
    pub solution: PathBuf,
    /// Reference: RTKLIB .pos (Q = 1 epochs are used) or a KF-GINS GNSS file.
    #[arg(long)]
    pub reference: PathBuf,
    /// JSON file with an `outages` array of \[start, end\] GPS seconds of week (e.g. info.json).
    #[arg(long)]
    pub outages: Option<PathBuf>,
    /// Print the figures as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Antenna lever arm in the vehicle frame, forward,right,down \[m\].
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, -0.05, 0.0], allow_hyphen_values = true)]
    pub lever_arm: Vec<f64>,
    /// Seconds after the first reference epoch left out of the all-epoch figures.
    #[arg(long, default_value_t = 100.0)]
    pub skip: f64,
}

/// Runs the evaluation and prints it.
pub fn run(args: Args) -> Result<(), EvaluationError> {
    let evaluation = evaluate_files(&args)?;
    if args.json {
        match serde_json::to_string_pretty(&evaluation.to_json(args.skip)) {
            Ok(text) => println!("{text}"),
            Err(e) => println!("{{\"error\": \"{e}\"}}"),
        }
    } else {
        print!("{}", table(&evaluation));
    }
    Ok(())
}

/// Reads the files named in `args` and evaluates.
pub fn evaluate_files(args: &Args) -> Result<Evaluation, EvaluationError> {
    let reference = Reference::from_file(&args.reference)?;
    let outages = args
        .outages
        .as_ref()
        .map(Outages::from_json_file)
        .transpose()?;
    let lever = match args.lever_arm.as_slice() {
        [x, y, z] => Vector3::new(*x, *y, *z),
        other => {
            return Err(EvaluationError::BadArgument(format!(
                "--lever-arm needs 3 comma-separated values, got {}",
                other.len()
            )));
        }
    };
    let config = EvaluationConfig {
        lever_arm: lever,
        skip: args.skip,
    };
    evaluate(
        NavResultReader::open(&args.solution)?,
        &reference,
        outages.as_ref(),
        &config,
    )
}

/// A human-readable table of an evaluation.
pub fn table(e: &Evaluation) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let a = &e.all_after_skip;
    let _ = writeln!(
        s,
        "solution epochs {}, reference epochs evaluated {} ({} after the skip)",
        e.n_nav_epochs, e.n_eval_gnss, a.n
    );
    let _ = writeln!(
        s,
        "all epochs:  rms H {:.4} m  max H {:.4} m  rms V {:.4} m  max V {:.4} m{}",
        a.rms_h,
        a.max_h,
        a.rms_v,
        a.max_v,
        a.rms_vel3
            .map(|v| format!("  rms vel3 {v:.4} m/s"))
            .unwrap_or_default()
            + &a.inside_3sigma_h
                .map(|f| format!("  inside 3σ H {:.1} %", 100.0 * f))
                .unwrap_or_default()
    );
    if let Some(o) = &e.outages_all {
        let sigma = o.inside_3sigma_h_in.is_some();
        let _ = writeln!(
            s,
            "outage  start[s]  epochs  max H [m]  max V [m]  end H [m]{}",
            if sigma { "  max H/3σ  in 3σ H" } else { "" }
        );
        for p in &e.per_outage {
            let honest = match (p.max_h_over_3sigma, p.inside_3sigma_h) {
                (Some(r), Some(f)) => format!("  {r:>8.2}  {:>6.1} %", 100.0 * f),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "{:>6}  {:>8.1}  {:>6}  {:>9.3}  {:>9.3}  {:>9.3}{honest}",
                p.k, p.start, p.n, p.max_h, p.max_v, p.end_h
            );
        }
        let _ = writeln!(
            s,
            "outages ({}): rms of max H {:.4} m (worst {:.3}), rms of max V {:.4} m (worst {:.3}); in-outage rms H {:.4} m, rms V {:.4} m",
            o.n, o.rms_of_max_h, o.max_max_h, o.rms_of_max_v, o.max_max_v, o.rms_h_in, o.rms_v_in
        );
        if let (Some(f), Some(r)) = (o.inside_3sigma_h_in, o.max_h_over_3sigma) {
            let _ = writeln!(
                s,
                "in-outage epochs inside the horizontal 3σ: {:.1} % (largest error {r:.2} × its 3σ)",
                100.0 * f
            );
        }
    }
    s
}
