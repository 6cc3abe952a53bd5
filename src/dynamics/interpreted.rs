//! A description file's dynamics without compiling it: the generator's graph flattened into
//! tapes (symdyn-derive's) and interpreted. What the CLI uses for `robot = "arm.urdf"`.
//!
//! The names and tree data are leaked once per loaded robot, so that an interpreted robot
//! answers with the same `&'static` data as a generated one.

use std::path::Path;
use std::sync::Arc;

use symdyn_derive::__private::{Id, Tape, Var};
use symdyn_derive::Model;

use crate::error::{Error, Result};
use crate::{
    coulomb_sign, spd_inverse, BaseRegressor, BaseRegressorSl, BodyInfo, CoriolisMatrix,
    ForwardDynamics, FrameInfo, FrameJacobian, Friction, Gravity, InverseDynamics, JointLimits,
    Kinematics, MassMatrix, Pose, Regressor, RegressorSl, Robot,
};

struct Inner {
    name: &'static str,
    source: &'static str,
    warnings: &'static [&'static str],
    joint_names: &'static [&'static str],
    param_names: &'static [&'static str],
    nominal: Vec<f64>,
    gravity: [f64; 3],
    bodies: &'static [BodyInfo],
    frames: &'static [FrameInfo],
    tau: Tape,
    mass: Tape,
    coriolis: Tape,
    grav: Tape,
    regressor: Tape,
    regressor_sl: Tape,
    body_poses: Tape,
    frame_poses: Tape,
    friction_names: &'static [&'static str],
    friction: &'static [f64],
    limits: Vec<JointLimits>,
    base_names: &'static [&'static str],
    base_formulas: &'static [&'static str],
    base_map: Vec<Vec<(usize, f64)>>,
    base_regressor: Tape,
    base_regressor_sl: Tape,
    /// Per frame (named frames, then bodies): J (6 N, row-major), J q̇ (6), J̇ q̇ (6).
    frame_terms: Vec<Tape>,
}

/// A robot with `N` joints and `P` parameters interpreted from its description.
#[derive(Clone)]
pub struct Interpreted<const N: usize, const P: usize> {
    inner: Arc<Inner>,
}

fn leak(s: &str) -> &'static str {
    Box::leak(s.to_owned().into_boxed_str())
}

fn leak_names(v: Vec<String>) -> &'static [&'static str] {
    Box::leak(
        v.iter()
            .map(|s| leak(s))
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    )
}

/// The file name of a description path (what generated code records as its source).
fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn pose(m: [[f64; 3]; 3], t: [f64; 3]) -> Pose {
    Pose {
        rotation: m,
        translation: t,
    }
}

/// The tree data of a model as the runtime's types (leaked, so that they are `'static` like a
/// generated robot's): for the numeric reference of a model that has no generated code.
pub fn tree(model: &Model) -> (&'static [BodyInfo], &'static [FrameInfo]) {
    let bodies: Vec<BodyInfo> = model
        .bodies
        .iter()
        .map(|b| BodyInfo {
            link: leak(&b.link),
            joint: leak(&b.joint),
            parent: b.parent,
            kind: b.kind,
            axis: b.axis,
            origin: pose(b.origin.rotation, b.origin.translation),
            coordinate: b.coordinate,
            multiplier: b.multiplier,
            offset: b.offset,
        })
        .collect();
    let frames: Vec<FrameInfo> = model
        .frames
        .iter()
        .map(|f| FrameInfo {
            name: leak(&f.name),
            body: f.body,
            offset: pose(f.transform.rotation, f.transform.translation),
        })
        .collect();
    (
        Box::leak(bodies.into_boxed_slice()),
        Box::leak(frames.into_boxed_slice()),
    )
}

/// The ids of a list of poses, rotation rows then translation, 12 per pose.
fn pose_ids(poses: &[([[Id; 3]; 3], [Id; 3])]) -> Vec<Id> {
    poses
        .iter()
        .flat_map(|(r, t)| r.iter().flatten().chain(t).copied().collect::<Vec<_>>())
        .collect()
}

