//! Floating-base robots: the trait a robot whose root link floats free implements, and the Lie
//! group operations on its configuration, as Pinocchio's free-flyer.
//!
//! q = [x, y, z, qx, qy, qz, qw, joints] (NQ = n + 7, the base position in the world and a unit
//! quaternion); v = [v_base, ω_base, q̇] (NV = n + 6), the base twist in base axes, linear first.

use crate::{frame_index, BodyInfo, FrameInfo, Pose};

/// Entries of q before the joints': position and unit quaternion (x, y, z, w) of the base.
pub const BASE_NQ: usize = 7;
/// Entries of v before the joints': linear and angular velocity of the base, in base axes.
pub const BASE_NV: usize = 6;

/// The dynamics of a floating-base robot: the arm functions' names over q (NQ) and v (NV),
/// with θ = [base, bodies...], ten parameters each. τ's and v's first six entries belong to
/// the base: its wrench (force, then moment, in base axes about its origin) and its twist.
pub trait FloatingRobot<const NQ: usize, const NV: usize, const P: usize>:
    Clone + Send + Sync + 'static
{
    /// The robot's name.
    fn name(&self) -> &'static str;
    /// The joints of q[7..], in order.
    fn joint_names(&self) -> &'static [&'static str];
    /// The name of each entry of θ, the base link's first.
    fn param_names(&self) -> &'static [&'static str];
    /// θ of the description.
    fn nominal_params(&self) -> [f64; P];
    /// Gravity acceleration in world axes.
    fn gravity_vector(&self) -> [f64; 3];
    /// The moving bodies after the base, parents first; a `parent` of `None` is the base.
    fn bodies(&self) -> &'static [BodyInfo];
    /// The named frames; a `body` of `None` is the base.
    fn frames(&self) -> &'static [FrameInfo];
    /// The index of a named frame or body link for [`frame_jacobian`](Self::frame_jacobian).
    fn frame_index(&self, name: &str) -> Option<usize> {
        frame_index(self.frames(), self.bodies(), name)
    }

    /// τ = M(q) a + C(q, v) v + g(q): the base wrench (6), then the joint forces.
    fn inverse_dynamics(
        &self,
        q: &[f64; NQ],
        v: &[f64; NV],
        a: &[f64; NV],
        theta: &[f64; P],
    ) -> [f64; NV];
    /// M(q), NV × NV, symmetric positive definite (it depends on the joints only).
    fn mass_matrix(&self, q: &[f64; NQ], theta: &[f64; P]) -> [[f64; NV]; NV];
    /// C(q, v) with C v the velocity terms and Ṁ − 2C skew along v.
    fn coriolis_matrix(&self, q: &[f64; NQ], v: &[f64; NV], theta: &[f64; P]) -> [[f64; NV]; NV];
    /// g(q): gravity's generalised force, through the base's orientation.
    fn gravity(&self, q: &[f64; NQ], theta: &[f64; P]) -> [f64; NV];
    /// Y(q, v, a) with τ = Y θ.
    fn regressor(&self, q: &[f64; NQ], v: &[f64; NV], a: &[f64; NV]) -> [[f64; P]; NV];
    /// The Slotine–Li form: Y(q, v, v_r, a_r) θ = M a_r + C(q, v) v_r + g.
    fn regressor_sl(
        &self,
        q: &[f64; NQ],
        v: &[f64; NV],
        v_r: &[f64; NV],
        a_r: &[f64; NV],
    ) -> [[f64; P]; NV];
    /// a = M⁻¹ (τ − C v − g), by an LDLᵀ factorisation of M; τ's first six entries are the
    /// wrench applied to the base (zero for a free-floating robot).
    fn forward_dynamics(
        &self,
        q: &[f64; NQ],
        v: &[f64; NV],
        tau: &[f64; NV],
        theta: &[f64; P],
    ) -> [f64; NV];
    /// The Jacobian of frame `frame` (named frames, then bodies, as for arms): 6 × NV, rows
    /// (v, ω) of the frame's origin in world axes (Pinocchio's LOCAL_WORLD_ALIGNED).
    fn frame_jacobian(&self, frame: usize, q: &[f64; NQ]) -> [[f64; NV]; 6];
    /// J(q) v: the frame's velocity [v; ω], as the Jacobian's rows.
    fn frame_velocity(&self, frame: usize, q: &[f64; NQ], v: &[f64; NV]) -> [f64; 6];
    /// J̇(q, v) v: the classical acceleration of the frame's origin (and its angular
    /// acceleration) when a = 0, so that [a_f; ω̇] = J a + J̇ v (a contact's or a task's drift
    /// term), with q̇ = [`configuration_rate`]`(q, v)`.
    fn frame_acceleration_bias(&self, frame: usize, q: &[f64; NQ], v: &[f64; NV]) -> [f64; 6];
    /// World pose of the base, then of every body.
    fn body_poses(&self, q: &[f64; NQ]) -> alloc::vec::Vec<Pose>;
    /// World pose of frame `frame`, numbered as for [`frame_jacobian`](Self::frame_jacobian):
    /// a named frame (its body's pose, then its offset), or a body; `None` past the last. The
    /// arguments are in the order of the arms' `Kinematics::frame_pose`; it takes one pass of
    /// [`body_poses`](Self::body_poses).
    fn frame_pose(&self, q: &[f64; NQ], frame: usize) -> Option<Pose> {
        let poses = self.body_poses(q);
        match self.frames().get(frame) {
            // Body b's pose is entry b + 1 (the base's is the first); a frame on the base has
            // no body.
            Some(named) => Some(poses[named.body.map_or(0, |b| b + 1)].compose(&named.offset)),
            None => poses.get(frame - self.frames().len() + 1).copied(),
        }
    }
    /// The centre of mass of the whole robot in the world.
    fn center_of_mass(&self, q: &[f64; NQ], theta: &[f64; P]) -> [f64; 3];
    /// A_G(q) with A_G v the momentum about the centre of mass in world axes, linear first
    /// (Orin and Goswami's centroidal momentum matrix; Pinocchio's `ccrba`).
    fn centroidal_momentum_matrix(&self, q: &[f64; NQ], theta: &[f64; P]) -> [[f64; NV]; 6];

    /// q ⊕ v dt: the base moves by the SE(3) exponential of its twist (in base axes), the
    /// joints by q̇ dt.
    fn integrate(&self, q: &[f64; NQ], v: &[f64; NV], dt: f64) -> [f64; NQ] {
        integrate(q, v, dt)
    }
    /// q1 ⊖ q0: the v that [`integrate`](Self::integrate) takes from q0 to q1 in unit time
    /// (the SE(3) logarithm of the base's relative pose).
    fn difference(&self, q0: &[f64; NQ], q1: &[f64; NQ]) -> [f64; NV] {
        difference(q0, q1)
    }
}

