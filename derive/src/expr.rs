//! The expression graph: a hash-consed DAG of scalar expressions in the joint variables and
//! inertial parameters, with the simplifications and the differentiation the derivation needs.
//!
//! Nodes are stored in creation order, and a node is only ever created after its operands, so
//! the node list is a topological order: walking it forwards is already straight-line code.

use indexmap::IndexSet;

/// Handle of a node in a [`Graph`]. Smaller ids were created earlier.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    /// The position of the node in its graph's node list.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The node at position `index` of a graph's node list.
    pub fn from_index(index: usize) -> Id {
        Id(u32::try_from(index).expect("graphs hold fewer than 2^32 nodes"))
    }
}

/// An input of the generated functions.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Var {
    /// Joint position.
    Q(u16),
    /// Joint velocity.
    Qd(u16),
    /// Joint acceleration.
    Qdd(u16),
    /// Reference velocity of the Slotine–Li regressor.
    V(u16),
    /// Reference acceleration of the Slotine–Li regressor.
    A(u16),
    /// Standard inertial parameter.
    Theta(u16),
    /// Seed of a derivative taken in all directions at once: in generated code, the unit
    /// vector e_j of lanes (one lane per direction), so that lane j of a tangent is ∂/∂x_j.
    Dir(u16),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
/// One node of the [`Graph`]: an input, a constant or an operation on earlier nodes.
pub enum Node {
    /// The bits of a finite f64 (never −0.0, so that equal constants hash equal).
    Const(u64),
    /// An input of the generated function.
    Var(Var),
    /// sin of a `Var` node (joint coordinates only: sin and cos are atoms).
    Sin(Id),
    /// cos of a `Var` node.
    Cos(Id),
    /// −x.
    Neg(Id),
    /// Commutative operands are stored in ascending id order.
    Add(Id, Id),
    /// a · b (operands in ascending id order).
    Mul(Id, Id),
}

/// The DAG itself. Structurally equal nodes exist once.
#[derive(Default, Clone)]
pub struct Graph {
    nodes: IndexSet<Node>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Graph::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node `id` names.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    fn intern(&mut self, node: Node) -> Id {
        let (index, _) = self.nodes.insert_full(node);
        Id(u32::try_from(index).expect("expression graph exceeds 2^32 nodes"))
    }

