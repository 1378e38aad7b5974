//! `soft_skin simulate`: offline rigid-body simulation of a URDF, written as CSV.

use super::csv::fmt_f64;
use super::names::{parse_assignments, parse_vec3};
use super::{runtime_error, warn_all, CliError};
use crate::dynamics::spatial::Vec3;
use crate::dynamics::{Inputs, Integrator, State};
use crate::model::{load_urdf, BaseMode, LoadOptions, Model, PackagePaths};
use crate::sim::adaptive::Tolerance;
use crate::sim::{self, RunConfig, RunError};
use anyhow::{bail, Context};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// The robot's URDF (or give a --scene).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "scene",
        conflicts_with = "scene"
    )]
    pub urdf: Option<PathBuf>,
    /// A scene file (bodies, obstacles, step): runs the collision + skeleton loop.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// With --scene: write a JSON summary (steps, contacts, energies, momentum, bodies).
    #[arg(long, value_name = "OUT.json")]
    pub summary: Option<PathBuf>,
    /// Fix the URDF's root link to the world (the default, unless the URDF has a floating joint).
    #[arg(long, conflicts_with = "floating_base")]
    pub fixed_base: bool,
    /// Give the root link 6 DOF (position + unit quaternion; twist in the base frame).
    #[arg(long)]
    pub floating_base: bool,
    /// Refuse a URDF that is otherwise repaired with a warning (an inertia tensor that is not
    /// positive semi-definite, a massless link on a movable joint).
    #[arg(long)]
    pub strict: bool,
    /// rk4 (4th-order Runge-Kutta, Munthe-Kaas on the base orientation) or euler (semi-implicit).
    #[arg(long, default_value = "rk4", value_name = "rk4|euler")]
    pub integrator: Integrator,
    /// Step size, s.
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub dt: f64,
    /// Simulated time, s (default 1, or the scene's `duration`).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// One CSV row every this many seconds (a multiple of --dt).
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub output_every: f64,
    /// Initial configuration, NAME=VAL,... (names as the CSV's q_ columns without the prefix).
    #[arg(long, value_name = "NAME=VAL,...", allow_hyphen_values = true)]
    pub q0: Vec<String>,
    /// Initial velocity, NAME=VAL,... (names as the CSV's v_ columns without the prefix).
    #[arg(long, value_name = "NAME=VAL,...", allow_hyphen_values = true)]
    pub v0: Vec<String>,
    /// Constant joint torques/forces, NAME=VAL,... (N·m or N; base: force then torque, base frame).
    #[arg(long, value_name = "NAME=VAL,...", allow_hyphen_values = true)]
    pub torque: Vec<String>,
    /// Gravity in the world frame, m/s².
    #[arg(
        long,
        default_value = "0,0,-9.81",
        value_name = "X,Y,Z",
        allow_hyphen_values = true
    )]
    pub gravity: String,
    /// Add the gravity torques g(q) to the commanded torques (at every integrator stage).
    #[arg(long)]
    pub gravity_compensation: bool,
    /// Ignore the URDF's <dynamics damping friction>.
    #[arg(long)]
    pub no_joint_damping: bool,
    /// Take every --dt step whole (the reference comparisons do). By default each step is
    /// covered by substeps sized by the integrator's embedded error estimate (--tolerance),
    /// so that fast motion shortens the step instead of diverging; slow motion runs at --dt.
    #[arg(long, conflicts_with = "scene")]
    pub fixed_step: bool,
    /// The adaptive step's tolerance per substep: positions within it (rad or m), velocities
    /// within it times (1 + |v|) (rad/s or m/s).
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "TOL",
        allow_hyphen_values = true,
        conflicts_with_all = ["fixed_step", "scene"]
    )]
    pub tolerance: f64,
    /// Let joints pass their URDF limits (by default they stop there, as a scene body's do);
    /// for comparisons with references that ignore limits.
    #[arg(long)]
    pub no_joint_limits: bool,
    /// Directory searched for package:// URIs (repeatable; ROS_PACKAGE_PATH is searched after).
    #[arg(long, value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Where to write the trajectory.
    #[arg(long, value_name = "OUT.csv", required_unless_present_any = ["scene", "record"])]
    pub csv: Option<PathBuf>,
    /// Record the run's outputs (/clock, /joint_states, /tf, /contacts, /contact_wrenches) to
    /// an MCAP file in rosbag2's layout, logged at sim time (with --scene).
    #[arg(long, value_name = "OUT.mcap", requires = "scene")]
    pub record: Option<PathBuf>,
    /// Record every this many seconds of sim time (a multiple of --output-every; 100 Hz, the
    /// node's publish_rate_hz).
    #[arg(long, default_value_t = 0.01, value_name = "S")]
    pub record_every: f64,
}

/// A model and its initial state and inputs, from the command line.
pub struct Setup {
    pub model: Model,
    pub state: State,
    pub inputs: Inputs,
}

pub fn load_model(
    urdf: &std::path::Path,
    fixed: bool,
    floating: bool,
    package_path: &[PathBuf],
    strict: bool,
) -> Result<Model, CliError> {
    let opts = LoadOptions {
        base: if floating {
            BaseMode::Floating
        } else if fixed {
            BaseMode::Fixed
        } else {
            BaseMode::Auto
        },
        package_paths: PackagePaths::new(package_path),
        strict,
    };
    let loaded = load_urdf(urdf, &opts)?;
    warn_all(&loaded.warnings);
    Ok(loaded.model)
}

