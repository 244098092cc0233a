//! Long-run round-off experiment: f32 conventional, Joseph, De Vries and UD filters over
//! 10⁶ steps of a slowly observed Schuler-loop INS error channel, against an f64 Joseph
//! reference. Prints the Markdown table recorded in the book chapter "Numerical stability".
//!
//! `cargo run --release -p estimation-core --example roundoff_long_run [steps] [every] [r] [sigma_b] [tau] [dt]`

#[path = "../tests/ud_common/mod.rs"]
mod ud_common;

use ud_common::long_run::{System, markdown, run};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: f64| {
        args.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(default)
    };
    let d = System::default();
    let steps = arg(1, 1e6) as usize;
    let sys = System {
        every: arg(2, d.every as f64) as usize,
        r: arg(3, d.r),
        sigma_b: arg(4, d.sigma_b),
        tau: arg(5, d.tau),
        dt: arg(6, d.dt),
    };
    println!("{sys:?}, steps = {steps}, seed = 2026");
    let start = std::time::Instant::now();
    let rows = run(sys, steps, 2026);
    print!("{}", markdown(&rows));
    println!("elapsed: {:.1} s", start.elapsed().as_secs_f64());
}
