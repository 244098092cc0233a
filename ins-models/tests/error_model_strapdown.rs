//! The 15-state psi-angle model (written-out `F`) against the project's own nonlinear
//! `Strapdown` mechanization, in each azimuth mode, including a pass over the pole in
//! wander azimuth (harness and conventions: `support/linear_vs_strapdown.rs`). The hour is
//! `#[ignore]`d; the book's table comes from `cargo run --release -p ins-models --example
//! linear_vs_strapdown`.

#[path = "support/linear_vs_strapdown.rs"]
mod harness;

use harness::{cases, compare, misfits};

const BLOCKS: [&str; 6] = ["ΔR_H", "ΔR_U", "δv_H", "δv_U", "ψ_H", "ψ_U"];
/// Blocks whose misfit is the second-order remainder. The vertical channel's is first
/// order: the model's free-air gradient `2g/R` differs from the mechanization's normal
/// gravity gradient `2γ(1 + f + m − 2f sin²φ)/a` by 0.35 % and ignores `∂γ/∂φ`, so its
/// misfit does not shrink with the errors (it is bounded instead).
const SECOND_ORDER: [bool; 6] = [true, false, true, false, true, true];

fn fmt(m: &[f64; 6]) -> String {
    m.iter()
        .map(|x| format!("{x:.1e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn check(horizons: &[f64], bound: &[f64]) {
    for case in cases() {
        let big = compare(&case, 1.0, 0.05, horizons);
        let small = compare(&case, 0.1, 0.05, horizons);
        assert_eq!(big.len(), horizons.len(), "{}", case.name);
        for ((b, s), limit) in big.iter().zip(&small).zip(bound) {
            let mb = misfits(b);
            let ms = misfits(s);
            println!(
                "{} t = {} s (max lat {:.3}°): ×1 {}, ×0.1 {}",
                case.name,
                b.t,
                b.max_lat_deg,
                fmt(&mb),
                fmt(&ms)
            );
            for (((name, big), small), second) in BLOCKS.iter().zip(mb).zip(ms).zip(SECOND_ORDER) {
                assert!(big < *limit, "{} {} {name}: {big:e}", case.name, b.t);
                if !second {
                    continue;
                }
                // the residual is mostly second order: errors ×0.1 → misfit ≈ ×0.1 (a
                // first-order model difference would give ×1; measured worst ×0.25, the
                // horizontal velocity at 300 s in wander azimuth)
                assert!(
                    small < 0.3 * big || small < 1e-6,
                    "{} {} {name}: {small:e} vs {big:e}",
                    case.name,
                    b.t
                );
            }
        }
    }
}

#[test]
fn linear_model_matches_strapdown_over_minutes() {
    check(&[10.0, 60.0, 300.0], &[1e-2, 1e-2, 2e-2]);
}

#[test]
fn polar_pass_reaches_the_pole_region() {
    let pole = cases()[3];
    let s = compare(&pole, 1.0, 0.05, &[600.0]);
    assert!(s[0].max_lat_deg > 89.9, "{}", s[0].max_lat_deg);
}

#[test]
#[ignore = "one hour per flight; the fast version above runs by default"]
fn linear_model_matches_strapdown_over_an_hour() {
    check(&[600.0, 1800.0, 3600.0], &[5e-2, 5e-2, 1e-1]);
}
