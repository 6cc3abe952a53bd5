//! The numeric oracle: recursive Newton–Euler, composite-rigid-body and energies written
//! directly with nalgebra, in world coordinates, from the generated tree data alone.
//!
//! It shares no code with the symbolic derivation (which works in body frames), so agreement
//! between the two is evidence that both are right. Used in tests and benchmarks only.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::{BodyInfo, JointKind, Pose};

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn m3(a: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| a[i][j])
}

/// A body's joint rate or acceleration from the generalised one (mimic joints follow theirs).
fn rate(b: &BodyInfo, x: &[f64]) -> f64 {
    b.multiplier * x[b.coordinate]
}

/// Jᵀ x: the generalised force of per-body joint forces x, J = ∂q_body/∂q.
fn project(bodies: &[BodyInfo], x: &[f64]) -> Vec<f64> {
    let n = bodies.iter().map(|b| b.coordinate + 1).max().unwrap_or(0);
    let mut out = vec![0.0; n];
    for (b, xb) in bodies.iter().zip(x) {
        out[b.coordinate] += b.multiplier * xb;
    }
    out
}

fn axis_angle(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).into_inner()
}

/// World placement of one body: rotation, origin, and joint axis in world coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    /// The body's axes in world coordinates.
    pub rotation: Matrix3<f64>,
    /// The body frame's origin in world coordinates.
    pub origin: Vector3<f64>,
    /// The joint axis in world coordinates.
    pub axis: Vector3<f64>,
}

/// Forward kinematics of every body at generalised coordinates q.
pub fn placements(bodies: &[BodyInfo], q: &[f64]) -> Vec<Placement> {
    placements_from(bodies, q, (Matrix3::identity(), Vector3::zeros()))
}

/// Forward kinematics with the root at pose `root` (rotation, origin) in the world.
fn placements_from(
    bodies: &[BodyInfo],
    q: &[f64],
    root: (Matrix3<f64>, Vector3<f64>),
) -> Vec<Placement> {
    let mut out: Vec<Placement> = Vec::with_capacity(bodies.len());
    for b in bodies {
        let (pr, po) = match b.parent {
            Some(p) => (out[p].rotation, out[p].origin),
            None => root,
        };
        let r0 = m3(b.origin.rotation);
        let p0 = v3(b.origin.translation);
        let k = v3(b.axis);
        let (rot, origin) = match b.kind {
            JointKind::Revolute => (pr * r0 * axis_angle(k, b.joint_value(q)), po + pr * p0),
            JointKind::Prismatic => (pr * r0, po + pr * (p0 + r0 * k * b.joint_value(q))),
        };
        out.push(Placement {
            rotation: rot,
            origin,
            axis: rot * k,
        });
    }
    out
}

/// World pose of a point-attached frame `offset` on body `body` (`None`: the root).
pub fn frame_pose(
    bodies: &[BodyInfo],
    q: &[f64],
    body: Option<usize>,
    offset: &Pose,
) -> (Matrix3<f64>, Vector3<f64>) {
    let (r, o) = match body {
        Some(b) => {
            let p = placements(bodies, q)[b];
            (p.rotation, p.origin)
        }
        None => (Matrix3::identity(), Vector3::zeros()),
    };
    (r * m3(offset.rotation), o + r * v3(offset.translation))
}

/// The parameters of body `i` in world coordinates: mass, first moment about the body origin,
/// inertia about the body origin.
fn world_inertial(p: &Placement, theta: &[f64], i: usize) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let t = &theta[10 * i..10 * i + 10];
    let h = Vector3::new(t[1], t[2], t[3]);
    let inertia = Matrix3::new(t[4], t[5], t[7], t[5], t[6], t[8], t[7], t[8], t[9]);
    (
        t[0],
        p.rotation * h,
        p.rotation * inertia * p.rotation.transpose(),
    )
}

