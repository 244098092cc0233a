//! The expression graph: hash-consed nodes in a thread-local arena, built through
//! simplifying constructors.
//!
//! Every node is stored once (hash-consing): building `a * b` twice returns the same
//! [`Sym`], so common subexpressions are shared by construction and equality of handles is
//! structural equality. The constructors fold constants, drop `+ 0`, `* 1`, `/ 1`, turn
//! `* 0` into the constant `0` (so a structural zero of a Jacobian is the constant `0`, not
//! an expression that happens to evaluate to zero), pull negations outwards and order the
//! operands of `+` and `*` canonically.
//!
//! `x * 0 = 0` is the algebraic rule, not IEEE's (`∞ · 0 = NaN`): the generated code is exact
//! for finite inputs, which is what a linearization point is.
//!
//! The arena lives in a thread-local slot; a [`Scope`] gives a fresh arena for one
//! derivation and restores the previous one when dropped. Handles of one scope must not be
//! used in another (they are plain indices).

use std::cell::RefCell;
use std::collections::HashMap;

/// A node handle: the index of a node in the current arena.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(pub(crate) u32);

/// Elementary one-argument functions of [`estimation_core::Scalar`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Arc sine.
    Asin,
    /// Arc cosine.
    Acos,
    /// Arc tangent.
    Atan,
    /// Square root.
    Sqrt,
    /// Exponential.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
}

impl Func {
    /// The function applied to a number.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
        }
    }

    /// The Rust method name (`sin`, …).
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
        }
    }
}

/// One node of the graph. Operands always have smaller ids (the arena is in topological
/// order).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A constant (the bits of an `f64`; `−0` is stored as `+0`).
    Const(u64),
    /// The `k`-th input symbol of the scope.
    Input(u32),
    /// `a + b`.
    Add(Id, Id),
    /// `a − b`.
    Sub(Id, Id),
    /// `a · b`.
    Mul(Id, Id),
    /// `a / b`.
    Div(Id, Id),
    /// `−a`.
    Neg(Id),
    /// `f(a)`.
    Call(Func, Id),
    /// `atan2(y, x)`.
    Atan2(Id, Id),
    /// `a^n`.
    Powi(Id, i32),
}

/// How an input symbol is printed and read.
#[derive(Clone, Debug, PartialEq)]
pub struct InputInfo {
    /// Readable name, e.g. `φ`.
    pub text: String,
    /// LaTeX, e.g. `\varphi`.
    pub latex: String,
    /// The Rust expression that reads it from the generated function's arguments, e.g.
    /// `nav.latitude`.
    pub rust: String,
    /// The value at which the model is traced (for [`Scalar::value`](estimation_core::Scalar::value)).
    pub nominal: f64,
}

/// The nodes of one scope.
#[derive(Default, Debug)]
pub struct Arena {
    pub(crate) nodes: Vec<Node>,
    pub(crate) values: Vec<f64>,
    index: HashMap<Node, Id>,
    pub(crate) inputs: Vec<InputInfo>,
    pub(crate) input_ids: Vec<Id>,
    /// Non-constant nodes whose value was read by model code (a branch fixed at tracing).
    pub(crate) branches: usize,
    /// Context values bound to symbols: `Scalar::from_f64` of a bound value (bit-exact)
    /// returns its symbol instead of a constant ([`Sym::bind`](crate::Sym::bind)).
    pub(crate) bindings: HashMap<u64, Id>,
}

thread_local! {
    static ARENA: RefCell<Arena> = RefCell::new(Arena::default());
}

/// Runs `f` on the current arena.
pub(crate) fn with<R>(f: impl FnOnce(&mut Arena) -> R) -> R {
    ARENA.with(|a| f(&mut a.borrow_mut()))
}

/// How input symbol `k` of the current scope is named and read (`None` past the last).
pub fn input_info(k: u32) -> Option<InputInfo> {
    with(|a| a.inputs.get(k as usize).cloned())
}

/// A fresh arena for one derivation; the previous arena comes back when the scope drops.
#[derive(Debug)]
pub struct Scope {
    saved: Option<Arena>,
}

impl Scope {
    /// Opens a new, empty arena on this thread.
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        let saved = with(std::mem::take);
        Self { saved: Some(saved) }
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        if let Some(saved) = self.saved.take() {
            with(|a| *a = saved);
        }
    }
}

impl Arena {
    /// The node behind a handle.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    /// The node's value at the nominal inputs.
    pub fn value(&self, id: Id) -> f64 {
        self.values[id.0 as usize]
    }

    /// Input description of input number `k`.
    pub fn input(&self, k: u32) -> &InputInfo {
        &self.inputs[k as usize]
    }

