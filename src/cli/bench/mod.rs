//! `soft_skin bench …`: benchmarks that print their figures, one file per bench (thread CPU
//! time, medians of repeats).

use super::bundled;
use super::simulate::load_model;
use super::{thread_cpu_s, CliError};
use crate::dynamics::aba::aba;
use crate::dynamics::crba::crba;
use crate::dynamics::rnea::rnea;
use crate::dynamics::{Inputs, Integrator, Scratch, State, Stepper};
use crate::flesh::coating::CoatingFile;
use crate::model::{JointMotion, Model};
use crate::sim::scene::{BodySpec, ObstacleKind, ObstacleSpec, SceneFile};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use nalgebra::DVector;
use rand::{RngExt, SeedableRng};
use std::hint::black_box;
use std::path::{Path, PathBuf};

mod dynamics;
mod grasp;
mod lod;
mod outputs;
mod robots;
mod scaling;
mod slope;
mod step;

pub use dynamics::{random_state, read_pin_state, DynamicsArgs, FleshArgs};
pub use grasp::GraspArgs;
pub use lod::LodArgs;
pub use outputs::OutputsArgs;
pub use robots::{robot_row, RobotRow, RobotsArgs};
pub use scaling::{loglog_slope, ScalingArgs};
pub use slope::SlopeArgs;
pub use step::StepArgs;

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// ABA, RNEA, CRBA and RK4-step cost on one robot.
    Dynamics(DynamicsArgs),
    /// Error against reference trajectories (Pinocchio) per integrator and step size.
    Accuracy(super::accuracy::AccuracyArgs),
    /// Flesh: free update per cylinder, skin tessellation and coating time of one robot.
    Flesh(FleshArgs),
    /// The full collision + skeleton step of a scene, and each of its stages.
    Step(StepArgs),
    /// Time per step against the sample count (100 → 100 000) and the obstacle count
    /// (1 → 1 000), with the fitted exponents.
    Scaling(ScalingArgs),
    /// ROS 2 loopback latency: torque command → the first joint state showing it, with the
    /// node at 1 kHz (median, p99), and whether the node held its physics rate.
    Latency(super::latency::LatencyArgs),
    /// What publishing and recording cost: size and build time of one /skin message, of one
    /// set of 100 Hz outputs, and the recording's overhead per physics step.
    Outputs(OutputsArgs),
    /// Level of detail on against off on one scene: CPU per step, the speed-up, and how far
    /// the joint trajectories and contact forces of the two runs differ.
    Lod(LodArgs),
    /// Every URDF under a directory loaded, coated and simulated at the defaults: per robot
    /// its warnings, DOF, samples, rest intersections, coating ms and skeleton step µs.
    Robots(RobotsArgs),
    /// Sticking friction: coated boxes on planes tilted below their friction angle (how far
    /// each moves over 2 s) and above it (its acceleration against g (sin θ − μ cos θ)).
    Slope(SlopeArgs),
    /// A grasp scene to its end (the bundled Panda grasp by default): the held object's rise,
    /// its slip against the hand over the hold, the steps and CPU; `--frictionless` the control.
    Grasp(GraspArgs),
}

pub fn run(cmd: BenchCommand) -> Result<(), CliError> {
    match cmd {
        BenchCommand::Dynamics(a) => dynamics::dynamics(a),
        BenchCommand::Accuracy(a) => super::accuracy::run(a),
        BenchCommand::Flesh(a) => dynamics::flesh(a),
        BenchCommand::Step(a) => step::step(a),
        BenchCommand::Scaling(a) => scaling::scaling(a),
        BenchCommand::Latency(a) => super::latency::latency(a),
        BenchCommand::Outputs(a) => outputs::outputs(a),
        BenchCommand::Lod(a) => lod::lod(a),
        BenchCommand::Robots(a) => robots::robots(a),
        BenchCommand::Slope(a) => slope::slope(a),
        BenchCommand::Grasp(a) => grasp::grasp(a),
    }
}

/// CPU time of the whole process, every thread, s.
fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Median ns per call of `f` over `repeats` runs of `calls` calls (after calls/10 warm-up).
pub fn time_ns(calls: u64, repeats: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..calls / 10 {
        f();
    }
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let t0 = thread_cpu_s();
            for _ in 0..calls {
                f();
            }
            (thread_cpu_s() - t0) * 1e9 / calls as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// The scene's world, stepped through `warmup` s of simulated time (its warnings printed).
fn warmed_up(scene: &Path, warmup: f64) -> Result<crate::sim::world::World, CliError> {
    let mut world = crate::sim::world::World::from_scene(scene)?;
    super::warn_all(&world.warnings);
    while world.t < warmup - 1e-12 {
        world.step().map_err(|e| super::runtime_error(e.into()))?;
    }
    Ok(world)
}
