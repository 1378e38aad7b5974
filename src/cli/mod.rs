//! The `soft_skin` command line: thin shells over the library.
//!
//! Exit status: 0 on success, 2 for bad input (arguments, URDF, names, values), 1 when a run
//! fails on its own (e.g. the state diverged).

mod accuracy;
pub mod bench;
pub mod bundled;
pub mod chart;
pub(crate) mod chart_peers;
pub mod coat;
mod compare;
pub mod csv;
mod demo;
mod latency;
mod names;
mod node;
mod plot;
mod replay;
mod scene_run;
mod simulate;
mod stability;
mod stability_joints;
mod stability_tunnel;

pub use compare::{compare_csv, compare_tables, Comparison};

use clap::{Parser, Subcommand};

/// A failure with the exit status it maps to.
#[derive(Debug)]
pub struct CliError {
    pub status: i32,
    pub error: anyhow::Error,
}

impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError {
            status: 2,
            error: e.into(),
        }
    }
}

/// A run that failed by itself, not because of its input.
pub fn runtime_error(e: anyhow::Error) -> CliError {
    CliError {
        status: 1,
        error: e,
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "soft_skin",
    version,
    about = "Robots with a rigid skeleton coated in deformable flesh, simulated for ROS 2",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job on bundled defaults: the node with the coated Panda pushing obstacles,
    /// topics live, recorded to demo.mcap.
    Demo(demo::DemoArgs),
    /// Simulate a URDF's rigid-body dynamics offline and write a CSV trajectory.
    Simulate(simulate::SimulateArgs),
    /// Coat a URDF's links with deformable flesh and report (or write the skin mesh).
    Coat(coat::CoatArgs),
    /// Benchmarks that print their figures.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Speed against accuracy: sweep integrators and steps (skeleton, flesh) and chart error
    /// against cost, with the Pareto front and the defaults (CSV + SVG).
    Chart(chart::ChartArgs),
    /// Where methods fail: a map over flesh stiffness × step × impact speed of bounded runs
    /// and blow-ups (energy growth, NaN, tunnelling) per integration method (CSV + heat map).
    Stability(stability::StabilityArgs),
    /// Compare a trajectory CSV with a reference CSV (max error per column group).
    Compare(compare::CompareArgs),
    /// Run the simulation as a ROS 2 node: torque commands in, joint states, transforms and
    /// contacts out (ros2-client over RustDDS; no ROS installation needed).
    Node(node::NodeArgs),
    /// Replay the torque commands of an MCAP recording through the simulation, offline and
    /// deterministically, into another MCAP recording.
    Replay(replay::ReplayArgs),
}

/// The library's messages on stderr: warnings as `warning: …`, notes as they are, the energy
/// rule's debug lines with SOFT_SKIN_DEBUG set. Only soft_skin's own (not its DDS stack's).
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.target().starts_with("soft_skin") && m.level() <= log::max_level()
    }
    fn log(&self, r: &log::Record) {
        if !self.enabled(r.metadata()) {
            return;
        }
        match r.level() {
            log::Level::Error | log::Level::Warn => eprintln!("warning: {}", r.args()),
            _ => eprintln!("{}", r.args()),
        }
    }
    fn flush(&self) {}
}

static LOG: StderrLog = StderrLog;

/// Parses arguments, runs, prints errors; returns the process exit status.
pub fn main() -> i32 {
    if log::set_logger(&LOG).is_ok() {
        log::set_max_level(if std::env::var_os("SOFT_SKIN_DEBUG").is_some() {
            log::LevelFilter::Debug
        } else {
            log::LevelFilter::Info
        });
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    let result = match cli.command {
        Command::Simulate(a) => match a.scene.clone() {
            Some(scene) => scene_run::run(&scene, &a),
            None => simulate::run(a),
        },
        Command::Bench(b) => bench::run(b),
        Command::Coat(a) => coat::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Node(a) => node::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Chart(a) => chart::run(a),
        Command::Stability(a) => stability::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {:#}", e.error);
            e.status
        }
    }
}

/// The world of `--scene FILE`, or of `--urdf FILE` alone: one fixed-base robot named
/// "robot", coated, 1 ms steps, no obstacles (clap makes sure one of the two is given).
pub(crate) fn world_from(
    scene: Option<&std::path::Path>,
    urdf: Option<&std::path::Path>,
) -> Result<crate::sim::world::World, CliError> {
    use crate::sim::scene::{BodySpec, SceneFile};
    use crate::sim::world::World;
    use anyhow::Context;
    match (scene, urdf) {
        (Some(s), _) => Ok(World::from_scene(s)?),
        (None, Some(u)) => {
            let urdf =
                std::fs::canonicalize(u).with_context(|| format!("cannot read {}", u.display()))?;
            let scene = SceneFile {
                bodies: vec![BodySpec::new("robot", urdf)],
                ..SceneFile::default()
            };
            Ok(World::new(&scene)?)
        }
        (None, None) => Err(anyhow::anyhow!("give --scene FILE or --urdf FILE").into()),
    }
}

/// This thread's CPU time, s (the pipeline's own clock).
pub(crate) fn thread_cpu_s() -> f64 {
    crate::sim::world::thread_cpu_ns() as f64 * 1e-9
}

/// Print warnings the way every subcommand does.
pub(crate) fn warn_all(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}