impl<const N: usize, const P: usize> Interpreted<N, P> {
    /// Derives `model` and flattens its functions; the model must have `N` joints and `P`
    /// parameters.
    pub fn new(model: &Model) -> Result<Self> {
        if model.floating {
            return Err(Error::Description(format!(
                "{}: a floating base is not interpreted; generate `{}` with `symdyn::robot!(.., floating)` or the build API",
                model.source.display(),
                model.name
            )));
        }
        if model.dof() != N || model.param_count() != P {
            return Err(Error::Description(format!(
                "{}: {} joints and {} parameters, not {N} and {P}",
                model.source.display(),
                model.dof(),
                model.param_count()
            )));
        }
        let mut d = symdyn_derive::__private::derive(model);
        let every: Vec<String> = symdyn_derive::__private::frame_targets(model)
            .into_iter()
            .map(|(_, name)| name)
            .collect();
        d.add_frames(model, Some(&every))
            .map_err(Error::Description)?;
        let g = &d.graph;
        let flat = |rows: &[Vec<Id>]| Tape::new(g, &rows.concat());
        let (bodies, frames) = tree(model);
        let base = symdyn_derive::base_parameters(model, &d);
        let select = |rows: &[Vec<Id>]| -> Vec<Vec<Id>> {
            rows.iter()
                .map(|r| base.columns.iter().map(|&c| r[c]).collect())
                .collect()
        };
        let inner = Inner {
            friction_names: leak_names(model.friction_param_names()),
            friction: Box::leak(model.nominal_friction().into_boxed_slice()),
            limits: model.limits.clone(),
            base_names: leak_names(base.names.clone()),
            base_formulas: leak_names(base.formulas.clone()),
            base_map: base.map.clone(),
            base_regressor: flat(&select(&d.regressor)),
            base_regressor_sl: flat(&select(&d.regressor_sl)),
            name: leak(&model.name),
            source: leak(&file_name(&model.source)),
            warnings: leak_names(model.warnings.clone()),
            joint_names: leak_names(model.joint_names()),
            param_names: leak_names(model.param_names()),
            nominal: model.nominal_params(),
            gravity: model.gravity,
            bodies,
            frames,
            tau: Tape::new(g, &d.tau),
            mass: flat(&d.mass),
            coriolis: flat(&d.coriolis),
            grav: Tape::new(g, &d.gravity),
            regressor: flat(&d.regressor),
            regressor_sl: flat(&d.regressor_sl),
            body_poses: Tape::new(g, &pose_ids(&d.body_poses)),
            frame_poses: Tape::new(g, &pose_ids(&d.frame_poses)),
            frame_terms: d
                .frames
                .iter()
                .filter_map(|(_, t)| t.as_ref())
                .map(|t| {
                    let ids = [t.jacobian.concat(), t.velocity.clone(), t.bias.clone()].concat();
                    Tape::new(g, &ids)
                })
                .collect(),
        };
        Ok(Interpreted {
            inner: Arc::new(inner),
        })
    }

    /// Loads a description file and interprets it.
    pub fn load(path: &Path) -> Result<Self> {
        let model = symdyn_derive::load(path).map_err(|e| Error::Description(e.to_string()))?;
        Self::new(&model)
    }
}

/// The value of each input variable from the state arguments.
fn inputs<'a>(
    q: &'a [f64],
    qd: &'a [f64],
    qdd: &'a [f64],
    v: &'a [f64],
    a: &'a [f64],
    theta: &'a [f64],
) -> impl Fn(Var) -> f64 + 'a {
    move |var| match var {
        Var::Q(i) => q[i as usize],
        Var::Qd(i) => qd[i as usize],
        Var::Qdd(i) => qdd[i as usize],
        Var::V(i) => v[i as usize],
        Var::A(i) => a[i as usize],
        Var::Theta(i) => theta[i as usize],
        // Seeds of the generated all-direction derivatives: no interpreted tape reaches one.
        Var::Dir(_) => 0.0,
    }
}

fn rows<const R: usize, const C: usize>(flat: &[f64]) -> [[f64; C]; R] {
    std::array::from_fn(|i| std::array::from_fn(|j| flat[i * C + j]))
}

fn poses(flat: &[f64]) -> Vec<Pose> {
    flat.chunks_exact(12)
        .map(|c| pose(rows::<3, 3>(&c[..9]), [c[9], c[10], c[11]]))
        .collect()
}

