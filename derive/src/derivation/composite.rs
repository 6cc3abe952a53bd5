//! M(q; θ) by the composite-rigid-body algorithm on the graph: composite parameters are
//! accumulated child to parent, then each joint's unit-acceleration wrench on its composite
//! body is carried up the tree. On the PUMA 560 this needs fewer operations than
//! differentiating τ in q̈ (lower triangle: 361 products).

use super::ctx::Ctx;
use super::newton_euler::project_matrix;
use super::{M3, V3};
use crate::expr::{Graph, Id, Var};
use crate::model::{JointKind, Model, PARAMS_PER_BODY};

/// The joint-space inertia matrix of the independent coordinates.
pub(super) fn mass_matrix(
    graph: &mut Graph,
    model: &Model,
    transforms: &[(M3, V3)],
    q: &[Id],
) -> Vec<Vec<Id>> {
    let theta: Vec<Id> = (0..model.param_count())
        .map(|k| graph.var(Var::Theta(k as u16)))
        .collect();
    let mut cx = Ctx { g: graph };
    let crba = composite_bodies(&mut cx, model, transforms, q, &theta, false);
    project_matrix(graph, model, &crba.mass)
}

/// A floating robot's M, NV × NV: the base block is the spatial inertia of the whole robot
/// about the base origin ([m E, −[h]×; [h]×, I], linear first), the base–joint blocks each
/// joint's unit-acceleration wrench on its composite body carried up to the base, and the joint
/// block the arm's. θ starts with the base's ten parameters.
pub(super) fn floating_mass_matrix(
    graph: &mut Graph,
    model: &Model,
    transforms: &[(M3, V3)],
    q: &[Id],
) -> (Vec<Vec<Id>>, Vec<[Id; 9]>) {
    let theta: Vec<Id> = (0..model.param_count())
        .map(|k| graph.var(Var::Theta(k as u16)))
        .collect();
    let (base, bodies) = theta.split_at(PARAMS_PER_BODY);
    let mut cx = Ctx { g: graph };
    let Crba {
        mc,
        hc,
        ic,
        mut added,
        mass: joints,
        to_base,
    } = composite_bodies(&mut cx, model, transforms, q, bodies, true);
    let t = |k: usize| base[k];
    let mut total: Composite = (
        t(0),
        [t(1), t(2), t(3)],
        [[t(4), t(5), t(7)], [t(5), t(6), t(8)], [t(7), t(8), t(9)]],
    );
    for (c, body) in model.bodies.iter().enumerate() {
        if body.parent.is_none() {
            added[c] = add_child(
                &mut cx,
                body,
                q[c],
                &transforms[c],
                (mc[c], hc[c], ic[c]),
                &mut total,
            );
        }
    }
    let joints = project_matrix(cx.g, model, &joints);
    // Base columns per coordinate: the bodies' wrenches projected as the joint forces are.
    let base_cols: Vec<Vec<Id>> = (0..6)
        .map(|k| {
            let row: Vec<Id> = to_base.iter().map(|w: &[Id; 6]| w[k]).collect();
            super::newton_euler::project(cx.g, model, &row)
        })
        .collect();
    let (m, h, i) = total;
    let zero = cx.g.zero();
    let neg = |cx: &mut Ctx, x: Id| cx.g.neg(x);
    let (hx, hy, hz) = (h[0], h[1], h[2]);
    let (nx, ny, nz) = (neg(&mut cx, hx), neg(&mut cx, hy), neg(&mut cx, hz));
    // [h]× = [[0, −hz, hy], [hz, 0, −hx], [−hy, hx, 0]].
    let block: [[Id; 6]; 6] = [
        [m, zero, zero, zero, hz, ny],
        [zero, m, zero, nz, zero, hx],
        [zero, zero, m, hy, nx, zero],
        [zero, nz, hy, i[0][0], i[0][1], i[0][2]],
        [hz, zero, nx, i[1][0], i[1][1], i[1][2]],
        [ny, hx, zero, i[2][0], i[2][1], i[2][2]],
    ];
    let n = model.dof();
    let mut out = vec![vec![zero; n + 6]; n + 6];
    for a in 0..6 {
        out[a][..6].copy_from_slice(&block[a]);
        for j in 0..n {
            out[a][6 + j] = base_cols[a][j];
            out[6 + j][a] = base_cols[a][j];
        }
    }
    for i in 0..n {
        out[6 + i][6..].copy_from_slice(&joints[i]);
    }
    (out, added)
}

/// What [`composite_bodies`] derives.
struct Crba {
    /// Each subtree's composite mass, first moment and inertia (about the body origin).
    mc: Vec<Id>,
    hc: Vec<V3>,
    ic: Vec<M3>,
    /// What each body adds to its parent's composite, as [`add_child`] returns it (zeros for
    /// the root's children, which add to no body).
    added: Vec<[Id; 9]>,
    /// The body joints' mass matrix (see [`mass_column`]).
    mass: Vec<Vec<Id>>,
    /// Per body, its joint's wrench carried on to the root link, when asked for.
    to_base: Vec<[Id; 6]>,
}

