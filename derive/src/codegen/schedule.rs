//! Scheduling one function: which nodes get a `let` (used twice, deep, or trigonometric), in
//! topological order, with sin and cos of all joint angles from one vectorised call.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::emit::{strip_neg, Emitter, Lanes, Out, MAX_INLINE_DEPTH};
use crate::expr::{Graph, Id, Node, Var};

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
    /// Whether lane values are `Zmm8` registers.
    zmm: bool,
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
            zmm: self.zmm,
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
                let v = super::emit::lane_value(rt, value, self.zmm);
                quote!(#v.to_array())
            }
            (Lanes::One | Lanes::X8 | Lanes::Tangent, None) => value,
        };
        if let Some(shape) = &self.into {
            let flat = Literal::usize_unsuffixed(flat_index(shape, path));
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

/// How many joint angles the function takes a sine or cosine of.
fn trig_joints(graph: &Graph, order: &[Id]) -> usize {
    let mut joints: Vec<u16> = order
        .iter()
        .filter_map(|&id| match graph.node(id) {
            Node::Sin(x) | Node::Cos(x) => match graph.node(x) {
                Node::Var(Var::Q(j)) => Some(j),
                _ => None,
            },
            _ => None,
        })
        .collect();
    joints.sort_unstable();
    joints.dedup();
    joints.len()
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
    body(graph, out, rt, Lanes::One, Target::Plain)
}

/// [`function_body`] with outputs of the given lane type, for a variant body with a type `T: Arith` in scope, which computes each a·b + c
/// whose product has no use but sums as `T::mul_add(a, b, c)`: fused in the AVX2 variants.
pub(super) fn arith_body(graph: &Graph, out: &Out, rt: &TokenStream, lanes: Lanes) -> TokenStream {
    body(graph, out, rt, lanes, Target::Arith)
}

/// [`arith_body`] on `Zmm8` registers rather than `Lanes` (the batched AVX-512 variant).
pub(super) fn zmm_body(graph: &Graph, out: &Out, rt: &TokenStream, lanes: Lanes) -> TokenStream {
    body(graph, out, rt, lanes, Target::Zmm)
}

/// [`zmm_body`] as statements that write a rectangular array output of `[f64; 8]` leaves
/// through `out_ptr: *mut [f64; 8]`, each element once (the structural zeros first, in runs),
/// for an output that starts uninitialised.
pub(super) fn zmm_body_into(graph: &Graph, out: &Out, rt: &TokenStream) -> TokenStream {
    body(graph, out, rt, Lanes::Arrays, Target::ZmmInto)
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

/// The zero leaves' runs, written through `out_ptr` (to `[f64; 8]` leaves, or with `scalar`
/// to f64 ones); checks that the leaves cover the array exactly once.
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
            false => quote!(unsafe { out_ptr.add(#at).cast::<[[f64; 8]; #len]>().write([[0.0f64; 8]; #len]) };),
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
    /// As `Arith`, on `Zmm8` registers (the batched AVX-512 variant).
    Zmm,
    /// As `Zmm`, the result written through `out_ptr` rather than returned.
    ZmmInto,
}

impl Target {
    fn fuses(self) -> bool {
        self != Target::Plain
    }

    fn zmm(self) -> bool {
        matches!(self, Target::Zmm | Target::ZmmInto)
    }
}

fn body(graph: &Graph, out: &Out, rt: &TokenStream, lanes: Lanes, target: Target) -> TokenStream {
    let (fuse, zmm, into) = (target.fuses(), target.zmm(), target == Target::ZmmInto);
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
    if trig_joints(graph, &order) > 0 {
        lets.push(joint_sin_cos(rt, lanes, target));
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
        zmm,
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
        s.lets.extend(zero_runs(graph, &shape, leaves, false));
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

/// The `let (sin_q, cos_q) = ..` of the joint angles for the target's lanes and arithmetic.
fn joint_sin_cos(rt: &TokenStream, lanes: Lanes, target: Target) -> TokenStream {
    match (lanes, target.fuses()) {
        (Lanes::One | Lanes::Tangent, false) => {
            quote!(let (sin_q, cos_q) = #rt::__private::sin_cos_joints(q);)
        }
        (Lanes::One | Lanes::Tangent, true) => {
            quote!(let (sin_q, cos_q) = T::sin_cos_joints(q);)
        }
        (Lanes::X8 | Lanes::Arrays, false) => {
            quote!(let (sin_q, cos_q) = #rt::__private::Lanes::sin_cos_joints(&q);)
        }
        (Lanes::X8 | Lanes::Arrays, true) if target.zmm() => {
            quote!(let (sin_q, cos_q) = #rt::__private::Zmm8::sin_cos_joints(&q);)
        }
        (Lanes::X8 | Lanes::Arrays, true) => {
            quote!(let (sin_q, cos_q) = T::sin_cos_lanes(&q);)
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
            zmm: self.zmm,
        }
        .out(out);
        quote! {
            #(#lets)*
            #result
        }
    }
}

/// [`arith_body`] (one state, `Lanes::One`) with the isomorphic limbs of `seeds` computed in
/// the tangent type's four lanes (see [`super::lanes`]): a scalar node a lane group computes is
/// taken from its lane, and the statements come in id order as far as the groups allow.
pub(super) fn lanes_body(
    graph: &Graph,
    out: &Out,
    rt: &TokenStream,
    seeds: &[Vec<Id>],
) -> TokenStream {
    let plan = super::lanes::plan(graph, seeds);
    if plan.groups.is_empty() {
        return arith_body(graph, out, rt, Lanes::One);
    }
    let mut roots = Vec::new();
    out.ids(&mut roots);
    let order = graph.reachable(&roots);
    let mut uses = count_uses(graph, &order, &roots);
    let mut root = vec![false; graph.len()];
    roots
        .iter()
        .for_each(|&r| root[strip_neg(graph, r).index()] = true);
    let fusable = fusable_products(graph);
    let lanes = LaneUses::new(graph, &plan, &roots, &fusable);
    // A scalar a group reads is bound once, not rendered in every group that reads it.
    for &id in &lanes.scalar_reads {
        uses[id.index()] += 2;
    }
    let mut lets = Vec::new();
    if trig_joints(graph, &order) > 0 || lanes.trig {
        lets.push(joint_sin_cos(rt, Lanes::One, Target::Arith));
    }
    let mut s = Schedule {
        graph,
        rt,
        names: vec![None; graph.len()],
        depth: vec![0; graph.len()],
        order: order.clone(),
        uses,
        lets,
        counter: 0,
        tangents: Vec::new(),
        fusable,
        root,
        zmm: false,
        into: None,
    };
    // Each entry of the output is written once, the structural zeros in runs, into an
    // uninitialised array: zeroing it first took 15 % of Solo 12's M (a third zeros: 210 →
    // 189 ns). Where over 40 % are zeros one `memset` is faster (the G1's M, 49 %: 978 ns
    // zeroed first, 1015 written once).
    let lets_before = s.lets.len();
    let early = early_leaves(out);
    let zero = Node::Const(0.0f64.to_bits());
    let many_zeros = |leaves: &std::collections::BTreeMap<usize, Vec<Leaf>>| {
        let count = |z: bool| -> usize {
            leaves
                .iter()
                .filter(|(&k, _)| (graph.node(Id::from_index(k)) == zero) == z)
                .map(|(_, p)| p.len())
                .sum()
        };
        let zeros = count(true);
        5 * zeros > 2 * (zeros + count(false))
    };
    let written_once = early.as_ref().filter(|l| !many_zeros(l)).map(|leaves| {
        let shape = shape_of(out);
        let ty = shape.iter().rev().fold(quote!(f64), |inner, &n| {
            let n = Literal::usize_unsuffixed(n);
            quote!([#inner; #n])
        });
        s.lets
            .push(quote!(let mut out = ::core::mem::MaybeUninit::<#ty>::uninit();));
        s.lets
            .push(quote!(let out_ptr = out.as_mut_ptr().cast::<f64>();));
        s.lets.extend(zero_runs(graph, &shape, leaves, true));
        s.into = Some(shape);
    });
    let items = lanes.schedule(graph, &plan, &order);
    for item in items {
        match item {
            Item::Scalar(id) => {
                s.visit(id);
                if let Some(paths) = early.as_ref().and_then(|e| e.get(&id.index())) {
                    for path in paths {
                        s.store(id, path, Lanes::One);
                    }
                }
            }
            Item::Group(k) => {
                let value = lanes.render(&mut s, &plan, k);
                let name = format_ident!("v{}", k);
                s.lets.push(quote!(let #name: T = #value;));
                let g = &plan.groups[k];
                let wanted: Vec<usize> = (0..g.lanes)
                    .filter(|&l| {
                        let m = g.members[l];
                        plan.owner[m.index()] == Some((k, l))
                            && (lanes.extracted[m.index()] || s.root[m.index()])
                    })
                    .collect();
                if wanted.is_empty() {
                    continue;
                }
                let arr = format_ident!("v{}_", k);
                s.lets
                    .push(quote!(let #arr = #rt::__private::Tangent::to_array(#name);));
                for l in wanted {
                    let m = g.members[l];
                    let e = format_ident!("t{}", s.counter);
                    s.counter += 1;
                    let li = Literal::usize_unsuffixed(l);
                    // A negation is named by its operand, which the emitter renders (as a
                    // difference's right side, say) in its place.
                    let m = match graph.node(m) {
                        Node::Neg(x) => {
                            s.lets.push(quote!(let #e = -#arr[#li];));
                            x
                        }
                        _ => {
                            s.lets.push(quote!(let #e = #arr[#li];));
                            m
                        }
                    };
                    s.names[m.index()].get_or_insert(e);
                    // A value from a lane is not a product to fuse again: its factors exist
                    // only in lanes.
                    s.fusable[m.index()] = false;
                    let member = g.members[l];
                    if let Some(paths) = early.as_ref().and_then(|e| e.get(&member.index())) {
                        for path in paths {
                            s.store(member, path, Lanes::One);
                        }
                    }
                }
            }
        }
    }
    if early.is_some() && written_once.is_none() {
        let zeros = zeros(out, Lanes::One);
        s.lets.insert(lets_before, quote!(let mut out = #zeros;));
    }
    let body = s.finish(out, Lanes::One, early.is_some());
    match written_once {
        // SAFETY: the statements wrote every entry once (`zero_runs` checked the leaves).
        Some(()) => quote! {
            #body
            unsafe { out.assume_init() }
        },
        None => body,
    }
}

/// One statement of a lane body: a scalar node, or a lane group.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
enum Item {
    Scalar(Id),
    Group(usize),
}

/// What the scalar code and the groups need of each other.
struct LaneUses {
    /// Scalar nodes the groups read (shared or packed operands).
    scalar_reads: Vec<Id>,
    /// Nodes a group computes that scalar code reads.
    extracted: Vec<bool>,
    /// Scalar nodes the function computes.
    needed: Vec<bool>,
    /// Groups rendered inside their one user as a fused multiply-add.
    inline: Vec<bool>,
    /// Groups the function computes.
    live: Vec<bool>,
    /// Whether a group takes a joint angle's sine or cosine.
    trig: bool,
    /// The lanes gathered so far (inputs, constants, sines and signs per lane), by what they
    /// gather: each is bound once, as `gK`, where first used.
    gathers: std::cell::RefCell<HashMap<String, Ident>>,
}

fn operand_scalars(o: &super::lanes::Operand, acc: &mut Vec<Id>) {
    use super::lanes::Operand as O;
    match o {
        O::Shared(id) => acc.push(*id),
        O::Pack(ids) => acc.extend(ids),
        O::Signed(x, _) => operand_scalars(x, acc),
        O::Group(_) | O::Const(_) | O::Var(_) | O::Trig(..) => {}
    }
}

fn operand_groups(o: &super::lanes::Operand, acc: &mut Vec<usize>) {
    use super::lanes::Operand as O;
    match o {
        O::Group(k) => acc.push(*k),
        O::Signed(x, _) => operand_groups(x, acc),
        _ => {}
    }
}

fn op_operands(op: &super::lanes::Op) -> Vec<&super::lanes::Operand> {
    use super::lanes::Op;
    match op {
        Op::Add(a, b) | Op::Mul(a, b) => vec![a, b],
        Op::Neg(a) => vec![a],
    }
}

impl LaneUses {
    fn new(graph: &Graph, plan: &super::lanes::Plan, roots: &[Id], fusable: &[bool]) -> Self {
        use super::lanes::{Op, Operand as O};
        let n = graph.len();
        let ng = plan.groups.len();
        // A group is live once a root or a scalar the function computes is one of its members,
        // or a live group reads it; a scalar is computed once a root or a live group reads it.
        let mut live = vec![false; ng];
        let mut needed = vec![false; n];
        let mut extracted = vec![false; n];
        let mut stack: Vec<Id> = Vec::new();
        let mut groups: Vec<usize> = Vec::new();
        for &r in roots {
            let r0 = strip_neg(graph, r);
            match plan.owner[r0.index()] {
                Some((k, _)) => groups.push(k),
                None => stack.push(r),
            }
            if r0 != r {
                stack.push(r);
            }
        }
        let mut scalar_reads = Vec::new();
        let mut trig = false;
        loop {
            if let Some(k) = groups.pop() {
                if std::mem::replace(&mut live[k], true) {
                    continue;
                }
                for o in op_operands(&plan.groups[k].op) {
                    operand_groups(o, &mut groups);
                    let at = scalar_reads.len();
                    operand_scalars(o, &mut scalar_reads);
                    stack.extend_from_slice(&scalar_reads[at..]);
                    trig |= matches!(o, O::Trig(..));
                }
                continue;
            }
            let Some(id) = stack.pop() else { break };
            if let Some((k, _)) = plan.owner[id.index()] {
                extracted[id.index()] = true;
                groups.push(k);
                continue;
            }
            if std::mem::replace(&mut needed[id.index()], true) {
                continue;
            }
            stack.extend(graph.operands(id));
        }
        let mut seen_reads = vec![false; n];
        scalar_reads.retain(|id| !std::mem::replace(&mut seen_reads[id.index()], true));
        let mut group_uses = vec![0u32; ng];
        for k in (0..ng).filter(|&k| live[k]) {
            let mut gs = Vec::new();
            for o in op_operands(&plan.groups[k].op) {
                operand_groups(o, &mut gs);
            }
            for j in gs {
                group_uses[j] += 1;
            }
        }
        // A product group used once, by a sum group, and every member of which the scalar
        // code would fuse too, becomes that sum's multiply-add.
        let mut inline = vec![false; ng];
        for k in 0..ng {
            let g = &plan.groups[k];
            let fused = (0..g.lanes).all(|l| fusable[g.members[l].index()]);
            let extracted_any = (0..g.lanes).any(|l| {
                let m = g.members[l].index();
                extracted[m] || roots.iter().any(|r| r.index() == m)
            });
            inline[k] =
                matches!(g.op, Op::Mul(..)) && fused && group_uses[k] == 1 && !extracted_any;
        }
        // Only a sum reading it may inline it.
        let mut read_by_sum = vec![false; ng];
        for g in plan.groups.iter() {
            if let Op::Add(a, b) = &g.op {
                for o in [a, b] {
                    if let O::Group(j) = o {
                        read_by_sum[*j] = true;
                    }
                }
            }
        }
        for k in 0..ng {
            inline[k] &= read_by_sum[k];
        }
        LaneUses {
            scalar_reads,
            extracted,
            needed,
            inline,
            live,
            trig,
            gathers: Default::default(),
        }
    }

    /// Where scalar code finds node `o`: its group's lane, or its own statement.
    fn item_of(&self, plan: &super::lanes::Plan, o: Id) -> Option<Item> {
        match plan.owner[o.index()] {
            Some((k, _)) if self.live[k] && self.extracted[o.index()] => Some(Item::Group(k)),
            _ if self.needed[o.index()] => Some(Item::Scalar(o)),
            _ => None,
        }
    }

    /// The items group `k` reads (through the groups it inlines).
    fn group_deps(&self, plan: &super::lanes::Plan, k: usize, acc: &mut Vec<Item>) {
        for o in op_operands(&plan.groups[k].op) {
            let mut gs = Vec::new();
            operand_groups(o, &mut gs);
            for j in gs {
                if self.inline[j] {
                    self.group_deps(plan, j, acc);
                } else {
                    acc.push(Item::Group(j));
                }
            }
            let mut ids = Vec::new();
            operand_scalars(o, &mut ids);
            acc.extend(ids.into_iter().filter_map(|id| self.item_of(plan, id)));
        }
    }

    /// The statements in an order that respects every dependency, as close to id order as the
    /// groups allow (a group at its last lane's id): Kahn's algorithm on a min-heap.
    fn schedule(&self, graph: &Graph, plan: &super::lanes::Plan, order: &[Id]) -> Vec<Item> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let mut items: Vec<Item> = order
            .iter()
            .filter(|id| self.needed[id.index()])
            .map(|&id| Item::Scalar(id))
            .collect();
        items.extend(
            (0..self.live.len())
                .filter(|&k| self.live[k] && !self.inline[k])
                .map(Item::Group),
        );
        let index: HashMap<Item, usize> =
            items.iter().enumerate().map(|(i, &it)| (it, i)).collect();
        let key = |it: Item| match it {
            Item::Scalar(id) => id.index(),
            Item::Group(k) => {
                let g = &plan.groups[k];
                (0..g.lanes)
                    .map(|l| g.members[l].index())
                    .max()
                    .unwrap_or(0)
            }
        };
        let mut users: Vec<Vec<usize>> = vec![Vec::new(); items.len()];
        let mut pending = vec![0usize; items.len()];
        for (i, &it) in items.iter().enumerate() {
            let mut deps = Vec::new();
            match it {
                Item::Scalar(id) => {
                    deps.extend(graph.operands(id).filter_map(|o| self.item_of(plan, o)));
                }
                Item::Group(k) => self.group_deps(plan, k, &mut deps),
            }
            deps.sort_unstable();
            deps.dedup();
            for d in deps {
                let j = index[&d];
                users[j].push(i);
                pending[i] += 1;
            }
        }
        let mut heap: BinaryHeap<Reverse<(usize, usize)>> = (0..items.len())
            .filter(|&i| pending[i] == 0)
            .map(|i| Reverse((key(items[i]), i)))
            .collect();
        let mut out = Vec::with_capacity(items.len());
        while let Some(Reverse((_, i))) = heap.pop() {
            out.push(items[i]);
            for &u in &users[i] {
                pending[u] -= 1;
                if pending[u] == 0 {
                    heap.push(Reverse((key(items[u]), u)));
                }
            }
        }
        assert_eq!(out.len(), items.len(), "the lane program has a cycle");
        out
    }

    /// The value of group `k` as an expression of type `T`.
    fn render(&self, s: &mut Schedule, plan: &super::lanes::Plan, k: usize) -> TokenStream {
        use super::lanes::Op;
        let rt = s.rt;
        let splat = |e: TokenStream| quote!(unsafe { <T as #rt::__private::Tangent>::splat(#e) });
        let vector = |(e, v): (TokenStream, bool)| if v { e } else { splat(e) };
        match &plan.groups[k].op {
            Op::Add(a, b) => {
                let fused = [(a, b), (b, a)].into_iter().find_map(|(m, c)| match m {
                    super::lanes::Operand::Group(j) if self.inline[*j] => Some((*j, c)),
                    _ => None,
                });
                if let Some((j, c)) = fused {
                    let Op::Mul(x, y) = &plan.groups[j].op else {
                        unreachable!("an inlined group is a product")
                    };
                    let c = vector(self.operand(s, plan, c));
                    let (x, y) = (self.operand(s, plan, x), self.operand(s, plan, y));
                    return match (x, y) {
                        ((x, true), (y, _)) | ((y, _), (x, true)) => quote!(T::mul_add(#x, #y, #c)),
                        ((x, false), (y, false)) => {
                            let p = splat(quote!(#x * #y));
                            quote!(#p + #c)
                        }
                    };
                }
                match (self.operand(s, plan, a), self.operand(s, plan, b)) {
                    ((x, true), (y, true)) => quote!(#x + #y),
                    ((x, true), (y, false)) | ((y, false), (x, true)) => {
                        let y = splat(y);
                        quote!(#x + #y)
                    }
                    ((x, false), (y, false)) => splat(quote!(#x + #y)),
                }
            }
            Op::Mul(a, b) => match (self.operand(s, plan, a), self.operand(s, plan, b)) {
                ((x, true), (y, _)) | ((y, _), (x, true)) => quote!(#x * #y),
                ((x, false), (y, false)) => splat(quote!(#x * #y)),
            },
            Op::Neg(a) => {
                let x = vector(self.operand(s, plan, a));
                quote!(-#x)
            }
        }
    }

    /// An operand, parenthesised, and whether it is a vector (`T`) rather than an f64.
    fn operand(
        &self,
        s: &mut Schedule,
        plan: &super::lanes::Plan,
        o: &super::lanes::Operand,
    ) -> (TokenStream, bool) {
        use super::lanes::Operand as O;
        let rt = s.rt;
        let lit = |x: f64| {
            let l = Literal::f64_unsuffixed(x.abs());
            if x < 0.0 {
                quote!((-#l))
            } else {
                quote!(#l)
            }
        };
        let array = |es: Vec<TokenStream>| quote!(unsafe { <T as #rt::__private::Tangent>::from_array([#(#es),*]) });
        // Gathers of inputs, constants and sines are bound once each.
        let gather = |s: &mut Schedule, es: Vec<TokenStream>| {
            let value = array(es);
            let mut cache = self.gathers.borrow_mut();
            let key = value.to_string();
            if let Some(name) = cache.get(&key) {
                return quote!(#name);
            }
            let name = format_ident!("g{}", cache.len());
            s.lets.push(quote!(let #name: T = #value;));
            cache.insert(key, name.clone());
            quote!(#name)
        };
        match o {
            O::Group(j) if self.inline[*j] => {
                let e = self.render(s, plan, *j);
                (quote!((#e)), true)
            }
            O::Group(j) => {
                let name = format_ident!("v{}", j);
                (quote!(#name), true)
            }
            O::Shared(id) => {
                let e = s.render(*id);
                (quote!((#e)), false)
            }
            O::Const(c) if c.iter().all(|&x| x == c[0]) => (lit(c[0]), false),
            O::Const(c) => (gather(s, c.iter().map(|&x| lit(x)).collect()), true),
            O::Var(vs) => (
                gather(s, vs.iter().map(|&v| super::emit::render_var(v)).collect()),
                true,
            ),
            O::Trig(sin, js) => {
                let arr = if *sin {
                    format_ident!("sin_q")
                } else {
                    format_ident!("cos_q")
                };
                let es = js.iter().map(|&j| {
                    let j = Literal::usize_unsuffixed(j as usize);
                    quote!(#arr[#j])
                });
                (gather(s, es.collect()), true)
            }
            O::Pack(ids) => {
                let es = ids.iter().map(|&id| {
                    let e = s.render(id);
                    quote!((#e))
                });
                (array(es.collect()), true)
            }
            O::Signed(x, signs) => {
                let (e, v) = self.operand(s, plan, x);
                let e = if v {
                    e
                } else {
                    quote!(unsafe { <T as #rt::__private::Tangent>::splat(#e) })
                };
                let sg = gather(s, signs.iter().map(|&x| lit(x)).collect());
                (quote!((#e * #sg)), true)
            }
        }
    }
}
