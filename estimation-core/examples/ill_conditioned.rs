//! The ill-conditioned measurement problem through every form, batch and sequential, in f32
//! and f64: prints the Markdown table recorded in the book chapter "Numerical stability".
//!
//! `cargo run -p estimation-core --example ill_conditioned`

#[path = "../tests/ud_common/mod.rs"]
mod ud_common;

fn main() {
    println!(
        "exact posterior of the f32 problem:{}",
        ud_common::exact_posterior::<f32>()
    );
    println!(
        "exact posterior of the f64 problem:{}",
        ud_common::exact_posterior::<f64>()
    );
    let mut rows = ud_common::table::<f32>();
    rows.extend(ud_common::table::<f64>());
    print!("{}", ud_common::markdown(&rows));
    for r in &rows {
        if let Some(p) = r.p {
            println!("{} {} {}:{p:.6e}", r.precision, r.form, r.mode);
        }
    }
}
