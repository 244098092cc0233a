//! Symbolic differentiation (forward mode over the graph, sparse) and substitution.
//!
//! Each node gets the list of its nonzero partial derivatives with respect to the chosen
//! inputs; a node that does not depend on an input has no entry for it, so structural zeros
//! of the Jacobian are never built. The derivative expressions go through the same
//! simplifying, hash-consing constructors as the traced model, which shares them with the
//! model's own subexpressions (`∂(ρ × ΔR)/∂ΔR` is made of the very nodes of `ρ`).

use crate::expr::{self, Arena, Func, Id, Node};
use crate::sym::Sym;
use std::collections::{BTreeMap, BTreeSet};

type Partials = BTreeMap<usize, Id>;

fn scale(a: &mut Arena, d: &Partials, k: Id) -> Partials {
    let mut out = Partials::new();
    for (&j, &dj) in d {
        let t = a.mul(k, dj);
        if a.constant(t) != Some(0.0) {
            out.insert(j, t);
        }
    }
    out
}

fn combine(a: &mut Arena, x: &Partials, y: &Partials, subtract: bool) -> Partials {
    let mut out = Partials::new();
    for j in x.keys().chain(y.keys()).copied().collect::<BTreeSet<_>>() {
        let t = match (x.get(&j), y.get(&j)) {
            (Some(&p), Some(&q)) if subtract => a.sub(p, q),
            (Some(&p), Some(&q)) => a.add(p, q),
            (Some(&p), None) => p,
            (None, Some(&q)) if subtract => a.neg(q),
            (None, Some(&q)) => q,
            (None, None) => continue,
        };
        if a.constant(t) != Some(0.0) {
            out.insert(j, t);
        }
    }
    out
}

/// The Jacobian `∂ outputs / ∂ wrt` (rows: outputs, columns: `wrt`), symbolic; entries
/// that do not depend on `wrt` are the constant `0`. `wrt` must be input symbols.
pub fn jacobian(outputs: &[Sym], wrt: &[Sym]) -> Vec<Vec<Sym>> {
    expr::with(|a| {
        let column: BTreeMap<Id, usize> = wrt.iter().enumerate().map(|(j, s)| (s.0, j)).collect();
        let needed = reachable(a, outputs.iter().map(|s| s.0));
        let mut d: BTreeMap<Id, Partials> = BTreeMap::new();
        let zero = Partials::new();
        for id in needed {
            let two = a.constant_node(2.0);
            let one = a.constant_node(1.0);
            let get = |d: &BTreeMap<Id, Partials>, x: Id| d.get(&x).cloned().unwrap_or_default();
            let p = match a.node(id) {
                Node::Const(_) => zero.clone(),
                Node::Input(_) => match column.get(&id) {
                    Some(&j) => Partials::from([(j, one)]),
                    None => zero.clone(),
                },
                Node::Add(x, y) => combine(a, &get(&d, x), &get(&d, y), false),
                Node::Sub(x, y) => combine(a, &get(&d, x), &get(&d, y), true),
                Node::Mul(x, y) => {
                    let l = scale(a, &get(&d, x), y);
                    let r = scale(a, &get(&d, y), x);
                    combine(a, &l, &r, false)
                }
                Node::Div(x, y) => {
                    // d(x/y) = (dx − (x/y) dy) / y
                    let inv = a.div(one, y);
                    let l = scale(a, &get(&d, x), inv);
                    let q = a.div(id, y);
                    let r = scale(a, &get(&d, y), q);
                    combine(a, &l, &r, true)
                }
                Node::Neg(x) => {
                    let m1 = a.constant_node(-1.0);
                    scale(a, &get(&d, x), m1)
                }
                Node::Call(f, x) => {
                    let k = call_derivative(a, f, x, id, one, two);
                    scale(a, &get(&d, x), k)
                }
                Node::Atan2(y, x) => {
                    // d atan2(y, x) = (x dy − y dx) / (x² + y²)
                    let x2 = a.powi(x, 2);
                    let y2 = a.powi(y, 2);
                    let r2 = a.add(x2, y2);
                    let kx = a.div(x, r2);
                    let ky = a.div(y, r2);
                    let l = scale(a, &get(&d, y), kx);
                    let r = scale(a, &get(&d, x), ky);
                    combine(a, &l, &r, true)
                }
                Node::Powi(x, n) => {
                    let c = a.constant_node(f64::from(n));
                    let p = a.powi(x, n - 1);
                    let k = a.mul(c, p);
                    scale(a, &get(&d, x), k)
                }
            };
            d.insert(id, p);
        }
        let zero_node = a.constant_node(0.0);
        outputs
            .iter()
            .map(|o| {
                let p = d.get(&o.0).cloned().unwrap_or_default();
                (0..wrt.len())
                    .map(|j| Sym(p.get(&j).copied().unwrap_or(zero_node)))
                    .collect()
            })
            .collect()
    })
}

