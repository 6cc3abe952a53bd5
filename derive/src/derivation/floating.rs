//! The floating base, as Pinocchio's free-flyer: the root link is a body of its own, with
//! q = [x, y, z, qx, qy, qz, qw, joints] and v = [v_base, ω_base, q̇] in base axes.
//!
//! τ comes from the arms' Newton–Euler passes started from the base's motion (its first six
//! entries are the wrench on the base, force first), M from the composite bodies carried on to
//! the base. A spatial Newton–Euler pass in body frames, bilinear in two velocities, gives
//! M a + C(q, v) u + g: its u-gradient is a C for which Ṁ − 2C is skew, since per body the force
//! is I (J a + J̇ u) + B(v_i) J u with B(v) = v×* I + I v×, skew, and B(v) v = v×* I v
//! (Echeandia and Wensing, "Numerical methods to compute the Coriolis matrix", 2021); its
//! θ-gradient is Y_sl.

use super::ctx::Ctx;
use super::{kinematics, newton_euler, regressor, Derivation, M3, V3};
use crate::expr::{Graph, Id, Var};
use crate::model::{JointKind, Model, PARAMS_PER_BODY};

/// Entries of q before the joints': position and unit quaternion (x, y, z, w) of the base.
pub const BASE_NQ: usize = 7;
/// Entries of v before the joints': linear and angular velocity of the base, in base axes.
pub const BASE_NV: usize = 6;

/// A spatial vector in body axes, linear part first.
type Sv = (V3, V3);

/// What a floating robot has beyond an arm's terms.
#[derive(Clone, Debug)]
pub struct FloatingTerms {
    /// NQ = joints + 7.
    pub nq: usize,
    /// The centre of mass times the total mass, in world axes from the world origin, and the
    /// total mass: c = `mass_moment` / `total_mass`.
    pub mass_moment: V3,
    /// Σ m over the base and every body.
    pub total_mass: Id,
    /// The centroidal momentum matrix's parts, 3 × NV each: R M_lin, R M_ang and
    /// R \[h\]× M_lin (h the base-axes first moment of the whole robot about the base origin),
    /// so that A_G = \[R M_lin; R M_ang − R \[h\]× M_lin / m\].
    pub centroidal: [Vec<Vec<Id>>; 3],
    /// World pose of the base, then of every body.
    pub body_poses: Vec<(M3, V3)>,
    /// The 6 × NV Jacobian (rows v then ω in world axes, at the frame's origin: Pinocchio's
    /// LOCAL_WORLD_ALIGNED), J v and J̇ v of every frame of [`super::frame_targets`], `None`
    /// for one not asked for; empty until [`Derivation::add_frames`].
    pub jacobians: Vec<(String, Option<super::FrameTerms>)>,
    /// What each body pushes into its parent in τ, then in the bias τ(q, v, 0): force, then
    /// moment about the parent's origin, in the parent's axes. The code generator computes a
    /// family of isomorphic limbs' pushes in lanes, as it does their joints' terms.
    pub pushed: [Vec<[Id; 6]>; 2],
    /// What each child of the base adds to the whole robot's composite inertia in M's base
    /// block (first moment, then the inertia's upper triangle; zeros for the other bodies),
    /// which isomorphic limbs also compute in lanes.
    pub added: Vec<[Id; 9]>,
}

