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
    let mass_body = body_mass_matrix(&mut Ctx { g: graph }, model, transforms, q, &theta);
    project_matrix(graph, model, &mass_body)
}

/// Composite parameters (mass, first moment, inertia about the body origin) of every subtree,
/// accumulated child to parent in body frames.
fn composite_bodies(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    q: &[Id],
    theta: &[Id],
) -> (Vec<Id>, Vec<V3>, Vec<M3>) {
    let n = model.bodies.len();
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
        let Some(p) = model.bodies[c].parent else {
            continue;
        };
        let (r, pos) = transforms[c];
        // First moment about the child origin, in the parent frame, and the rotated inertia.
        let hr = cx.mat_vec(&r, hc[c]);
        let irot = rotate_inertia(cx, &model.bodies[c], q[c], &r, &ic[c]);
        // Shift from the child origin (at pos) to the parent origin:
        // I_O = I − m [p]×[p]× − [p]×[h]× − [h]×[p]×, h the first moment about the child origin.
        let m = mc[c];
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
                let v = cx.g.add(ic[p][a][b], v);
                ic[p][a][b] = v;
                ic[p][b][a] = v;
            }
        }
        mc[p] = cx.g.add(mc[p], m);
        hc[p] = cx.vadd(hc[p], h_total);
    }
    (mc, hc, ic)
}

/// The mass matrix of the body joints: column i is joint i's unit-acceleration wrench on its
/// composite body, carried up to every ancestor joint.
fn body_mass_matrix(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    q: &[Id],
    theta: &[Id],
) -> Vec<Vec<Id>> {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let (mc, hc, ic) = composite_bodies(cx, model, transforms, q, theta);
    let mut mass = vec![vec![zero; n]; n];
    for i in 0..n {
        let body = &model.bodies[i];
        let k = cx.vconst(body.axis);
        let (mut f, mut nm) = match body.kind {
            JointKind::Revolute => (cx.cross(k, hc[i]), cx.mat_vec(&ic[i], k)),
            JointKind::Prismatic => (cx.scale(k, mc[i]), cx.cross(hc[i], k)),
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
            let Some(p) = bj.parent else { break };
            let (r, pos) = transforms[j];
            f = cx.mat_vec(&r, f);
            let rn = cx.mat_vec(&r, nm);
            let pf = cx.cross(pos, f);
            nm = cx.vadd(rn, pf);
            j = p;
        }
    }
    mass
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
