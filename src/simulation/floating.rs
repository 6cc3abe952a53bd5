//! The floating-base plant: a = M⁻¹(τ − C v − g) from a floating robot's generated forward
//! dynamics, stepped by RK4 on the embedding coordinates of q with the quaternion renormalised.

use crate::floating::{configuration_rate, normalise};
use crate::FloatingRobot;

/// One RK4 step of length `dt` from (q, v): `tau(s, q, v)` is the generalised force at time
/// s ∈ [0, dt] into the step (its first six entries the wrench on the base).
pub fn rk4_step<R, const NQ: usize, const NV: usize, const P: usize>(
    robot: &R,
    q: &[f64; NQ],
    v: &[f64; NV],
    theta: &[f64; P],
    dt: f64,
    tau: impl Fn(f64, &[f64; NQ], &[f64; NV]) -> [f64; NV],
) -> ([f64; NQ], [f64; NV])
where
    R: FloatingRobot<NQ, NV, P>,
{
    let rate = |s: f64, q: &[f64; NQ], v: &[f64; NV]| {
        let a = robot.forward_dynamics(q, v, &tau(s, q, v), theta);
        (configuration_rate(q, v), a)
    };
    let shift = |q: &[f64; NQ], v: &[f64; NV], (dq, dv): &([f64; NQ], [f64; NV]), h: f64| {
        let q: [f64; NQ] = std::array::from_fn(|i| q[i] + h * dq[i]);
        let v: [f64; NV] = std::array::from_fn(|i| v[i] + h * dv[i]);
        (q, v)
    };
    let k1 = rate(0.0, q, v);
    let (q2, v2) = shift(q, v, &k1, 0.5 * dt);
    let k2 = rate(0.5 * dt, &q2, &v2);
    let (q3, v3) = shift(q, v, &k2, 0.5 * dt);
    let k3 = rate(0.5 * dt, &q3, &v3);
    let (q4, v4) = shift(q, v, &k3, dt);
    let k4 = rate(dt, &q4, &v4);
    let q1: [f64; NQ] =
        std::array::from_fn(|i| q[i] + dt / 6.0 * (k1.0[i] + 2.0 * (k2.0[i] + k3.0[i]) + k4.0[i]));
    let v1: [f64; NV] =
        std::array::from_fn(|i| v[i] + dt / 6.0 * (k1.1[i] + 2.0 * (k2.1[i] + k3.1[i]) + k4.1[i]));
    (normalise(&q1), v1)
}
