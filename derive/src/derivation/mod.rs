//! The symbolic derivation: recursive Newton–Euler on the expression graph gives τ(q, q̇, q̈; θ);
//! g, the Christoffel C and both regressors follow from it by substitution and differentiation,
//! and M from a composite-rigid-body pass on the same graph.
//!
//! Everything is expressed in body frames, so each joint transform is a constant rotation times
//! an elementary rotation about a constant axis, and constant folding removes its zeros and ones.

mod composite;
mod ctx;
mod floating;
mod frames;
mod kinematics;
mod newton_euler;
mod regressor;

use crate::expr::{Graph, Id, Var};
use crate::model::Model;
use ctx::Ctx;
pub use floating::{FloatingTerms, BASE_NQ, BASE_NV};
pub use frames::{frame_targets, FrameRef, FrameTerms};

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

/// The derived quantities of one robot, as nodes of one shared graph.
pub struct Derivation {
    /// The graph every quantity below is a node of.
    pub graph: Graph,
    /// Independent coordinates N.
    pub dof: usize,
    /// Standard inertial parameters P = 10 × bodies.
    pub params: usize,
    /// τ_i(q, q̇, q̈; θ).
    pub tau: Vec<Id>,
    /// M_ij(q; θ), row-major, symmetric by construction.
    pub mass: Vec<Vec<Id>>,
    /// C_ij(q, q̇; θ), Christoffel form.
    pub coriolis: Vec<Vec<Id>>,
    /// g_i(q; θ).
    pub gravity: Vec<Id>,
    /// Y_ij(q, q̇, q̈) with τ = Y θ.
    pub regressor: Vec<Vec<Id>>,
    /// Y with its rows on lanes, `[group][column]` (see `regressor_lanes`): the scalar
    /// `regressor` function's form where it saves enough operations (the code generator's
    /// `regressor_on_lanes`); the one above serves the rest, the batched form and the interpreter.
    pub regressor_dir: Vec<Vec<Id>>,
    /// Y_ij(q, q̇, v, a) with M a + C v + g = Y θ.
    pub regressor_sl: Vec<Vec<Id>>,
    /// h_i(q, q̇; θ) = τ_i at q̈ = 0: C q̇ + g, the bias of the forward dynamics.
    pub bias: Vec<Id>,
    /// ∂τ_i/∂x for x = (q, q̇) in all directions at once, `[row i][group k]`: the variables go
    /// in groups of `DIRECTIONS` (`dx_groups`), and each group's tangent is linear in the seeds
    /// `Var::Dir(l)`, so that with seed e_l in lane l its lane l is ∂τ_i/∂x for the variable
    /// x = `dx_groups[k][l]`.
    pub tau_dx_dir: Vec<Vec<Id>>,
    /// The variables of `tau_dx_dir`'s groups, lane by lane: q's in groups of four, then q̇'s,
    /// the two remainders in one group where they fit (`direction_groups`).
    pub dx_groups: Vec<Vec<Var>>,
    /// Row i of C in all directions at once, grouped as above: ½ ∂τ_i/∂q̇.
    pub coriolis_dir: Vec<Vec<Id>>,
    /// τ, M and g with θ the nominal parameters, folded in as constants.
    pub nominal_tau: Vec<Id>,
    /// M with the nominal θ folded in.
    pub nominal_mass: Vec<Vec<Id>>,
    /// g with the nominal θ folded in.
    pub nominal_gravity: Vec<Id>,
    /// The bias h = τ(q, q̇, 0) with the nominal θ folded in (with `nominal_mass`, the θ-baked
    /// forward dynamics).
    pub nominal_bias: Vec<Id>,
    /// World pose of every body frame (rotation, translation).
    pub body_poses: Vec<(M3, V3)>,
    /// World pose of every named frame.
    pub frame_poses: Vec<(M3, V3)>,
    /// The task-space terms of each frame of [`frame_targets`] (named frames, then bodies),
    /// `None` for one not asked for; empty until [`Derivation::add_frames`].
    pub frames: Vec<(String, Option<FrameTerms>)>,
    /// A floating robot's further terms; `None` for a fixed base. With a floating base `dof`
    /// is NV, the rows of τ, M, C, g and Y are v's entries, and the nominal and lane forms
    /// are empty.
    pub floating: Option<FloatingTerms>,
}

