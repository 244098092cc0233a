//! The LaTeX notation of the names of states and symbols, written with Unicode in the model
//! code (`ΔR_E`, `θ_gxy`, `ω_U`): shared by the derivation's labels and the LaTeX emitter.

/// LaTeX of a state or symbol name written with Unicode (`ΔR_E` → `\Delta R_E`,
/// `θ_gxy` → `\theta_{gxy}`).
pub fn latex_of_text(text: &str) -> String {
    let (head, sub) = match text.split_once('_') {
        Some((h, s)) => (h, Some(greek(s))),
        None => (text, None),
    };
    let out = greek(head);
    match sub {
        Some(s) if s.chars().count() == 1 || s.starts_with('\\') => format!("{out}_{s}"),
        Some(s) => format!("{out}_{{{s}}}"),
        None => out,
    }
}

/// Greek letters and `Δ`, `δ` as LaTeX commands.
fn greek(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        let g = match c {
            'Δ' => "\\Delta ",
            'δ' => "\\delta ",
            'ψ' => "\\psi",
            'φ' => "\\varphi",
            'θ' => "\\theta",
            'ω' => "\\omega",
            'Ω' => "\\Omega",
            'ρ' => "\\rho",
            'α' => "\\alpha",
            'λ' => "\\lambda",
            'τ' => "\\tau",
            'μ' => "\\mu",
            _ => {
                out.push(c);
                continue;
            }
        };
        out.push_str(g);
    }
    out.trim_end().to_string()
}
