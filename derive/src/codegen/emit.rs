//! Rendering graph nodes as Rust expressions: operator precedence, signs folded into
//! subtractions, names of bound nodes, and the shape of a function's return value.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::expr::{Graph, Id, Node, Var};

/// The shape of a generated function's return value.
pub enum Out {
    Scalar(Id),
    Array(Vec<Out>),
    /// `(a, b, ...)`.
    Tuple(Vec<Out>),
    /// `<runtime>::Pose { rotation, translation }`.
    Pose([[Id; 3]; 3], [Id; 3]),
    /// `[f64; cells.len()]`: a row of a Jacobian whose columns come from the tangents `ids`,
    /// each taken in all its directions at once: column j is lane `cells[j].1` of tangent
    /// `ids[cells[j].0]`.
    LaneRow {
        ids: Vec<Id>,
        lanes: usize,
        cells: Vec<(usize, usize)>,
    },
    /// `f64`: lane `.1` of the tangent `.0` (a zero constant is 0).
    Lane(Id, usize),
}

impl Out {
    pub(super) fn ids(&self, acc: &mut Vec<Id>) {
        match self {
            Out::Scalar(id) | Out::Lane(id, _) => acc.push(*id),
            Out::LaneRow { ids, .. } => acc.extend(ids),
            Out::Array(items) | Out::Tuple(items) => items.iter().for_each(|o| o.ids(acc)),
            Out::Pose(r, t) => {
                acc.extend(r.iter().flatten());
                acc.extend(t);
            }
        }
    }

    pub fn vector(ids: &[Id]) -> Out {
        Out::Array(ids.iter().map(|&i| Out::Scalar(i)).collect())
    }

    pub fn matrix(rows: &[Vec<Id>]) -> Out {
        Out::Array(rows.iter().map(|r| Out::vector(r)).collect())
    }

    /// A `rows × columns` matrix whose rows come `lanes` at a time: entry (i, j) is lane
    /// i mod `lanes` of the tangent `groups[i / lanes][j]`.
    pub fn lane_columns(groups: &[Vec<Id>], lanes: usize, rows: usize) -> Out {
        Out::Array(
            (0..rows)
                .map(|i| {
                    let row = groups[i / lanes].iter();
                    Out::Array(row.map(|&id| Out::Lane(id, i % lanes)).collect())
                })
                .collect(),
        )
    }

    /// An `n × n` Jacobian whose row i is the all-direction tangents `rows[i]`, one a group
    /// of `lanes` columns.
    pub fn lane_rows(rows: &[Vec<Id>], lanes: usize) -> Out {
        let (_, cells) = plain_cells(rows.len(), lanes);
        Out::Array(
            rows.iter()
                .map(|ids| Out::LaneRow {
                    ids: ids.clone(),
                    lanes,
                    cells: cells.clone(),
                })
                .collect(),
        )
    }

    /// The `n × n` Jacobian ∂τ/∂(`var(0)` .. `var(n-1)`) of all-direction tangents `rows`
    /// (`[row][group]`) whose groups' lanes carry the variables `groups`: each row takes only
    /// the groups with one of its columns.
    pub fn jacobian_rows(rows: &[Vec<Id>], groups: &[Vec<Var>], var: fn(u16) -> Var) -> Out {
        let (used, cells) = lane_cells(groups, rows.len(), var);
        let lanes = crate::derivation::DIRECTIONS;
        Out::Array(
            rows.iter()
                .map(|row| Out::LaneRow {
                    ids: used.iter().map(|&g| row[g]).collect(),
                    lanes,
                    cells: cells.clone(),
                })
                .collect(),
        )
    }
}

/// [`lane_cells`] for `n` columns in order, `lanes` a group: column j is lane j mod `lanes` of
/// group j / `lanes`.
pub(super) fn plain_cells(n: usize, lanes: usize) -> (Vec<usize>, Vec<(usize, usize)>) {
    let cells = (0..n).map(|j| (j / lanes, j % lanes)).collect();
    ((0..n.div_ceil(lanes)).collect(), cells)
}