impl<const N: usize, const P: usize> Interpreted<N, P> {
    /// J (6 N), J q̇ and J̇ q̇ of `frame`, in one evaluation.
    fn eval_frame_terms(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> Vec<f64> {
        let count = self.inner.frame_terms.len();
        let Some(tape) = self.inner.frame_terms.get(frame) else {
            panic!("frame index {frame} out of range: the robot has {count} frames");
        };
        tape.values(inputs(q, qd, &[], &[], &[], &[]))
    }
}

impl<const N: usize, const P: usize> Robot<N, P> for Interpreted<N, P> {
    fn name(&self) -> &'static str {
        self.inner.name
    }
    fn source(&self) -> &'static str {
        self.inner.source
    }
    fn joint_names(&self) -> &'static [&'static str] {
        self.inner.joint_names
    }
    fn param_names(&self) -> &'static [&'static str] {
        self.inner.param_names
    }
    fn nominal_params(&self) -> [f64; P] {
        std::array::from_fn(|j| self.inner.nominal[j])
    }
    fn gravity_vector(&self) -> [f64; 3] {
        self.inner.gravity
    }
    fn bodies(&self) -> &'static [BodyInfo] {
        self.inner.bodies
    }
    fn frames(&self) -> &'static [FrameInfo] {
        self.inner.frames
    }
    fn warnings(&self) -> &'static [&'static str] {
        self.inner.warnings
    }
    fn limits(&self) -> [JointLimits; N] {
        std::array::from_fn(|i| self.inner.limits[i])
    }
    fn friction_param_names(&self) -> &'static [&'static str] {
        self.inner.friction_names
    }
    fn nominal_friction(&self) -> &'static [f64] {
        self.inner.friction
    }
}

impl<const N: usize, const P: usize> InverseDynamics<N, P> for Interpreted<N, P> {
    fn inverse_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N] {
        let at = inputs(q, qd, qdd, &[], &[], theta);
        rows::<1, N>(&self.inner.tau.values(at))[0]
    }
}

impl<const N: usize, const P: usize> MassMatrix<N, P> for Interpreted<N, P> {
    fn mass_matrix(&self, q: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        rows(&self.inner.mass.values(inputs(q, &[], &[], &[], &[], theta)))
    }
}

impl<const N: usize, const P: usize> CoriolisMatrix<N, P> for Interpreted<N, P> {
    fn coriolis_matrix(&self, q: &[f64; N], qd: &[f64; N], theta: &[f64; P]) -> [[f64; N]; N] {
        rows(
            &self
                .inner
                .coriolis
                .values(inputs(q, qd, &[], &[], &[], theta)),
        )
    }
}

impl<const N: usize, const P: usize> Gravity<N, P> for Interpreted<N, P> {
    fn gravity(&self, q: &[f64; N], theta: &[f64; P]) -> [f64; N] {
        let at = inputs(q, &[], &[], &[], &[], theta);
        rows::<1, N>(&self.inner.grav.values(at))[0]
    }
}

impl<const N: usize, const P: usize> Regressor<N, P> for Interpreted<N, P> {
    fn regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [[f64; P]; N] {
        rows(
            &self
                .inner
                .regressor
                .values(inputs(q, qd, qdd, &[], &[], &[])),
        )
    }
}

impl<const N: usize, const P: usize> RegressorSl<N, P> for Interpreted<N, P> {
    fn regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [[f64; P]; N] {
        rows(
            &self
                .inner
                .regressor_sl
                .values(inputs(q, qd, &[], v, a, &[])),
        )
    }
}

impl<const N: usize, const P: usize> ForwardDynamics<N, P> for Interpreted<N, P> {
    /// M⁻¹(τ − C q̇ − g) by LDLᵀ, as the generated code solves it.
    fn forward_dynamics(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        theta: &[f64; P],
    ) -> [f64; N] {
        let bias = self.inverse_dynamics(q, qd, &[0.0; N], theta);
        let inv = spd_inverse(&self.mass_matrix(q, theta));
        std::array::from_fn(|i| (0..N).map(|j| inv[i][j] * (tau[j] - bias[j])).sum())
    }
}

impl<const N: usize, const P: usize> Kinematics<N, P> for Interpreted<N, P> {
    fn body_pose(&self, q: &[f64; N], body: usize) -> Option<Pose> {
        self.body_poses(q).get(body).copied()
    }
    fn frame_pose(&self, q: &[f64; N], frame: usize) -> Option<Pose> {
        let Some(body) = frame.checked_sub(self.inner.frames.len()) else {
            let at = inputs(q, &[], &[], &[], &[], &[]);
            return poses(&self.inner.frame_poses.values(at))
                .get(frame)
                .copied();
        };
        self.body_pose(q, body)
    }
    fn body_poses(&self, q: &[f64; N]) -> Vec<Pose> {
        poses(
            &self
                .inner
                .body_poses
                .values(inputs(q, &[], &[], &[], &[], &[])),
        )
    }
}

