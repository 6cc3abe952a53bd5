//! The regressors: τ and M a + C v + g are linear in θ, so their θ-gradients are Y and Y_sl.

use super::ctx::{velocity_matrix, Ctx};
use super::kinematics::Motion;
use super::newton_euler::project;
use super::{M3, V3};
use crate::expr::{Graph, Id, Var};
use crate::model::{JointKind, Model, PARAMS_PER_BODY};

/// ∂rows/∂θ_j for every parameter `j` that `which` selects (the others are left zero).
pub(super) fn theta_jacobian(
    graph: &mut Graph,
    rows: &[Id],
    p: usize,
    which: impl Fn(usize) -> bool,
) -> Vec<Vec<Id>> {
    let zero = graph.zero();
    let mut y = vec![vec![zero; p]; rows.len()];
    for j in (0..p).filter(|&j| which(j)) {
        let col = graph.partial(rows, Var::Theta(j as u16));
        for (i, id) in col.into_iter().enumerate() {
            y[i][j] = id;
        }
    }
    y
}

/// Y with τ = Y θ, one body-joint pair at a time. Body k's wrench (f, n) about its origin
/// reaches joint i (an ancestor, or k itself) as τ_i = u_ik · n + w_ik · f, with
/// (u, w) = (k_i, 0) for a revolute joint i, (0, k_i) for a prismatic one, and, a step from
/// the parent p of k, u_ik = Rᵀ u_ip and w_ik = Rᵀ (w_ip + u_ip × p_k). Since f = m a + K h and
/// n = Σ_j I_j c_j + h × a, the pair's ten entries are w·a, Kᵀw + a × u and u·c_j: two
/// rotations per pair, where differentiating τ carried each mass and first-moment column up
/// the tree with a rotation per column and step (UR5: 631 products down to 469, Panda: 1137
/// to 952; 161 → 134 ns and 220 → 207 ns).
pub(super) fn regressor(
    graph: &mut Graph,
    model: &Model,
    transforms: &[(M3, V3)],
    motion: &Motion,
    inertia_coeffs: &[[V3; 6]],
) -> Vec<Vec<Id>> {
    let p = model.param_count();
    let mut cx = Ctx { g: graph };
    let body_rows = body_rows(&mut cx, model, transforms, motion, inertia_coeffs);
    let zero = cx.g.zero();
    let mut regressor = vec![vec![zero; p]; model.dof()];
    for col in 0..p {
        let column: Vec<Id> = body_rows.iter().map(|r| r[col]).collect();
        for (i, id) in project(cx.g, model, &column).into_iter().enumerate() {
            regressor[i][col] = id;
        }
    }
    regressor
}

/// The regressor rows of the body joints (columns of bodies that are not descendants left zero).
fn body_rows(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    motion: &Motion,
    inertia_coeffs: &[[V3; 6]],
) -> Vec<Vec<Id>> {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let z3 = [zero; 3];
    let mut rows = vec![vec![zero; model.param_count()]; n];
    for (i, row) in rows.iter_mut().enumerate() {
        let axis = cx.vconst(model.bodies[i].axis);
        let mut uw: Vec<Option<(V3, V3)>> = vec![None; n];
        uw[i] = Some(match model.bodies[i].kind {
            JointKind::Revolute => (axis, z3),
            JointKind::Prismatic => (z3, axis),
        });
        for k in i + 1..n {
            if let Some(parent) = model.bodies[k].parent.and_then(|pk| uw[pk]) {
                uw[k] = Some(carry(cx, transforms[k], parent));
            }
        }
        for (k, pair) in uw.iter().enumerate() {
            let Some((u, w)) = *pair else { continue };
            let entries = pair_entries(cx, motion, &inertia_coeffs[k], k, u, w);
            row[k * PARAMS_PER_BODY..(k + 1) * PARAMS_PER_BODY].copy_from_slice(&entries);
        }
    }
    rows
}

