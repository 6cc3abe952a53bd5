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
) -> Vec<Vec<Id>> {
    let theta: Vec<Id> = (0..model.param_count())
        .map(|k| graph.var(Var::Theta(k as u16)))
        .collect();
    let mass_body = body_mass_matrix(&mut Ctx { g: graph }, model, transforms, &theta);
    project_matrix(graph, model, &mass_body)
}

/// Composite parameters (mass, first moment, inertia about the body origin) of every subtree,
/// accumulated child to parent in body frames.
fn composite_bodies(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    theta: &[Id],
) -> (Vec<Id>, Vec<V3>, Vec<M3>) {
    let n = model.bodies.len();
    let zero = cx.g.zero();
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
        let ri = cx.mat_mul(&r, &ic[c]);
        let mut irot = [[zero; 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let row = [r[b][0], r[b][1], r[b][2]];
                let v = cx.dot(ri[a], row);
                irot[a][b] = v;
                irot[b][a] = v;
            }
        }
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
    theta: &[Id],
) -> Vec<Vec<Id>> {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let (mc, hc, ic) = composite_bodies(cx, model, transforms, theta);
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
