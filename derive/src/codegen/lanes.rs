//! Isomorphic limbs in SIMD lanes: a quadruped's four legs, or a humanoid's two legs and two
//! arms, have the same joints in the same order, so each of their expressions is one expression
//! with a different constant or input per limb. Found here by matching the graph limb against
//! limb, and computed four lanes at a time in the variant's tangent type.
//!
//! Matching is structural and falls back per node: where the limbs' expressions differ (a zero
//! offset in one leg only, say), the lanes are computed one by one as scalars and packed, so the
//! lane program always computes exactly the graph's values.

use std::collections::HashMap;

use crate::expr::{Graph, Id, Node, Var};
use crate::model::Model;

/// Lanes of one vector value: up to four limbs, padded by repeating the first.
pub(super) const WIDTH: usize = 4;

/// Isomorphic limbs computed together: each lane's velocity coordinates (v indices, the
/// base's six first) in matching order, and each lane's ancestor coordinates from the root,
/// cut to the length all lanes have.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Family {
    pub lanes: Vec<Vec<usize>>,
    pub ancestors: Vec<Vec<usize>>,
}

/// The families of isomorphic limbs: up to four chains (paths of bodies whose inner bodies
/// have one child each) with the same joints (kind, and axis up to sign), in lanes. Chains may
/// hang from different bodies (a humanoid's fingers, say), but no chain of a family is an
/// ancestor of another (a lane would wait on a lane of its own group); and none at all with a
/// mimic joint (a shared coordinate would be in two lanes).
///
/// Chains that share only their first joints were tried too: the G1's legs and arms four wide
/// over their hip/shoulder and knee/elbow joints, the ankles and wrists in pairs. It took τ
/// from 4516 instructions to 4955, as the legs' tilted hip frames leave their expressions a
/// different shape from the arms', so that a quarter of the lanes' values were packed one by
/// one.
pub(super) fn limb_families(model: &Model, first_coordinate: usize) -> Vec<Family> {
    let n = model.bodies.len();
    if model.bodies.iter().any(|b| b.is_mimic()) {
        return Vec::new();
    }
    let children = |p: Option<usize>| -> Vec<usize> {
        (0..n).filter(|&b| model.bodies[b].parent == p).collect()
    };
    let signature = |chain: &[usize]| -> Vec<String> {
        chain
            .iter()
            .map(|&b| {
                let body = &model.bodies[b];
                let axis = body.axis.map(|a| (a.abs() * 1e6).round() as i64);
                format!("{:?}{axis:?}", body.kind)
            })
            .collect()
    };
    // Chains start at the root's children and at the children of branching bodies.
    let starts = (0..n).filter(|&b| match model.bodies[b].parent {
        None => true,
        Some(p) => children(Some(p)).len() > 1,
    });
    let mut by_shape: Vec<(Vec<String>, Vec<Vec<usize>>)> = Vec::new();
    for start in starts {
        let mut chain = vec![start];
        while let [only] = children(chain.last().copied())[..] {
            chain.push(only);
        }
        let shape = signature(&chain);
        match by_shape.iter_mut().find(|(s, _)| *s == shape) {
            Some((_, chains)) => chains.push(chain),
            None => by_shape.push((shape, vec![chain])),
        }
    }
    // Each body's ancestors, root first (parents come first, so theirs are known).
    let mut up: Vec<Vec<usize>> = Vec::with_capacity(n);
    for body in &model.bodies {
        let chain = body.parent.map_or_else(Vec::new, |p| {
            let mut c = up[p].clone();
            c.push(p);
            c
        });
        up.push(chain);
    }
    let coordinate = |b: usize| first_coordinate + model.bodies[b].coordinate;
    let mut families = Vec::new();
    for (_, mut chains) in by_shape {
        while chains.len() > 1 {
            let mut lanes = vec![chains.remove(0)];
            let mut i = 0;
            while i < chains.len() && lanes.len() < WIDTH {
                let head = chains[i][0];
                let independent = lanes
                    .iter()
                    .all(|l| !up[head].contains(&l[0]) && !up[l[0]].contains(&head));
                if independent {
                    lanes.push(chains.remove(i));
                } else {
                    i += 1;
                }
            }
            if lanes.len() < 2 {
                continue;
            }
            // Each lane's ancestors from the root: the base's coordinates, then its bodies'.
            let ancestors: Vec<Vec<usize>> = lanes
                .iter()
                .map(|l| {
                    let above = up[l[0]].iter().map(|&b| coordinate(b));
                    (0..first_coordinate).chain(above).collect()
                })
                .collect();
            let depth = ancestors.iter().map(Vec::len).min().unwrap_or(0);
            families.push(Family {
                lanes: lanes
                    .iter()
                    .map(|l| l.iter().map(|&b| coordinate(b)).collect())
                    .collect(),
                ancestors: ancestors.into_iter().map(|a| a[..depth].to_vec()).collect(),
            });
        }
    }
    families.sort_by_key(|f| f.lanes[0][0]);
    families
}