/// q ⊕ v dt on SE(3) × Rⁿ (see [`FloatingRobot::integrate`]); the quaternion comes out
/// normalised.
pub fn integrate<const NQ: usize, const NV: usize>(
    q: &[f64; NQ],
    v: &[f64; NV],
    dt: f64,
) -> [f64; NQ] {
    let w = [v[3] * dt, v[4] * dt, v[5] * dt];
    let u = [v[0] * dt, v[1] * dt, v[2] * dt];
    let quat = [q[3], q[4], q[5], q[6]];
    // p₁ = p₀ + R₀ V(ω dt) v dt, R₁ = R₀ exp(ω dt).
    let step = mat_vec(&left_jacobian(w), u);
    let dp = mat_vec(&rotation(quat), step);
    let q1 = normalised(quat_mul(quat, exp_quat(w)));
    let mut out = *q;
    for k in 0..3 {
        out[k] = q[k] + dp[k];
    }
    out[3..7].copy_from_slice(&q1);
    for j in BASE_NQ..NQ {
        out[j] = q[j] + v[j - 1] * dt;
    }
    out
}

/// q1 ⊖ q0 (see [`FloatingRobot::difference`]).
pub fn difference<const NQ: usize, const NV: usize>(q0: &[f64; NQ], q1: &[f64; NQ]) -> [f64; NV] {
    let (a, b) = ([q0[3], q0[4], q0[5], q0[6]], [q1[3], q1[4], q1[5], q1[6]]);
    let rel = quat_mul(conjugate(normalised(a)), normalised(b));
    let w = log_quat(rel);
    let dp = [q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]];
    let local = mat_t_vec(&rotation(a), dp);
    let u = mat_vec(&inverse_left_jacobian(w), local);
    let mut out = [0.0; NV];
    out[..3].copy_from_slice(&u);
    out[3..6].copy_from_slice(&w);
    for j in BASE_NV..NV {
        out[j] = q1[j + 1] - q0[j + 1];
    }
    out
}