impl<const N: usize, const P: usize> BaseRegressor<N, P> for Interpreted<N, P> {
    /// The number of base parameters is the description's, known at run time only.
    type BaseRow = Vec<f64>;
    fn base_param_names(&self) -> &'static [&'static str] {
        self.inner.base_names
    }
    fn base_param_formulas(&self) -> &'static [&'static str] {
        self.inner.base_formulas
    }
    fn base_regressor(&self, q: &[f64; N], qd: &[f64; N], qdd: &[f64; N]) -> [Vec<f64>; N] {
        let at = inputs(q, qd, qdd, &[], &[], &[]);
        split_rows(self.inner.base_regressor.values(at))
    }
    fn base_params(&self, theta: &[f64; P]) -> Vec<f64> {
        self.inner
            .base_map
            .iter()
            .map(|row| row.iter().map(|&(j, c)| c * theta[j]).sum())
            .collect()
    }
}

impl<const N: usize, const P: usize> BaseRegressorSl<N, P> for Interpreted<N, P> {
    fn base_regressor_sl(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        v: &[f64; N],
        a: &[f64; N],
    ) -> [Vec<f64>; N] {
        let at = inputs(q, qd, &[], v, a, &[]);
        split_rows(self.inner.base_regressor_sl.values(at))
    }
}

impl<const N: usize, const P: usize> Friction<N, P> for Interpreted<N, P> {
    type FrictionRow = Vec<f64>;
    fn friction_regressor(&self, qd: &[f64; N], qdd: &[f64; N]) -> [Vec<f64>; N] {
        // The model of symdyn_derive::JointDynamics, as the generated code writes it.
        std::array::from_fn(|i| {
            let mut row = vec![0.0; 4 * N];
            row[4 * i..][..4].copy_from_slice(&[qd[i], coulomb_sign(qd[i]), 1.0, qdd[i]]);
            row
        })
    }
}

impl<const N: usize, const P: usize> FrameJacobian<N, P> for Interpreted<N, P> {
    fn frame_jacobian(&self, frame: usize, q: &[f64; N]) -> [[f64; N]; 6] {
        rows(&self.eval_frame_terms(frame, q, &[0.0; N]))
    }
    fn frame_velocity(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6] {
        self.frame_terms(frame, q, qd).1
    }
    fn frame_acceleration_bias(&self, frame: usize, q: &[f64; N], qd: &[f64; N]) -> [f64; 6] {
        self.frame_terms(frame, q, qd).2
    }
    fn frame_terms(
        &self,
        frame: usize,
        q: &[f64; N],
        qd: &[f64; N],
    ) -> ([[f64; N]; 6], [f64; 6], [f64; 6]) {
        let t = self.eval_frame_terms(frame, q, qd);
        (
            rows(&t),
            std::array::from_fn(|k| t[6 * N + k]),
            std::array::from_fn(|k| t[6 * N + 6 + k]),
        )
    }
}

/// A row-major N × B matrix as its N rows.
fn split_rows<const N: usize>(flat: Vec<f64>) -> [Vec<f64>; N] {
    let b = flat.len() / N;
    std::array::from_fn(|i| flat[i * b..(i + 1) * b].to_vec())
}

/// Runs `$body` with `$d` the interpreted robot of `$model` (a `symdyn_derive::Model`) and
/// `$n`, `$p` its joint and parameter counts: `Some(result)` for 1 to 7 joints without mimic
/// joints (one body per joint), `None` otherwise. Each size is compiled code of its own.
#[macro_export]
macro_rules! with_interpreted {
    ($model:expr, $d:ident, $n:ident, $p:ident => $body:expr) => {{
        let model = $model;
        macro_rules! arm {
            ($k:literal, $q:literal) => {{
                #[allow(non_upper_case_globals, dead_code)]
                const $n: usize = $k;
                #[allow(non_upper_case_globals, dead_code)]
                const $p: usize = $q;
                match $crate::dynamics::Interpreted::<$k, $q>::new(model) {
                    Ok($d) => Some(Ok($body)),
                    Err(e) => Some(Err(e)),
                }
            }};
        }
        match (model.dof(), model.param_count()) {
            (1, 10) => arm!(1, 10),
            (2, 20) => arm!(2, 20),
            (3, 30) => arm!(3, 30),
            (4, 40) => arm!(4, 40),
            (5, 50) => arm!(5, 50),
            (6, 60) => arm!(6, 60),
            (7, 70) => arm!(7, 70),
            _ => None,
        }
    }};
}