/// The seed groups of a vector output: entry i of every limb of a family, together.
pub(super) fn vector_seeds(families: &[Family], v: &[Id]) -> Vec<Vec<Id>> {
    let mut seeds = Vec::new();
    for f in families {
        for i in 0..f.lanes[0].len() {
            seeds.push(f.lanes.iter().map(|limb| v[limb[i]]).collect());
        }
    }
    seeds
}

/// The body whose joint has velocity coordinate `v` (a limb's: no mimic joints in families).
fn body_of(model: &Model, first_coordinate: usize, v: usize) -> usize {
    model
        .bodies
        .iter()
        .position(|b| first_coordinate + b.coordinate == v)
        .expect("a coordinate of a body")
}

/// The seed groups of what each family's limbs push into their parent (`pushed`, per body).
pub(super) fn pushed_seeds<const K: usize>(
    model: &Model,
    first_coordinate: usize,
    families: &[Family],
    pushed: &[[Id; K]],
) -> Vec<Vec<Id>> {
    let mut seeds = Vec::new();
    for f in families {
        for c in 0..K {
            seeds.push(
                f.lanes
                    .iter()
                    .map(|limb| pushed[body_of(model, first_coordinate, limb[0])][c])
                    .collect(),
            );
        }
    }
    seeds
}

/// The seed groups of a square matrix output: the limbs' blocks, and their rows and columns
/// against each lane's ancestors, paired by depth from the root (in a tree the other entries
/// of a limb's rows are zeros).
pub(super) fn matrix_seeds(families: &[Family], m: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let mut seeds = Vec::new();
    for f in families {
        let len = f.lanes[0].len();
        for i in 0..len {
            for j in 0..len {
                seeds.push(f.lanes.iter().map(|limb| m[limb[i]][limb[j]]).collect());
            }
            for d in 0..f.ancestors[0].len() {
                let lanes = || f.lanes.iter().zip(&f.ancestors);
                seeds.push(lanes().map(|(limb, up)| m[up[d]][limb[i]]).collect());
                seeds.push(lanes().map(|(limb, up)| m[limb[i]][up[d]]).collect());
            }
        }
    }
    seeds
}

/// The seed groups of a floating robot's regressor (rows v, columns θ with the base's ten
/// first): each limb joint's row and its lanes' ancestors' rows (paired by depth, as in
/// [`matrix_seeds`]) against each limb body's ten parameters.
pub(super) fn regressor_seeds(
    model: &Model,
    first_coordinate: usize,
    families: &[Family],
    y: &[Vec<Id>],
) -> Vec<Vec<Id>> {
    use crate::model::PARAMS_PER_BODY;
    let column =
        |v: usize, k: usize| PARAMS_PER_BODY * (body_of(model, first_coordinate, v) + 1) + k;
    let mut seeds = Vec::new();
    for f in families {
        let len = f.lanes[0].len();
        for j in 0..len {
            for k in 0..PARAMS_PER_BODY {
                let lanes = || f.lanes.iter().zip(&f.ancestors);
                for i in 0..len {
                    seeds.push(lanes().map(|(l, _)| y[l[i]][column(l[j], k)]).collect());
                }
                for d in 0..f.ancestors[0].len() {
                    seeds.push(lanes().map(|(l, up)| y[up[d]][column(l[j], k)]).collect());
                }
            }
        }
    }
    seeds
}