/// Derives the floating-base dynamics of `model` (`model.floating`).
pub fn derive(model: &Model) -> Derivation {
    let (nv, p) = (model.dof() + BASE_NV, model.param_count());
    let mut graph = Graph::new();
    let mut cx = Ctx { g: &mut graph };
    let q = kinematics::body_values(&mut cx, model, |c| Var::Q(c + BASE_NQ as u16), true);
    let transforms = kinematics::joint_transforms(&mut cx, model, &q);
    let rotation = base_rotation(&mut cx);
    let (tau, pushed) = classical_tau(&mut cx, model, &transforms, &rotation);
    let m_c_g = bilinear_rnea(&mut cx, model, &transforms, &rotation);
    let zero = graph.zero();
    let gravity = graph.substitute(&tau, |v| {
        matches!(v, Var::Qd(_) | Var::Qdd(_)).then_some(zero)
    });
    let (mass, added) = super::composite::floating_mass_matrix(&mut graph, model, &transforms, &q);
    let coriolis = columns(&mut graph, &m_c_g, nv, Var::V);
    let regressor = regressor::theta_jacobian(&mut graph, &tau, p, |_| true);
    let regressor_sl = regressor::theta_jacobian(&mut graph, &m_c_g, p, |_| true);
    let bias = graph.substitute(&tau, |v| matches!(v, Var::Qdd(_)).then_some(zero));
    let flat: Vec<Id> = pushed.iter().flatten().copied().collect();
    let flat_bias = graph.substitute(&flat, |v| matches!(v, Var::Qdd(_)).then_some(zero));
    let mut cx = Ctx { g: &mut graph };
    let (relative, frame_relative) = kinematics::poses(&mut cx, model, &transforms);
    let mut terms = floating_terms(&mut cx, model, &rotation, &relative, &mass);
    let six = |v: &[Id]| v.chunks(6).map(|c| std::array::from_fn(|i| c[i])).collect();
    terms.pushed = [six(&flat), six(&flat_bias)];
    terms.added = added;
    Derivation {
        graph,
        dof: nv,
        params: p,
        tau,
        mass,
        coriolis,
        gravity,
        regressor,
        regressor_dir: Vec::new(),
        regressor_sl,
        bias,
        tau_dx_dir: Vec::new(),
        dx_groups: Vec::new(),
        coriolis_dir: Vec::new(),
        nominal_tau: Vec::new(),
        nominal_mass: Vec::new(),
        nominal_gravity: Vec::new(),
        nominal_bias: Vec::new(),
        body_poses: relative,
        frame_poses: frame_relative,
        frames: Vec::new(),
        floating: Some(terms),
    }
}

/// R(q₃..q₆) of the unit quaternion (x, y, z, w): the base's axes in the world.
fn base_rotation(cx: &mut Ctx) -> M3 {
    let [x, y, z, w] = [3, 4, 5, 6].map(|i| cx.g.var(Var::Q(i)));
    let two = cx.c(2.0);
    let one = cx.c(1.0);
    let mut p = |a: Id, b: Id| {
        let ab = cx.g.mul(a, b);
        cx.g.mul(two, ab)
    };
    let (xx, yy, zz) = (p(x, x), p(y, y), p(z, z));
    let (xy, xz, yz) = (p(x, y), p(x, z), p(y, z));
    let (xw, yw, zw) = (p(x, w), p(y, w), p(z, w));
    let g = &mut *cx.g;
    let diag = |g: &mut Graph, a: Id, b: Id| {
        let s = g.add(a, b);
        g.sub(one, s)
    };
    [
        [diag(g, yy, zz), g.sub(xy, zw), g.add(xz, yw)],
        [g.add(xy, zw), diag(g, xx, zz), g.sub(yz, xw)],
        [g.sub(xz, yw), g.add(yz, xw), diag(g, xx, yy)],
    ]
}

fn sv_add(cx: &mut Ctx, a: Sv, b: Sv) -> Sv {
    (cx.vadd(a.0, b.0), cx.vadd(a.1, b.1))
}

/// A motion vector of the parent in the child's axes at the child's origin.
fn to_child(cx: &mut Ctx, (r, pos): &(M3, V3), (l, a): Sv) -> Sv {
    let a_x_p = cx.cross(a, *pos);
    let l_o = cx.vadd(l, a_x_p);
    (cx.mat_t_vec(r, l_o), cx.mat_t_vec(r, a))
}

/// A force of the child in the parent's axes about the parent's origin.
fn to_parent(cx: &mut Ctx, (r, pos): &(M3, V3), (f, n): Sv) -> Sv {
    let f_p = cx.mat_vec(r, f);
    let n_r = cx.mat_vec(r, n);
    let p_x_f = cx.cross(*pos, f_p);
    (f_p, cx.vadd(n_r, p_x_f))
}

/// Motion cross product a × b.
fn motion_cross(cx: &mut Ctx, (l1, a1): Sv, (l2, a2): Sv) -> Sv {
    let t1 = cx.cross(a1, l2);
    let t2 = cx.cross(l1, a2);
    (cx.vadd(t1, t2), cx.cross(a1, a2))
}

