//! A function body with the isomorphic limbs in lanes: the scalar statements and the lane
//! groups of [`lanes::plan`] in one dependency order, and each group rendered in the tangent
//! type `T`. A child of the scheduler, whose `Schedule` renders the scalar part.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::*;
use crate::codegen::lanes;

/// [`arith_body`] (one state, `Lanes::One`) with the isomorphic limbs of `seeds` computed in
/// the tangent type's four lanes (see [`lanes`]): a scalar node a lane group computes is
/// taken from its lane, and the statements come in id order as far as the groups allow.
pub(in crate::codegen) fn lanes_body(
    graph: &Graph,
    out: &Out,
    rt: &TokenStream,
    seeds: &[Vec<Id>],
) -> TokenStream {
    let mut plan = lanes::plan(graph, seeds);
    // Past some 10 000 groups LLVM's time grows faster than the code: the G1's C in lanes
    // (27 000 groups) ran 1.5× faster and took the robot's build from 91–98 s to 146–174 s.
    if plan.groups.is_empty() || plan.groups.len() > MAX_GROUPS {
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
    // Where the seeds paired a node with one of another stage (a lane waiting on another lane
    // of its group, through other groups), the groups on that cycle go back to scalar code;
    // a few rounds end every cycle, or the function keeps its scalar code.
    let mut schedule = None;
    for _ in 0..8 {
        let lanes = LaneUses::new(graph, &plan, &roots, &fusable);
        match lanes.schedule(graph, &plan, &order) {
            Ok(items) => {
                schedule = Some((lanes, items));
                break;
            }
            Err(cycles) => plan.dissolve(&cycles),
        }
    }
    let Some((lanes, items)) = schedule else {
        return arith_body(graph, out, rt, Lanes::One);
    };
    // A scalar a group reads is bound once, not rendered in every group that reads it.
    for &id in &lanes.scalar_reads {
        uses[id.index()] += 2;
    }
    let mut lets = Vec::new();
    if let Some(first) = kernel_start(graph, &order).or(lanes.trig.then_some(0)) {
        lets.push(scalar_sin_cos(rt, first));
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
        reg: None,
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

/// The most lane groups a body takes (see [`lanes_body`]).
const MAX_GROUPS: usize = 10_000;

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
    /// The lanes of the group being rendered: its gathers fill the others with zeros.
    rendering: std::cell::Cell<usize>,
}

fn operand_scalars(o: &lanes::Operand, acc: &mut Vec<Id>) {
    use lanes::Operand as O;
    match o {
        O::Shared(id) => acc.push(*id),
        O::Pack(ids) => acc.extend(ids),
        O::Signed(x, _) => operand_scalars(x, acc),
        O::Group(_) | O::Const(_) | O::Var(_) | O::Trig(..) => {}
    }
}

fn operand_groups(o: &lanes::Operand, acc: &mut Vec<usize>) {
    use lanes::Operand as O;
    match o {
        O::Group(k) => acc.push(*k),
        O::Signed(x, _) => operand_groups(x, acc),
        _ => {}
    }
}

fn op_operands(op: &lanes::Op) -> Vec<&lanes::Operand> {
    use lanes::Op;
    match op {
        Op::Add(a, b) | Op::Mul(a, b) => vec![a, b],
        Op::Neg(a) => vec![a],
    }
}

impl LaneUses {
    fn new(graph: &Graph, plan: &lanes::Plan, roots: &[Id], fusable: &[bool]) -> Self {
        use lanes::{Op, Operand as O};
        let n = graph.len();
        let mut is_root = vec![false; n];
        roots.iter().for_each(|r| is_root[r.index()] = true);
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
                extracted[m] || is_root[m]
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
            rendering: std::cell::Cell::new(lanes::WIDTH),
        }
    }

    /// Where scalar code finds node `o`: its group's lane, or its own statement.
    fn item_of(&self, plan: &lanes::Plan, o: Id) -> Option<Item> {
        match plan.owner[o.index()] {
            Some((k, _)) if self.live[k] && self.extracted[o.index()] => Some(Item::Group(k)),
            _ if self.needed[o.index()] => Some(Item::Scalar(o)),
            _ => None,
        }
    }

    /// The items group `k` reads (through the groups it inlines).
    fn group_deps(&self, plan: &lanes::Plan, k: usize, acc: &mut Vec<Item>) {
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
    /// groups allow (a group at its last lane's id): Kahn's algorithm on a min-heap. Where
    /// the dependencies have cycles, the groups on some of them.
    fn schedule(
        &self,
        graph: &Graph,
        plan: &lanes::Plan,
        order: &[Id],
    ) -> Result<Vec<Item>, Vec<usize>> {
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
        if out.len() == items.len() {
            return Ok(out);
        }
        // Every unscheduled item waits on another: walking back through those finds a cycle
        // from each start not yet walked.
        let mut deps: Vec<Vec<usize>> = vec![Vec::new(); items.len()];
        for (j, us) in users.iter().enumerate() {
            for &u in us {
                deps[u].push(j);
            }
        }
        let mut walked = vec![false; items.len()];
        let mut cycles = Vec::new();
        for start in (0..items.len()).filter(|&i| pending[i] > 0) {
            let mut path = Vec::new();
            let mut i = start;
            while !walked[i] {
                walked[i] = true;
                path.push(i);
                i = *deps[i]
                    .iter()
                    .find(|&&j| pending[j] > 0)
                    .expect("an unscheduled item waits on an unscheduled one");
            }
            if let Some(at) = path.iter().position(|&x| x == i) {
                cycles.extend(path[at..].iter().filter_map(|&c| match items[c] {
                    Item::Group(k) => Some(k),
                    Item::Scalar(_) => None,
                }));
            }
        }
        Err(cycles)
    }

    /// The value of group `k` as an expression of type `T`.
    fn render(&self, s: &mut Schedule, plan: &lanes::Plan, k: usize) -> TokenStream {
        use lanes::Op;
        self.rendering.set(plan.groups[k].lanes);
        let rt = s.rt;
        let splat = |e: TokenStream| quote!(unsafe { <T as #rt::__private::Tangent>::splat(#e) });
        let vector = |(e, v): (TokenStream, bool)| if v { e } else { splat(e) };
        match &plan.groups[k].op {
            Op::Add(a, b) => {
                let fused = [(a, b), (b, a)].into_iter().find_map(|(m, c)| match m {
                    lanes::Operand::Group(j) if self.inline[*j] => Some((*j, c)),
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
        plan: &lanes::Plan,
        o: &lanes::Operand,
    ) -> (TokenStream, bool) {
        use lanes::Operand as O;
        let rt = s.rt;
        let lit = |x: f64| {
            let l = Literal::f64_unsuffixed(x.abs());
            if x < 0.0 {
                quote!((-#l))
            } else {
                quote!(#l)
            }
        };
        // Lanes past the group's own take zeros, which load with the others (two of four lanes:
        // two loads, where copies of the first lane took a third instruction to place); no lane
        // is read past the group's, and zeros keep those lanes' arithmetic finite.
        let used = self.rendering.get();
        let array = |es: Vec<TokenStream>| {
            let es = es
                .into_iter()
                .enumerate()
                .map(|(l, e)| if l < used { e } else { quote!(0.0) });
            quote!(unsafe { <T as #rt::__private::Tangent>::from_array([#(#es),*]) })
        };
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
                self.rendering.set(used);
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
                gather(
                    s,
                    vs.iter()
                        .map(|&v| super::super::emit::render_var(v))
                        .collect(),
                ),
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
                let e = match self.operand(s, plan, x) {
                    (e, true) => e,
                    (e, false) => quote!(unsafe { <T as #rt::__private::Tangent>::splat(#e) }),
                };
                let sg = gather(s, signs.iter().map(|&x| lit(x)).collect());
                (quote!((#e * #sg)), true)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lanes [a, b] with b = a·q₁ would need a to compute b and b's group to give a: no
    /// order exists, so that group goes back to scalar code, and a group beside it stays.
    #[test]
    fn a_lane_that_needs_another_lane_goes_back_to_scalar_code() {
        let mut g = Graph::new();
        let (q0, q1, t0) = (g.var(Var::Q(0)), g.var(Var::Q(1)), g.var(Var::Theta(0)));
        let a = g.mul(q0, t0);
        let b = g.mul(a, q1);
        let out = Out::vector(&[a, b]);
        let rt = quote!(::symdyn);
        let scalar = arith_body(&g, &out, &rt, Lanes::One).to_string();
        assert_eq!(lanes_body(&g, &out, &rt, &[vec![a, b]]).to_string(), scalar);
        // With an independent pair beside it, only the pair is a group.
        let t1 = g.var(Var::Theta(1));
        let (c, d) = (g.mul(q1, t1), g.mul(q0, t1));
        let out = Out::vector(&[a, b, c, d]);
        let body = lanes_body(&g, &out, &rt, &[vec![a, b], vec![c, d]]).to_string();
        // Group 0, [a, b], is gone; group 1, [c, d], stays.
        assert!(!body.contains("let v0 : T"), "{body}");
        assert!(body.contains("let v1 : T"), "{body}");
        // Independent lanes do become a group.
        let c = g.mul(q1, t0);
        let out = Out::vector(&[a, c]);
        let lanes = lanes_body(&g, &out, &rt, &[vec![a, c]]).to_string();
        assert!(lanes.contains("let v0 : T"), "{lanes}");
    }
}