/// An operand of a lane operation.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Operand {
    /// The value of another lane group.
    Group(usize),
    /// One scalar node in every lane.
    Shared(Id),
    /// A constant per lane.
    Const([f64; WIDTH]),
    /// An input per lane.
    Var([Var; WIDTH]),
    /// sin (`true`) or cos of a joint coordinate per lane.
    Trig(bool, [u16; WIDTH]),
    /// Scalar nodes that did not match, one per lane.
    Pack([Id; WIDTH]),
    /// An operand times ±1 per lane (the graph keeps signs outside, so mirrored limbs differ
    /// in them).
    Signed(Box<Operand>, [f64; WIDTH]),
}

/// One lane operation.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Op {
    Add(Operand, Operand),
    Mul(Operand, Operand),
    Neg(Operand),
}

/// A vector value: the nodes it holds per lane (`lanes` of them real), and how it is computed.
#[derive(Clone, Debug)]
pub(super) struct Group {
    pub members: [Id; WIDTH],
    pub lanes: usize,
    pub op: Op,
}

/// The lane groups of one function, operands before users.
pub(super) struct Plan {
    pub groups: Vec<Group>,
    /// The group and lane that computes each node, if one does.
    pub owner: Vec<Option<(usize, usize)>>,
    /// Groups given back to scalar code ([`Plan::dissolve`]).
    dissolved: Vec<bool>,
}

impl Plan {
    /// Gives groups `ks` back to scalar code: their members are computed one by one, and the
    /// groups that read them take them packed. For groups on a dependency cycle (lanes that
    /// matched nodes of different stages): a scalar member depends only on what it reads, so
    /// the cycle through the group is gone.
    pub(super) fn dissolve(&mut self, ks: &[usize]) {
        for &k in ks {
            self.dissolved[k] = true;
        }
        let members: Vec<[Id; WIDTH]> = self.groups.iter().map(|g| g.members).collect();
        let dissolved = &self.dissolved;
        let unpack = |o: &mut Operand| {
            fn go(o: &mut Operand, dissolved: &[bool], members: &[[Id; WIDTH]]) {
                match o {
                    Operand::Group(k) if dissolved[*k] => *o = Operand::Pack(members[*k]),
                    Operand::Signed(x, _) => go(x, dissolved, members),
                    _ => {}
                }
            }
            go(o, dissolved, &members)
        };
        for g in &mut self.groups {
            match &mut g.op {
                Op::Add(a, b) | Op::Mul(a, b) => {
                    unpack(a);
                    unpack(b);
                }
                Op::Neg(a) => unpack(a),
            }
        }
        self.owner = owners(&self.groups, &self.dissolved, self.owner.len());
    }
}

/// The first group (not dissolved) and lane that computes each node.
fn owners(groups: &[Group], dissolved: &[bool], nodes: usize) -> Vec<Option<(usize, usize)>> {
    let mut owner = vec![None; nodes];
    for (k, g) in groups.iter().enumerate().filter(|(k, _)| !dissolved[*k]) {
        for l in 0..g.lanes {
            owner[g.members[l].index()].get_or_insert((k, l));
        }
    }
    owner
}

struct Matcher<'g> {
    graph: &'g Graph,
    memo: HashMap<[Id; WIDTH], Operand>,
    groups: Vec<Group>,
    lanes: usize,
    /// Nodes some group computes already.
    owned: Vec<bool>,
    /// The seed tuples (padded as matched), and the nodes in any of them.
    seed_tuples: std::collections::HashSet<[Id; WIDTH]>,
    in_seed: Vec<bool>,
}

/// The shape of a node for pairing commutative operands: its kind, and its operands' kinds.
fn shape(graph: &Graph, id: Id) -> (u8, u8, u8) {
    // A negation is told apart by what it negates.
    let kind = |id: Id| match graph.node(id) {
        Node::Neg(x) => 10 + kind_plain(graph, x),
        _ => kind_plain(graph, id),
    };
    let ops: Vec<Id> = graph.operands(id).collect();
    let k = |i: usize| ops.get(i).map_or(0, |&o| kind(o));
    (kind(id), k(0).min(k(1)), k(0).max(k(1)))
}