/// Joint velocities of every body: (angular velocity, velocity of the body origin), world frame.
fn velocities(
    bodies: &[BodyInfo],
    pl: &[Placement],
    qd: &[f64],
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let mut out: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(bodies.len());
    for (i, b) in bodies.iter().enumerate() {
        let (wp, vp, op) = match b.parent {
            Some(p) => (out[p].0, out[p].1, pl[p].origin),
            None => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
        };
        let v = vp + wp.cross(&(pl[i].origin - op));
        out.push(match b.kind {
            JointKind::Revolute => (wp + pl[i].axis * rate(b, qd), v),
            JointKind::Prismatic => (wp, v + pl[i].axis * rate(b, qd)),
        });
    }
    out
}

/// Kinetic energy Σ ½ m v² + v·(ω × h) + ½ ωᵀ I ω, from body velocities.
pub fn kinetic_energy(bodies: &[BodyInfo], q: &[f64], qd: &[f64], theta: &[f64]) -> f64 {
    let pl = placements(bodies, q);
    let vel = velocities(bodies, &pl, qd);
    (0..bodies.len())
        .map(|i| {
            let (m, h, inertia) = world_inertial(&pl[i], theta, i);
            let (w, v) = vel[i];
            0.5 * m * v.dot(&v) + v.dot(&w.cross(&h)) + 0.5 * w.dot(&(inertia * w))
        })
        .sum()
}

/// Potential energy −Σ g·(m o + h) of the bodies in the gravity field.
pub fn potential_energy(bodies: &[BodyInfo], gravity: [f64; 3], q: &[f64], theta: &[f64]) -> f64 {
    let pl = placements(bodies, q);
    let g = v3(gravity);
    (0..bodies.len())
        .map(|i| {
            let (m, h, _) = world_inertial(&pl[i], theta, i);
            -g.dot(&(pl[i].origin * m + h))
        })
        .sum()
}

/// Inverse dynamics τ by the recursive Newton–Euler algorithm in world coordinates.
pub fn rnea(
    bodies: &[BodyInfo],
    gravity: [f64; 3],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    theta: &[f64],
) -> Vec<f64> {
    let pl = placements(bodies, q);
    let z = Vector3::zeros();
    let root = RootMotion {
        origin: z,
        omega: z,
        omega_dot: z,
        acc: -v3(gravity),
    };
    rnea_from(bodies, &pl, &root, qd, qdd, theta).0
}

/// The root's motion in world coordinates: its origin, ω, ω̇ and the classical acceleration
/// of its origin (gravity included as an upward acceleration).
struct RootMotion {
    origin: Vector3<f64>,
    omega: Vector3<f64>,
    omega_dot: Vector3<f64>,
    acc: Vector3<f64>,
}

/// The world-frame body motions (ω, ω̇, acceleration of the origin) from the root's.
#[allow(clippy::type_complexity)]
fn motions(
    bodies: &[BodyInfo],
    pl: &[Placement],
    root: &RootMotion,
    qd: &[f64],
    qdd: &[f64],
) -> Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let mut out: Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(pl.len());
    for (i, b) in bodies.iter().enumerate() {
        let ((wp, wdp, ap), op) = match b.parent {
            Some(p) => (out[p], pl[p].origin),
            None => ((root.omega, root.omega_dot, root.acc), root.origin),
        };
        let r = pl[i].origin - op;
        let z = pl[i].axis;
        let a_point = ap + wdp.cross(&r) + wp.cross(&wp.cross(&r));
        let (qd, qdd) = (rate(b, qd), rate(b, qdd));
        out.push(match b.kind {
            JointKind::Revolute => (wp + z * qd, wdp + wp.cross(&(z * qd)) + z * qdd, a_point),
            JointKind::Prismatic => (wp, wdp, a_point + wp.cross(&(z * qd)) * 2.0 + z * qdd),
        });
    }
    out
}

