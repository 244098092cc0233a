//! Infix printing of expressions, readable text or LaTeX, with named intermediates printed
//! by name and minimal parentheses.

use crate::derivation::{Derivation, Named};
use crate::diff::reachable;
use crate::expr::{self, Arena, Func, Id, Node};
use std::collections::{BTreeMap, BTreeSet};

/// Output style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Unicode text (`ρ_z`, `·`, `/`).
    Text,
    /// LaTeX for markdown (`\rho_z`, juxtaposition, `\frac`).
    Latex,
}

const ADD: u8 = 10;
const NEG: u8 = 15;
const MUL: u8 = 20;
const POW: u8 = 30;
const ATOM: u8 = 40;

/// Prints expressions of one derivation.
pub(crate) struct Printer<'a> {
    arena: &'a Arena,
    names: BTreeMap<Id, &'a Named>,
    /// Nodes whose negation is named: `y` prints as `−n` when `n = −y`.
    negated_names: BTreeMap<Id, &'a Named>,
    style: Style,
}

impl<'a> Printer<'a> {
    pub(crate) fn new(arena: &'a Arena, named: &'a [Named], style: Style) -> Self {
        let names: BTreeMap<Id, &'a Named> = named.iter().map(|n| (n.sym.0, n)).collect();
        let negated_names = named
            .iter()
            .filter_map(|n| match arena.node(n.sym.0) {
                Node::Neg(y) if !names.contains_key(&y) => Some((y, n)),
                _ => None,
            })
            .collect();
        Self {
            arena,
            names,
            negated_names,
            style,
        }
    }

    /// The arena being printed.
    pub(crate) fn arena(&self) -> &Arena {
        self.arena
    }

    /// An expression; named nodes print as their name.
    pub(crate) fn expr(&self, id: Id) -> String {
        self.at(id, 0)
    }

    /// The definition of a named node (its own node expanded one level).
    pub(crate) fn definition(&self, id: Id) -> String {
        match self.arena.node(id) {
            Node::Neg(y) if self.negated_names.get(&y).map(|n| n.sym.0) == Some(id) => {
                let minus = if self.style == Style::Latex {
                    "-"
                } else {
                    "−"
                };
                format!("{minus}{}", self.node(y, MUL))
            }
            _ => self.node(id, 0),
        }
    }

    fn at(&self, id: Id, context: u8) -> String {
        match self.names.get(&id) {
            Some(n) => match self.style {
                Style::Text => n.text.clone(),
                Style::Latex => n.latex.clone(),
            },
            None => match self.negated_names.get(&id) {
                Some(n) => {
                    let name = match self.style {
                        Style::Text => format!("−{}", n.text),
                        Style::Latex => format!("-{}", n.latex),
                    };
                    self.paren(name, NEG, context)
                }
                None => self.node(id, context),
            },
        }
    }

    fn paren(&self, s: String, own: u8, context: u8) -> String {
        if own < context {
            match self.style {
                Style::Text => format!("({s})"),
                Style::Latex => format!("\\left({s}\\right)"),
            }
        } else {
            s
        }
    }

    fn node(&self, id: Id, context: u8) -> String {
        let latex = self.style == Style::Latex;
        match self.arena.node(id) {
            Node::Const(bits) => {
                let x = f64::from_bits(bits);
                let s = number(x, self.style);
                if x < 0.0 {
                    self.paren(s, NEG, context)
                } else {
                    s
                }
            }
            Node::Input(k) => {
                let i = self.arena.input(k);
                if latex {
                    i.latex.clone()
                } else {
                    i.text.clone()
                }
            }
            Node::Add(a, b) => {
                let s = format!("{} + {}", self.at(a, ADD), self.at(b, ADD));
                self.paren(s, ADD, context)
            }
            Node::Sub(a, b) => {
                let minus = if latex { "-" } else { "−" };
                let s = format!("{} {minus} {}", self.at(a, ADD), self.at(b, ADD + 1));
                self.paren(s, ADD, context)
            }
            Node::Mul(a, b) => {
                let op = if latex { " " } else { "·" };
                let s = format!("{}{op}{}", self.at(a, MUL), self.at(b, MUL + 1));
                self.paren(s, MUL, context)
            }
            Node::Div(a, b) => {
                if latex {
                    let s = format!("\\frac{{{}}}{{{}}}", self.at(a, 0), self.at(b, 0));
                    self.paren(s, MUL, context)
                } else {
                    let s = format!("{}/{}", self.at(a, MUL), self.at(b, MUL + 1));
                    self.paren(s, MUL, context)
                }
            }
            Node::Neg(a) => {
                let minus = if latex { "-" } else { "−" };
                let s = format!("{minus}{}", self.at(a, MUL));
                self.paren(s, NEG, context)
            }
            Node::Call(f, a) => self.call(f, a),
            Node::Atan2(y, x) => {
                if latex {
                    format!(
                        "\\operatorname{{atan2}}\\left({}, {}\\right)",
                        self.at(y, 0),
                        self.at(x, 0)
                    )
                } else {
                    format!("atan2({}, {})", self.at(y, 0), self.at(x, 0))
                }
            }
            Node::Powi(a, n) => {
                let s = if latex {
                    format!("{{{}}}^{{{n}}}", self.at(a, POW + 1))
                } else {
                    format!("{}^{n}", self.at(a, POW + 1))
                };
                self.paren(s, POW, context)
            }
        }
    }

    fn call(&self, f: Func, a: Id) -> String {
        match self.style {
            Style::Text => format!("{}({})", f.name(), self.at(a, 0)),
            Style::Latex => match f {
                Func::Sqrt => format!("\\sqrt{{{}}}", self.at(a, 0)),
                Func::Abs => format!("\\left|{}\\right|", self.at(a, 0)),
                Func::Exp => format!("e^{{{}}}", self.at(a, 0)),
                _ => {
                    let name = match f {
                        Func::Asin => "\\arcsin".to_string(),
                        Func::Acos => "\\arccos".to_string(),
                        Func::Atan => "\\arctan".to_string(),
                        other => format!("\\{}", other.name()),
                    };
                    let arg = self.at(a, ATOM);
                    if arg.starts_with("\\left(") {
                        format!("{name}{arg}")
                    } else {
                        format!("{name} {arg}")
                    }
                }
            },
        }
    }
}

/// A number: integers plainly, others in the shortest round-trip form (LaTeX: `×10^{n}`).
pub(crate) fn number(x: f64, style: Style) -> String {
    if x.fract() == 0.0 && x.abs() < 1e6 {
        return format!("{x:.0}");
    }
    let s = format!("{x:?}");
    match (style, s.split_once('e')) {
        (Style::Latex, Some((m, e))) => format!("{m}\\times 10^{{{e}}}"),
        _ => s,
    }
}

/// The named quantities the entries use, in definition order.
pub(crate) fn used_names<'d>(arena: &Arena, d: &'d Derivation) -> Vec<&'d Named> {
    let roots = d.entries.iter().flatten().map(|s| s.0);
    let seen: BTreeSet<Id> = reachable(arena, roots).into_iter().collect();
    d.named.iter().filter(|n| seen.contains(&n.sym.0)).collect()
}

/// Runs `f` with a printer of the current scope.
pub(crate) fn with_printer<R>(d: &Derivation, style: Style, f: impl FnOnce(&Printer) -> R) -> R {
    expr::with(|a| f(&Printer::new(a, &d.named, style)))
}
