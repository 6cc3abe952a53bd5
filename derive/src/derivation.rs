//! The symbolic derivation: recursive Newton–Euler on the expression graph gives τ(q, q̇, q̈; θ);
//! g, the Christoffel C and both regressors follow from it by substitution and differentiation,
//! and M from a composite-rigid-body pass on the same graph.
//!
//! Everything is expressed in body frames, so each joint transform is a constant rotation times
//! an elementary rotation about a constant axis, and constant folding removes its zeros and ones.

use crate::expr::{Graph, Id, Var};
use crate::model::{JointKind, Model, Transform, PARAMS_PER_BODY};

type V3 = [Id; 3];
type M3 = [[Id; 3]; 3];

/// The derived quantities of one robot, as nodes of one shared graph.
pub struct Derivation {
    pub graph: Graph,
    pub dof: usize,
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
    /// Y_ij(q, q̇, v, a) with M a + C v + g = Y θ.
    pub regressor_sl: Vec<Vec<Id>>,
    /// World pose of every body frame (rotation, translation).
    pub body_poses: Vec<(M3, V3)>,
    /// World pose of every named frame.
    pub frame_poses: Vec<(M3, V3)>,
}

struct Ctx<'g> {
    g: &'g mut Graph,
}

impl Ctx<'_> {
    fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }
    fn vconst(&mut self, v: [f64; 3]) -> V3 {
        v.map(|x| self.c(x))
    }
    fn mconst(&mut self, m: [[f64; 3]; 3]) -> M3 {
        m.map(|r| r.map(|x| self.c(x)))
    }
    fn dot(&mut self, a: V3, b: V3) -> Id {
        let t = [0, 1, 2].map(|i| self.g.mul(a[i], b[i]));
        self.g.sum(t)
    }
    fn vadd(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|i| self.g.add(a[i], b[i]))
    }
    fn scale(&mut self, a: V3, s: Id) -> V3 {
        a.map(|x| self.g.mul(x, s))
    }
    fn cross(&mut self, a: V3, b: V3) -> V3 {
        let mut r = [a[0]; 3];
        for (i, (j, k)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let p = self.g.mul(a[j], b[k]);
            let q = self.g.mul(a[k], b[j]);
            r[i] = self.g.sub(p, q);
        }
        r
    }
    fn mat_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|i| self.dot(m[i], v))
    }
    fn mat_t_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|i| {
            let col = [m[0][i], m[1][i], m[2][i]];
            self.dot(col, v)
        })
    }
    fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let col = [b[0][j], b[1][j], b[2][j]];
                self.dot(a[i], col)
            })
        })
    }
    /// The pose `child` expressed through `parent`: (R_p R_c, p_p + R_p p_c).
    fn compose(&mut self, (rp, pp): (M3, V3), (rc, pc): (M3, V3)) -> (M3, V3) {
        let rot = self.mat_mul(&rp, &rc);
        let off = self.mat_vec(&rp, pc);
        (rot, self.vadd(pp, off))
    }
    /// Rotation by angle q about the constant unit axis k (Rodrigues), written as
    /// k kᵀ + (E − k kᵀ) cos q + [k]× sin q so that constant folding sees the zero coefficients.
    fn axis_rotation(&mut self, k: [f64; 3], q: Id) -> M3 {
        let s = self.g.sin(q);
        let c = self.g.cos(q);
        let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let kk = k[i] * k[j];
                let delta = if i == j { 1.0 } else { 0.0 };
                let a = self.c(kk);
                let bc = self.c(delta - kk);
                let b = self.g.mul(bc, c);
                let sc = self.c(skew[i][j]);
                let d = self.g.mul(sc, s);
                let ab = self.g.add(a, b);
                self.g.add(ab, d)
            })
        })
    }
}

/// K = [ω̇]× + ω ωᵀ − |ω|² E, so that ω̇×x + ω×(ω×x) = K x, and the six products ω_i ω_j
/// (xx, yy, zz, xy, xz, yz) it is made of.
fn velocity_matrix(g: &mut Graph, [wx, wy, wz]: V3, [dx, dy, dz]: V3) -> (M3, [Id; 6]) {
    let (xx, yy, zz) = (g.mul(wx, wx), g.mul(wy, wy), g.mul(wz, wz));
    let (xy, xz, yz) = (g.mul(wx, wy), g.mul(wx, wz), g.mul(wy, wz));
    let yy_zz = g.add(yy, zz);
    let xx_zz = g.add(xx, zz);
    let xx_yy = g.add(xx, yy);
    let k = [
        [g.neg(yy_zz), g.sub(xy, dz), g.add(xz, dy)],
        [g.add(xy, dz), g.neg(xx_zz), g.sub(yz, dx)],
        [g.sub(xz, dy), g.add(yz, dx), g.neg(xx_yy)],
    ];
    (k, [xx, yy, zz, xy, xz, yz])
}