/// Y again, its rows on lanes: `[group][column]`, each entry a tangent linear in the seeds
/// `Var::Dir(l)` whose lane l is row `DIRECTIONS · group + l`. (u, w) of every joint of a group
/// at once is the body velocity with the group's joint rates as seeds: u_k = Rᵀ u_p + k_k d_k,
/// w_k = Rᵀ (w_p + u_p × p_k) (prismatic: the seed in w), so that one vector operation serves
/// four pairs where [`regressor`] takes them one by one. Mimic joints follow their coordinate's
/// seed times their multiplier, which is the projection Jᵀ.
pub(super) fn regressor_lanes(
    graph: &mut Graph,
    model: &Model,
    transforms: &[(M3, V3)],
    motion: &Motion,
    inertia_coeffs: &[[V3; 6]],
) -> Vec<Vec<Id>> {
    let lanes = super::DIRECTIONS;
    let mut cx = Ctx { g: graph };
    let zero = cx.g.zero();
    let z3 = [zero; 3];
    let n = model.bodies.len();
    let mut groups = Vec::new();
    for first in (0..model.dof()).step_by(lanes) {
        let mut cols = vec![zero; model.param_count()];
        let mut uw: Vec<(V3, V3)> = vec![(z3, z3); n];
        for k in 0..n {
            let body = &model.bodies[k];
            let parent = body.parent.map_or((z3, z3), |p| uw[p]);
            let (mut u, mut w) = carry(&mut cx, transforms[k], parent);
            if (first..first + lanes).contains(&body.coordinate) {
                let dir = cx.g.var(Var::Dir((body.coordinate - first) as u16));
                let m = cx.c(body.multiplier);
                let seed = cx.g.mul(m, dir);
                let axis = cx.vconst(body.axis);
                let seeded = cx.scale(axis, seed);
                match body.kind {
                    JointKind::Revolute => u = cx.vadd(u, seeded),
                    JointKind::Prismatic => w = cx.vadd(w, seeded),
                }
            }
            uw[k] = (u, w);
            let entries = pair_entries(&mut cx, motion, &inertia_coeffs[k], k, u, w);
            cols[k * PARAMS_PER_BODY..(k + 1) * PARAMS_PER_BODY].copy_from_slice(&entries);
        }
        groups.push(cols);
    }
    groups
}

/// (u, w) of a joint seen from a body's parent carried into the body: (Rᵀ u, Rᵀ (w + u × p)).
fn carry(cx: &mut Ctx, (r, pos): (M3, V3), (u, w): (V3, V3)) -> (V3, V3) {
    let u_x_p = cx.cross(u, pos);
    let wp = cx.vadd(w, u_x_p);
    (cx.mat_t_vec(&r, u), cx.mat_t_vec(&r, wp))
}

/// The ten entries of joint (u, w) and body k: ∂(u·n + w·f)/∂θ_k.
fn pair_entries(
    cx: &mut Ctx,
    motion: &Motion,
    coeffs: &[V3; 6],
    k: usize,
    u: V3,
    w: V3,
) -> [Id; PARAMS_PER_BODY] {
    let a = motion.acc[k];
    // The same K as the wrench's, shared through hash-consing.
    let (kv, _) = velocity_matrix(cx.g, motion.omega[k], motion.omega_dot[k]);
    let kt_w = cx.mat_t_vec(&kv, w);
    let a_x_u = cx.cross(a, u);
    let h = cx.vadd(kt_w, a_x_u);
    let mut out = [cx.dot(w, a); PARAMS_PER_BODY];
    out[1..4].copy_from_slice(&h);
    for (j, c) in coeffs.iter().enumerate() {
        out[4 + j] = cx.dot(u, *c);
    }
    out
}
/// Y_sl with M a + C v + g = Y_sl θ: M a + g = τ(q, 0, a) and C v = ½ Σ_j ∂τ/∂q̇_j v_j, the
/// derivative of τ along v in q̇.
pub(super) fn regressor_sl(graph: &mut Graph, tau: &[Id], dof: usize, p: usize) -> Vec<Vec<Id>> {
    let zero = graph.zero();
    let half = graph.constant(0.5);
    let v: Vec<Id> = (0..dof).map(|i| graph.var(Var::V(i as u16))).collect();
    let a: Vec<Id> = (0..dof).map(|i| graph.var(Var::A(i as u16))).collect();
    let m_a_g = graph.substitute(tau, |x| match x {
        Var::Qd(_) => Some(zero),
        Var::Qdd(i) => Some(a[i as usize]),
        _ => None,
    });
    let c_v = graph.derivative(tau, |x| match x {
        Var::Qd(i) => Some(v[i as usize]),
        _ => None,
    });
    let sl: Vec<Id> = (0..dof)
        .map(|i| {
            let cv = graph.mul(half, c_v[i]);
            graph.add(m_a_g[i], cv)
        })
        .collect();
    theta_jacobian(graph, &sl, p, |_| true)
}
