//! The `nav` command.
use clap::{Parser, Subcommand};

mod simulate;

/// Sextant's navigation command line.
#[derive(Debug, Parser)]
#[command(name = "nav", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a trajectory: truth, ideal and errored IMU, optional free-inertial solution.
    Simulate(simulate::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(args) => simulate::run(&args).map_err(|e| e.to_string()),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nav: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
