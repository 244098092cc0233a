//! The book's table (error-models chapter): the 15-state psi-angle model against the
//! project's `Strapdown` mechanization, per azimuth mode, from 10 s to an hour, for the
//! nominal initial error and one ten times smaller.
//!
//! `cargo run --release -p ins-models --example linear_vs_strapdown`

#[path = "../tests/support/linear_vs_strapdown.rs"]
mod harness;

fn main() {
    let horizons = [10.0, 60.0, 300.0, 600.0, 1800.0, 3600.0];
    println!("| flight | t [s] | max lat [°] | scale | ΔR_H | ΔR_U | δv_H | δv_U | ψ_H | ψ_U |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for case in harness::cases() {
        for scale in [1.0, 0.1] {
            for s in harness::compare(&case, scale, 0.05, &horizons) {
                let m = harness::misfits(&s);
                println!(
                    "| {} | {} | {:.3} | ×{scale} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} |",
                    case.name, s.t, s.max_lat_deg, m[0], m[1], m[2], m[3], m[4], m[5]
                );
            }
        }
    }
}