/// Force cross product v ×* f.
fn force_cross(cx: &mut Ctx, (vl, va): Sv, (fl, fa): Sv) -> Sv {
    let lin = cx.cross(va, fl);
    let t1 = cx.cross(vl, fl);
    let t2 = cx.cross(va, fa);
    (lin, cx.vadd(t1, t2))
}

/// The spatial inertia of parameters `th` (ten) times a motion: (m l − h × a, I a + h × l).
fn inertia_times(cx: &mut Ctx, th: &[Id], (l, a): Sv) -> Sv {
    let m = th[0];
    let h = [th[1], th[2], th[3]];
    let i = [
        [th[4], th[5], th[7]],
        [th[5], th[6], th[8]],
        [th[7], th[8], th[9]],
    ];
    let ml = cx.scale(l, m);
    let h_x_a = cx.cross(h, a);
    let neg = h_x_a.map(|x| cx.g.neg(x));
    let ia = cx.mat_vec(&i, a);
    let h_x_l = cx.cross(h, l);
    (cx.vadd(ml, neg), cx.vadd(ia, h_x_l))
}

/// A joint's motion subspace times a rate: (0, k x) revolute, (k x, 0) prismatic.
fn joint_motion(cx: &mut Ctx, kind: JointKind, axis: [f64; 3], x: Id) -> Sv {
    let z = [cx.g.zero(); 3];
    let k = cx.vconst(axis);
    let kx = cx.scale(k, x);
    match kind {
        JointKind::Revolute => (z, kx),
        JointKind::Prismatic => (kx, z),
    }
}

/// The ten parameters of the base (`None`) or of body `b`: the base's come first in θ.
fn params(cx: &mut Ctx, body: Option<usize>) -> Vec<Id> {
    let first = body.map_or(0, |b| (b + 1) * PARAMS_PER_BODY);
    (first..first + PARAMS_PER_BODY)
        .map(|k| cx.g.var(Var::Theta(k as u16)))
        .collect()
}

/// The body force I acc + v ×* (I w) + I (v × w), B(v) w with B(v) = v×* I + I v×.
fn body_force(cx: &mut Ctx, th: &[Id], v: Sv, w: Sv, acc: Sv) -> Sv {
    let ia = inertia_times(cx, th, acc);
    let iw = inertia_times(cx, th, w);
    let gyro = force_cross(cx, v, iw);
    let f = sv_add(cx, ia, gyro);
    let vw = motion_cross(cx, v, w);
    let ivw = inertia_times(cx, th, vw);
    sv_add(cx, f, ivw)
}

/// τ by the arms' Newton–Euler passes (classical accelerations, the wrench in parameter-times-
/// coefficient form: about half the operations of the spatial pass), from the base's motion:
/// ω, ω̇ and the classical acceleration a_lin + ω × v_lin − Rᵀ g of its origin, in base axes.
fn classical_tau(
    cx: &mut Ctx,
    model: &Model,
    tf: &[(M3, V3)],
    rot: &M3,
) -> (Vec<Id>, Vec<[Id; 6]>) {
    let n = model.bodies.len();
    let qd = kinematics::body_values(cx, model, |c| Var::Qd(c + BASE_NV as u16), false);
    let qdd = kinematics::body_values(cx, model, |c| Var::Qdd(c + BASE_NV as u16), false);
    let var3 =
        |cx: &mut Ctx, f: fn(u16) -> Var, first: u16| [0, 1, 2].map(|i| cx.g.var(f(first + i)));
    let (v, w) = (var3(cx, Var::Qd, 0), var3(cx, Var::Qd, 3));
    let (a, wd) = (var3(cx, Var::Qdd, 0), var3(cx, Var::Qdd, 3));
    let g = cx.vconst(model.gravity);
    let g_base = cx.mat_t_vec(rot, g);
    let minus_g = g_base.map(|x| cx.g.neg(x));
    let w_x_v = cx.cross(w, v);
    let t = cx.vadd(a, w_x_v);
    let acc0 = cx.vadd(t, minus_g);
    let motion = kinematics::forward_pass_from(cx, model, tf, &qd, &qdd, Some((w, wd, acc0)));
    let (force, moment, _) = newton_euler::body_wrenches_from(cx, n, &motion, PARAMS_PER_BODY);
    let base = kinematics::Motion {
        omega: vec![w],
        omega_dot: vec![wd],
        acc: vec![acc0],
    };
    let (bf, bm, _) = newton_euler::body_wrenches_from(cx, 1, &base, 0);
    let mut root = (bf[0], bm[0]);
    let (tau_body, pushed) =
        newton_euler::backward_pass_into(cx, model, tf, force, moment, Some(&mut root));
    let joints = newton_euler::project(cx.g, model, &tau_body);
    (
        root.0.into_iter().chain(root.1).chain(joints).collect(),
        pushed,
    )
}

