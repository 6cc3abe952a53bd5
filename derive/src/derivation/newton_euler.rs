//! The Newton–Euler wrenches and the backward pass that turns them into joint forces, and the
//! projection Jᵀ of per-body joint forces onto the independent coordinates (mimic joints).

use super::ctx::{velocity_matrix, Ctx};
use super::kinematics::Motion;
use super::{M3, V3};
use crate::expr::{Graph, Id, Var};
use crate::model::{JointKind, Model, PARAMS_PER_BODY};

/// Body wrenches about the body origin, linear in the body's ten parameters, with ∂n/∂I.
#[allow(clippy::type_complexity)]
pub(super) fn body_wrenches(
    cx: &mut Ctx,
    n: usize,
    motion: &Motion,
) -> (Vec<V3>, Vec<V3>, Vec<[V3; 6]>) {
    body_wrenches_from(cx, n, motion, 0)
}

/// [`body_wrenches`] with body i's parameters at θ[first + 10 i ..].
#[allow(clippy::type_complexity)]
pub(super) fn body_wrenches_from(
    cx: &mut Ctx,
    n: usize,
    motion: &Motion,
    first: usize,
) -> (Vec<V3>, Vec<V3>, Vec<[V3; 6]>) {
    let var = |cx: &mut Ctx, f: fn(u16) -> Var, i: usize| cx.g.var(f(i as u16));
    let z3 = [cx.g.zero(); 3];
    let mut force = vec![z3; n];
    let mut moment = vec![z3; n];
    let mut inertia_coeffs: Vec<[V3; 6]> = Vec::with_capacity(n);
    for i in 0..n {
        let th: Vec<Id> = (0..PARAMS_PER_BODY)
            .map(|k| var(cx, Var::Theta, first + i * PARAMS_PER_BODY + k))
            .collect();
        let m = th[0];
        let h = [th[1], th[2], th[3]];
        let (w, wd, a) = (motion.omega[i], motion.omega_dot[i], motion.acc[i]);
        let [ixx, ixy, iyy, ixz, iyz, izz] = [th[4], th[5], th[6], th[7], th[8], th[9]];
        // The velocity products are shared by the force and the moment. Written as sums of
        // parameters times kinematic coefficients, the wrench costs 39 products per body
        // instead of 51 for the vector form m a + ω̇×h + ω×(ω×h), I ω̇ + ω×(I ω) + h×a.
        let (k, [xx, yy, zz, xy, xz, yz]) = velocity_matrix(cx.g, w, wd);
        let [dx, dy, dz] = wd;
        let kh = cx.mat_vec(&k, h);
        let ma = cx.scale(a, m);
        force[i] = cx.vadd(ma, kh);
        // n = I ω̇ + ω × (I ω) + h × a, component by component.
        let g = &mut *cx.g;
        let terms = |g: &mut Graph, pairs: &[(Id, Id)]| -> Id {
            let t: Vec<Id> = pairs.iter().map(|&(p, c)| g.mul(p, c)).collect();
            g.sum(t)
        };
        let c_xy = g.sub(dy, xz);
        let c_xz = g.add(dz, xy);
        let c_yz = g.sub(yy, zz);
        let d_zy = g.sub(izz, iyy);
        let nx = terms(
            g,
            &[(ixx, dx), (ixy, c_xy), (ixz, c_xz), (iyz, c_yz), (d_zy, yz)],
        );
        let c_xy = g.add(dx, yz);
        let c_yz = g.sub(dz, xy);
        let c_xz = g.sub(zz, xx);
        let d_xz = g.sub(ixx, izz);
        let ny = terms(
            g,
            &[(ixy, c_xy), (iyy, dy), (iyz, c_yz), (ixz, c_xz), (d_xz, xz)],
        );
        let c_xz = g.sub(dx, yz);
        let c_yz = g.add(dy, xz);
        let c_xy = g.sub(xx, yy);
        let d_yx = g.sub(iyy, ixx);
        let nz = terms(
            g,
            &[(ixz, c_xz), (iyz, c_yz), (izz, dz), (ixy, c_xy), (d_yx, xy)],
        );
        let h_x_a = cx.cross(h, a);
        moment[i] = cx.vadd([nx, ny, nz], h_x_a);
        // ∂n/∂I for the six inertia parameters, in parameter order (Ixx, Ixy, Iyy, Ixz, Iyz, Izz).
        let g = &mut *cx.g;
        let nxy = g.neg(xy);
        let nyz = g.neg(yz);
        let nxz = g.neg(xz);
        inertia_coeffs.push([
            [dx, xz, nxy],
            [g.sub(dy, xz), g.add(dx, yz), g.sub(xx, yy)],
            [nyz, dy, xy],
            [g.add(dz, xy), g.sub(zz, xx), g.sub(dx, yz)],
            [g.sub(yy, zz), g.sub(dz, xy), g.add(dy, xz)],
            [yz, nxz, dz],
        ]);
    }
    (force, moment, inertia_coeffs)
}