    /// The node of constant `value` (−0 is stored as 0).
    pub fn constant(&mut self, value: f64) -> Id {
        assert!(
            value.is_finite(),
            "non-finite constant {value} in the expression graph"
        );
        // Normalise −0.0 to 0.0 so both hash to one node.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// The input `var`.
    pub fn var(&mut self, var: Var) -> Id {
        self.intern(Node::Var(var))
    }

    /// The value of `id` if it is a constant.
    pub fn const_value(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// Whether `id` is the constant 0.
    pub fn is_zero(&self, id: Id) -> bool {
        self.const_value(id) == Some(0.0)
    }

    /// sin(arg), folded when `arg` is a constant.
    pub fn sin(&mut self, arg: Id) -> Id {
        match self.const_value(arg) {
            Some(c) => self.constant(c.sin()),
            None => self.intern(Node::Sin(arg)),
        }
    }

    /// cos(arg), folded when `arg` is a constant.
    pub fn cos(&mut self, arg: Id) -> Id {
        match self.const_value(arg) {
            Some(c) => self.constant(c.cos()),
            None => self.intern(Node::Cos(arg)),
        }
    }

    /// −a, folded for constants and double negation.
    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(inner) => inner,
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// a + b, with constants folded, zeros dropped and operands ordered.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => {
                return self.constant(f64::from_bits(x) + f64::from_bits(y))
            }
            _ if self.is_zero(a) => return b,
            _ if self.is_zero(b) => return a,
            (Node::Neg(x), _) if x == b => return self.zero(),
            (_, Node::Neg(y)) if y == a => return self.zero(),
            // −x + −y = −(x + y): keeps the sign outside so that a parent sum can subtract.
            (Node::Neg(x), Node::Neg(y)) => {
                let sum = self.add(x, y);
                return self.neg(sum);
            }
            // Fold constants through one level of a sum: c + (d + x) = (c + d) + x.
            (Node::Const(c), Node::Add(p, r)) | (Node::Add(p, r), Node::Const(c)) => {
                if let Some(d) = self.const_value(p) {
                    let cd = self.constant(f64::from_bits(c) + d);
                    return self.add(cd, r);
                }
            }
            _ => {}
        }
        // x − y and y − x are one node and its negation: a difference is stored with the
        // smaller id on the positive side, so that e.g. ω̇_y − ω_x ω_z and ω_x ω_z − ω̇_y share.
        match (self.node(a), self.node(b)) {
            (Node::Neg(y), x_node) | (x_node, Node::Neg(y)) if !matches!(x_node, Node::Neg(_)) => {
                let x = if matches!(self.node(a), Node::Neg(_)) {
                    b
                } else {
                    a
                };
                if y < x {
                    let nx = self.neg(x);
                    let d = self.add(y, nx);
                    return self.neg(d);
                }
            }
            _ => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// a − b, as a + (−b).
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// a · b, with constants folded, zeros and ones simplified and operands ordered.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.node(a), self.node(b)) {
            (Node::Const(x), Node::Const(y)) => {
                return self.constant(f64::from_bits(x) * f64::from_bits(y))
            }
            _ if self.is_zero(a) || self.is_zero(b) => return self.zero(),
            // The sign is pulled out of products so that sums of products become subtractions
            // and a·b and (−a)·b share one node.
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            _ => {}
        }
        let (a, b) = if self.const_value(b).is_some() {
            (b, a)
        } else {
            (a, b)
        };
        if let Some(c) = self.const_value(a) {
            if c == 1.0 {
                return b;
            }
            if c == -1.0 {
                return self.neg(b);
            }
            if c < 0.0 {
                let pos = self.constant(-c);
                let p = self.mul(pos, b);
                return self.neg(p);
            }
            // c · (d · x) = (c d) · x
            if let Node::Mul(p, r) = self.node(b) {
                if let Some(d) = self.const_value(p) {
                    let cd = self.constant(c * d);
                    return self.mul(cd, r);
                }
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// Sum of many terms, built left to right.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// The nodes reachable from `roots`, one per line in topological order (`%12 = %3 * %7`),
    /// then each root as `name = %id`: the graph as straight-line code, for debugging.
    pub fn dump(&self, roots: &[(String, Id)]) -> String {
        use std::fmt::Write;
        let ids: Vec<Id> = roots.iter().map(|(_, id)| *id).collect();
        let mut out = String::new();
        for id in self.reachable(&ids) {
            let _ = writeln!(out, "%{} = {}", id.0, self.describe(id));
        }
        for (name, id) in roots {
            let _ = writeln!(out, "{name} = %{}", id.0);
        }
        out
    }

    fn describe(&self, id: Id) -> String {
        match self.node(id) {
            Node::Const(bits) => format!("{}", f64::from_bits(bits)),
            Node::Var(v) => format!("{v:?}").to_lowercase(),
            Node::Sin(x) => format!("sin %{}", x.0),
            Node::Cos(x) => format!("cos %{}", x.0),
            Node::Neg(x) => format!("-%{}", x.0),
            Node::Add(a, b) => format!("%{} + %{}", a.0, b.0),
            Node::Mul(a, b) => format!("%{} * %{}", a.0, b.0),
        }
    }

    /// Sorted ids of every node reachable from `roots` (operands included).
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.operands(id));
        }
        seen.iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(i, _)| Id(i as u32))
            .collect()
    }

    /// The nodes `roots` depend on, each after its operands, in depth-first post-order from the
    /// roots in turn: each value is computed just before its first use, which keeps fewer
    /// values live at once than id order (measured: fewer register spills in the emitted code,
    /// which the x86 backend schedules mostly in source order).
    pub fn post_order(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.len()];
        let mut order = Vec::new();
        let mut stack: Vec<(Id, bool)> = Vec::new();
        for &root in roots {
            stack.push((root, false));
            while let Some((id, expanded)) = stack.pop() {
                if expanded {
                    order.push(id);
                    continue;
                }
                if std::mem::replace(&mut seen[id.index()], true) {
                    continue;
                }
                stack.push((id, true));
                // Pushed in reverse so that the first operand is visited first.
                let ops: Vec<Id> = self.operands(id).collect();
                for &o in ops.iter().rev() {
                    if !seen[o.index()] {
                        stack.push((o, false));
                    }
                }
            }
        }
        order
    }

    /// Operands of a node (the argument of sin and cos included).
    pub fn operands(&self, id: Id) -> impl Iterator<Item = Id> {
        let (a, b) = match self.node(id) {
            Node::Const(_) | Node::Var(_) => (None, None),
            Node::Sin(x) | Node::Cos(x) | Node::Neg(x) => (Some(x), None),
            Node::Add(x, y) | Node::Mul(x, y) => (Some(x), Some(y)),
        };
        a.into_iter().chain(b)
    }

    /// Rebuilds `roots` with every node passed through `f` first: `f` returns a replacement
    /// for a node (given the already rebuilt operands) or `None` to rebuild it as it is.
    fn rewrite(
        &mut self,
        roots: &[Id],
        mut leaf: impl FnMut(&mut Graph, Node) -> Option<Id>,
    ) -> Vec<Id> {
        let order = self.reachable(roots);
        let mut new = vec![None::<Id>; self.len()];
        for id in order {
            let node = self.node(id);
            let m = |x: Id| new[x.index()].expect("operand rebuilt before its parent");
            let rebuilt = match leaf(self, node) {
                Some(r) => r,
                None => match node {
                    Node::Const(_) | Node::Var(_) => id,
                    Node::Sin(x) => {
                        let x = m(x);
                        self.sin(x)
                    }
                    Node::Cos(x) => {
                        let x = m(x);
                        self.cos(x)
                    }
                    Node::Neg(x) => {
                        let x = m(x);
                        self.neg(x)
                    }
                    Node::Add(x, y) => {
                        let (x, y) = (m(x), m(y));
                        self.add(x, y)
                    }
                    Node::Mul(x, y) => {
                        let (x, y) = (m(x), m(y));
                        self.mul(x, y)
                    }
                },
            };
            new[id.index()] = Some(rebuilt);
        }
        roots.iter().map(|r| new[r.index()].unwrap()).collect()
    }

    /// Substitutes variables: `f(var)` gives the replacement, `None` keeps the variable.
    pub fn substitute(&mut self, roots: &[Id], f: impl Fn(Var) -> Option<Id>) -> Vec<Id> {
        self.rewrite(roots, |_, node| match node {
            Node::Var(v) => f(v),
            _ => None,
        })
    }

    /// Directional derivative of `roots`: Σ_v ∂root/∂v · dir(v), where `dir(v)` is the
    /// derivative of the variable (`None` for zero). With `dir` the indicator of one variable
    /// this is the partial derivative; with `dir(Q(i)) = Qd(i)` it is the time derivative of a
    /// function of q.
    pub fn derivative(&mut self, roots: &[Id], dir: impl Fn(Var) -> Option<Id>) -> Vec<Id> {
        let order = self.reachable(roots);
        let zero = self.zero();
        let mut d = vec![zero; self.len()];
        for id in order {
            let dv = match self.node(id) {
                Node::Const(_) => zero,
                Node::Var(v) => dir(v).unwrap_or(zero),
                Node::Sin(x) => {
                    let c = self.cos(x);
                    self.mul(c, d[x.index()])
                }
                Node::Cos(x) => {
                    let s = self.sin(x);
                    let p = self.mul(s, d[x.index()]);
                    self.neg(p)
                }
                Node::Neg(x) => self.neg(d[x.index()]),
                Node::Add(x, y) => self.add(d[x.index()], d[y.index()]),
                Node::Mul(x, y) => {
                    let l = self.mul(d[x.index()], y);
                    let r = self.mul(x, d[y.index()]);
                    self.add(l, r)
                }
            };
            d[id.index()] = dv;
        }
        roots.iter().map(|r| d[r.index()]).collect()
    }

    /// Partial derivative with respect to one variable.
    pub fn partial(&mut self, roots: &[Id], var: Var) -> Vec<Id> {
        let one = self.one();
        self.derivative(roots, |v| (v == var).then_some(one))
    }

    /// Evaluates every node up to the largest root; `value(var)` gives the inputs.
    pub fn eval(&self, roots: &[Id], value: impl Fn(Var) -> f64) -> Vec<f64> {
        let order = self.reachable(roots);
        let mut val = vec![0.0; self.len()];
        for id in order {
            let v = |x: Id| val[x.index()];
            val[id.index()] = match self.node(id) {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Var(var) => value(var),
                Node::Sin(x) => v(x).sin(),
                Node::Cos(x) => v(x).cos(),
                Node::Neg(x) => -v(x),
                Node::Add(x, y) => v(x) + v(y),
                Node::Mul(x, y) => v(x) * v(y),
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_shares_equal_subexpressions() {
        let mut g = Graph::new();
        let x = g.var(Var::Q(0));
        let y = g.var(Var::Q(1));
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let n = g.len();
        let _ = g.add(a, b);
        let _ = g.add(b, a);
        assert_eq!(g.len(), n + 1);
    }

    #[test]
    fn identities_fold() {
        let mut g = Graph::new();
        let x = g.var(Var::Q(0));
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.add(x, zero), x);
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
        assert_eq!(g.add(x, nx), zero);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.const_value(six), Some(6.0));
        let m = g.constant(-2.0);
        let p = g.mul(m, x);
        assert!(matches!(g.node(p), Node::Neg(_)));
    }

    #[test]
    fn opposite_differences_share_one_node() {
        let mut g = Graph::new();
        let x = g.var(Var::Q(0));
        let y = g.var(Var::Q(1));
        let a = g.sub(x, y);
        let b = g.sub(y, x);
        assert_eq!(g.neg(a), b);
        let v = |var: Var| if var == Var::Q(0) { 0.3 } else { 1.7 };
        assert_eq!(g.eval(&[a, b], v), vec![0.3 - 1.7, 1.7 - 0.3]);
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let mut g = Graph::new();
        let q = g.var(Var::Q(0));
        let t = g.var(Var::Theta(0));
        let s = g.sin(q);
        let c = g.cos(q);
        let sc = g.mul(s, c);
        let f = g.mul(sc, t);
        let f = g.add(f, q);
        let df = g.partial(&[f], Var::Q(0))[0];
        let at = |x: f64| move |v: Var| if v == Var::Q(0) { x } else { 2.0 };
        let h = 1e-6;
        let fd = (g.eval(&[f], at(0.7 + h))[0] - g.eval(&[f], at(0.7 - h))[0]) / (2.0 * h);
        let exact = g.eval(&[df], at(0.7))[0];
        assert!((fd - exact).abs() < 1e-8, "{fd} vs {exact}");
    }

    #[test]
    fn substitution_folds() {
        let mut g = Graph::new();
        let q = g.var(Var::Q(0));
        let qd = g.var(Var::Qd(0));
        let f = g.mul(q, qd);
        let f = g.add(f, q);
        let zero = g.zero();
        let r = g.substitute(&[f], |v| matches!(v, Var::Qd(_)).then_some(zero))[0];
        assert_eq!(r, q);
    }
}