fn setup(a: &SimulateArgs) -> Result<Setup, CliError> {
    let urdf = a
        .urdf
        .as_deref()
        .expect("clap requires --urdf without --scene");
    let mut model = load_model(
        urdf,
        a.fixed_base,
        a.floating_base,
        &a.package_path,
        a.strict,
    )?;
    model.gravity = Vec3::from(parse_vec3("--gravity", &a.gravity)?);
    model.joint_damping = !a.no_joint_damping;
    let mut state = State::new(&model);
    for (i, x) in parse_assignments("--q0", &a.q0, &model.q_names())? {
        state.q[i] = x;
    }
    if model.floating_base() {
        let n = state.q.rows(3, 4).norm();
        if !(n > 1e-9) {
            return Err(anyhow::anyhow!(
                "--q0: the base quaternion (base_qx, base_qy, base_qz, base_qw) is zero"
            )
            .into());
        }
        let unit = state.q.rows(3, 4) / n;
        state.q.rows_mut(3, 4).copy_from(&unit);
    }
    for (i, x) in parse_assignments("--v0", &a.v0, &model.v_names())? {
        state.v[i] = x;
    }
    let mut inputs = Inputs::new(&model);
    for (i, x) in parse_assignments("--torque", &a.torque, &model.v_names())? {
        inputs.tau[i] = x;
    }
    Ok(Setup {
        model,
        state,
        inputs,
    })
}

fn check_times(a: &SimulateArgs) -> anyhow::Result<(u64, u64)> {
    if !(a.dt > 0.0) || !a.dt.is_finite() {
        bail!("--dt must be a positive number of seconds, got {}", a.dt);
    }
    if !(a.tolerance > 0.0) || !a.tolerance.is_finite() {
        bail!("--tolerance must be a positive number, got {}", a.tolerance);
    }
    let duration = a.duration.unwrap_or(1.0);
    if !(duration >= 0.0) || !duration.is_finite() {
        bail!("--duration must be ≥ 0 s, got {duration}");
    }
    if !(a.output_every > 0.0) || !a.output_every.is_finite() {
        bail!(
            "--output-every must be a positive number of seconds, got {}",
            a.output_every
        );
    }
    let every = (a.output_every / a.dt).round();
    if every < 1.0 || (every * a.dt - a.output_every).abs() > 1e-9 * a.output_every {
        bail!(
            "--output-every {} s is not a whole multiple of --dt {} s",
            a.output_every,
            a.dt
        );
    }
    let steps = (duration / a.dt - 1e-9).ceil().max(0.0);
    if steps > 1e12 {
        bail!("--duration / --dt = {steps:e} steps: too many");
    }
    Ok((steps as u64, every as u64))
}

/// `simulate --urdf` (`simulate --scene` is [`super::scene_run`]).
pub fn run(a: SimulateArgs) -> Result<(), CliError> {
    let (steps, every) = check_times(&a)?;
    let csv = a.csv.clone().expect("clap requires --csv without --scene");
    let Setup {
        model,
        mut state,
        inputs,
    } = setup(&a)?;
    let file =
        std::fs::File::create(&csv).with_context(|| format!("cannot create {}", csv.display()))?;
    let mut out = std::io::BufWriter::new(file);
    writeln!(out, "{}", csv_header(&model).join(","))?;
    let mut buf = ryu::Buffer::new();
    let cfg = RunConfig {
        integrator: a.integrator,
        dt: a.dt,
        steps,
        output_every: every,
        gravity_compensation: a.gravity_compensation,
        joint_limits: !a.no_joint_limits,
        adaptive: (!a.fixed_step).then_some(Tolerance {
            rtol: a.tolerance,
            atol: a.tolerance,
        }),
    };
    let started = std::time::Instant::now();
    let result = sim::run(&model, &mut state, &inputs, &cfg, |state, e| {
        write!(out, "{}", fmt_f64(state.t, &mut buf))?;
        for x in state.q.iter().chain(state.v.iter()) {
            write!(out, ",{}", fmt_f64(*x, &mut buf))?;
        }
        for x in [e.kinetic, e.potential, e.mechanical()] {
            write!(out, ",{}", fmt_f64(x, &mut buf))?;
        }
        writeln!(out)?;
        Ok(())
    });
    out.flush()?;
    let summary = match result {
        Ok(summary) => summary,
        Err(RunError::Diverged { t, rows }) => {
            return Err(runtime_error(anyhow::anyhow!(
                "the state diverged (NaN or infinity) at t = {t} s; the {rows} rows before it \
                 are in {} (try a smaller --dt or --integrator rk4)",
                csv.display()
            )))
        }
        Err(RunError::Output(e)) => return Err(anyhow::anyhow!(e).into()),
    };
    let wall = started.elapsed().as_secs_f64();
    let simulated = steps as f64 * a.dt;
    let stepping = if a.fixed_step {
        "fixed".to_string()
    } else {
        format!(
            "adaptive: {} substeps ({} retried), shortest {:e} s",
            summary.substeps, summary.retried, summary.shortest_substep
        )
    };
    println!(
        "wrote {} rows to {} ({simulated} s simulated, dt = {} s, {:?}, {stepping}; {wall:.3} s \
         wall, real-time factor {:.1})",
        summary.rows,
        csv.display(),
        a.dt,
        a.integrator,
        simulated / wall.max(1e-9)
    );
    Ok(())
}

/// `t, q_…, v_…, kinetic_energy, potential_energy, mechanical_energy`.
pub fn csv_header(model: &Model) -> Vec<String> {
    let mut header = vec!["t".to_string()];
    header.extend(model.q_names().iter().map(|n| format!("q_{n}")));
    header.extend(model.v_names().iter().map(|n| format!("v_{n}")));
    header.extend(["kinetic_energy", "potential_energy", "mechanical_energy"].map(String::from));
    header
}
