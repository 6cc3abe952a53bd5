//! Scheduling one function: which nodes get a `let` (used twice, deep, or trigonometric), in
//! topological order, with sin and cos of all joint angles from one vectorised call.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

pub(super) use super::emit::Reg;
use super::emit::{strip_neg, Emitter, Lanes, Out, MAX_INLINE_DEPTH};

mod in_lanes;
use crate::expr::{Graph, Id, Node, Var};
pub(super) use in_lanes::lanes_body;

struct Schedule<'g> {
    graph: &'g Graph,
    rt: &'g TokenStream,
    order: Vec<Id>,
    uses: Vec<u32>,
    names: Vec<Option<Ident>>,
    depth: Vec<u32>,
    lets: Vec<TokenStream>,
    counter: usize,
    /// Which nodes are tangents (depend on a direction seed); empty without seeds.
    tangents: Vec<bool>,
    /// The products a sum fuses with (see [`Emitter::fusable`]); empty when not fusing.
    fusable: Vec<bool>,
    /// Which nodes are outputs of the function.
    root: Vec<bool>,
    /// The register type of lane values, if not `Lanes`.
    reg: Option<Reg>,
    /// The output's shape when it is written through `out_ptr` rather than into `out`.
    into: Option<Vec<usize>>,
}

/// How many times each node is used by the others and by the outputs. A negation is rendered
/// in place, so a use of −x is a use of x.
fn count_uses(graph: &Graph, order: &[Id], roots: &[Id]) -> Vec<u32> {
    let mut uses = vec![0u32; graph.len()];
    for &id in order {
        if matches!(graph.node(id), Node::Neg(_)) {
            continue;
        }
        for o in graph.operands(id) {
            uses[strip_neg(graph, o).index()] += 1;
        }
    }
    for &r in roots {
        uses[strip_neg(graph, r).index()] += 1;
    }
    uses
}