/// Derives every quantity of `model`, stage by stage on one graph.
pub fn derive(model: &Model) -> Derivation {
    if model.floating {
        return floating::derive(model);
    }
    let dof = model.dof();
    let p = model.param_count();
    let mut graph = Graph::new();
    let mut cx = Ctx { g: &mut graph };
    // Each body's joint value, rate and acceleration; a mimic body follows its coordinate.
    let q = kinematics::body_values(&mut cx, model, Var::Q, true);
    let qd = kinematics::body_values(&mut cx, model, Var::Qd, false);
    let qdd = kinematics::body_values(&mut cx, model, Var::Qdd, false);
    let transforms = kinematics::joint_transforms(&mut cx, model, &q);
    let motion = kinematics::forward_pass(&mut cx, model, &transforms, &qd, &qdd);
    let (force, moment, inertia_coeffs) =
        newton_euler::body_wrenches(&mut cx, model.bodies.len(), &motion);
    let tau_body = newton_euler::backward_pass(&mut cx, model, &transforms, force, moment);
    // The generalised force of each coordinate: Jᵀ τ_body, J = ∂q_body/∂q constant.
    let tau = newton_euler::project(cx.g, model, &tau_body);
    let (body_poses, frame_poses) = kinematics::poses(&mut cx, model, &transforms);
    // g = τ(q, 0, 0).
    let zero = graph.zero();
    let gravity = graph.substitute(&tau, |v| {
        matches!(v, Var::Qd(_) | Var::Qdd(_)).then_some(zero)
    });
    let mass = composite::mass_matrix(&mut graph, model, &transforms, &q);
    let coriolis = christoffel(&mut graph, &tau, dof);
    let regressor = regressor::regressor(&mut graph, model, &transforms, &motion, &inertia_coeffs);
    let regressor_sl = regressor::regressor_sl(&mut graph, &tau, dof, p);
    // Created last, so that the functions above keep their nodes and their emitted code.
    let bias = graph.substitute(&tau, |v| matches!(v, Var::Qdd(_)).then_some(zero));
    let (nominal_tau, nominal_mass, nominal_gravity) =
        nominal(&mut graph, model, &tau, &mass, &gravity);
    let dx_groups = direction_groups(dof);
    let tau_dx_dir = directions(&mut graph, &tau, &dx_groups);
    let tau_dqd_dir = qd_directions(&mut graph, &tau, &tau_dx_dir, &dx_groups);
    let half = graph.constant(0.5);
    let coriolis_dir = tau_dqd_dir
        .iter()
        .map(|row| row.iter().map(|&t| graph.mul(half, t)).collect())
        .collect();
    let regressor_dir =
        regressor::regressor_lanes(&mut graph, model, &transforms, &motion, &inertia_coeffs);
    // Last, as the bias above: the other functions keep their nodes and their emitted code.
    let nominal_bias = fold_nominal(&mut graph, model, &bias);
    Derivation {
        graph,
        dof,
        params: p,
        tau,
        mass,
        coriolis,
        gravity,
        regressor,
        regressor_dir,
        regressor_sl,
        bias,
        tau_dx_dir,
        dx_groups,
        coriolis_dir,
        nominal_tau,
        nominal_mass,
        nominal_gravity,
        nominal_bias,
        body_poses,
        frame_poses,
        frames: Vec::new(),
        floating: None,
    }
}

/// The Christoffel C from τ alone. The velocity terms h = C(q, q̇) q̇ = Σ_jk Γ_ijk q̇_j q̇_k
/// are quadratic in q̇ with Γ_ijk symmetric in (j, k), so ∂h_i/∂q̇_m = 2 Σ_k Γ_imk q̇_k = 2 C_im:
/// C = ½ ∂τ/∂q̇ (M q̈ and g do not depend on q̇). One forward derivative pass per column of the
/// RNEA graph, which keeps C as compact as τ's own structure.
fn christoffel(graph: &mut Graph, tau: &[Id], dof: usize) -> Vec<Vec<Id>> {
    let zero = graph.zero();
    let half = graph.constant(0.5);
    let mut coriolis = vec![vec![zero; dof]; dof];
    for j in 0..dof {
        let col = graph.partial(tau, Var::Qd(j as u16));
        for (i, id) in col.into_iter().enumerate() {
            coriolis[i][j] = graph.mul(half, id);
        }
    }
    coriolis
}

