//! Task-space kinematics of a frame: the geometric Jacobian J(q) (6 × N, rows v then ω, both in
//! world axes: Pinocchio's LOCAL_WORLD_ALIGNED), the frame velocity J q̇ and the bias J̇ q̇,
//! built on the graph's world poses so that they share its subexpressions.

use super::ctx::Ctx;
use super::{Derivation, M3, V3};
use crate::expr::{Id, Var};
use crate::model::{JointKind, Model};

/// A frame of the task space: a named frame (index into `Model::frames`) or a body frame.
/// The generated code numbers them named frames first, then bodies (see [`frame_targets`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameRef {
    /// A named frame: an index into `Model::frames`.
    Named(usize),
    /// A body frame: an index into `Model::bodies`.
    Body(usize),
}

/// Every frame of `model` in the order of the task-space functions' `frame` index: the named
/// frames (`FRAMES` order), then the body frames (`BODIES` order).
pub fn frame_targets(model: &Model) -> Vec<(FrameRef, String)> {
    let named = model
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| (FrameRef::Named(i), f.name.clone()));
    let bodies = model
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| (FrameRef::Body(b), body.link.clone()));
    named.chain(bodies).collect()
}

/// J, J q̇ and J̇ q̇ of one frame, as graph nodes.
#[derive(Clone, Debug)]
pub struct FrameTerms {
    /// 6 rows (v_x, v_y, v_z, ω_x, ω_y, ω_z) of N columns.
    pub jacobian: Vec<Vec<Id>>,
    /// J q̇.
    pub velocity: Vec<Id>,
    /// J̇ q̇ = Σ_j ∂(J q̇)/∂q_j q̇_j: the classical acceleration of the origin (and ω̇) at q̈ = 0.
    pub bias: Vec<Id>,
}

/// Robots up to this many joints get the task-space terms of every frame by default, the
/// others those of their named frames (a humanoid's 33 bodies would be a lot of code).
pub const ALL_FRAMES_UP_TO: usize = 8;

impl Derivation {
    /// Derives the task-space terms of the frames `picked` names (named frames or links), or
    /// by default of every frame up to `ALL_FRAMES_UP_TO` (8) joints and of the named frames
    /// beyond. Err: a name that is no frame, with the known ones.
    pub fn add_frames(&mut self, model: &Model, picked: Option<&[String]>) -> Result<(), String> {
        let targets = frame_targets(model);
        if let Some(names) = picked {
            if let Some(bad) = names.iter().find(|n| !targets.iter().any(|(_, t)| t == *n)) {
                let known: Vec<&str> = targets.iter().map(|(_, t)| t.as_str()).collect();
                return Err(format!(
                    "no frame or link `{bad}`; the robot has {}",
                    known.join(", ")
                ));
            }
        }
        let default_all =
            self.dof - self.floating.as_ref().map_or(0, |_| super::BASE_NV) <= ALL_FRAMES_UP_TO;
        if self.floating.is_some() {
            let wanted = |name: &str, named: bool| match picked {
                Some(names) => names.iter().any(|n| n == name),
                None => default_all || named,
            };
            super::floating::add_jacobians(self, model, &wanted);
            return Ok(());
        }
        self.frames = targets
            .into_iter()
            .map(|(frame, name)| {
                let wanted = match picked {
                    Some(names) => names.contains(&name),
                    None => self.dof <= ALL_FRAMES_UP_TO || matches!(frame, FrameRef::Named(_)),
                };
                let terms = wanted.then(|| self.frame_terms(model, frame));
                (name, terms)
            })
            .collect();
        Ok(())
    }

    /// The task-space terms of `frame`, appended to the graph (after every other function's
    /// nodes, so that their emitted code does not change).
    pub fn frame_terms(&mut self, model: &Model, frame: FrameRef) -> FrameTerms {
        let (body, (_, p_f)) = match frame {
            FrameRef::Named(i) => (model.frames[i].body, self.frame_poses[i]),
            FrameRef::Body(b) => (Some(b), self.body_poses[b]),
        };
        let dof = self.dof;
        let mut cx = Ctx { g: &mut self.graph };
        let zero = cx.g.zero();
        let cols = joint_columns(&mut cx, model, &self.body_poses, body, p_f);
        let jacobian: Vec<Vec<Id>> = (0..6)
            .map(|k| cols.iter().map(|c| c[k]).collect())
            .collect();
        let qd: Vec<Id> = (0..dof).map(|j| cx.g.var(Var::Qd(j as u16))).collect();
        let velocity = velocity(&mut cx, &jacobian);
        let mut bias = vec![zero; 6];
        for (j, &qd_j) in qd.iter().enumerate() {
            let d = cx.g.partial(&velocity, Var::Q(j as u16));
            for (b, dk) in bias.iter_mut().zip(d) {
                let t = cx.g.mul(dk, qd_j);
                *b = cx.g.add(*b, t);
            }
        }
        FrameTerms {
            jacobian,
            velocity,
            bias,
        }
    }
}

/// J q̇, row by row, q̇ the `Qd` inputs (v for a floating robot).
pub(super) fn velocity(cx: &mut Ctx, jacobian: &[Vec<Id>]) -> Vec<Id> {
    let qd: Vec<Id> = (0..jacobian[0].len())
        .map(|j| cx.g.var(Var::Qd(j as u16)))
        .collect();
    jacobian
        .iter()
        .map(|row| {
            let terms: Vec<Id> = row.iter().zip(&qd).map(|(&a, &b)| cx.g.mul(a, b)).collect();
            cx.g.sum(terms)
        })
        .collect()
}

/// The joint columns (v then ω, world axes) of the Jacobian of point `p_f` fixed to `body`:
/// each joint on the path to the root adds its motion to its coordinate's column; a mimic
/// joint adds its multiplier times it.
pub(super) fn joint_columns(
    cx: &mut Ctx,
    model: &Model,
    body_poses: &[(M3, V3)],
    body: Option<usize>,
    p_f: V3,
) -> Vec<[Id; 6]> {
    let zero = cx.g.zero();
    let mut cols = vec![[zero; 6]; model.dof()];
    let mut next = body;
    while let Some(b) = next {
        let body = &model.bodies[b];
        let axis = joint_axis_world(cx, model, body_poses, b);
        let (lin, ang) = match body.kind {
            JointKind::Revolute => {
                let o_b = body_poses[b].1;
                let neg_o = o_b.map(|x| cx.g.neg(x));
                let r = cx.vadd(p_f, neg_o);
                (cx.cross(axis, r), axis)
            }
            JointKind::Prismatic => (axis, [zero; 3]),
        };
        let m = cx.c(body.multiplier);
        let col = &mut cols[body.coordinate];
        for (k, x) in lin.into_iter().chain(ang).enumerate() {
            let mx = cx.g.mul(m, x);
            col[k] = cx.g.add(col[k], mx);
        }
        next = body.parent;
    }
    cols
}

/// Body `b`'s joint axis in world axes: R_parent R_origin k, which does not depend on the joint's
/// own angle (a rotation leaves its axis fixed), so the graph needs no identity to see it.
fn joint_axis_world(cx: &mut Ctx, model: &Model, body_poses: &[(M3, V3)], b: usize) -> V3 {
    let body = &model.bodies[b];
    let k = cx.vconst(body.axis);
    let r0 = cx.mconst(body.origin.rotation);
    let k0 = cx.mat_vec(&r0, k);
    match body.parent {
        Some(p) => cx.mat_vec(&body_poses[p].0, k0),
        None => k0,
    }
}