impl Schedule<'_> {
    /// Depth of the expression `id` would render to, counting bound operands as leaves.
    fn depth_of(&self, id: Id) -> u32 {
        self.graph
            .operands(id)
            .map(|o| {
                if self.names[o.index()].is_some() {
                    0
                } else {
                    self.depth[o.index()]
                }
            })
            .max()
            .map_or(0, |m| m + 1)
    }

    fn find(&self, node: Node) -> Option<Id> {
        self.order
            .iter()
            .copied()
            .find(|&id| self.graph.node(id) == node)
    }

    /// Binds sin q_j and cos q_j, whichever the function uses, with one call.
    fn bind_trig(&mut self, x: Id, j: u16) {
        let s_name = format_ident!("s{}", j as usize);
        let c_name = format_ident!("c{}", j as usize);
        let k = Literal::usize_unsuffixed(j as usize);
        let (sin, cos) = (quote!(sin_q[#k]), quote!(cos_q[#k]));
        let sin_cos = quote!((#sin, #cos));
        match (self.find(Node::Sin(x)), self.find(Node::Cos(x))) {
            (Some(s), Some(c)) => {
                self.lets.push(quote!(let (#s_name, #c_name) = #sin_cos;));
                self.names[s.index()] = Some(s_name);
                self.names[c.index()] = Some(c_name);
            }
            (Some(s), None) => {
                self.lets.push(quote!(let #s_name = #sin;));
                self.names[s.index()] = Some(s_name);
            }
            (None, Some(c)) => {
                self.lets.push(quote!(let #c_name = #cos;));
                self.names[c.index()] = Some(c_name);
            }
            (None, None) => unreachable!("bind_trig is called for a sin or cos node"),
        }
    }

    /// The expression of `id`, with the names bound so far.
    fn render(&mut self, id: Id) -> TokenStream {
        let expr = Emitter {
            graph: self.graph,
            rt: self.rt,
            names: std::mem::take(&mut self.names),
            lanes: Lanes::One,
            tangents: &self.tangents,
            fusable: &self.fusable,
            reg: self.reg,
        };
        let value = expr.render(id).0;
        self.names = expr.names;
        value
    }

    /// Binds `id` to a fresh `let tK = ...;`.
    fn bind(&mut self, id: Id) {
        let name = format_ident!("t{}", self.counter);
        self.counter += 1;
        let value = self.render(id);
        self.lets.push(quote!(let #name = #value;));
        self.names[id.index()] = Some(name);
    }

    /// `out[i][j]... = value of id;`, for an output leaf stored as soon as it is computed: the
    /// value, or lane `lane` of it.
    fn store(&mut self, id: Id, (path, lane): &(Vec<usize>, Option<usize>), lanes: Lanes) {
        if self.graph.node(id) == Node::Const(0.0f64.to_bits()) {
            return; // `out` starts as zeros
        }
        let value = self.render(id);
        let rt = self.rt;
        let value = match (lanes, lane) {
            // A constant is the same in every lane (the lane forms have only zeros, skipped above).
            (_, Some(_)) if self.graph.const_value(id).is_some() => value,
            (_, Some(l)) => {
                let l = Literal::usize_unsuffixed(*l);
                quote!(#rt::__private::Tangent::to_array(#value)[#l])
            }
            (Lanes::Arrays, None) => {
                let v = super::emit::lane_value(rt, value, self.reg);
                quote!(#v.to_array())
            }
            (Lanes::One | Lanes::X8 | Lanes::Tangent, None) => value,
        };
        if let Some(shape) = &self.into {
            // On `Ymm4` a pass writes one half of each eight-lane leaf: `out_ptr` points at
            // [f64; 4] halves, two a leaf.
            let halves = if self.reg == Some(Reg::Ymm4) { 2 } else { 1 };
            let flat = Literal::usize_unsuffixed(halves * flat_index(shape, path));
            // SAFETY: `flat` is an index of the output array (`flat_index`).
            self.lets
                .push(quote!({ let v = #value; unsafe { out_ptr.add(#flat).write(v) } }));
            return;
        }
        let index = path.iter().map(|&i| Literal::usize_unsuffixed(i));
        self.lets.push(quote!(out #([#index])* = #value;));
    }

    fn visit(&mut self, id: Id) {
        let node = self.graph.node(id);
        let d = self.depth_of(id);
        self.depth[id.index()] = d;
        let bind = match node {
            Node::Const(_) | Node::Var(_) | Node::Neg(_) => false,
            Node::Sin(_) | Node::Cos(_) => true,
            // A product every use of which fuses it is never needed on its own, unless it is
            // an output itself.
            Node::Mul(..)
                if self.fusable.get(id.index()) == Some(&true) && !self.root[id.index()] =>
            {
                false
            }
            _ => self.uses[id.index()] > 1 || d > MAX_INLINE_DEPTH,
        };
        if !bind || self.names[id.index()].is_some() {
            return;
        }
        match node {
            Node::Sin(x) | Node::Cos(x) => match self.graph.node(x) {
                Node::Var(Var::Q(j)) => self.bind_trig(x, j),
                _ => self.bind(id),
            },
            _ => self.bind(id),
        }
    }
}

/// The products every use of which in the whole graph is a sum, which then computes a·b + c as
/// one fused operation: k sums of a shared product take k fused operations, not one product and
/// k sums. Decided on the whole graph, not per function, so that every function containing the
/// sum (τ alone, all_terms, a batched form) fuses it alike and gets the same bits.
fn fusable_products(graph: &Graph) -> Vec<bool> {
    let mut uses = vec![0u32; graph.len()];
    let mut by_sum = vec![true; graph.len()];
    for k in 0..graph.len() {
        let id = Id::from_index(k);
        let node = graph.node(id);
        if matches!(node, Node::Neg(_)) {
            continue; // a use of −x is a use of x (negations render in place)
        }
        for o in graph.operands(id) {
            let o = strip_neg(graph, o).index();
            uses[o] += 1;
            by_sum[o] &= matches!(node, Node::Add(..));
        }
    }
    (0..graph.len())
        .map(|k| {
            let mul = matches!(graph.node(Id::from_index(k)), Node::Mul(..));
            mul && uses[k] >= 1 && by_sum[k]
        })
        .collect()
}

/// Where the one-state sine kernel starts, None when the body takes no joint's sine or
/// cosine: past the coordinates before the first whose sine it takes (a floating robot's base
/// position and quaternion) when that saves one of the kernel's blocks of eight, else at 0.
fn kernel_start(graph: &Graph, order: &[Id]) -> Option<usize> {
    let mut first = None;
    // The coordinates the body reads, up to the last it takes.
    let mut n = 0;
    for &id in order {
        match graph.node(id) {
            Node::Sin(x) | Node::Cos(x) => {
                if let Node::Var(Var::Q(j)) = graph.node(x) {
                    first = Some(first.map_or(usize::from(j), |f: usize| f.min(usize::from(j))));
                }
            }
            Node::Var(Var::Q(j)) => n = n.max(usize::from(j) + 1),
            _ => {}
        }
    }
    let blocks = |from: usize| n.saturating_sub(from).div_ceil(8);
    first.map(|f| if blocks(f) < blocks(0) { f } else { 0 })
}

/// Whether each node depends on a direction seed, for the functions that have seeds.
fn tangent_nodes(graph: &Graph, order: &[Id]) -> Vec<bool> {
    let mut t = vec![false; graph.len()];
    for &id in order {
        t[id.index()] = match graph.node(id) {
            Node::Var(Var::Dir(_)) => true,
            _ => graph.operands(id).any(|o| t[o.index()]),
        };
    }
    if t.iter().any(|&x| x) {
        t
    } else {
        Vec::new()
    }
}

/// `let dir = e_0 .. e_{n-1};` when the function takes derivatives in all directions at once.
fn direction_seeds(graph: &Graph, order: &[Id], rt: &TokenStream) -> Option<TokenStream> {
    let n = order
        .iter()
        .filter_map(|&id| match graph.node(id) {
            Node::Var(Var::Dir(j)) => Some(j as usize + 1),
            _ => None,
        })
        .max()?;
    let lanes = crate::derivation::DIRECTIONS;
    assert!(n <= lanes, "{n} directions on {lanes} lanes");
    // Opaque to the optimiser: folded, the seeds' zeros and ones would make each lane a different
    // expression. `T` is the body's tangent type, which its caller chose for this CPU.
    Some(
        quote!(let dir = ::core::hint::black_box(unsafe { <T as #rt::__private::Tangent>::units() });),
    )
}

/// An output leaf's index path, and the lane it takes of a tangent if it is one.
type Leaf = (Vec<usize>, Option<usize>);

/// Leaves worth storing early, by node, when the output is an array of scalars or of arrays
/// of scalars (or of tangent lanes) with at least 16 leaves.
fn early_leaves(out: &Out) -> Option<std::collections::BTreeMap<usize, Vec<Leaf>>> {
    fn walk(out: &Out, path: &mut Vec<usize>, acc: &mut Vec<(Leaf, Id)>) -> bool {
        match out {
            Out::Scalar(id) => {
                acc.push(((path.clone(), None), *id));
                true
            }
            Out::Lane(id, lane) => {
                acc.push(((path.clone(), Some(*lane)), *id));
                true
            }
            Out::Array(items) => items.iter().enumerate().all(|(i, o)| {
                path.push(i);
                let ok = walk(o, path, acc);
                path.pop();
                ok
            }),
            Out::Tuple(_) | Out::Pose(..) | Out::LaneRow { .. } => false,
        }
    }
    let mut leaves = Vec::new();
    if !matches!(out, Out::Array(_)) || !walk(out, &mut Vec::new(), &mut leaves) {
        return None;
    }
    if leaves.len() < 16 {
        return None;
    }
    let mut by = std::collections::BTreeMap::<usize, Vec<Leaf>>::new();
    for (leaf, id) in leaves {
        by.entry(id.index()).or_default().push(leaf);
    }
    Some(by)
}

/// The zero value of an array output: `[0.0; n]`, `[[0.0; m]; n]`, with `[0.0; 8]` leaves for
/// lanes.
fn zeros(out: &Out, lanes: Lanes) -> TokenStream {
    match out {
        Out::Array(items) => {
            let inner = zeros(&items[0], lanes);
            let n = Literal::usize_unsuffixed(items.len());
            quote!([#inner; #n])
        }
        _ => match lanes {
            Lanes::Arrays => quote!([0.0f64; L]),
            Lanes::One | Lanes::X8 | Lanes::Tangent => quote!(0.0f64),
        },
    }
}

/// The body of one function: `let`s for shared nodes, then the return expression.
pub fn function_body(graph: &Graph, out: &Out, rt: &TokenStream) -> TokenStream {
    body(graph, out, rt, Lanes::One, Target::Plain, true)
}

/// [`function_body`] with outputs of the given lane type, for a variant body with a type `T: Arith` in scope, which computes each a·b + c
/// whose product has no use but sums as `T::mul_add(a, b, c)`: fused in the AVX2 variants.
pub(super) fn arith_body(graph: &Graph, out: &Out, rt: &TokenStream, lanes: Lanes) -> TokenStream {
    body(graph, out, rt, lanes, Target::Arith, true)
}

/// [`arith_body`] for a caller that binds `sin_q` and `cos_q` itself (by [`joint_trig`]), so
/// that two bodies of one function share one pass of the sine kernel.
pub(super) fn arith_body_given_trig(
    graph: &Graph,
    out: &Out,
    rt: &TokenStream,
    lanes: Lanes,
) -> TokenStream {
    body(graph, out, rt, lanes, Target::Arith, false)
}

/// The `let (sin_q, cos_q) = ..` that [`arith_body_given_trig`] bodies for `outs` need, on
/// scalar or tangent lanes; `None` when none takes a joint angle's sine.
pub(super) fn joint_trig(graph: &Graph, outs: &[&Out], rt: &TokenStream) -> Option<TokenStream> {
    let mut roots = Vec::new();
    outs.iter().for_each(|o| o.ids(&mut roots));
    let first = kernel_start(graph, &graph.reachable(&roots))?;
    Some(scalar_sin_cos(rt, first))
}

/// [`joint_sin_cos`] of a scalar (or tangent) body over `T: Arith`.
fn scalar_sin_cos(rt: &TokenStream, first: usize) -> TokenStream {
    joint_sin_cos(rt, Lanes::One, Target::Arith, first, &[], false)
}

/// [`arith_body`] on `reg` registers rather than `Lanes` (the batched AVX-512 and AVX2
/// variants).
pub(super) fn reg_body(
    graph: &Graph,
    out: &Out,
    rt: &TokenStream,
    lanes: Lanes,
    reg: Reg,
) -> TokenStream {
    body(graph, out, rt, lanes, Target::Reg(reg), true)
}

/// [`reg_body`] as statements that write a rectangular array output of `[f64; 8]` leaves
/// through `out_ptr`, each element once (the structural zeros first, in runs, through `out8`),
/// for an output that starts uninitialised. On `Zmm8` `out_ptr` is `*mut [f64; 8]`; on `Ymm4`
/// it is `*mut [f64; 4]` at the pass's half of the first leaf, and the zeros are written by the
/// pass with `half == 0` alone.
pub(super) fn reg_body_into(graph: &Graph, out: &Out, rt: &TokenStream, reg: Reg) -> TokenStream {
    body(graph, out, rt, Lanes::Arrays, Target::RegInto(reg), true)
}

fn shape_of(out: &Out) -> Vec<usize> {
    let mut shape = Vec::new();
    let mut o = out;
    while let Out::Array(items) = o {
        shape.push(items.len());
        o = &items[0];
    }
    shape
}

fn flat_index(shape: &[usize], path: &[usize]) -> usize {
    assert_eq!(path.len(), shape.len(), "leaf {path:?} of {shape:?}");
    path.iter().zip(shape).fold(0, |acc, (&i, &n)| {
        assert!(i < n, "leaf {path:?} of {shape:?}");
        acc * n + i
    })
}

/// The zero leaves' runs, written through `out8` (to `[f64; 8]` leaves), or with `scalar`
/// through `out_ptr` (to f64 ones); checks that the leaves cover the array exactly once.
fn zero_runs(
    graph: &Graph,
    shape: &[usize],
    leaves: &std::collections::BTreeMap<usize, Vec<Leaf>>,
    scalar: bool,
) -> Vec<TokenStream> {
    let total: usize = shape.iter().product();
    let (mut zero, mut written) = (vec![false; total], vec![0u32; total]);
    for (&node, paths) in leaves {
        for (path, _) in paths {
            let k = flat_index(shape, path);
            written[k] += 1;
            zero[k] = graph.node(Id::from_index(node)) == Node::Const(0.0f64.to_bits());
        }
    }
    assert!(
        written.iter().all(|&w| w == 1),
        "the leaves must cover {shape:?} once"
    );
    let mut runs = Vec::new();
    let mut k = 0;
    while k < total {
        let run = zero[k..].iter().take_while(|&&z| z).count();
        if run == 0 {
            k += 1;
            continue;
        }
        let (at, len) = (Literal::usize_unsuffixed(k), Literal::usize_unsuffixed(run));
        // SAFETY: [k, k + run) lies in the array; [[f64; 8]; run] has [f64; 8]'s alignment
        // ([f64; run] f64's).
        runs.push(match scalar {
            false => quote!(unsafe { out8.add(#at).cast::<[[f64; 8]; #len]>().write([[0.0f64; 8]; #len]) };),
            true => quote!(unsafe { out_ptr.add(#at).cast::<[f64; #len]>().write([0.0f64; #len]) };),
        });
        k += run;
    }
    runs
}

/// What a body's arithmetic is and where its result goes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Target {
    /// Plain `f64` (or lane) operations, the result returned.
    Plain,
    /// Over a type `T: Arith` in scope, each product used once fused into its sum.
    Arith,
    /// As `Arith`, on registers (the batched AVX-512 and AVX2 variants).
    Reg(Reg),
    /// As `Reg`, the result written through `out_ptr` rather than returned.
    RegInto(Reg),
}

impl Target {
    fn fuses(self) -> bool {
        self != Target::Plain
    }

    fn reg(self) -> Option<Reg> {
        match self {
            Target::Reg(r) | Target::RegInto(r) => Some(r),
            Target::Plain | Target::Arith => None,
        }
    }
}

/// `trig`: whether the body binds `sin_q` and `cos_q` itself.
fn body(
    graph: &Graph,
    out: &Out,
    rt: &TokenStream,
    lanes: Lanes,
    target: Target,
    trig: bool,
) -> TokenStream {
    let (fuse, reg) = (target.fuses(), target.reg());
    let into = matches!(target, Target::RegInto(_));
    let mut roots = Vec::new();
    out.ids(&mut roots);
    let order = graph.reachable(&roots);
    let uses = count_uses(graph, &order, &roots);
    let mut root = vec![false; graph.len()];
    roots
        .iter()
        .for_each(|&r| root[strip_neg(graph, r).index()] = true);
    // One vectorised call for all angles (measured: 7 libm `sin_cos` calls took 60 ns of the
    // Panda's τ). Used whenever a joint angle's sine or cosine is, so that every function gets
    // the same bits for them (`all_terms` equals the single functions exactly).
    let mut lets = Vec::new();
    if let Some(seeds) = direction_seeds(graph, &order, rt) {
        lets.push(seeds);
    }
    match kernel_start(graph, &order) {
        Some(first) if trig => {
            // Only the batched forms list their joints; a scalar body takes them all.
            let batched = matches!(lanes, Lanes::X8 | Lanes::Arrays);
            let joints = if batched {
                trig_joints(graph, &order)
            } else {
                Vec::new()
            };
            let large = batched && operations(graph, &order) > LOOPED_KERNEL_OPS;
            lets.push(joint_sin_cos(rt, lanes, target, first, &joints, large))
        }
        _ => {}
    }
    let tangents = tangent_nodes(graph, &order);
    let mut s = Schedule {
        graph,
        rt,
        names: vec![None; graph.len()],
        depth: vec![0; graph.len()],
        order,
        uses,
        lets,
        counter: 0,
        tangents,
        fusable: if fuse {
            fusable_products(graph)
        } else {
            Vec::new()
        },
        root,
        reg,
        into: None,
    };
    // An array output (vector or matrix) is stored leaf by leaf as soon as each is computed,
    // rather than as one literal at the end, which kept every intermediate value live to the
    // end: measured, the Panda's batched regressor went from 609 to 518 ns per state.
    let early = match lanes {
        Lanes::X8 | Lanes::Tangent => None,
        Lanes::One | Lanes::Arrays => early_leaves(out),
    };
    if let (true, Some(leaves)) = (into, early.as_ref()) {
        let shape = shape_of(out);
        let runs = zero_runs(graph, &shape, leaves, false);
        s.lets.push(match reg {
            Some(Reg::Ymm4) => quote!(if half == 0 { #(#runs)* }),
            _ => quote!(#(#runs)*),
        });
        s.into = Some(shape);
    } else if let Some(leaves) = early.as_ref() {
        let zeros = zeros(out, lanes);
        // Zero leaves are not stored (`out` starts as zeros), so an output of zeros alone (the
        // Jacobian of a frame on the fixed root) is never written.
        let zero = Node::Const(0.0f64.to_bits());
        let written = leaves
            .keys()
            .any(|&i| graph.node(Id::from_index(i)) != zero);
        s.lets.push(if written {
            quote!(let mut out = #zeros;)
        } else {
            quote!(let out = #zeros;)
        });
    }
    for k in 0..s.order.len() {
        let id = s.order[k];
        s.visit(id);
        if let Some(paths) = early.as_ref().and_then(|e| e.get(&id.index())) {
            for path in paths {
                s.store(id, path, lanes);
            }
        }
    }
    s.finish(out, lanes, early.is_some())
}

/// Above this many operations (additions and multiplications) a batched body on registers
/// takes the sine kernel of every joint, a loop the compiler keeps: with the joints it reads
/// listed, it unrolled them into the body, which spilled more (the UR5's forward dynamics x8,
/// five joints, 1.04-1.12× the time on Zen 3).
const LOOPED_KERNEL_OPS: usize = 900;

/// The additions and multiplications among `ids`: the size measure by which the batched
/// forms choose their form.
pub(super) fn operations(graph: &Graph, ids: &[Id]) -> usize {
    ids.iter()
        .filter(|&&id| matches!(graph.node(id), Node::Add(..) | Node::Mul(..)))
        .count()
}

/// The joints whose angle's sine or cosine the body takes, in order.
fn trig_joints(graph: &Graph, order: &[Id]) -> Vec<usize> {
    let mut joints: Vec<usize> = order
        .iter()
        .filter_map(|&id| match graph.node(id) {
            Node::Sin(x) | Node::Cos(x) => match graph.node(x) {
                Node::Var(Var::Q(j)) => Some(usize::from(j)),
                _ => None,
            },
            _ => None,
        })
        .collect();
    joints.sort_unstable();
    joints.dedup();
    joints
}

/// The `let (sin_q, cos_q) = ..` of the joint angles for the target's lanes and arithmetic.
/// The scalar forms take every angle from `first` on (one vector pass of eight lanes costs the
/// same for fewer); the batched forms, a pass per joint, take those in `joints` alone.
fn joint_sin_cos(
    rt: &TokenStream,
    lanes: Lanes,
    target: Target,
    first: usize,
    joints: &[usize],
    large: bool,
) -> TokenStream {
    let joints: Vec<Literal> = joints
        .iter()
        .map(|&j| Literal::usize_unsuffixed(j))
        .collect();
    match (lanes, target.fuses()) {
        (Lanes::One | Lanes::Tangent, false) if first > 0 => {
            quote!(let (sin_q, cos_q) = #rt::__private::sin_cos_joints_from(q, #first);)
        }
        (Lanes::One | Lanes::Tangent, true) if first > 0 => {
            quote!(let (sin_q, cos_q) = T::sin_cos_joints_from(q, #first);)
        }
        (Lanes::One | Lanes::Tangent, false) => {
            quote!(let (sin_q, cos_q) = #rt::__private::sin_cos_joints(q);)
        }
        (Lanes::One | Lanes::Tangent, true) => {
            quote!(let (sin_q, cos_q) = T::sin_cos_joints(q);)
        }
        (Lanes::X8 | Lanes::Arrays, false) => {
            quote!(let (sin_q, cos_q) = #rt::__private::Lanes::sin_cos_joints_of(&q, &[#(#joints),*]);)
        }
        (Lanes::X8 | Lanes::Arrays, true) if target.reg().is_some() => {
            let r = target.reg().map(Reg::name);
            if large {
                quote!(let (sin_q, cos_q) = #rt::__private::#r::sin_cos_joints(&q);)
            } else {
                quote!(let (sin_q, cos_q) = #rt::__private::#r::sin_cos_joints_of(&q, &[#(#joints),*]);)
            }
        }
        (Lanes::X8 | Lanes::Arrays, true) => {
            quote!(let (sin_q, cos_q) = T::sin_cos_lanes(&q, &[#(#joints),*]);)
        }
    }
}

impl Schedule<'_> {
    /// The body from the scheduled statements: with the leaves stored `early`, the statements
    /// and `out` (or the statements alone when they write through `out_ptr`); else the
    /// statements and the output literal.
    fn finish(mut self, out: &Out, lanes: Lanes, early: bool) -> TokenStream {
        let lets = std::mem::take(&mut self.lets);
        if early {
            if self.into.is_some() {
                return quote!(#(#lets)*);
            }
            return quote! {
                #(#lets)*
                out
            };
        }
        let result = Emitter {
            graph: self.graph,
            rt: self.rt,
            names: self.names,
            lanes,
            tangents: &self.tangents,
            fusable: &self.fusable,
            reg: self.reg,
        }
        .out(out);
        quote! {
            #(#lets)*
            #result
        }
    }
}