/// `f'(x)` expressed with the node `fx = f(x)` where that is shorter.
fn call_derivative(a: &mut Arena, f: Func, x: Id, fx: Id, one: Id, two: Id) -> Id {
    match f {
        Func::Sin => a.call(Func::Cos, x),
        Func::Cos => {
            let s = a.call(Func::Sin, x);
            a.neg(s)
        }
        Func::Tan => {
            // 1 / cos² x
            let c = a.call(Func::Cos, x);
            let c2 = a.powi(c, 2);
            a.div(one, c2)
        }
        Func::Asin | Func::Acos => {
            let x2 = a.powi(x, 2);
            let r = a.sub(one, x2);
            let s = a.call(Func::Sqrt, r);
            let k = a.div(one, s);
            if f == Func::Asin { k } else { a.neg(k) }
        }
        Func::Atan => {
            let x2 = a.powi(x, 2);
            let r = a.add(one, x2);
            a.div(one, r)
        }
        Func::Sqrt => {
            let t = a.mul(two, fx);
            a.div(one, t)
        }
        Func::Exp => fx,
        Func::Ln => a.div(one, x),
        Func::Abs => {
            // the sign at the nominal point: a branch fixed at tracing (the derivative at
            // 0 is that of the positive branch, as for the dual numbers)
            a.branches += 1;
            let s = if a.value(x) < 0.0 { -1.0 } else { 1.0 };
            a.constant_node(s)
        }
    }
}

/// The nodes the `roots` depend on (including them), in topological (ascending) order.
pub(crate) fn reachable(a: &Arena, roots: impl IntoIterator<Item = Id>) -> Vec<Id> {
    let mut seen = BTreeSet::new();
    let mut stack: Vec<Id> = roots.into_iter().collect();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        stack.extend(operands(a.node(id)));
    }
    seen.into_iter().collect()
}

/// The operands of a node.
pub(crate) fn operands(n: Node) -> Vec<Id> {
    match n {
        Node::Const(_) | Node::Input(_) => vec![],
        Node::Add(x, y) | Node::Sub(x, y) | Node::Mul(x, y) | Node::Div(x, y) => vec![x, y],
        Node::Atan2(y, x) => vec![y, x],
        Node::Neg(x) | Node::Call(_, x) | Node::Powi(x, _) => vec![x],
    }
}

/// Rebuilds `roots` with some inputs replaced (e.g. the error state by `0` to linearize at
/// `δx = 0`), simplifying on the way.
pub fn substitute(roots: &[Sym], replace: &[(Sym, Sym)]) -> Vec<Sym> {
    expr::with(|a| {
        let mut map: BTreeMap<Id, Id> = replace.iter().map(|(s, r)| (s.0, r.0)).collect();
        for id in reachable(a, roots.iter().map(|s| s.0)) {
            if map.contains_key(&id) {
                continue;
            }
            let m = |x: Id| map.get(&x).copied().unwrap_or(x);
            let new = match a.node(id) {
                Node::Const(_) | Node::Input(_) => id,
                Node::Add(x, y) => a.add(m(x), m(y)),
                Node::Sub(x, y) => a.sub(m(x), m(y)),
                Node::Mul(x, y) => a.mul(m(x), m(y)),
                Node::Div(x, y) => a.div(m(x), m(y)),
                Node::Neg(x) => a.neg(m(x)),
                Node::Call(f, x) => a.call(f, m(x)),
                Node::Atan2(y, x) => a.atan2(m(y), m(x)),
                Node::Powi(x, n) => a.powi(m(x), n),
            };
            map.insert(id, new);
        }
        roots
            .iter()
            .map(|s| Sym(map.get(&s.0).copied().unwrap_or(s.0)))
            .collect()
    })
}

/// Evaluates `roots` numerically with input `k` set to `inputs(k)`: the graph's own
/// interpreter, independent of the emitted code.
pub fn evaluate(roots: &[Sym], inputs: impl Fn(u32) -> f64) -> Vec<f64> {
    expr::with(|a| {
        let mut v: BTreeMap<Id, f64> = BTreeMap::new();
        for id in reachable(a, roots.iter().map(|s| s.0)) {
            let g = |x: Id| v[&x];
            let value = match a.node(id) {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Input(k) => inputs(k),
                Node::Add(x, y) => g(x) + g(y),
                Node::Sub(x, y) => g(x) - g(y),
                Node::Mul(x, y) => g(x) * g(y),
                Node::Div(x, y) => g(x) / g(y),
                Node::Neg(x) => -g(x),
                Node::Call(f, x) => f.apply(g(x)),
                Node::Atan2(y, x) => g(y).atan2(g(x)),
                Node::Powi(x, n) => g(x).powi(n),
            };
            v.insert(id, value);
        }
        roots.iter().map(|s| v[&s.0]).collect()
    })
}