fn kind_plain(graph: &Graph, id: Id) -> u8 {
    match graph.node(id) {
        Node::Const(_) => 1,
        Node::Var(_) => 2,
        Node::Sin(_) => 3,
        Node::Cos(_) => 4,
        Node::Neg(_) => 7,
        Node::Add(..) => 5,
        Node::Mul(..) => 6,
    }
}

impl Matcher<'_> {
    fn group(&mut self, members: [Id; WIDTH], op: Op) -> Operand {
        for &m in &members[..self.lanes] {
            self.owned[m.index()] = true;
        }
        self.groups.push(Group {
            members,
            lanes: self.lanes,
            op,
        });
        Operand::Group(self.groups.len() - 1)
    }

    fn operands(&self, id: Id) -> (Id, Id) {
        match self.graph.node(id) {
            Node::Add(a, b) | Node::Mul(a, b) => (a, b),
            _ => unreachable!("a binary node"),
        }
    }

    fn matched(&mut self, ids: [Id; WIDTH]) -> Operand {
        if let Some(r) = self.memo.get(&ids) {
            return r.clone();
        }
        let r = self.match_new(ids);
        self.memo.insert(ids, r.clone());
        r
    }

    fn match_new(&mut self, ids: [Id; WIDTH]) -> Operand {
        let g = self.graph;
        if ids.iter().all(|&x| x == ids[0]) {
            return Operand::Shared(ids[0]);
        }
        let real = &ids[..self.lanes];
        // Where the lanes meet values other groups compute already (the palms' motion, to a
        // family of fingers below a family of arms) or another family's seeds (what those
        // fingers push into the palms, to the arms), they take those values lane by lane:
        // matching on would compute them again, or pair nodes of different stages, whose
        // groups would wait on each other. So too where some lanes share a node that others do
        // not (the fingers of two hands, each hand's palm in its own fingers' lanes), as one
        // such node may depend on the other.
        let repeated = (1..real.len()).any(|l| real[..l].contains(&real[l]));
        let inputs = real.iter().all(|&x| {
            matches!(
                g.node(x),
                Node::Const(_) | Node::Var(_) | Node::Sin(_) | Node::Cos(_)
            )
        });
        if !inputs
            && !self.seed_tuples.contains(&ids)
            && (repeated
                || real.iter().all(|x| self.owned[x.index()])
                || real.iter().any(|x| self.in_seed[x.index()]))
        {
            return Operand::Pack(ids);
        }
        let nodes = ids.map(|x| g.node(x));
        if let Some(c) = all(&nodes, |n| match n {
            Node::Const(b) => Some(f64::from_bits(*b)),
            _ => None,
        }) {
            return Operand::Const(c);
        }
        let negated = nodes.map(|n| matches!(n, Node::Neg(_)));
        if negated.iter().any(|&n| n) {
            let inner = ids.map(|x| match g.node(x) {
                Node::Neg(y) => y,
                _ => x,
            });
            let r = self.matched(inner);
            if negated.iter().all(|&n| n) {
                return match r {
                    Operand::Const(c) => Operand::Const(c.map(|x| -x)),
                    r => self.group(ids, Op::Neg(r)),
                };
            }
            let signs = negated.map(|n| if n { -1.0 } else { 1.0 });
            return match r {
                Operand::Const(c) => Operand::Const(std::array::from_fn(|l| c[l] * signs[l])),
                r => Operand::Signed(Box::new(r), signs),
            };
        }
        if let Some(v) = all(&nodes, |n| match n {
            Node::Var(v) if !matches!(v, Var::Dir(_)) => Some(*v),
            _ => None,
        }) {
            return Operand::Var(v);
        }
        let trig = |sin: bool| {
            all(&nodes, |n| match (n, sin) {
                (Node::Sin(x), true) | (Node::Cos(x), false) => match g.node(*x) {
                    Node::Var(Var::Q(j)) => Some(j),
                    _ => None,
                },
                _ => None,
            })
        };
        if let Some(j) = trig(true) {
            return Operand::Trig(true, j);
        }
        if let Some(j) = trig(false) {
            return Operand::Trig(false, j);
        }
        let add = nodes.iter().all(|n| matches!(n, Node::Add(..)));
        let mul = nodes.iter().all(|n| matches!(n, Node::Mul(..)));
        if !(add || mul) {
            return Operand::Pack(ids);
        }
        // Pairs each lane's operands with the first lane's by shape (the graph orders
        // commutative operands by id, which mirrored limbs need not share).
        let (a0, b0) = self.operands(ids[0]);
        let (s_a, s_b) = (shape(g, a0), shape(g, b0));
        let mut a = [a0; WIDTH];
        let mut b = [b0; WIDTH];
        for l in 0..WIDTH {
            let (x, y) = self.operands(ids[l]);
            let swap = shape(g, x) != s_a && shape(g, y) == s_a && shape(g, x) == s_b;
            (a[l], b[l]) = if swap { (y, x) } else { (x, y) };
        }
        let (oa, ob) = (self.matched(a), self.matched(b));
        let op = if add {
            Op::Add(oa, ob)
        } else {
            Op::Mul(oa, ob)
        };
        self.group(ids, op)
    }
}