/// dq/dt of the embedding coordinates: (R v_lin, ½ quat ⊗ (ω, 0), q̇), for integrators that
/// step q as a vector (and renormalise the quaternion after each step).
pub fn configuration_rate<const NQ: usize, const NV: usize>(
    q: &[f64; NQ],
    v: &[f64; NV],
) -> [f64; NQ] {
    let quat = [q[3], q[4], q[5], q[6]];
    let p = mat_vec(&rotation(quat), [v[0], v[1], v[2]]);
    let dq = quat_mul(quat, [v[3], v[4], v[5], 0.0]);
    let mut out = [0.0; NQ];
    out[..3].copy_from_slice(&p);
    for k in 0..4 {
        out[3 + k] = 0.5 * dq[k];
    }
    out[BASE_NQ..].copy_from_slice(&v[BASE_NV..]);
    out
}

/// q with its quaternion scaled to unit length.
pub fn normalise<const NQ: usize>(q: &[f64; NQ]) -> [f64; NQ] {
    let unit = normalised([q[3], q[4], q[5], q[6]]);
    let mut out = *q;
    out[3..7].copy_from_slice(&unit);
    out
}

/// The rotation matrix of unit quaternion (x, y, z, w).
pub fn rotation([x, y, z, w]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn quat_mul([ax, ay, az, aw]: [f64; 4], [bx, by, bz, bw]: [f64; 4]) -> [f64; 4] {
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn conjugate([x, y, z, w]: [f64; 4]) -> [f64; 4] {
    [-x, -y, -z, w]
}

fn normalised(q: [f64; 4]) -> [f64; 4] {
    let n = sqrt(q.iter().map(|x| x * x).sum());
    q.map(|x| x / n)
}

/// exp of the rotation vector w as a quaternion.
fn exp_quat(w: [f64; 3]) -> [f64; 4] {
    let t = norm(w);
    let (s, c) = sin_cos(0.5 * t);
    // sin(t/2)/t, by its series where t is small.
    let k = if t < 1e-4 { 0.5 - t * t / 48.0 } else { s / t };
    [k * w[0], k * w[1], k * w[2], c]
}

/// The rotation vector of a unit quaternion, the shorter way round.
fn log_quat(q: [f64; 4]) -> [f64; 3] {
    let q = if q[3] < 0.0 { q.map(|x| -x) } else { q };
    let s = norm([q[0], q[1], q[2]]);
    let half = atan2(s, q[3]);
    let k = if s < 1e-8 { 2.0 / q[3] } else { 2.0 * half / s };
    [k * q[0], k * q[1], k * q[2]]
}

/// V(w) = E + (1 − cos t)/t² [w]× + (t − sin t)/t³ [w]×², which maps the body twist's linear
/// part to the displacement.
fn left_jacobian(w: [f64; 3]) -> [[f64; 3]; 3] {
    let t = norm(w);
    // The closed forms lose t⁻² of their digits to cancellation; below 0.01 the series
    // (three terms, truncated at t⁶/8!) is exact to rounding.
    let t2 = t * t;
    let (a, b) = if t < 1e-2 {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        let (s, c) = sin_cos(t);
        ((1.0 - c) / (t * t), (t - s) / (t * t * t))
    };
    skew_series(w, a, b)
}

/// V(w)⁻¹ = E − ½ [w]× + (1 − t sin t / (2 (1 − cos t)))/t² [w]×².
fn inverse_left_jacobian(w: [f64; 3]) -> [[f64; 3]; 3] {
    let t = norm(w);
    let t2 = t * t;
    let b = if t < 1e-2 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        let (s, c) = sin_cos(t);
        (1.0 - t * s / (2.0 * (1.0 - c))) / (t * t)
    };
    skew_series(w, -0.5, b)
}

/// E + a [w]× + b [w]×².
fn skew_series(w: [f64; 3], a: f64, b: f64) -> [[f64; 3]; 3] {
    let k = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let kk: f64 = (0..3).map(|m| k[i][m] * k[m][j]).sum();
            let e = if i == j { 1.0 } else { 0.0 };
            e + a * k[i][j] + b * kk
        })
    })
}

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
}