/// Body-frame joint transform: rotation of body i in its parent and the origin of body i there.
fn joint_transform(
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

/// Derives every quantity of `model`.
pub fn derive(model: &Model) -> Derivation {
    let dof = model.dof();
    let n = model.bodies.len();
    let p = model.param_count();
    let mut graph = Graph::new();
    let mut cx = Ctx { g: &mut graph };

    // Each body's joint value, rate and acceleration; a mimic body follows its coordinate.
    let q: Vec<Id> = body_values(&mut cx, model, Var::Q, true);
    let qd: Vec<Id> = body_values(&mut cx, model, Var::Qd, false);
    let qdd: Vec<Id> = body_values(&mut cx, model, Var::Qdd, false);

    let transforms: Vec<(M3, V3)> = model
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| joint_transform(&mut cx, &b.origin, b.kind, b.axis, q[i]))
        .collect();

    let motion = forward_pass(&mut cx, model, &transforms, &qd, &qdd);
    let (force, moment, inertia_coeffs) = body_wrenches(&mut cx, n, &motion);
    let tau_body = backward_pass(&mut cx, model, &transforms, force, moment);
    let zero = cx.g.zero();

    // The generalised force of each coordinate: Jᵀ τ_body, J = ∂q_body/∂q constant.
    let tau = project(cx.g, model, &tau_body);

    // Forward kinematics of the body frames and named frames.
    let mut body_poses: Vec<(M3, V3)> = Vec::with_capacity(n);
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

    // g = τ(q, 0, 0); M_ij = ∂τ_i/∂q̈_j (τ is linear in q̈, so this is free of q̇ and q̈).
    let gravity = graph.substitute(&tau, |v| {
        matches!(v, Var::Qd(_) | Var::Qdd(_)).then_some(zero)
    });
    // M by the composite-rigid-body algorithm: on the PUMA 560 it needs fewer operations than
    // differentiating τ in q̈ (lower triangle: 361 products).
    let theta: Vec<Id> = (0..p).map(|k| graph.var(Var::Theta(k as u16))).collect();
    let mass_body = composite_rigid_body(&mut Ctx { g: &mut graph }, model, &transforms, &theta);
    let mass = project_matrix(&mut graph, model, &mass_body);

    // The Christoffel C from τ alone. The velocity terms h = C(q, q̇) q̇ = Σ_jk Γ_ijk q̇_j q̇_k
    // are quadratic in q̇ with Γ_ijk symmetric in (j, k), so ∂h_i/∂q̇_m = 2 Σ_k Γ_imk q̇_k = 2 C_im:
    // C = ½ ∂τ/∂q̇ (M q̈ and g do not depend on q̇). One forward derivative pass per column of the
    // RNEA graph, which keeps C as compact as τ's own structure.
    let half = graph.constant(0.5);
    let mut coriolis = vec![vec![zero; dof]; dof];
    for j in 0..dof {
        let col = graph.partial(&tau, Var::Qd(j as u16));
        for (i, id) in col.into_iter().enumerate() {
            coriolis[i][j] = graph.mul(half, id);
        }
    }

    // Regressors: τ and M a + C v + g are linear in θ, so their θ-gradients are the regressors.
    // The inertia columns directly: body k's moment n_k = Σ_j I_j c_j reaches revolute joint i
    // (an ancestor) as u_ik · n_k with u_ik = R_{i←k}ᵀ k_i, so Y_{i,(k,I_j)} = u_ik · c_j. This
    // costs one rotation per (i, k) pair instead of one per column and pair.
    let inertia_column = |j: usize| j % PARAMS_PER_BODY >= 4;
    let mut regressor = theta_jacobian(&mut graph, &tau, p, |j| !inertia_column(j));
    {
        let mut cx = Ctx { g: &mut graph };
        let mut body_rows = vec![vec![zero; p]; n];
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
        for col in (0..p).filter(|&j| inertia_column(j)) {
            let column: Vec<Id> = body_rows.iter().map(|r| r[col]).collect();
            for (i, id) in project(cx.g, model, &column).into_iter().enumerate() {
                regressor[i][col] = id;
            }
        }
    }
    let v: Vec<Id> = (0..dof).map(|i| graph.var(Var::V(i as u16))).collect();
    let a: Vec<Id> = (0..dof).map(|i| graph.var(Var::A(i as u16))).collect();
    // M a + g = τ(q, 0, a) and C v = ½ Σ_j ∂τ/∂q̇_j v_j, the derivative of τ along v in q̇.
    let m_a_g = graph.substitute(&tau, |x| match x {
        Var::Qd(_) => Some(zero),
        Var::Qdd(i) => Some(a[i as usize]),
        _ => None,
    });
    let c_v = graph.derivative(&tau, |x| match x {
        Var::Qd(i) => Some(v[i as usize]),
        _ => None,
    });
    let sl: Vec<Id> = (0..dof)
        .map(|i| {
            let cv = graph.mul(half, c_v[i]);
            graph.add(m_a_g[i], cv)
        })
        .collect();
    let regressor_sl = theta_jacobian(&mut graph, &sl, p, |_| true);

    Derivation {
        graph,
        dof,
        params: p,
        tau,
        mass,
        coriolis,
        gravity,
        regressor,
        regressor_sl,
        body_poses,
        frame_poses,
    }
}

