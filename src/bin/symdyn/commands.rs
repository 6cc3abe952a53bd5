//! The `identify` and `excite` commands: generic over the robot, printing tables or JSON.

use std::path::{Path, PathBuf};

use anyhow::Context;
use symdyn::dynamics::Dynamics;
use symdyn::identification::{self, data, excite, filter, FrictionModel, Layout, Measurements};
use symdyn::sig4;

// `symdyn identify ROBOT DATA`: its flags (the about is the subcommand's, in main.rs).
#[derive(clap::Args)]
pub struct IdentifyArgs {
    pub robot: String,
    pub data: PathBuf,
    /// Friction columns per joint: none, viscous (fv), coulomb (fv, fc) or full (fv, fc,
    /// offset fo, armature ia).
    #[arg(long, default_value = "full")]
    pub friction: FrictionModel,
    /// Estimate standard parameters with every body physically consistent.
    #[arg(long)]
    pub physical: bool,
    /// Cut-off (Hz) of the zero-phase Butterworth filter used when q̇ and q̈ are estimated.
    #[arg(long, default_value_t = 10.0)]
    pub cutoff: f64,
    /// Other data to report the torque prediction error on.
    #[arg(long)]
    pub validate: Option<PathBuf>,
    /// Folder for prediction.csv and torque_fit.png/svg: measured against predicted torque
    /// (on the validation data when given).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Reads a data file and fills in q̇ and q̈ if it has none.
fn measurements<const N: usize>(
    path: &Path,
    joints: &[&str],
    cutoff: f64,
) -> anyhow::Result<Measurements<N>> {
    let m = Measurements::<N>::read(path, joints)?;
    Ok(filter::estimate_derivatives(&m, cutoff)?)
}

pub fn identify<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    opts: &IdentifyArgs,
) -> anyhow::Result<()> {
    let m = measurements::<N>(&opts.data, robot.joint_names(), opts.cutoff)?;
    let layout = Layout::new(robot, opts.friction);
    let start = std::time::Instant::now();
    let mut id = if opts.physical {
        identification::physical::identify(robot, &layout, &m)?
    } else {
        identification::identify(robot, &layout, &m)?
    };
    let elapsed = start.elapsed();
    let validation = match opts.validate.as_deref() {
        Some(v) => Some(measurements::<N>(v, robot.joint_names(), opts.cutoff)?),
        None => None,
    };
    if let Some(v) = &validation {
        id.validation_rms = Some(identification::prediction_rms(
            robot,
            &layout,
            &id.base_params,
            v,
        ));
    }
    if let Some(out) = opts.out.as_deref() {
        let shown = validation.as_ref().unwrap_or(&m);
        write_fit(robot, &layout, &id.base_params, shown, out)?;
    }
    if opts.json {
        println!("{}", serde_json::to_string(&id)?);
        return Ok(());
    }
    println!(
        "{}: {} parameters from {} samples of {} in {:.2} s; condition number {}",
        robot.name(),
        id.base_params.len(),
        id.samples,
        opts.data.display(),
        elapsed.as_secs_f64(),
        sig4(id.condition_number)
    );
    let width = id
        .base_param_names
        .iter()
        .map(|n| n.len())
        .max()
        .unwrap_or(0);
    for ((n, x), s) in id
        .base_param_names
        .iter()
        .zip(&id.base_params)
        .zip(&id.std_errors)
    {
        println!("  {n:<width$}  {:>11} ± {}", sig4(*x), sig4(*s));
    }
    for g in &id.grouped {
        println!("  grouped: {g}");
    }
    let joints = |v: &[f64]| -> String {
        robot
            .joint_names()
            .iter()
            .zip(v)
            .map(|(j, x)| format!("{j} {}", sig4(*x)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!("rms residual per joint: {}", joints(&id.rms_residual));
    if let Some(v) = &id.validation_rms {
        println!("validation rms per joint: {}", joints(v));
    }
    Ok(())
}

// `symdyn excite ROBOT`: its flags.
#[derive(clap::Args)]
pub struct ExciteArgs {
    pub robot: String,
    /// Folder for trajectory.csv and measurements.csv.
    #[arg(long, default_value = "out/excite")]
    pub out: PathBuf,
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// Base frequency (Hz): the trajectory repeats every 1 / f seconds.
    #[arg(long, default_value_t = 0.1)]
    pub base_frequency: f64,
    /// Sampling rate (Hz) of the written files.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Periods to write.
    #[arg(long, default_value_t = 1.0)]
    pub periods: f64,
    /// Steps of the search.
    #[arg(long, default_value_t = 500)]
    pub iterations: usize,
    /// States per period at which the condition number is evaluated.
    #[arg(long, default_value_t = 100)]
    pub points: usize,
    /// Friction columns included in the condition number (as for identify).
    #[arg(long, default_value = "full")]
    pub friction: FrictionModel,
    /// Standard deviation of the noise on the measured q (rad or m).
    #[arg(long, default_value_t = 0.0)]
    pub noise_q: f64,
    /// Standard deviation of the noise on the measured τ (N·m or N).
    #[arg(long, default_value_t = 0.0)]
    pub noise_tau: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also write the exact qd_ and qdd_ columns into measurements.csv.
    #[arg(long)]
    pub derivatives: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn check_options(o: &ExciteArgs) -> anyhow::Result<()> {
    let positive = [
        ("--base-frequency", o.base_frequency),
        ("--rate", o.rate),
        ("--periods", o.periods),
    ];
    for (flag, x) in positive {
        anyhow::ensure!(x.is_finite() && x > 0.0, "{flag} must be > 0, got {x}");
    }
    for (flag, x) in [("--noise-q", o.noise_q), ("--noise-tau", o.noise_tau)] {
        anyhow::ensure!(x.is_finite() && x >= 0.0, "{flag} must be ≥ 0, got {x}");
    }
    anyhow::ensure!(o.harmonics >= 1, "--harmonics must be at least 1");
    anyhow::ensure!(o.points >= 2, "--points must be at least 2");
    anyhow::ensure!(
        o.periods * o.rate / o.base_frequency <= 1e8,
        "--periods × --rate / --base-frequency asks for more than 1e8 samples"
    );
    Ok(())
}

pub fn excite<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    o: &ExciteArgs,
) -> anyhow::Result<()> {
    check_options(o)?;
    let layout = Layout::new(robot, o.friction);
    let (f, e) = excite::optimise(
        robot,
        &layout,
        o.harmonics,
        o.base_frequency,
        o.points,
        o.iterations,
        o.seed,
    );
    let (t, states, q_meas, tau_meas) = excite::measure(
        robot,
        &f,
        &robot.nominal_params(),
        robot.nominal_friction(),
        o.rate,
        o.periods,
        (o.noise_q, o.noise_tau),
        o.seed.wrapping_add(1),
    );
    std::fs::create_dir_all(&o.out).with_context(|| format!("creating {}", o.out.display()))?;
    let q: Vec<[f64; N]> = states.iter().map(|s| s.0).collect();
    let qd: Vec<[f64; N]> = states.iter().map(|s| s.1).collect();
    let qdd: Vec<[f64; N]> = states.iter().map(|s| s.2).collect();
    let joints = robot.joint_names();
    let traj = o.out.join("trajectory.csv");
    data::write_csv(&traj, joints, &t, &[("q", &q), ("qd", &qd), ("qdd", &qdd)])?;
    let meas = o.out.join("measurements.csv");
    let mut cols: Vec<(&str, &[[f64; N]])> = vec![("q", &q_meas)];
    if o.derivatives {
        cols.extend([("qd", qd.as_slice()), ("qdd", qdd.as_slice())]);
    }
    cols.push(("tau", &tau_meas));
    data::write_csv(&meas, joints, &t, &cols)?;
    if o.json {
        let out = serde_json::json!({
            "robot": robot.name(), "condition_number": e.condition_number,
            "harmonics": e.harmonics, "base_frequency": e.base_frequency,
            "evaluations": e.evaluations, "samples": t.len(), "parameters": layout.len(),
            "trajectory": traj, "measurements": meas,
        });
        println!("{out}");
    } else {
        println!(
            "{}: condition number {} for {} parameters ({} harmonics at {} Hz, {} evaluations); wrote {} and {} ({} samples)",
            robot.name(),
            sig4(e.condition_number),
            layout.len(),
            e.harmonics,
            e.base_frequency,
            e.evaluations,
            traj.display(),
            meas.display(),
            t.len()
        );
    }
    Ok(())
}

/// prediction.csv (t, tau_<joint>, tau_pred_<joint>) and torque_fit.png/svg in `out`.
fn write_fit<D: Dynamics<N, P>, const N: usize, const P: usize>(
    robot: &D,
    layout: &Layout,
    x: &[f64],
    m: &Measurements<N>,
    out: &Path,
) -> anyhow::Result<()> {
    use symdyn::report::plots::{write, Figure, Line, Panel, DESIRED, PALETTE};
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let pred: Vec<[f64; N]> = identification::samples(m)
        .iter()
        .map(|(q, qd, qdd)| layout.predict(robot, x, q, qd, qdd))
        .collect();
    let joints = robot.joint_names();
    data::write_csv(
        &out.join("prediction.csv"),
        joints,
        &m.t,
        &[("tau", &m.tau), ("tau_pred", &pred)],
    )?;
    let panels = (0..N)
        .map(|i| {
            let mut p = Panel::new(joints[i], "t (s)", "τ (N·m or N)");
            let pts = |v: &[[f64; N]]| -> Vec<(f64, f64)> {
                m.t.iter().zip(v).map(|(t, x)| (*t, x[i])).collect()
            };
            p.lines.push(Line {
                label: "measured".into(),
                points: pts(&m.tau),
                color: DESIRED,
                dashed: false,
            });
            p.lines.push(Line {
                label: "predicted".into(),
                points: pts(&pred),
                color: PALETTE[i % PALETTE.len()],
                dashed: true,
            });
            p
        })
        .collect();
    let fig = Figure {
        title: format!(
            "{}: measured and predicted torque ({})",
            robot.name(),
            m.path
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned())
        ),
        panels,
        size: (1000, 220 * N as u32 + 60),
    };
    write(&fig, &out.join("torque_fit")).map_err(|e| anyhow::anyhow!(e))?;
    Ok(())
}
