//! `cargo run -p codegen`: regenerates every generated file (Rust, text, LaTeX);
//! `cargo run -p codegen -- --check` only reports the files that would change.

use std::process::ExitCode;

fn main() -> ExitCode {
    let root = codegen::workspace_root();
    let check = std::env::args().any(|a| a == "--check");
    let result = if check {
        codegen::stale_files(&root)
    } else {
        codegen::write_all(&root)
    };
    match result {
        Ok(files) if check && !files.is_empty() => {
            for f in files {
                eprintln!("stale: {}", f.display());
            }
            ExitCode::FAILURE
        }
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("codegen: {e}");
            ExitCode::FAILURE
        }
    }
}