/// Composite parameters (mass, first moment, inertia about the body origin) of every subtree,
/// accumulated child to parent in body frames, and M's columns. Each body's column is taken as
/// soon as its composite is complete, before it is added to its parent's, so that the
/// statements that follow the graph's order use each composite while it is fresh: with every
/// composite first and the columns after, all of them were live at once (the G1's AVX2 M:
/// 1275 → 1185 stores, 35.4 → 34.3 KB of code; timed alone on Zen 3 967 → 879 ns, though
/// one run of `benches/pinocchio/run.sh` after it showed no change, 876 → 883 ns).
fn composite_bodies(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    q: &[Id],
    theta: &[Id],
    to_base: bool,
) -> Crba {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let mut added = vec![[zero; 9]; n];
    let mut mass = vec![vec![zero; n]; n];
    let mut base = vec![[zero; 6]; if to_base { n } else { 0 }];
    let mut mc: Vec<Id> = (0..n).map(|i| theta[i * PARAMS_PER_BODY]).collect();
    let mut hc: Vec<V3> = (0..n)
        .map(|i| [1, 2, 3].map(|k| theta[i * PARAMS_PER_BODY + k]))
        .collect();
    let mut ic: Vec<M3> = (0..n)
        .map(|i| {
            let t = |k: usize| theta[i * PARAMS_PER_BODY + k];
            [[t(4), t(5), t(7)], [t(5), t(6), t(8)], [t(7), t(8), t(9)]]
        })
        .collect();
    for c in (0..n).rev() {
        // The children come after their parent: c's composite is complete.
        let column = (mc[c], &hc[c], &ic[c]);
        if let Some(w) = mass_column(cx, model, transforms, column, (c, to_base), &mut mass) {
            base[c] = w;
        }
        let Some(p) = model.bodies[c].parent else {
            continue;
        };
        let child = (mc[c], hc[c], ic[c]);
        let mut parent = (mc[p], hc[p], ic[p]);
        added[c] = add_child(
            cx,
            &model.bodies[c],
            q[c],
            &transforms[c],
            child,
            &mut parent,
        );
        (mc[p], hc[p], ic[p]) = parent;
    }
    Crba {
        mc,
        hc,
        ic,
        added,
        mass,
        to_base: base,
    }
}

/// A composite body (mass, first moment, inertia): body axes, about the body origin.
pub(super) type Composite = (Id, V3, M3);

/// Adds the composite `child` of body `body` (joint value `q`, transform `(r, pos)` in its
/// parent) to its parent's composite, and returns what it adds: the first moment, then the
/// inertia's upper triangle (xx, xy, xz, yy, yz, zz), in the parent's axes about its origin.
pub(super) fn add_child(
    cx: &mut Ctx,
    body: &crate::model::Body,
    q: Id,
    (r, pos): &(M3, V3),
    (m, hc, ic): Composite,
    parent: &mut Composite,
) -> [Id; 9] {
    let (r, pos) = (*r, *pos);
    let zero = cx.g.zero();
    let mut added = [zero; 9];
    let mut k = 3;
    // First moment about the child origin, in the parent frame, and the rotated inertia.
    let hr = cx.mat_vec(&r, hc);
    let irot = rotate_inertia(cx, body, q, &r, &ic);
    // Shift from the child origin (at pos) to the parent origin:
    // I_O = I − m [p]×[p]× − [p]×[h]× − [h]×[p]×, h the first moment about the child origin.
    let mp = cx.scale(pos, m);
    let h_total = cx.vadd(hr, mp);
    let shift = |cx: &mut Ctx, a: usize, b: usize| -> Id {
        // (−[p]×[p]× m − [p]×[h]× − [h]×[p]×)_ab = m(p·p δ − p_a p_b) + (p·h δ − p_a h_b) + (h·p δ − h_a p_b)
        // = δ_ab (2 p·h + m p·p) − (p_a (h_b + m p_b) + h_a p_b), with h + m p = h_total.
        let t1 = cx.g.mul(pos[a], h_total[b]);
        let t2 = cx.g.mul(hr[a], pos[b]);
        let off = cx.g.add(t1, t2);
        if a == b {
            let ph = cx.dot(pos, hr);
            let pht = cx.dot(pos, h_total);
            let d = cx.g.add(ph, pht);
            cx.g.sub(d, off)
        } else {
            cx.g.neg(off)
        }
    };
    for a in 0..3 {
        for b in a..3 {
            let sft = shift(cx, a, b);
            let v = cx.g.add(irot[a][b], sft);
            added[k] = v;
            k += 1;
            let v = cx.g.add(parent.2[a][b], v);
            parent.2[a][b] = v;
            parent.2[b][a] = v;
        }
    }
    parent.0 = cx.g.add(parent.0, m);
    parent.1 = cx.vadd(parent.1, h_total);
    added[..3].copy_from_slice(&h_total);
    added
}