/// M a + C(q, v) u + g with v = `Qd`, u = `V`, a = `A`: [base wrench (6); joint forces (n)].
fn bilinear_rnea(cx: &mut Ctx, model: &Model, tf: &[(M3, V3)], rot: &M3) -> Vec<Id> {
    let n = model.bodies.len();
    let base = |cx: &mut Ctx, f: fn(u16) -> Var| -> Sv {
        let [a, b, c, d, e, g] = [0, 1, 2, 3, 4, 5].map(|i| cx.g.var(f(i)));
        ([a, b, c], [d, e, g])
    };
    let (v0, w0, a0) = (base(cx, Var::Qd), base(cx, Var::V), base(cx, Var::A));
    // Gravity is an upward acceleration of the base: a − Rᵀ g in base axes.
    let g = cx.vconst(model.gravity);
    let g_base = cx.mat_t_vec(rot, g);
    let minus_g = g_base.map(|x| cx.g.neg(x));
    let acc0 = (cx.vadd(a0.0, minus_g), a0.1);
    let rates = |cx: &mut Ctx, f: fn(u16) -> Var| -> Vec<Id> {
        model
            .bodies
            .iter()
            .map(|b| {
                let x = cx.g.var(f((b.coordinate + BASE_NV) as u16));
                let m = cx.c(b.multiplier);
                cx.g.mul(m, x)
            })
            .collect()
    };
    let (jv, ju, ja) = (rates(cx, Var::Qd), rates(cx, Var::V), rates(cx, Var::A));
    let mut motion: Vec<(Sv, Sv, Sv)> = Vec::with_capacity(n);
    let mut force: Vec<Sv> = Vec::with_capacity(n);
    for (i, body) in model.bodies.iter().enumerate() {
        let (vp, wp, ap) = match body.parent {
            Some(p) => motion[p],
            None => (v0, w0, acc0),
        };
        let (xv, xw, xa) = (
            to_child(cx, &tf[i], vp),
            to_child(cx, &tf[i], wp),
            to_child(cx, &tf[i], ap),
        );
        let sv = joint_motion(cx, body.kind, body.axis, jv[i]);
        let v = sv_add(cx, xv, sv);
        let su = joint_motion(cx, body.kind, body.axis, ju[i]);
        let w = sv_add(cx, xw, su);
        let sa = joint_motion(cx, body.kind, body.axis, ja[i]);
        let coupling = motion_cross(cx, w, sv);
        let t = sv_add(cx, xa, sa);
        let acc = sv_add(cx, t, coupling);
        motion.push((v, w, acc));
        let th = params(cx, Some(i));
        force.push(body_force(cx, &th, v, w, acc));
    }
    let th0 = params(cx, None);
    let mut base_force = body_force(cx, &th0, v0, w0, acc0);
    let zero = cx.g.zero();
    let mut tau_body = vec![zero; n];
    for i in (0..n).rev() {
        let body = &model.bodies[i];
        let k = cx.vconst(body.axis);
        tau_body[i] = match body.kind {
            JointKind::Revolute => cx.dot(k, force[i].1),
            JointKind::Prismatic => cx.dot(k, force[i].0),
        };
        let up = to_parent(cx, &tf[i], force[i]);
        let target = match body.parent {
            Some(p) => &mut force[p],
            None => &mut base_force,
        };
        *target = sv_add(cx, *target, up);
    }
    let joints = newton_euler::project(cx.g, model, &tau_body);
    base_force
        .0
        .into_iter()
        .chain(base_force.1)
        .chain(joints)
        .collect()
}

