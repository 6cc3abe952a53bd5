//! The regressors: τ and M a + C v + g are linear in θ, so their θ-gradients are Y and Y_sl.

use super::ctx::Ctx;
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

fn inertia_column(j: usize) -> bool {
    j % PARAMS_PER_BODY >= 4
}

/// Y with τ = Y θ. The mass and first-moment columns are θ-derivatives of τ. The inertia
/// columns directly: body k's moment n_k = Σ_j I_j c_j reaches revolute joint i (an ancestor)
/// as u_ik · n_k with u_ik = R_{i←k}ᵀ k_i, so Y_{i,(k,I_j)} = u_ik · c_j. This costs one
/// rotation per (i, k) pair instead of one per column and pair.
pub(super) fn regressor(
    graph: &mut Graph,
    model: &Model,
    transforms: &[(M3, V3)],
    inertia_coeffs: &[[V3; 6]],
    tau: &[Id],
) -> Vec<Vec<Id>> {
    let p = model.param_count();
    let mut regressor = theta_jacobian(graph, tau, p, |j| !inertia_column(j));
    let mut cx = Ctx { g: graph };
    let body_rows = inertia_rows(&mut cx, model, transforms, inertia_coeffs);
    for col in (0..p).filter(|&j| inertia_column(j)) {
        let column: Vec<Id> = body_rows.iter().map(|r| r[col]).collect();
        for (i, id) in project(cx.g, model, &column).into_iter().enumerate() {
            regressor[i][col] = id;
        }
    }
    regressor
}

/// The inertia columns of each body joint's row (the others left zero).
fn inertia_rows(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    inertia_coeffs: &[[V3; 6]],
) -> Vec<Vec<Id>> {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let mut body_rows = vec![vec![zero; model.param_count()]; n];
    for i in 0..n {
        if model.bodies[i].kind != JointKind::Revolute {
            continue;
        }
        let mut u: Vec<Option<V3>> = vec![None; n];
        u[i] = Some(cx.vconst(model.bodies[i].axis));
        for k in i + 1..n {
            if let Some(up) = model.bodies[k].parent.and_then(|pk| u[pk]) {
                u[k] = Some(cx.mat_t_vec(&transforms[k].0, up));
            }
        }
        for (k, uk) in u.iter().enumerate() {
            let Some(uk) = uk else { continue };
            for (j, c) in inertia_coeffs[k].iter().enumerate() {
                body_rows[i][k * PARAMS_PER_BODY + 4 + j] = cx.dot(*uk, *c);
            }
        }
    }
    body_rows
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