    /// The constant behind `id`, if it is one.
    pub fn constant(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let v = |id: Id| self.values[id.0 as usize];
        let value = match node {
            Node::Const(bits) => f64::from_bits(bits),
            Node::Input(k) => self.inputs[k as usize].nominal,
            Node::Add(a, b) => v(a) + v(b),
            Node::Sub(a, b) => v(a) - v(b),
            Node::Mul(a, b) => v(a) * v(b),
            Node::Div(a, b) => v(a) / v(b),
            Node::Neg(a) => -v(a),
            Node::Call(f, a) => f.apply(v(a)),
            Node::Atan2(y, x) => v(y).atan2(v(x)),
            Node::Powi(a, n) => v(a).powi(n),
        };
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node);
        self.values.push(value);
        self.index.insert(node, id);
        id
    }

    /// A constant node.
    pub fn constant_node(&mut self, x: f64) -> Id {
        let x = if x == 0.0 { 0.0 } else { x };
        self.intern(Node::Const(x.to_bits()))
    }

    /// A new input symbol.
    pub fn new_input(&mut self, info: InputInfo) -> Id {
        let k = self.inputs.len() as u32;
        self.inputs.push(info);
        let id = self.intern(Node::Input(k));
        self.input_ids.push(id);
        id
    }

    fn is(&self, id: Id, x: f64) -> bool {
        self.constant(id) == Some(x)
    }

    fn negated(&self, id: Id) -> Option<Id> {
        match self.node(id) {
            Node::Neg(a) => Some(a),
            _ => None,
        }
    }

    /// `a + b`, simplified.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.constant_node(x + y);
        }
        if self.is(a, 0.0) {
            return b;
        }
        if self.is(b, 0.0) {
            return a;
        }
        if let Some(nb) = self.negated(b) {
            return self.sub(a, nb);
        }
        if let Some(na) = self.negated(a) {
            return self.sub(b, na);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a − b`, simplified.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.constant_node(x - y);
        }
        if a == b {
            return self.constant_node(0.0);
        }
        if self.is(b, 0.0) {
            return a;
        }
        if self.is(a, 0.0) {
            return self.neg(b);
        }
        if let Some(nb) = self.negated(b) {
            return self.add(a, nb);
        }
        if let Some(na) = self.negated(a) {
            // −x − b = −(x + b)
            let s = self.add(na, b);
            return self.neg(s);
        }
        self.intern(Node::Sub(a, b))
    }

    /// `a · b`, simplified.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.constant_node(x * y);
        }
        if self.is(a, 0.0) || self.is(b, 0.0) {
            return self.constant_node(0.0);
        }
        if self.is(a, 1.0) {
            return b;
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(a, -1.0) {
            return self.neg(b);
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if let Some(na) = self.negated(a) {
            let m = self.mul(na, b);
            return self.neg(m);
        }
        if let Some(nb) = self.negated(b) {
            let m = self.mul(a, nb);
            return self.neg(m);
        }
        if let Some(x) = self.constant(b) {
            // constants first: 2 k, not k 2
            if x < 0.0 {
                let p = self.constant_node(-x);
                let m = self.mul(p, a);
                return self.neg(m);
            }
            return self.mul(b, a);
        }
        if let Some(x) = self.constant(a) {
            if x < 0.0 {
                let p = self.constant_node(-x);
                let m = self.mul(p, b);
                return self.neg(m);
            }
            return self.intern(Node::Mul(a, b));
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`, simplified.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b))
            && y != 0.0
        {
            return self.constant_node(x / y);
        }
        if self.is(a, 0.0) {
            return self.constant_node(0.0);
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if let Some(na) = self.negated(a) {
            let d = self.div(na, b);
            return self.neg(d);
        }
        if let Some(nb) = self.negated(b) {
            let d = self.div(a, nb);
            return self.neg(d);
        }
        self.intern(Node::Div(a, b))
    }

    /// `−a`, simplified.
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.constant_node(-x);
        }
        match self.node(a) {
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `f(a)`, folded when `a` is a constant.
    pub fn call(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.constant_node(f.apply(x));
        }
        self.intern(Node::Call(f, a))
    }

    /// `atan2(y, x)`, folded when both are constants.
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(a), Some(b)) = (self.constant(y), self.constant(x)) {
            return self.constant_node(a.atan2(b));
        }
        self.intern(Node::Atan2(y, x))
    }

    /// `a^n`, simplified.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if let Some(x) = self.constant(a) {
            return self.constant_node(x.powi(n));
        }
        match n {
            0 => self.constant_node(1.0),
            1 => a,
            _ => self.intern(Node::Powi(a, n)),
        }
    }
}