/// The wrench (force, moment about the origin) of a body of world inertial data `(m, h, I)`.
fn wrench(
    (m, h, inertia): (f64, Vector3<f64>, Matrix3<f64>),
    (w, wd, a): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
) -> (Vector3<f64>, Vector3<f64>) {
    (
        a * m + wd.cross(&h) + w.cross(&w.cross(&h)),
        inertia * wd + w.cross(&(inertia * w)) + h.cross(&a),
    )
}

/// τ of the bodies from the root's motion, and the wrench their joints to the root carry
/// into it (world axes, about the root's origin).
fn rnea_from(
    bodies: &[BodyInfo],
    pl: &[Placement],
    root: &RootMotion,
    qd: &[f64],
    qdd: &[f64],
    theta: &[f64],
) -> (Vec<f64>, (Vector3<f64>, Vector3<f64>)) {
    let n = bodies.len();
    let mo = motions(bodies, pl, root, qd, qdd);
    let (mut f, mut nm): (Vec<_>, Vec<_>) = (0..n)
        .map(|i| wrench(world_inertial(&pl[i], theta, i), mo[i]))
        .unzip();
    let mut tau = vec![0.0; n];
    let mut to_root = (Vector3::zeros(), Vector3::zeros());
    for i in (0..n).rev() {
        tau[i] = match bodies[i].kind {
            JointKind::Revolute => pl[i].axis.dot(&nm[i]),
            JointKind::Prismatic => pl[i].axis.dot(&f[i]),
        };
        let (fi, ni) = (f[i], nm[i]);
        match bodies[i].parent {
            Some(p) => {
                let r = pl[i].origin - pl[p].origin;
                f[p] += fi;
                nm[p] += ni + r.cross(&fi);
            }
            None => {
                let r = pl[i].origin - root.origin;
                to_root.0 += fi;
                to_root.1 += ni + r.cross(&fi);
            }
        }
    }
    (project(bodies, &tau), to_root)
}

/// The base of a floating robot at q: its rotation (from the quaternion) and origin.
fn base_pose(q: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
    let quat = nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]);
    let rot = nalgebra::UnitQuaternion::from_quaternion(quat).to_rotation_matrix();
    (rot.into_inner(), Vector3::new(q[0], q[1], q[2]))
}

/// Floating-base inverse dynamics by Newton–Euler in world coordinates: q, v, a and θ as
/// [`FloatingRobot::inverse_dynamics`](crate::FloatingRobot::inverse_dynamics) takes them
/// (θ's first ten entries the base's). The base's twist is turned into world axes, its classical
/// acceleration is a_lin + ω × v_lin, and the base wrench comes back to base axes.
pub fn rnea_floating(
    bodies: &[BodyInfo],
    gravity: [f64; 3],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    theta: &[f64],
) -> Vec<f64> {
    let (rot, origin) = base_pose(q);
    let (vb, wb) = (v3([v[0], v[1], v[2]]), v3([v[3], v[4], v[5]]));
    let (ab, alpha) = (v3([a[0], a[1], a[2]]), v3([a[3], a[4], a[5]]));
    let root = RootMotion {
        origin,
        omega: rot * wb,
        omega_dot: rot * alpha,
        acc: rot * (ab + wb.cross(&vb)) - v3(gravity),
    };
    let base = Placement {
        rotation: rot,
        origin,
        axis: Vector3::zeros(),
    };
    let pl = placements_from(bodies, &q[7..], (rot, origin));
    let (tau, (f, n)) = rnea_from(bodies, &pl, &root, &v[6..], &a[6..], &theta[10..]);
    let motion = (root.omega, root.omega_dot, root.acc);
    let (f0, n0) = wrench(world_inertial(&base, theta, 0), motion);
    let (f, n) = (rot.transpose() * (f + f0), rot.transpose() * (n + n0));
    [f.x, f.y, f.z, n.x, n.y, n.z]
        .into_iter()
        .chain(tau)
        .collect()
}

