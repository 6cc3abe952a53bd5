//! Kinematics in body frames: each body's joint value (mimic joints follow their coordinate),
//! joint transforms, the velocity and acceleration pass, and world poses of bodies and frames.

use super::ctx::{velocity_matrix, Ctx};
use super::{M3, V3};
use crate::expr::{Id, Var};
use crate::model::{JointKind, Model, Transform};

/// Body-frame joint transform: rotation of body i in its parent and the origin of body i there.
pub(super) fn joint_transform(
    cx: &mut Ctx,
    origin: &Transform,
    kind: JointKind,
    axis: [f64; 3],
    q: Id,
) -> (M3, V3) {
    let r0 = cx.mconst(origin.rotation);
    let p0 = cx.vconst(origin.translation);
    match kind {
        JointKind::Revolute => {
            let rq = cx.axis_rotation(axis, q);
            (cx.mat_mul(&r0, &rq), p0)
        }
        JointKind::Prismatic => {
            let k = cx.vconst(axis);
            let kq = cx.scale(k, q);
            let off = cx.mat_vec(&r0, kq);
            (r0, cx.vadd(p0, off))
        }
    }
}

/// The joint value (`position`: with the offset), rate or acceleration of every body:
/// `multiplier · x[coordinate] (+ offset)`, the bare variable for an independent joint.
pub(super) fn body_values(
    cx: &mut Ctx,
    model: &Model,
    f: fn(u16) -> Var,
    position: bool,
) -> Vec<Id> {
    model
        .bodies
        .iter()
        .map(|b| {
            let x = cx.g.var(f(b.coordinate as u16));
            let m = cx.c(b.multiplier);
            let mx = cx.g.mul(m, x);
            let off = cx.c(if position { b.offset } else { 0.0 });
            cx.g.add(mx, off)
        })
        .collect()
}

/// Every body's joint transform at its joint value `q[i]`.
pub(super) fn joint_transforms(cx: &mut Ctx, model: &Model, q: &[Id]) -> Vec<(M3, V3)> {
    model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| joint_transform(cx, &b.origin, b.kind, b.axis, q[i]))
        .collect()
}

/// Velocities and accelerations of each body frame, in that frame.
pub(super) struct Motion {
    pub(super) omega: Vec<V3>,
    pub(super) omega_dot: Vec<V3>,
    pub(super) acc: Vec<V3>,
}

/// Forward pass of the Newton–Euler algorithm. Gravity enters as an upward acceleration of
/// the base, so the bodies need no separate weight term.
pub(super) fn forward_pass(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    qd: &[Id],
    qdd: &[Id],
) -> Motion {
    forward_pass_from(cx, model, transforms, qd, qdd, None)
}

/// [`forward_pass`] from a moving root: its (ω, ω̇, acceleration of its origin, gravity
/// included) in its own axes; `None` is a fixed root under gravity.
pub(super) fn forward_pass_from(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    qd: &[Id],
    qdd: &[Id],
    root: Option<(V3, V3, V3)>,
) -> Motion {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let z3 = [zero; 3];
    let (w0, wd0, base_acc) = match root {
        Some(r) => r,
        None => (z3, z3, cx.vconst(model.gravity.map(|x| -x))),
    };
    let mut omega = vec![z3; n];
    let mut omega_dot = vec![z3; n];
    let mut acc = vec![z3; n];
    for (i, body) in model.bodies.iter().enumerate() {
        let (w_p, wd_p, a_p) = match body.parent {
            Some(pi) => (omega[pi], omega_dot[pi], acc[pi]),
            None => (w0, wd0, base_acc),
        };
        let (r, pos) = transforms[i];
        let k = cx.vconst(body.axis);
        let w_in = cx.mat_t_vec(&r, w_p);
        let wd_in = cx.mat_t_vec(&r, wd_p);
        // Acceleration of the joint origin as a point of the parent body.
        // ω̇×p + ω×(ω×p) = K p with the parent's K (see `velocity_matrix`), whose products the
        // parent's wrench shares through hash-consing.
        let (k_p, _) = velocity_matrix(cx.g, w_p, wd_p);
        let kp = cx.mat_vec(&k_p, pos);
        let a1 = cx.vadd(a_p, kp);
        let a_in = cx.mat_t_vec(&r, a1);
        match body.kind {
            JointKind::Revolute => {
                let kqd = cx.scale(k, qd[i]);
                let kqdd = cx.scale(k, qdd[i]);
                omega[i] = cx.vadd(w_in, kqd);
                let coupling = cx.cross(w_in, kqd);
                let t = cx.vadd(wd_in, kqdd);
                omega_dot[i] = cx.vadd(t, coupling);
                acc[i] = a_in;
            }
            JointKind::Prismatic => {
                omega[i] = w_in;
                omega_dot[i] = wd_in;
                let kqd = cx.scale(k, qd[i]);
                let kqdd = cx.scale(k, qdd[i]);
                let cor = cx.cross(w_in, kqd);
                let two = cx.c(2.0);
                let cor = cx.scale(cor, two);
                let t = cx.vadd(a_in, cor);
                acc[i] = cx.vadd(t, kqdd);
            }
        }
    }
    Motion {
        omega,
        omega_dot,
        acc,
    }
}

/// World poses of the body frames and of the named frames.
#[allow(clippy::type_complexity)]
pub(super) fn poses(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
) -> (Vec<(M3, V3)>, Vec<(M3, V3)>) {
    let mut body_poses: Vec<(M3, V3)> = Vec::with_capacity(model.bodies.len());
    for (i, body) in model.bodies.iter().enumerate() {
        let (r, pos) = transforms[i];
        let pose = match body.parent {
            None => (r, pos),
            Some(pi) => cx.compose(body_poses[pi], (r, pos)),
        };
        body_poses.push(pose);
    }
    let frame_poses = model
        .frames
        .iter()
        .map(|f| {
            let r = cx.mconst(f.transform.rotation);
            let t = cx.vconst(f.transform.translation);
            match f.body {
                None => (r, t),
                Some(b) => cx.compose(body_poses[b], (r, t)),
            }
        })
        .collect();
    (body_poses, frame_poses)
}