/// Velocities and accelerations of each body frame, in that frame.
struct Motion {
    omega: Vec<V3>,
    omega_dot: Vec<V3>,
    acc: Vec<V3>,
}

/// Forward pass of the Newton–Euler algorithm. Gravity enters as an upward acceleration of
/// the base, so the bodies need no separate weight term.
fn forward_pass(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    qd: &[Id],
    qdd: &[Id],
) -> Motion {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let z3 = [zero; 3];
    let base_acc = cx.vconst(model.gravity.map(|x| -x));
    let mut omega = vec![z3; n];
    let mut omega_dot = vec![z3; n];
    let mut acc = vec![z3; n];
    for (i, body) in model.bodies.iter().enumerate() {
        let (w_p, wd_p, a_p) = match body.parent {
            Some(pi) => (omega[pi], omega_dot[pi], acc[pi]),
            None => (z3, z3, base_acc),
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

/// Body wrenches about the body origin, linear in the body's ten parameters, with ∂n/∂I.
#[allow(clippy::type_complexity)]
fn body_wrenches(cx: &mut Ctx, n: usize, motion: &Motion) -> (Vec<V3>, Vec<V3>, Vec<[V3; 6]>) {
    let var = |cx: &mut Ctx, f: fn(u16) -> Var, i: usize| cx.g.var(f(i as u16));
    let z3 = [cx.g.zero(); 3];
    let mut force = vec![z3; n];
    let mut moment = vec![z3; n];
    let mut inertia_coeffs: Vec<[V3; 6]> = Vec::with_capacity(n);
    for i in 0..n {
        let th: Vec<Id> = (0..PARAMS_PER_BODY)
            .map(|k| var(cx, Var::Theta, i * PARAMS_PER_BODY + k))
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
fn backward_pass(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    mut force: Vec<V3>,
    mut moment: Vec<V3>,
) -> Vec<Id> {
    let n = model.bodies.len();
    let zero = cx.g.zero();
    let mut tau_body = vec![zero; n];
    for i in (0..n).rev() {
        let body = &model.bodies[i];
        let k = cx.vconst(body.axis);
        tau_body[i] = match body.kind {
            JointKind::Revolute => cx.dot(k, moment[i]),
            JointKind::Prismatic => cx.dot(k, force[i]),
        };
        if let Some(pi) = body.parent {
            let (r, pos) = transforms[i];
            let f = cx.mat_vec(&r, force[i]);
            let nm = cx.mat_vec(&r, moment[i]);
            let p_x_f = cx.cross(pos, f);
            let nm = cx.vadd(nm, p_x_f);
            force[pi] = cx.vadd(force[pi], f);
            moment[pi] = cx.vadd(moment[pi], nm);
        }
    }
    tau_body
}

/// The joint value (`position`: with the offset), rate or acceleration of every body:
/// `multiplier · x[coordinate] (+ offset)`, the bare variable for an independent joint.
fn body_values(cx: &mut Ctx, model: &Model, f: fn(u16) -> Var, position: bool) -> Vec<Id> {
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

/// Jᵀ x for a per-body vector x: each coordinate collects its bodies' entries times their
/// multipliers (the identity without mimic joints).
fn project(g: &mut Graph, model: &Model, x: &[Id]) -> Vec<Id> {
    let mut out = vec![g.zero(); model.dof()];
    for (b, body) in model.bodies.iter().enumerate() {
        let m = g.constant(body.multiplier);
        let term = g.mul(m, x[b]);
        out[body.coordinate] = g.add(out[body.coordinate], term);
    }
    out
}

/// Jᵀ A J for a per-body square matrix A.
fn project_matrix(g: &mut Graph, model: &Model, a: &[Vec<Id>]) -> Vec<Vec<Id>> {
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

/// M(q; θ) by the composite-rigid-body algorithm on the graph: composite parameters (mass,
/// first moment, inertia about the body origin) are accumulated child to parent in body frames,
/// then each joint's unit-acceleration wrench on its composite body is carried up the tree.
fn composite_rigid_body(
    cx: &mut Ctx,
    model: &Model,
    transforms: &[(M3, V3)],
    theta: &[Id],
) -> Vec<Vec<Id>> {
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

/// ∂rows/∂θ_j for every parameter `j` that `which` selects (the others are left zero).
fn theta_jacobian(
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
