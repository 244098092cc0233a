//! The `nav` command.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod observability;

/// Sextant's filters and navigation models from the command line.
#[derive(Debug, Parser)]
#[command(name = "nav", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Observability of a linear problem: rank, singular values, unobservable directions.
    Observability(observability::ObservabilityArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Observability(args) => observability::run(&args).map_err(|e| e.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nav: {e}");
            ExitCode::FAILURE
        }
    }
}