/// Column `i` of the body joints' mass matrix (and its row): joint i's unit-acceleration
/// wrench on its composite body, carried up to every ancestor joint; with `to_base`, carried on
/// to the root link as well and returned (in its axes about its origin, force first).
fn mass_column(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    (mc, hc, ic): (Id, &V3, &M3),
    (i, to_base): (usize, bool),
    mass: &mut [Vec<Id>],
) -> Option<[Id; 6]> {
    let body = &model.bodies[i];
    let k = cx.vconst(body.axis);
    let (mut f, mut nm) = match body.kind {
        JointKind::Revolute => (cx.cross(k, *hc), cx.mat_vec(ic, k)),
        JointKind::Prismatic => (cx.scale(k, mc), cx.cross(*hc, k)),
    };
    let mut j = i;
    loop {
        let bj = &model.bodies[j];
        let kj = cx.vconst(bj.axis);
        let v = match bj.kind {
            JointKind::Revolute => cx.dot(kj, nm),
            JointKind::Prismatic => cx.dot(kj, f),
        };
        mass[i][j] = v;
        mass[j][i] = v;
        if bj.parent.is_none() && !to_base {
            return None;
        }
        let (r, pos) = transforms[j];
        f = cx.mat_vec(&r, f);
        let rn = cx.mat_vec(&r, nm);
        let pf = cx.cross(pos, f);
        nm = cx.vadd(rn, pf);
        match bj.parent {
            Some(p) => j = p,
            None => return Some([f[0], f[1], f[2], nm[0], nm[1], nm[2]]),
        }
    }
}

/// R I Rᵀ for body `body`'s joint rotation R = R₀ R_q(q). About a coordinate axis ±e_k and with
/// R₀ a signed permutation (constant folding makes it free), R_q I R_qᵀ is written in the
/// double angle: with d = I_aa − I_bb, S = sin² q and P = ± sin q cos q,
/// I'_aa = I_aa − u, I'_bb = I_bb + u with u = S d + 2P I_ab, I'_ab = P d + (1 − 2S) I_ab,
/// and (I'_ak, I'_bk) the plane rotation of (I_ak, I_bk): 8 products instead of 18.
fn rotate_inertia(cx: &mut Ctx, body: &crate::model::Body, q: Id, r: &M3, inertia: &M3) -> M3 {
    let coordinate_axis = body.axis.iter().position(|&x| x.abs() == 1.0);
    let permutation = body
        .origin
        .rotation
        .iter()
        .flatten()
        .filter(|&&x| x != 0.0)
        .count()
        == 3;
    match (body.kind, coordinate_axis) {
        (JointKind::Revolute, Some(k)) if permutation => {
            let sign = body.axis[k];
            let local = rotate_about_axis(cx, k, sign, q, inertia);
            let r0 = cx.mconst(body.origin.rotation);
            conjugate(cx, &r0, &local)
        }
        _ => conjugate(cx, r, inertia),
    }
}

/// R_q I R_qᵀ for the rotation by q about sign · e_k, in the double angle (see `rotate_inertia`).
fn rotate_about_axis(cx: &mut Ctx, k: usize, sign: f64, q: Id, i: &M3) -> M3 {
    // (a, b, k) is a right-handed cyclic order, in which R_q's plane block is [[c, −s], [s, c]].
    let (a, b) = ((k + 1) % 3, (k + 2) % 3);
    let s = cx.g.sin(q);
    let c = cx.g.cos(q);
    let sgn = cx.c(sign);
    let s = cx.g.mul(sgn, s);
    let ss = cx.g.mul(s, s);
    let p = cx.g.mul(s, c);
    let two = cx.c(2.0);
    let p2 = cx.g.mul(two, p);
    let one = cx.c(1.0);
    let ss2 = cx.g.mul(two, ss);
    let c2 = cx.g.sub(one, ss2);
    let d = cx.g.sub(i[a][a], i[b][b]);
    let sd = cx.g.mul(ss, d);
    let pab = cx.g.mul(p2, i[a][b]);
    let u = cx.g.add(sd, pab);
    let mut out = *i;
    out[a][a] = cx.g.sub(i[a][a], u);
    out[b][b] = cx.g.add(i[b][b], u);
    let pd = cx.g.mul(p, d);
    let cab = cx.g.mul(c2, i[a][b]);
    out[a][b] = cx.g.add(pd, cab);
    out[b][a] = out[a][b];
    let (cak, sbk) = (cx.g.mul(c, i[a][k]), cx.g.mul(s, i[b][k]));
    let (sak, cbk) = (cx.g.mul(s, i[a][k]), cx.g.mul(c, i[b][k]));
    out[a][k] = cx.g.sub(cak, sbk);
    out[b][k] = cx.g.add(sak, cbk);
    out[k][a] = out[a][k];
    out[k][b] = out[b][k];
    out
}

/// R I Rᵀ for a symmetric I, computing the upper triangle once.
fn conjugate(cx: &mut Ctx, r: &M3, inertia: &M3) -> M3 {
    let ri = cx.mat_mul(r, inertia);
    let mut out = *inertia;
    for a in 0..3 {
        for b in a..3 {
            let v = cx.dot(ri[a], r[b]);
            out[a][b] = v;
            out[b][a] = v;
        }
    }
    out
}
