//! Snapshots of the derivations (readable text and LaTeX) of the 9-, 15- and 21-state `F`
//! and of every aid's `H`: a change to a model shows up as a reviewable diff here.

fn render(module: &str) -> codegen::Rendered {
    let entry = codegen::entries()
        .into_iter()
        .find(|e| e.module == module)
        .unwrap();
    codegen::render(&entry).unwrap()
}

#[test]
fn psi9_text() {
    insta::assert_snapshot!(render("psi9").text);
}

#[test]
fn psi9_latex() {
    insta::assert_snapshot!(render("psi9").latex);
}

#[test]
fn psi15_text() {
    insta::assert_snapshot!(render("psi15").text);
}

#[test]
fn psi15_latex() {
    insta::assert_snapshot!(render("psi15").latex);
}

#[test]
fn psi21_text() {
    insta::assert_snapshot!(render("psi21").text);
}

#[test]
fn psi21_latex() {
    insta::assert_snapshot!(render("psi21").latex);
}

/// The text and LaTeX of each aid's `H` (`aiding-models/src/generated/`).
#[test]
fn aid_derivations() {
    for e in codegen::aid_entries() {
        let r = codegen::render(&e).unwrap();
        insta::assert_snapshot!(format!("{}_text", e.module), r.text);
        insta::assert_snapshot!(format!("{}_latex", e.module), r.latex);
    }
}

/// Rendering twice gives the same output (the arena is fresh per scope, so node numbering
/// and hence the temporaries do not depend on what ran before).
#[test]
fn rendering_is_deterministic() {
    let a = render("psi21");
    let _other = render("psi9");
    assert_eq!(a, render("psi21"));
}