/// Where the columns `var(0)` .. `var(n-1)` lie among `groups`' lanes: the groups taken, in
/// the order of their first column, and for each column (its index among those, its lane).
pub(super) fn lane_cells(
    groups: &[Vec<Var>],
    n: usize,
    var: fn(u16) -> Var,
) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut used = Vec::new();
    let cells = (0..n as u16)
        .map(|j| {
            let (g, l) = groups
                .iter()
                .enumerate()
                .find_map(|(g, vs)| vs.iter().position(|&v| v == var(j)).map(|l| (g, l)))
                .expect("every column has a lane");
            let k = used.iter().position(|&u| u == g).unwrap_or_else(|| {
                used.push(g);
                used.len() - 1
            });
            (k, l)
        })
        .collect();
    (used, cells)
}

const ADD: u8 = 1;
const MUL: u8 = 2;
const UNARY: u8 = 3;
const ATOM: u8 = 4;
/// Single-use subexpressions nested deeper than this get a `let` of their own, which keeps
/// the emitted expressions readable and rustc's recursion shallow.
pub(super) const MAX_INLINE_DEPTH: u32 = 32;

pub(super) struct Emitter<'g> {
    pub(super) graph: &'g Graph,
    /// The path of the runtime crate that defines `Pose`.
    pub(super) rt: &'g TokenStream,
    /// Name of each bound node.
    pub(super) names: Vec<Option<proc_macro2::Ident>>,
    /// What an output leaf is converted to.
    pub(super) lanes: Lanes,
    /// Which nodes are tangents (empty when the function has none).
    pub(super) tangents: &'g [bool],
    /// The products (by node) every use of which is a sum, which then renders as
    /// `T::mul_add(a, b, c)`, for a body with `T: Arith` in scope; empty when not fusing.
    pub(super) fusable: &'g [bool],
    /// The register type of lane values (the batched AVX-512 and AVX2 variants), if not `Lanes`.
    pub(super) reg: Option<Reg>,
}

/// The number type of a function's outputs. The same straight-line body computes f64 or, with
/// the state arguments rebound to [`X8`](symdyn_core's `X8`) lanes, eight states at once; θ and
/// constants stay f64 either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lanes {
    /// f64 outputs.
    One,
    /// `X8` outputs, for code that goes on computing with them.
    X8,
    /// `[f64; 8]` outputs: the lanes of each result.
    Arrays,
    /// Tangent outputs (the body's type `T`), for code that goes on computing with them; a
    /// constant leaf is splatted.
    Tangent,
}

/// The register type of a batched body's lane values: eight lanes of AVX-512 or four of AVX2.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Reg {
    Zmm8,
    Ymm4,
}

impl Reg {
    /// The type's name in `__private`.
    pub(super) fn name(self) -> proc_macro2::Ident {
        match self {
            Reg::Zmm8 => quote::format_ident!("Zmm8"),
            Reg::Ymm4 => quote::format_ident!("Ymm4"),
        }
    }
}