/// Backward pass: children (later in the order) push their wrench into the parent; each
/// joint takes the component along its axis.
pub(super) fn backward_pass(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    force: Vec<V3>,
    moment: Vec<V3>,
) -> Vec<Id> {
    backward_pass_into(cx, model, transforms, force, moment, None).0
}

/// [`backward_pass`] that also adds what the root's children push into `root` (force, moment
/// about its origin, its axes), and returns what each body pushes into its parent (force, then
/// moment about the parent's origin, in its axes; zeros where nothing is pushed).
pub(super) fn backward_pass_into(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    mut force: Vec<V3>,
    mut moment: Vec<V3>,
    mut root: Option<&mut (V3, V3)>,
) -> (Vec<Id>, Vec<[Id; 6]>) {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let mut tau_body = vec![zero; n];
    let mut pushed = vec![[zero; 6]; n];
    for i in (0..n).rev() {
        let body = &model.bodies[i];
        let k = cx.vconst(body.axis);
        tau_body[i] = match body.kind {
            JointKind::Revolute => cx.dot(k, moment[i]),
            JointKind::Prismatic => cx.dot(k, force[i]),
        };
        if body.parent.is_none() && root.is_none() {
            continue;
        }
        let (r, pos) = transforms[i];
        let f = cx.mat_vec(&r, force[i]);
        let nm = cx.mat_vec(&r, moment[i]);
        let p_x_f = cx.cross(pos, f);
        let nm = cx.vadd(nm, p_x_f);
        pushed[i] = [f[0], f[1], f[2], nm[0], nm[1], nm[2]];
        let (fp, np) = match (body.parent, root.as_deref_mut()) {
            (Some(pi), _) => (&mut force[pi], &mut moment[pi]),
            (None, Some((rf, rn))) => (rf, rn),
            (None, None) => continue,
        };
        *fp = cx.vadd(*fp, f);
        *np = cx.vadd(*np, nm);
    }
    (tau_body, pushed)
}

/// Jᵀ x for a per-body vector x: each coordinate collects its bodies' entries times their
/// multipliers (the identity without mimic joints).
pub(super) fn project(g: &mut Graph, model: &Model, x: &[Id]) -> Vec<Id> {
    let mut out = vec![g.zero(); model.dof()];
    for (b, body) in model.bodies.iter().enumerate() {
        let m = g.constant(body.multiplier);
        let term = g.mul(m, x[b]);
        out[body.coordinate] = g.add(out[body.coordinate], term);
    }
    out
}

/// Jᵀ A J for a per-body square matrix A.
pub(super) fn project_matrix(g: &mut Graph, model: &Model, a: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let rows: Vec<Vec<Id>> = (0..a.len())
        .map(|j| {
            let col: Vec<Id> = a.iter().map(|r| r[j]).collect();
            project(g, model, &col)
        })
        .collect();
    // rows[j][i] = (Jᵀ A)_ij; project each row of Jᵀ A on the right, and mirror the upper
    // triangle so that the result is symmetric to the bit, as A is.
    let mut out: Vec<Vec<Id>> = (0..model.dof())
        .map(|i| {
            let row: Vec<Id> = rows.iter().map(|c| c[i]).collect();
            project(g, model, &row)
        })
        .collect();
    for i in 0..out.len() {
        for j in 0..i {
            out[i][j] = out[j][i];
        }
    }
    out
}