/// ∂rows_i/∂x_j for j < n, as a matrix.
fn columns(graph: &mut Graph, rows: &[Id], n: usize, x: fn(u16) -> Var) -> Vec<Vec<Id>> {
    let zero = graph.zero();
    let mut out = vec![vec![zero; n]; rows.len()];
    for j in 0..n {
        for (i, d) in graph.partial(rows, x(j as u16)).into_iter().enumerate() {
            out[i][j] = d;
        }
    }
    out
}

/// The world pose of the base, and the centre of mass, centroidal momentum matrix and body
/// poses that follow from the base-relative poses.
fn floating_terms(
    cx: &mut Ctx,
    model: &Model,
    rot: &M3,
    relative: &[(M3, V3)],
    mass: &[Vec<Id>],
) -> FloatingTerms {
    let nv = model.dof() + BASE_NV;
    let pos = [0, 1, 2].map(|i| cx.g.var(Var::Q(i)));
    let base = (*rot, pos);
    // The first moment about the base origin in base axes: h₀ + Σ (m p + R h).
    let th0 = params(cx, None);
    let mut h = [th0[1], th0[2], th0[3]];
    let mut total = th0[0];
    for (b, (r, p)) in relative.iter().enumerate() {
        let th = params(cx, Some(b));
        let mp = cx.scale(*p, th[0]);
        let rh = cx.mat_vec(r, [th[1], th[2], th[3]]);
        let hb = cx.vadd(mp, rh);
        h = cx.vadd(h, hb);
        total = cx.g.add(total, th[0]);
    }
    // m c_world = m p + R h.
    let mp = cx.scale(pos, total);
    let rh = cx.mat_vec(rot, h);
    let mass_moment = cx.vadd(mp, rh);
    let rows = |cx: &mut Ctx, m: &[Vec<Id>]| -> Vec<Vec<Id>> {
        (0..3)
            .map(|i| {
                (0..nv)
                    .map(|j| {
                        let col = [m[0][j], m[1][j], m[2][j]];
                        cx.dot(rot[i], col)
                    })
                    .collect()
            })
            .collect()
    };
    let lin = rows(cx, &mass[0..3]);
    let ang = rows(cx, &mass[3..6]);
    // [h]× M_lin, column by column, then rotated.
    let hx: Vec<Vec<Id>> = {
        let mut out: Vec<Vec<Id>> = (0..3).map(|_| Vec::with_capacity(nv)).collect();
        for j in 0..nv {
            let col = [mass[0][j], mass[1][j], mass[2][j]];
            let c = cx.cross(h, col);
            for (row, x) in out.iter_mut().zip(c) {
                row.push(x);
            }
        }
        out
    };
    let corr = rows(cx, &hx);
    let mut body_poses = vec![base];
    body_poses.extend(relative.iter().map(|&p| cx.compose(base, p)));
    FloatingTerms {
        nq: model.dof() + BASE_NQ,
        mass_moment,
        total_mass: total,
        centroidal: [lin, ang, corr],
        body_poses,
        jacobians: Vec::new(),
        pushed: [Vec::new(), Vec::new()],
        added: Vec::new(),
    }
}

/// The Jacobians of the frames `wanted` picks (see [`Derivation::add_frames`]).
pub(super) fn add_jacobians(
    d: &mut Derivation,
    model: &Model,
    wanted: &dyn Fn(&str, bool) -> bool,
) {
    let Some(f) = d.floating.as_mut() else {
        return;
    };
    let mut cx = Ctx { g: &mut d.graph };
    let base = f.body_poses[0];
    let rate = configuration_rate(&mut cx, f.nq, &base.0);
    f.jacobians = super::frame_targets(model)
        .into_iter()
        .map(|(frame, name)| {
            let (body, p_f) = match frame {
                super::FrameRef::Named(i) => (model.frames[i].body, d.frame_poses[i].1),
                super::FrameRef::Body(b) => (Some(b), d.body_poses[b].1),
            };
            let named = matches!(frame, super::FrameRef::Named(_));
            let terms = wanted(&name, named).then(|| {
                let jacobian = frame_jacobian(&mut cx, model, &d.body_poses, base, body, p_f);
                frame_terms(&mut cx, jacobian, &rate)
            });
            (name, terms)
        })
        .collect();
}