/// An f64 or lane expression as a lane value (an f64 is splatted).
pub(super) fn lane_value(rt: &TokenStream, e: TokenStream, reg: Option<Reg>) -> TokenStream {
    match reg {
        // SAFETY (in the generated code): a register body runs only in its variant, on a CPU
        // with the register's instructions.
        Some(r) => {
            let r = r.name();
            quote!(unsafe { #rt::__private::#r::lane(#e) })
        }
        None => quote!(#rt::__private::Lanes::from(#e)),
    }
}

pub(super) fn strip_neg(graph: &Graph, id: Id) -> Id {
    match graph.node(id) {
        Node::Neg(x) => x,
        _ => id,
    }
}

pub(super) fn render_var(v: Var) -> TokenStream {
    {
        let (name, i) = match v {
            Var::Q(i) => ("q", i),
            Var::Qd(i) => ("qd", i),
            Var::Qdd(i) => ("qdd", i),
            Var::V(i) => ("v", i),
            Var::A(i) => ("a", i),
            Var::Theta(i) => ("theta", i),
            Var::Dir(i) => ("dir", i),
        };
        let name = format_ident!("{}", name);
        let i = Literal::usize_unsuffixed(i as usize);
        quote!(#name[#i])
    }
}

impl Emitter<'_> {
    fn operand(&self, id: Id, min: u8) -> TokenStream {
        let (ts, prec) = self.render(id);
        if prec < min {
            quote!((#ts))
        } else {
            ts
        }
    }

    pub(super) fn render(&self, id: Id) -> (TokenStream, u8) {
        if let Some(name) = &self.names[id.index()] {
            return (quote!(#name), ATOM);
        }
        let g = self.graph;
        // A variant body's sin/cos kernel fuses as its arithmetic does (`T: Arith`).
        let kernel = match self.fusable.is_empty() {
            true => {
                let rt = self.rt;
                quote!(#rt::__private)
            }
            false => quote!(T),
        };
        match g.node(id) {
            Node::Const(bits) => {
                let x = f64::from_bits(bits);
                let lit = Literal::f64_unsuffixed(x.abs());
                if x < 0.0 {
                    (quote!(-#lit), UNARY)
                } else {
                    (quote!(#lit), ATOM)
                }
            }
            Node::Var(v) => (render_var(v), ATOM),
            // The runtime's kernel rather than libm's, for the same bits as the joint angles'
            // one-pass sin/cos (and in every lane of the batched forms).
            Node::Sin(x) => {
                let x = self.render(x).0;
                (quote!(#kernel::kernel_sin(#x)), ATOM)
            }
            Node::Cos(x) => {
                let x = self.render(x).0;
                (quote!(#kernel::kernel_cos(#x)), ATOM)
            }
            Node::Neg(x) => {
                let x = self.operand(x, ATOM);
                (quote!(-#x), UNARY)
            }
            Node::Add(a, b) if self.product(a).is_some() || self.product(b).is_some() => {
                let (m, c) = match self.product(a) {
                    Some(m) => (m, b),
                    None => (self.product(b).expect("checked"), a),
                };
                (self.mul_add(m, c), ATOM)
            }
            Node::Add(a, b) => {
                let (na, nb) = (g.node(a), g.node(b));
                match (na, nb) {
                    (_, Node::Neg(y)) if !matches!(na, Node::Neg(_)) => {
                        let l = self.operand(a, ADD);
                        let r = self.operand(y, ADD + 1);
                        (quote!(#l - #r), ADD)
                    }
                    (Node::Neg(x), _) => {
                        let l = self.operand(b, ADD);
                        let r = self.operand(x, ADD + 1);
                        (quote!(#l - #r), ADD)
                    }
                    _ => {
                        let l = self.operand(a, ADD);
                        let r = self.operand(b, ADD + 1);
                        (quote!(#l + #r), ADD)
                    }
                }
            }
            Node::Mul(a, b) => {
                // A tangent goes on the left: the body's tangent type multiplies by f64 on its
                // right (`f64 * T` would need a bound that breaks inference of f64 products).
                let is_tangent = |x: Id| self.tangents.get(x.index()) == Some(&true);
                let (a, b) = if !is_tangent(a) && is_tangent(b) {
                    (b, a)
                } else {
                    (a, b)
                };
                let l = self.operand(a, MUL);
                let r = self.operand(b, MUL + 1);
                (quote!(#l * #r), MUL)
            }
        }
    }

    /// `(x, y, negated)` when `id` is a fusable product x·y, or its negation.
    fn product(&self, id: Id) -> Option<(Id, Id, bool)> {
        let m = strip_neg(self.graph, id);
        match self.graph.node(m) {
            Node::Mul(x, y) if self.fusable.get(m.index()) == Some(&true) => Some((x, y, m != id)),
            _ => None,
        }
    }

    /// `T::mul_add(x, y, c)` for ±x·y + c. A tangent factor goes first, as in a product; a
    /// negation goes on the other factor.
    fn mul_add(&self, (x, y, negated): (Id, Id, bool), c: Id) -> TokenStream {
        let is_tangent = |v: Id| self.tangents.get(v.index()) == Some(&true);
        let (x, y) = if !is_tangent(x) && is_tangent(y) {
            (y, x)
        } else {
            (x, y)
        };
        // Arguments need no parentheses, but a negated one does.
        let (x, c) = (self.render(x).0, self.render(c).0);
        let y = match negated {
            true => {
                let y = self.operand(y, ATOM);
                quote!(-#y)
            }
            false => self.render(y).0,
        };
        quote!(T::mul_add(#x, #y, #c))
    }

    /// Lane `lane` of the tangent `id`, as an f64.
    pub(super) fn lane(&self, id: Id, lane: usize) -> TokenStream {
        if let Some(c) = self.graph.const_value(id) {
            let c = Literal::f64_unsuffixed(c);
            return quote!(#c);
        }
        let (rt, e, l) = (self.rt, self.render(id).0, Literal::usize_unsuffixed(lane));
        quote!(#rt::__private::Tangent::to_array(#e)[#l])
    }

    pub(super) fn out(&self, out: &Out) -> TokenStream {
        match out {
            Out::Scalar(id) => {
                let e = self.render(*id).0;
                let rt = self.rt;
                // A leaf may be an f64 (a θ-only or constant entry): X8::from splats it.
                match self.lanes {
                    Lanes::One => e,
                    Lanes::X8 => lane_value(rt, e, self.reg),
                    Lanes::Arrays => {
                        let v = lane_value(rt, e, self.reg);
                        quote!(#v.to_array())
                    }
                    Lanes::Tangent if self.graph.const_value(*id).is_some() => {
                        quote!(unsafe { <T as #rt::__private::Tangent>::splat(#e) })
                    }
                    Lanes::Tangent => e,
                }
            }
            Out::Lane(id, lane) => self.lane(*id, *lane),
            Out::LaneRow { ids, lanes, cells } => {
                let rt = self.rt;
                // A group with no dependence on the variables is a constant (zero).
                let groups = ids.iter().map(|&id| match self.graph.const_value(id) {
                    Some(c) => {
                        let (c, l) = (
                            Literal::f64_unsuffixed(c),
                            Literal::usize_unsuffixed(*lanes),
                        );
                        quote!([#c; #l])
                    }
                    None => {
                        let e = self.render(id).0;
                        quote!(#rt::__private::Tangent::to_array(#e))
                    }
                });
                let cells = cells.iter().map(|&(g, k)| {
                    let (g, k) = (format_ident!("g{}", g), Literal::usize_unsuffixed(k));
                    quote!(#g[#k])
                });
                let names = (0..ids.len()).map(|g| format_ident!("g{}", g));
                quote!({ let (#(#names,)*) = (#(#groups,)*); [#(#cells),*] })
            }
            Out::Array(items) => {
                let items = items.iter().map(|o| self.out(o));
                quote!([#(#items),*])
            }
            Out::Tuple(items) => {
                let items = items.iter().map(|o| self.out(o));
                quote!((#(#items),*))
            }
            Out::Pose(r, t) => {
                let rows = r.iter().map(|row| {
                    let row = row.iter().map(|&x| self.render(x).0);
                    quote!([#(#row),*])
                });
                let t = t.iter().map(|&x| self.render(x).0);
                let rt = self.rt;
                quote!(#rt::Pose { rotation: [#(#rows),*], translation: [#(#t),*] })
            }
        }
    }
}