/// `f` of every lane's node when it gives a value for each.
fn all<T: Copy>(nodes: &[Node; WIDTH], f: impl Fn(&Node) -> Option<T>) -> Option<[T; WIDTH]> {
    let first = f(&nodes[0])?;
    let mut out = [first; WIDTH];
    for (o, n) in out.iter_mut().zip(nodes).skip(1) {
        *o = f(n)?;
    }
    Some(out)
}

/// The lane groups that compute `seeds` (each a group of 2 to 4 corresponding nodes).
pub(super) fn plan(graph: &Graph, seeds: &[Vec<Id>]) -> Plan {
    let padded = |seed: &Vec<Id>| -> [Id; WIDTH] {
        let lanes = seed.len();
        assert!((2..=WIDTH).contains(&lanes), "a seed of {lanes} lanes");
        std::array::from_fn(|l| seed[if l < lanes { l } else { 0 }])
    };
    let mut m = Matcher {
        graph,
        memo: HashMap::new(),
        groups: Vec::new(),
        lanes: WIDTH,
        owned: vec![false; graph.len()],
        seed_tuples: seeds.iter().map(padded).collect(),
        in_seed: vec![false; graph.len()],
    };
    for seed in seeds {
        seed.iter().for_each(|x| m.in_seed[x.index()] = true);
    }
    for seed in seeds {
        m.lanes = seed.len();
        m.matched(padded(seed));
    }
    let dissolved = vec![false; m.groups.len()];
    Plan {
        owner: owners(&m.groups, &dissolved, graph.len()),
        groups: m.groups,
        dissolved,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn families(file: &str) -> Vec<Vec<Vec<usize>>> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../generated/robots")
            .join(file);
        families_of(&path).into_iter().map(|f| f.lanes).collect()
    }

    fn families_of(path: &std::path::Path) -> Vec<Family> {
        let reading = crate::Reading {
            strict: false,
            floating: true,
        };
        let model = crate::load_as(path, reading).expect("a shipped robot");
        limb_families(&model, 6)
    }

    #[test]
    fn fingers_of_two_hands_share_lanes_and_pair_their_ancestors() {
        // Each arm: a shoulder (v 6, 11), then a palm with two fingers of two joints.
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/robots/two_hands.toml");
        let f = families_of(&path);
        let lanes: Vec<_> = f.iter().map(|f| f.lanes.clone()).collect();
        assert_eq!(
            lanes,
            vec![
                vec![vec![6], vec![11]],
                vec![vec![7, 8], vec![9, 10], vec![12, 13], vec![14, 15]],
            ]
        );
        // A finger's ancestors: the base's six coordinates, then its own hand's shoulder.
        let base: Vec<usize> = (0..6).collect();
        let with = |s: usize| base.iter().copied().chain([s]).collect::<Vec<_>>();
        assert_eq!(f[1].ancestors, vec![with(6), with(6), with(11), with(11)]);
        assert_eq!(f[0].ancestors, vec![base.clone(), base]);
    }

    #[test]
    fn a_quadruped_has_four_legs_in_lanes() {
        // Solo 12: four legs of HAA, HFE, KFE off the base, in v order.
        let legs: Vec<Vec<usize>> = (0..4)
            .map(|l| (0..3).map(|j| 6 + 3 * l + j).collect())
            .collect();
        assert_eq!(families("solo12.toml"), vec![legs]);
    }

    #[test]
    fn a_humanoid_pairs_its_legs_and_its_arms() {
        // The G1: the legs (6 joints each) off the pelvis, the arms (7 each) off the torso; the
        // waist's three joints are in no family.
        let f = families("g1.toml");
        let range = |r: std::ops::Range<usize>| r.collect::<Vec<_>>();
        assert_eq!(
            f,
            vec![
                vec![range(6..12), range(12..18)],
                vec![range(21..28), range(28..35)],
            ]
        );
    }

    #[test]
    fn a_regressor_pairs_each_leg_with_its_own_bodies() {
        // Solo 12's legs are v 6–8, 9–11, 12–14, 15–17 and bodies 0–2, 3–5, ...: θ column
        // 10 (b + 1) + k. The HAA rows against each leg's first body's parameters make the
        // first seeds, and the plan computes their Ixx entries (k = 4; the mass's are zero, its
        // force acting on the HAA axis) as one group, each leg in its lane.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../generated/robots/solo12.toml");
        let reading = crate::Reading {
            strict: false,
            floating: true,
        };
        let model = crate::load_as(&path, reading).expect("a shipped robot");
        let d = crate::derivation::derive(&model);
        let families = limb_families(&model, 6);
        let seeds = regressor_seeds(&model, 6, &families, &d.regressor);
        let entry = |k: usize| -> Vec<Id> {
            (0..4)
                .map(|l| d.regressor[6 + 3 * l][10 * (3 * l + 1) + k])
                .collect()
        };
        assert_eq!(seeds[0], entry(0));
        let want = entry(4);
        // Per body parameter: the leg's three rows, then the base's six.
        assert_eq!(seeds[4 * (3 + 6)], want);
        let plan = plan(&d.graph, &seeds);
        let (k, lane) = plan.owner[want[0].index()].expect("a group computes the seed");
        assert_eq!(lane, 0);
        for (l, id) in want.iter().enumerate() {
            assert_eq!(plan.owner[id.index()], Some((k, l)), "leg {l}");
        }
    }

    #[test]
    fn mirrored_limbs_match_with_signs_and_shared_values() {
        // x·c + s and (−x)·c' + s in two lanes: one product group over a signed operand...
        let mut g = Graph::new();
        let x = g.var(Var::Q(0));
        let y = g.var(Var::Q(1));
        let s = g.var(Var::Theta(0));
        let (c1, c2) = (g.constant(0.5), g.constant(0.25));
        let ny = g.neg(y);
        let (p1, p2) = (g.mul(x, c1), g.mul(ny, c2));
        let (a1, a2) = (g.add(p1, s), g.add(p2, s));
        let plan = plan(&g, &[vec![a1, a2]]);
        let root = plan.owner[a1.index()].expect("the sums are a group").0;
        assert_eq!(plan.owner[a2.index()], Some((root, 1)));
        let Op::Add(a, b) = &plan.groups[root].op else {
            panic!("a sum")
        };
        // ...and θ₀ shared by both lanes.
        assert!(
            [a, b].contains(&&Operand::Shared(s)),
            "{:?}",
            plan.groups[root].op
        );
        // The lane that differs only in a sign is a signed product, not two scalars.
        assert!(plan.groups.iter().all(|g| !matches!(
            &g.op,
            Op::Add(Operand::Pack(_), _) | Op::Add(_, Operand::Pack(_))
        )));
    }
}