/// The momentum of a floating robot, world axes: linear, and angular about the world origin,
/// summed body by body from world velocities (base first).
pub fn momentum_floating(
    bodies: &[BodyInfo],
    q: &[f64],
    v: &[f64],
    theta: &[f64],
) -> (Vector3<f64>, Vector3<f64>) {
    let (rot, origin) = base_pose(q);
    let base = Placement {
        rotation: rot,
        origin,
        axis: Vector3::zeros(),
    };
    let pl = placements_from(bodies, &q[7..], (rot, origin));
    let (wb, vb) = (rot * v3([v[3], v[4], v[5]]), rot * v3([v[0], v[1], v[2]]));
    let mut vel: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(bodies.len());
    for (i, b) in bodies.iter().enumerate() {
        let (wp, vp, op) = match b.parent {
            Some(p) => (vel[p].0, vel[p].1, pl[p].origin),
            None => (wb, vb, origin),
        };
        let vo = vp + wp.cross(&(pl[i].origin - op));
        let r = rate(b, &v[6..]);
        vel.push(match b.kind {
            JointKind::Revolute => (wp + pl[i].axis * r, vo),
            JointKind::Prismatic => (wp, vo + pl[i].axis * r),
        });
    }
    let body = |p: &Placement, th: &[f64], i: usize, (w, vo): (Vector3<f64>, Vector3<f64>)| {
        let (m, h, inertia) = world_inertial(p, th, i);
        let lin = vo * m + w.cross(&h);
        let ang = inertia * w + h.cross(&vo) + p.origin.cross(&lin);
        (lin, ang)
    };
    let mut total = body(&base, theta, 0, (wb, vb));
    for (i, p) in pl.iter().enumerate() {
        let (l, k) = body(p, &theta[10..], i, vel[i]);
        total = (total.0 + l, total.1 + k);
    }
    total
}

fn skew(v: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The joint-space inertia matrix by the composite-rigid-body algorithm, with spatial inertias
/// and motion axes taken about the world origin (angular part first).
pub fn crba(bodies: &[BodyInfo], q: &[f64], theta: &[f64]) -> Vec<Vec<f64>> {
    let n = bodies.len();
    let pl = placements(bodies, q);
    let mut composite: Vec<Matrix6<f64>> = (0..n)
        .map(|i| {
            let (m, h, inertia) = world_inertial(&pl[i], theta, i);
            let o = pl[i].origin;
            let ho = o * m + h;
            let io = inertia - skew(o) * skew(o) * m - skew(o) * skew(h) - skew(h) * skew(o);
            let mut s = Matrix6::zeros();
            s.fixed_view_mut::<3, 3>(0, 0).copy_from(&io);
            s.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(ho));
            s.fixed_view_mut::<3, 3>(3, 0)
                .copy_from(&skew(ho).transpose());
            s.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(Matrix3::identity() * m));
            s
        })
        .collect();
    for i in (0..n).rev() {
        if let Some(p) = bodies[i].parent {
            let c = composite[i];
            composite[p] += c;
        }
    }
    let motion: Vec<Vector6<f64>> = (0..n)
        .map(|i| {
            let z = pl[i].axis;
            match bodies[i].kind {
                JointKind::Revolute => {
                    let lin = pl[i].origin.cross(&z);
                    Vector6::new(z.x, z.y, z.z, lin.x, lin.y, lin.z)
                }
                JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, z.x, z.y, z.z),
            }
        })
        .collect();
    let mut m = vec![vec![0.0; n]; n];
    for i in 0..n {
        let f = composite[i] * motion[i];
        let mut j = Some(i);
        while let Some(k) = j {
            let v = motion[k].dot(&f);
            m[i][k] = v;
            m[k][i] = v;
            j = bodies[k].parent;
        }
    }
    // Jᵀ M J: project the columns, then the rows.
    let cols: Vec<Vec<f64>> = (0..n)
        .map(|j| project(bodies, &m.iter().map(|r| r[j]).collect::<Vec<_>>()))
        .collect();
    let dof = cols.first().map_or(0, Vec::len);
    (0..dof)
        .map(|i| project(bodies, &cols.iter().map(|c| c[i]).collect::<Vec<_>>()))
        .collect()
}
