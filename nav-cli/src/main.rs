//! `nav`: Sextant's filters and navigation models from the command line.
//!
//! This file holds only the command table and the one exit point. Each subcommand lives in
//! its own module with an `Args` struct (clap derive; its doc comment is the command's
//! help) and `pub fn run(args: Args) -> Result<(), E>` with `CliError: From<E>`. Adding a
//! subcommand is one line in `commands!` below plus its module file.

use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

mod demo;
mod error;
mod filters;
mod health;
mod identify_noise;
mod lkf;
mod observability;
mod select_sensors;
mod simulate;

use error::CliError;

/// Declares the clap enum [`Cli`] and its dispatch from one list of `Variant => module`
/// lines.
macro_rules! commands {
    ($($variant:ident => $($module:ident)::+),* $(,)?) => {
        /// Sextant navigation and estimation tools.
        #[derive(Debug, Parser)]
        #[command(name = "nav", version)]
        enum Cli {
            $($variant($($module)::+::Args),)*
        }

        impl Cli {
            fn run(self) -> Result<(), CliError> {
                match self {
                    $(Cli::$variant(args) => $($module)::+::run(args).map_err(CliError::from),)*
                }
            }
        }
    };
}

commands! {
    Demo => demo,
    Lkf => lkf,
    Observability => observability,
    Simulate => simulate,
    Evaluate => nav_cli::evaluate_cmd,
    SelectSensors => select_sensors,
    IdentifyNoise => identify_noise,
    Run => nav_cli::run_cmd,
    Allan => nav_cli::allan_cmd,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // usage errors, --help and --version: clap prints them, with its exit status (2, 0)
        Err(usage) => {
            let status = u8::try_from(usage.exit_code()).unwrap_or(2);
            // a failed print (closed stdout) changes nothing about the status
            let _ = usage.print();
            return ExitCode::from(status);
        }
    };
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // the error chain, outermost first; a closed stderr leaves only the status
            let mut stderr = std::io::stderr().lock();
            let _ = writeln!(stderr, "error: {error}");
            let mut source = std::error::Error::source(&error);
            while let Some(cause) = source {
                let _ = writeln!(stderr, "  caused by: {cause}");
                source = cause.source();
            }
            ExitCode::FAILURE
        }
    }
}