/// dq/dt as a function of (q, v): R v_lin, ½ quat ⊗ (ω, 0), then the joints' rates, per
/// entry of q (`rotation` = R(q₃..q₆)).
fn configuration_rate(cx: &mut Ctx, nq: usize, rotation: &M3) -> Vec<Id> {
    let v = |cx: &mut Ctx, k: usize| cx.g.var(Var::Qd(k as u16));
    let lin = [0, 1, 2].map(|k| v(cx, k));
    let mut rate = cx.mat_vec(rotation, lin).to_vec();
    let [x, y, z, w] = [3, 4, 5, 6].map(|i| cx.g.var(Var::Q(i)));
    let [a, b, c] = [3, 4, 5].map(|k| v(cx, k));
    // quat ⊗ (ω, 0) in (x, y, z, w) order: w ω + (x, y, z) × ω, then −(x, y, z)·ω.
    let terms = [
        [(w, a, 1.0), (y, c, 1.0), (z, b, -1.0)],
        [(w, b, 1.0), (z, a, 1.0), (x, c, -1.0)],
        [(w, c, 1.0), (x, b, 1.0), (y, a, -1.0)],
        [(x, a, -1.0), (y, b, -1.0), (z, c, -1.0)],
    ];
    for t in terms {
        let parts: Vec<Id> = t
            .iter()
            .map(|&(p, q, sign)| {
                let pq = cx.g.mul(p, q);
                let s = cx.c(0.5 * sign);
                cx.g.mul(s, pq)
            })
            .collect();
        rate.push(cx.g.sum(parts));
    }
    rate.extend((BASE_NQ..nq).map(|k| v(cx, k - 1)));
    rate
}

/// J, J v (v = `qd`) and J̇ v = Σ_k ∂(J v)/∂q_k q̇_k with q̇ = `rate`: the frame's classical
/// acceleration when a = 0, so that [a_f; ω̇] = J a + J̇ v.
fn frame_terms(cx: &mut Ctx, jacobian: Vec<Vec<Id>>, rate: &[Id]) -> super::FrameTerms {
    let velocity = super::frames::velocity(cx, &jacobian);
    let bias = cx.g.derivative(&velocity, |var| match var {
        Var::Q(k) => rate.get(k as usize).copied(),
        _ => None,
    });
    super::FrameTerms {
        jacobian,
        velocity,
        bias,
    }
}

/// The world-aligned Jacobian of a point `p_f` (base axes) fixed to `body`: the base's columns
/// (R; 0) and (−R [p]×; R), then R times the arm Jacobian in base axes.
fn frame_jacobian(
    cx: &mut Ctx,
    model: &Model,
    relative: &[(M3, V3)],
    (rot, _): (M3, V3),
    body: Option<usize>,
    p_f: V3,
) -> Vec<Vec<Id>> {
    let zero = cx.g.zero();
    let one = cx.g.one();
    let mut cols: Vec<[Id; 6]> = Vec::with_capacity(model.dof() + BASE_NV);
    for k in 0..3 {
        let mut e = [zero; 3];
        e[k] = one;
        cols.push([e, [zero; 3]].concat().try_into().expect("six"));
    }
    for k in 0..3 {
        let mut e = [zero; 3];
        e[k] = one;
        let lin = cx.cross(e, p_f);
        cols.push([lin, e].concat().try_into().expect("six"));
    }
    cols.extend(super::frames::joint_columns(cx, model, relative, body, p_f));
    let rotate = |cx: &mut Ctx, c: [Id; 6]| -> [Id; 6] {
        let l = cx.mat_vec(&rot, [c[0], c[1], c[2]]);
        let a = cx.mat_vec(&rot, [c[3], c[4], c[5]]);
        [l[0], l[1], l[2], a[0], a[1], a[2]]
    };
    let cols: Vec<[Id; 6]> = cols.into_iter().map(|c| rotate(cx, c)).collect();
    (0..6)
        .map(|k| cols.iter().map(|c| c[k]).collect())
        .collect()
}
