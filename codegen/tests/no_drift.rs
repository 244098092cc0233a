//! The checked-in generated files (Rust in `ins-models/src/generated/` and
//! `aiding-models/src/generated/`, text and LaTeX in
//! `codegen/derivations/`) are exactly what the current model code generates: a change of
//! a model without `cargo run -p codegen` fails here.

#[test]
fn generated_files_match_the_model_code() {
    let stale = codegen::stale_files(&codegen::workspace_root()).unwrap();
    assert!(
        stale.is_empty(),
        "regenerate with `cargo run -p codegen`; stale: {stale:?}"
    );
}

#[test]
fn every_entry_has_its_three_forms_and_the_module_file() {
    let files = codegen::generated_files().unwrap();
    let entries = codegen::entries();
    // rust, text, latex per entry, plus one mod.rs per owning crate
    let mut crates: Vec<&str> = entries.iter().map(|e| e.crate_dir).collect();
    crates.sort();
    crates.dedup();
    assert_eq!(crates, ["aiding-models", "ins-models"]);
    assert_eq!(files.len(), 3 * entries.len() + crates.len());
    for (path, contents) in &files {
        assert!(contents.contains("@generated"), "{path:?} lacks the marker");
    }
}
