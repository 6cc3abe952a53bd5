//! Building what a scenario describes for a robot: its gains checked against the robot's sizes,
//! the plant's setup and the controllers.

use super::schema::{default_smoothing, default_tool};
use super::*;
use crate::control::{
    Actc, ActcCraig, Adapt, AdaptationSign, Controller, Ctc, Projection, SlotineLi,
};
use crate::dynamics::{Dynamics, TaskSpace};
use crate::simulation::{Payload, PlantFriction, Realism, Setup};

impl Scenario {
    fn gain<const K: usize>(&self, field: &str, g: &Gain, what: &str) -> Result<[f64; K]> {
        let v = match g {
            Gain::Scalar(x) => [*x; K],
            Gain::Diagonal(v) if v.len() == K => std::array::from_fn(|i| v[i]),
            Gain::Diagonal(v) => {
                return Err(self.err(
                    field,
                    format!("has {} entries; the robot has {K} {what}", v.len()),
                ));
            }
        };
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(field, "has a non-finite entry"));
        }
        Ok(v)
    }

    pub(crate) fn positive<const K: usize>(
        &self,
        field: &str,
        g: &Gain,
        what: &str,
    ) -> Result<[f64; K]> {
        let v = self.gain::<K>(field, g, what)?;
        if v.iter().any(|x| *x <= 0.0) {
            return Err(self.err(field, format!("gains must be positive, got {v:?}")));
        }
        Ok(v)
    }

    fn projection<const P: usize>(
        &self,
        field: &str,
        p: &Option<ProjectionSpec>,
    ) -> Result<Projection<P>> {
        let Some(p) = p else {
            return Ok(Projection::default());
        };
        Ok(Projection {
            physical: p.physical,
            lower: p
                .lower
                .as_ref()
                .map(|g| self.gain::<P>(&format!("{field}.lower"), g, "parameters"))
                .transpose()?,
            upper: p
                .upper
                .as_ref()
                .map(|g| self.gain::<P>(&format!("{field}.upper"), g, "parameters"))
                .transpose()?,
        })
    }

    /// Checks and sets the robust modifications of the law at `field`.
    fn robust(
        &self,
        field: &str,
        sigma: f64,
        dead_zone: f64,
        robust: &mut crate::control::Robust,
    ) -> Result<()> {
        for (name, x) in [("sigma", sigma), ("dead_zone", dead_zone)] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(self.err(&format!("{field}.{name}"), format!("must be ≥ 0, got {x}")));
            }
        }
        robust.sigma = sigma;
        robust.dead_zone = dead_zone;
        Ok(())
    }

    /// Γ of the adaptive law at `field`: for θ (standard) P values and no β gains; for β the
    /// standard slot unused (ones) and one gain per base parameter.
    #[allow(clippy::type_complexity)]
    fn adaptive_gamma<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        field: &str,
        g: &Gain,
        adapt: Adapt,
        projection: &Option<ProjectionSpec>,
    ) -> Result<([f64; P], Option<Vec<f64>>)> {
        let gamma = format!("{field}.gamma");
        Ok(match adapt {
            Adapt::Standard => (self.positive(&gamma, g, "parameters")?, None),
            Adapt::Base => (
                [1.0; P],
                Some(self.base_gamma(robot, &gamma, g, projection)?),
            ),
        })
    }

    /// Γ of an adaptive law adapting β: one number, or one per base parameter.
    fn base_gamma<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        field: &str,
        g: &Gain,
        projection: &Option<ProjectionSpec>,
    ) -> Result<Vec<f64>> {
        if projection.is_some() {
            return Err(self.err(
                &field.replace(".gamma", ".projection"),
                "adapt = \"base\" has no projection: β has no bounds or physical-consistency constraint of its own",
            ));
        }
        let b = robot.base_param_names().len();
        let v = match g {
            Gain::Scalar(x) => vec![*x; b],
            Gain::Diagonal(v) if v.len() == b => v.clone(),
            Gain::Diagonal(v) => {
                return Err(self.err(
                    field,
                    format!(
                        "has {} entries; with adapt = \"base\" the robot has {b} base parameters",
                        v.len()
                    ),
                ))
            }
        };
        if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(self.err(field, format!("gains must be positive, got {v:?}")));
        }
        Ok(v)
    }

    /// The plant's friction φ (4 per joint), if the scenario has a `[friction]` table.
    pub fn plant_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Option<Vec<f64>>> {
        let Some(f) = &self.friction else {
            return Ok(None);
        };
        let mut phi = robot.nominal_friction().to_vec();
        let fields = [
            ("viscous", &f.viscous, false),
            ("coulomb", &f.coulomb, false),
            ("offset", &f.offset, true),
            ("armature", &f.armature, false),
        ];
        for (k, (name, g, signed)) in fields.into_iter().enumerate() {
            let Some(g) = g else { continue };
            let field = format!("friction.{name}");
            let v = self.gain::<N>(&field, g, "joints")?;
            if !signed && v.iter().any(|x| *x < 0.0) {
                return Err(self.err(&field, format!("must be ≥ 0, got {v:?}")));
            }
            for i in 0..N {
                phi[4 * i + k] = v[i];
            }
        }
        Ok(Some(phi))
    }

    /// The plant's sensors and actuators from `[plant]`.
    fn realism<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Realism> {
        let p = &self.plant;
        for (name, x) in [
            ("noise_q", p.noise_q),
            ("noise_qd", p.noise_qd),
            ("resolution", p.resolution),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(self.err(&format!("plant.{name}"), format!("must be ≥ 0, got {x}")));
            }
        }
        if p.delay > 1000 {
            return Err(self.err(
                "plant.delay",
                format!(
                    "{} steps is not a delay this simulation models (at most 1000)",
                    p.delay
                ),
            ));
        }
        let effort = match (&p.effort, p.saturation) {
            (Some(g), _) => self.positive::<N>("plant.effort", g, "joints")?.to_vec(),
            (None, true) => {
                let limits = robot.limits();
                if let Some(i) = limits.iter().position(|l| !l.effort.is_finite()) {
                    return Err(self.err(
                        "plant.saturation",
                        format!(
                            "`{}` gives no effort limit for joint `{}`: give `effort` in [plant]",
                            robot.name(),
                            robot.joint_names()[i]
                        ),
                    ));
                }
                limits.iter().map(|l| l.effort).collect()
            }
            (None, false) => Vec::new(),
        };
        Ok(Realism {
            noise_q: p.noise_q,
            noise_qd: p.noise_qd,
            resolution: p.resolution,
            effort,
            delay: p.delay,
            seed: p.seed,
        })
    }

    /// The controllers' model of friction: the plant's when `[friction] model = true`.
    fn model_friction<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Option<Vec<f64>>> {
        match &self.friction {
            Some(f) if f.model => self.plant_friction(robot),
            _ => Ok(None),
        }
    }

    /// The simulation setup for `robot`.
    pub fn setup<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Setup<N>> {
        if self.trajectory.len() != N {
            return Err(self.err(
                "trajectory",
                format!(
                    "has {} joints; `{}` has {N}",
                    self.trajectory.len(),
                    robot.name()
                ),
            ));
        }
        let frame = |field: &str, name: &str| {
            robot.frame_index(name).ok_or_else(|| {
                let names: Vec<&str> = robot.frames().iter().map(|f| f.name).collect();
                self.err(
                    field,
                    format!(
                        "`{}` has no frame `{name}`; its frames are [{}]",
                        robot.name(),
                        names.join(", ")
                    ),
                )
            })
        };
        let payloads = self
            .payload
            .iter()
            .enumerate()
            .map(|(i, p)| {
                Ok(Payload {
                    time: p.time,
                    mass: p.mass,
                    frame: frame(&format!("payload[{i}].frame"), &p.frame)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let tool_frame = if robot.frames().is_empty() && self.tool == default_tool() {
            None
        } else {
            Some(frame("tool", &self.tool)?)
        };
        let initial = self.initial_state::<N>()?;
        Ok(Setup {
            duration: self.duration,
            dt: self.dt,
            integrator: self.integrator,
            trajectory: std::array::from_fn(|i| self.trajectory[i].clone()),
            payloads,
            initial,
            max_position: self.bounds.max_position,
            max_velocity: self.bounds.max_velocity,
            tool_frame,
            friction: self.friction_setup(robot)?,
            realism: self.realism(robot)?,
        })
    }

    /// `[initial]`: the plant's initial (q, q̇), if given (q̇ defaults to zero).
    fn initial_state<const N: usize>(&self) -> Result<Option<([f64; N], [f64; N])>> {
        let Some(i) = &self.initial else {
            return Ok(None);
        };
        let q = self.gain::<N>("initial.q", &Gain::Diagonal(i.q.clone()), "joints")?;
        let qd = match &i.qd {
            Some(v) => self.gain::<N>("initial.qd", &Gain::Diagonal(v.clone()), "joints")?,
            None => [0.0; N],
        };
        Ok(Some((q, qd)))
    }

    /// The plant's friction with its Coulomb smoothing, if the scenario has a `[friction]` table.
    fn friction_setup<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
    ) -> Result<Option<PlantFriction>> {
        let Some(phi) = self.plant_friction(robot)? else {
            return Ok(None);
        };
        let smoothing = self
            .friction
            .as_ref()
            .map_or(default_smoothing(), |f| f.smoothing);
        if !(smoothing > 0.0 && smoothing.is_finite()) {
            return Err(self.err(
                "friction.smoothing",
                format!("must be > 0, got {smoothing}"),
            ));
        }
        Ok(Some(PlantFriction { phi, smoothing }))
    }

    /// The controllers to run: `only` if given, else every one the scenario configures (the
    /// paper-sign ACTC only on request).
    pub fn controllers<D: TaskSpace<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        only: Option<ControllerKind>,
    ) -> Result<Vec<Box<dyn Controller<N, P>>>> {
        let wanted = match only {
            Some(k) => vec![k],
            None => self.configured_controllers(),
        };
        if wanted.is_empty() {
            return Err(self.err("controllers", "no controller configured: add [controllers.ctc], [controllers.actc], [controllers.actc_craig], [controllers.slotine_li], [task.osc] or [task.adaptive]"));
        }
        let friction = self.model_friction(robot)?;
        let mut out: Vec<Box<dyn Controller<N, P>>> = Vec::new();
        for kind in wanted {
            match kind {
                ControllerKind::Osc => out.extend(self.task_controllers(robot, Some("osc"))?),
                ControllerKind::AdaptiveOsc => {
                    out.extend(self.task_controllers(robot, Some("adaptive"))?)
                }
                ControllerKind::Ctc => out.push(Box::new(self.ctc(robot, &friction)?)),
                ControllerKind::Actc | ControllerKind::ActcPaperSign => {
                    out.push(Box::new(self.actc(robot, kind, &friction)?))
                }
                ControllerKind::ActcCraig => out.push(Box::new(self.actc_craig(robot, &friction)?)),
                ControllerKind::SlotineLi => out.push(Box::new(self.slotine_li(robot, &friction)?)),
            }
        }
        Ok(out)
    }

    /// Every controller the scenario has a table for, in the order they are run.
    fn configured_controllers(&self) -> Vec<ControllerKind> {
        let c = &self.controllers;
        let task = self.task.as_ref();
        [
            c.ctc.as_ref().map(|_| ControllerKind::Ctc),
            c.actc.as_ref().map(|_| ControllerKind::Actc),
            c.actc_craig.as_ref().map(|_| ControllerKind::ActcCraig),
            c.slotine_li.as_ref().map(|_| ControllerKind::SlotineLi),
            task.and_then(|t| t.osc.as_ref())
                .map(|_| ControllerKind::Osc),
            task.and_then(|t| t.adaptive.as_ref())
                .map(|_| ControllerKind::AdaptiveOsc),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// `[controllers.ctc]`.
    fn ctc<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        friction: &Option<Vec<f64>>,
    ) -> Result<Ctc<D, N, P>> {
        let s = self.controllers.ctc.as_ref();
        let s = s.ok_or_else(|| self.err("controllers.ctc", "not configured"))?;
        let mut ctc = Ctc::new(
            robot.clone(),
            self.positive("controllers.ctc.kp", &s.kp, "joints")?,
            self.positive("controllers.ctc.kd", &s.kd, "joints")?,
            robot.nominal_params(),
        );
        ctc.friction = friction.clone();
        Ok(ctc)
    }

    /// `[controllers.actc]`, with the corrected sign or (`ActcPaperSign`) the paper's.
    fn actc<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        kind: ControllerKind,
        friction: &Option<Vec<f64>>,
    ) -> Result<Actc<D, N, P>> {
        let f = "controllers.actc";
        let s = self.controllers.actc.as_ref();
        let s = s.ok_or_else(|| self.err(f, "not configured"))?;
        let nominal = robot.nominal_params();
        let (gamma, base) = self.adaptive_gamma(robot, f, &s.gamma, s.adapt, &s.projection)?;
        let mut a = Actc::new(
            robot.clone(),
            self.positive("controllers.actc.kp", &s.kp, "joints")?,
            self.positive("controllers.actc.kd", &s.kd, "joints")?,
            self.positive("controllers.actc.lambda", &s.lambda, "joints")?,
            gamma,
            nominal,
        );
        if let Some(g) = base {
            a = a.adapting_base(g, &nominal);
        }
        a.adaptation.projection = self.projection("controllers.actc.projection", &s.projection)?;
        self.robust(f, s.sigma, s.dead_zone, &mut a.adaptation.robust)?;
        if kind == ControllerKind::ActcPaperSign {
            a.sign = AdaptationSign::Paper;
        }
        a.friction = friction.clone();
        Ok(a)
    }

    /// `[controllers.actc_craig]`.
    fn actc_craig<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        friction: &Option<Vec<f64>>,
    ) -> Result<ActcCraig<D, N, P>> {
        let f = "controllers.actc_craig";
        let s = self.controllers.actc_craig.as_ref();
        let s = s.ok_or_else(|| self.err(f, "not configured"))?;
        let nominal = robot.nominal_params();
        let kp = self.positive(&format!("{f}.kp"), &s.kp, "joints")?;
        let kd = self.positive(&format!("{f}.kd"), &s.kd, "joints")?;
        let lambda = self.positive(&format!("{f}.lambda"), &s.lambda, "joints")?;
        let mut gamma: [f64; P] = self.positive(&format!("{f}.gamma"), &s.gamma, "parameters")?;
        if s.relative_gamma {
            for (g, t) in gamma.iter_mut().zip(&nominal) {
                *g *= (t.abs() + 1e-3).powi(2);
            }
        }
        let mut a = ActcCraig::new(robot.clone(), kp, kd, lambda, gamma, nominal);
        a.adaptation.projection = self.projection(&format!("{f}.projection"), &s.projection)?;
        self.robust(f, s.sigma, s.dead_zone, &mut a.adaptation.robust)?;
        a.friction = friction.clone();
        Ok(a)
    }

    /// `[controllers.slotine_li]`.
    fn slotine_li<D: Dynamics<N, P>, const N: usize, const P: usize>(
        &self,
        robot: &D,
        friction: &Option<Vec<f64>>,
    ) -> Result<SlotineLi<D, N, P>> {
        let f = "controllers.slotine_li";
        let s = self.controllers.slotine_li.as_ref();
        let s = s.ok_or_else(|| self.err(f, "not configured"))?;
        let nominal = robot.nominal_params();
        let (gamma, base) = self.adaptive_gamma(robot, f, &s.gamma, s.adapt, &s.projection)?;
        let mut sl = SlotineLi::new(
            robot.clone(),
            self.positive("controllers.slotine_li.lambda", &s.lambda, "joints")?,
            self.positive("controllers.slotine_li.kd", &s.kd, "joints")?,
            gamma,
            nominal,
        );
        if let Some(g) = base {
            sl = sl.adapting_base(g, &nominal);
        }
        sl.adaptation.projection =
            self.projection("controllers.slotine_li.projection", &s.projection)?;
        sl.friction = friction.clone();
        self.robust(f, s.sigma, s.dead_zone, &mut sl.adaptation.robust)?;
        Ok(sl)
    }
}
