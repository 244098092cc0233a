//! Snapshots of the derivations (readable text and LaTeX) of the 9-, 15- and 21-state `F`
//! (geographic, wander- and free-azimuth frames) and of every aid's `H`: a change to a
//! model shows up as a reviewable diff here.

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

/// The text and LaTeX of the wander- and free-azimuth `F` (`ins-models/src/generated/`).
#[test]
fn wander_and_free_azimuth_derivations() {
    let frames = codegen::entries()
        .into_iter()
        .filter(|e| e.module.ends_with("_wander") || e.module.ends_with("_free"));
    let mut n = 0;
    for e in frames {
        let r = codegen::render(&e).unwrap();
        insta::assert_snapshot!(format!("{}_text", e.module), r.text);
        insta::assert_snapshot!(format!("{}_latex", e.module), r.latex);
        n += 1;
    }
    assert_eq!(n, 6, "9, 15 and 21 states in two frames");
}