fn mat_t_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|i| (0..3).map(|j| m[j][i] * v[j]).sum())
}

fn norm(v: [f64; 3]) -> f64 {
    sqrt(v.iter().map(|x| x * x).sum())
}

// The C library's functions: core has no libm (the compiler's own intrinsics lower to it too).
extern "C" {
    #[link_name = "sqrt"]
    fn c_sqrt(x: f64) -> f64;
    #[link_name = "atan2"]
    fn c_atan2(y: f64, x: f64) -> f64;
    #[link_name = "sin"]
    fn c_sin(x: f64) -> f64;
    #[link_name = "cos"]
    fn c_cos(x: f64) -> f64;
}

fn sqrt(x: f64) -> f64 {
    // SAFETY: the C library's sqrt is a pure function of a double.
    unsafe { c_sqrt(x) }
}

fn atan2(y: f64, x: f64) -> f64 {
    // SAFETY: a pure function of two doubles.
    unsafe { c_atan2(y, x) }
}

fn sin_cos(x: f64) -> (f64, f64) {
    // SAFETY: pure functions of a double.
    unsafe { (c_sin(x), c_cos(x)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp and log are inverse: difference(q, integrate(q, v, 1)) = v, at large and small
    /// rotations (the series branches), to rounding.
    #[test]
    fn difference_inverts_integrate() {
        let q = [0.3, -1.0, 2.0, 0.1, -0.5, 0.3, 0.8, 0.4];
        let n = sqrt(q[3..7].iter().map(|x| x * x).sum());
        let q: [f64; 8] =
            core::array::from_fn(|i| if (3..7).contains(&i) { q[i] / n } else { q[i] });
        for scale in [1.0, 1e-3, 1e-6, 0.0] {
            let v = [0.7, -0.2, 1.1, 1.3 * scale, -0.4 * scale, 0.9 * scale, 2.5];
            let q1 = integrate(&q, &v, 1.0);
            let back: [f64; 7] = difference(&q, &q1);
            for (a, b) in back.iter().zip(&v) {
                assert!((a - b).abs() < 1e-12, "{back:?} vs {v:?}");
            }
        }
    }

    /// A pure rotation about the base's own z turns the quaternion by exp, and a twist with
    /// ω ∥ v moves the base along the screw: p = R₀ v t for ω = 0.
    #[test]
    fn integrate_translation_is_in_base_axes() {
        // Base turned 90° about z: its x axis is the world's y.
        let h = sqrt(0.5);
        let q = [1.0, 2.0, 3.0, 0.0, 0.0, h, h];
        let q1 = integrate(&q, &[2.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.5);
        assert!((q1[0] - 1.0).abs() < 1e-15 && (q1[1] - 3.0).abs() < 1e-15);
        let q2 = integrate(&q, &[0.0, 0.0, 0.0, 0.0, 0.0, core::f64::consts::PI], 0.5);
        // Another 90° about z: 180° in all, quaternion (0, 0, 1, 0) up to sign.
        assert!((q2[5].abs() - 1.0).abs() < 1e-15 && q2[6].abs() < 1e-15);
    }
}
