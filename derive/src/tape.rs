//! A derived function flattened for interpretation at run time: the nodes its outputs reach,
//! in topological order, each reading earlier slots. What the CLI runs for a description file
//! that was never compiled.

use crate::expr::{Graph, Id, Node, Var};

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(f64),
    Var(Var),
    Sin(u32),
    Cos(u32),
    Neg(u32),
    Add(u32, u32),
    Mul(u32, u32),
}

/// Straight-line code as data: evaluating it gives the outputs it was built for, in order.
#[derive(Clone, Debug)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<u32>,
}

impl Tape {
    /// The tape of `roots` in `graph`.
    pub fn new(graph: &Graph, roots: &[Id]) -> Tape {
        let order = graph.reachable(roots);
        let mut slot = vec![u32::MAX; graph.len()];
        let mut ops = Vec::with_capacity(order.len());
        for (k, &id) in order.iter().enumerate() {
            let s = |x: Id| slot[x.index()];
            ops.push(match graph.node(id) {
                Node::Const(bits) => Op::Const(f64::from_bits(bits)),
                Node::Var(v) => Op::Var(v),
                Node::Sin(x) => Op::Sin(s(x)),
                Node::Cos(x) => Op::Cos(s(x)),
                Node::Neg(x) => Op::Neg(s(x)),
                Node::Add(x, y) => Op::Add(s(x), s(y)),
                Node::Mul(x, y) => Op::Mul(s(x), s(y)),
            });
            slot[id.index()] = k as u32;
        }
        let outputs = roots.iter().map(|r| slot[r.index()]).collect();
        Tape { ops, outputs }
    }

    /// Number of outputs.
    pub fn len(&self) -> usize {
        self.outputs.len()
    }

    /// Whether the tape has no output.
    pub fn is_empty(&self) -> bool {
        self.outputs.is_empty()
    }

    /// The outputs at the inputs `value` gives, as a new vector (see [`Tape::eval`]).
    pub fn values(&self, value: impl Fn(Var) -> f64) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        self.eval(value, &mut out);
        out
    }

    /// Evaluates the tape with the inputs `value(var)`, writing the outputs into `out`.
    pub fn eval(&self, value: impl Fn(Var) -> f64, out: &mut [f64]) {
        let mut v: Vec<f64> = Vec::with_capacity(self.ops.len());
        for op in &self.ops {
            let x = match *op {
                Op::Const(c) => c,
                Op::Var(var) => value(var),
                Op::Sin(a) => v[a as usize].sin(),
                Op::Cos(a) => v[a as usize].cos(),
                Op::Neg(a) => -v[a as usize],
                Op::Add(a, b) => v[a as usize] + v[b as usize],
                Op::Mul(a, b) => v[a as usize] * v[b as usize],
            };
            v.push(x);
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = v[s as usize];
        }
    }
}
