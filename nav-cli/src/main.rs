//! The `nav` command.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "nav", about = "Sextant: state estimation for navigation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate a navigation solution against RTK-fixed GNSS (the drive_0708 protocol).
    Evaluate(nav_cli::evaluate_cmd::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Evaluate(args) => nav_cli::evaluate_cmd::run(args).map_err(|e| e.to_string()),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("nav: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