/// Σ_j ∂rows_i/∂x_j · d_j with symbolic seeds d_j = `Var::Dir(j)`, for each group of up to
/// [`DIRECTIONS`] variables: one forward pass a group whose tangents carry all of its
/// directions, so that code evaluating it on lanes (d = e_l in lane l) gets the group's
/// columns at once. One pass per column touched each node once per direction it depends on;
/// this touches it once with a vector operation (measured: the Panda's ∂τ went from 6 141 scalar
/// operations to 2 365, scalar and vector, and ran 4.6x faster).
fn directions(graph: &mut Graph, rows: &[Id], groups: &[Vec<Var>]) -> Vec<Vec<Id>> {
    let mut out = vec![Vec::new(); rows.len()];
    for group in groups {
        let seeds: Vec<(Var, Id)> = group
            .iter()
            .enumerate()
            .map(|(l, &v)| (v, graph.var(Var::Dir(l as u16))))
            .collect();
        let tangents = graph.derivative(rows, |v| seeds.iter().find(|s| s.0 == v).map(|s| s.1));
        for (row, t) in out.iter_mut().zip(tangents) {
            row.push(t);
        }
    }
    out
}

/// ∂τ/∂q̇ in q̇'s own groups, as C takes it: those of `tau_dx_dir`'s groups that are q̇'s
/// alone, and a pass for a q̇ group that shares its tangent with q there.
fn qd_directions(
    graph: &mut Graph,
    tau: &[Id],
    dx: &[Vec<Id>],
    groups: &[Vec<Var>],
) -> Vec<Vec<Id>> {
    let mut out = vec![Vec::new(); tau.len()];
    for group in plain_groups(tau.len(), Var::Qd) {
        let column: Vec<Id> = match groups.iter().position(|g| *g == group) {
            Some(k) => dx.iter().map(|row| row[k]).collect(),
            None => directions(graph, tau, &[group])
                .into_iter()
                .flatten()
                .collect(),
        };
        for (row, t) in out.iter_mut().zip(column) {
            row.push(t);
        }
    }
    out
}

/// The `n` variables `f(0) .. f(n-1)` in groups of [`DIRECTIONS`].
fn plain_groups(n: usize, f: fn(u16) -> Var) -> Vec<Vec<Var>> {
    let vars: Vec<Var> = (0..n as u16).map(f).collect();
    vars.chunks(DIRECTIONS).map(<[Var]>::to_vec).collect()
}

/// The groups of ∂τ/∂x, x = (q, q̇): q's in groups of [`DIRECTIONS`], then q̇'s. Where the two
/// remainders fit one group together (n mod 4 = 1 or 2: a 6-joint arm's q₄, q₅, q̇₄, q̇₅), they
/// share it, one pass fewer: both remainders touch only the last bodies on the way out, so
/// their union costs about what one of them does. Measured on the UR5: ∂τ/∂x's products and
/// sums 2412 → 2248, with the primal τ's 640 among both.
fn direction_groups(n: usize) -> Vec<Vec<Var>> {
    let full = n / DIRECTIONS * DIRECTIONS;
    let rest = n - full;
    if rest == 0 || 2 * rest > DIRECTIONS {
        let mut groups = plain_groups(n, Var::Q);
        groups.extend(plain_groups(n, Var::Qd));
        return groups;
    }
    let mut groups = plain_groups(full, Var::Q);
    let shared = (full..n).map(|j| Var::Q(j as u16));
    groups.push(shared.chain((full..n).map(|j| Var::Qd(j as u16))).collect());
    groups.extend(plain_groups(full, Var::Qd));
    groups
}

/// Directions per tangent: four f64, one AVX register.
pub const DIRECTIONS: usize = 4;

/// τ, M and g with every θ_k replaced by the description's value: constant folding then drops
/// the products with zero parameters and merges the others into the coefficients.
#[allow(clippy::type_complexity)]
fn nominal(
    graph: &mut Graph,
    model: &Model,
    tau: &[Id],
    mass: &[Vec<Id>],
    gravity: &[Id],
) -> (Vec<Id>, Vec<Vec<Id>>, Vec<Id>) {
    let t = fold_nominal(graph, model, tau);
    let m = mass
        .iter()
        .map(|row| fold_nominal(graph, model, row))
        .collect();
    let g = fold_nominal(graph, model, gravity);
    (t, m, g)
}

/// `rows` with θ the nominal parameters, folded in as constants.
fn fold_nominal(graph: &mut Graph, model: &Model, rows: &[Id]) -> Vec<Id> {
    let theta: Vec<Id> = model
        .nominal_params()
        .into_iter()
        .map(|x| graph.constant(x))
        .collect();
    graph.substitute(rows, |v| match v {
        Var::Theta(k) => Some(theta[k as usize]),
        _ => None,
    })
}
