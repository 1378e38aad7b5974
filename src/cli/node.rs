//! `soft_skin node`: the simulation as a ROS 2 node — a thin shell over
//! [`SimNode`](crate::ros::node::SimNode): arguments, the signal handlers, the log printed to
//! stderr, the summary to stdout.

use super::{runtime_error, warn_all, CliError};
use crate::ros::node::{parse_ros_args, NodeError, NodeOptions, SimNode};
use anyhow::anyhow;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Args, Debug)]
pub struct NodeArgs {
    /// The scene to simulate.
    #[arg(long, value_name = "FILE", required_unless_present = "urdf")]
    pub scene: Option<PathBuf>,
    /// Or one fixed-base robot, coated, with no obstacles.
    #[arg(long, value_name = "FILE", conflicts_with = "scene")]
    pub urdf: Option<PathBuf>,
    /// Record every subscribed and published topic to this MCAP file (rosbag2's layout).
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// Stop after this much sim time (default: run until SIGINT/SIGTERM).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// DDS on the loopback interface only (tests; nothing leaves the machine).
    #[arg(long)]
    pub loopback: bool,
    /// ROS-style arguments: `--ros-args -p name:=value -r __node:=name -r __ns:=/ns`.
    #[arg(long = "ros-args", num_args = 0.., allow_hyphen_values = true, value_name = "ARGS")]
    pub ros_args: Vec<String>,
}

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

pub fn run(a: NodeArgs) -> Result<(), CliError> {
    // Bad arguments fail before the world is built.
    parse_ros_args(&a.ros_args).map_err(|e| anyhow!(e))?;
    let world = super::world_from(a.scene.as_deref(), a.urdf.as_deref())?;
    serve(world, a)
}

/// The node on a world already built (`a.scene`, `a.urdf` unused).
pub fn serve(world: crate::sim::world::World, a: NodeArgs) -> Result<(), CliError> {
    let params = parse_ros_args(&a.ros_args).map_err(|e| anyhow!(e))?;
    warn_all(&world.warnings);
    // DDS: the domain from ROS_DOMAIN_ID (ros2-client's Context::new ignores it).
    let domain: u16 = match std::env::var("ROS_DOMAIN_ID") {
        Ok(s) if !s.is_empty() => s
            .parse()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| anyhow!("ROS_DOMAIN_ID '{s}' is not a domain id (0 … 232)"))?,
        _ => 0,
    };
    let options = NodeOptions {
        record: a.record.clone(),
        duration: a.duration,
        loopback: a.loopback,
        domain,
        rate_given: a.ros_args.iter().any(|s| s.starts_with("rate_hz:=")),
    };
    let fail = |e: NodeError| match e {
        NodeError::Setup(_) => CliError::from(anyhow!(e)),
        e => runtime_error(anyhow!(e)),
    };
    let node = SimNode::new(world, params, options).map_err(fail)?;
    // SAFETY: installs a handler that only stores to an atomic.
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
    }
    let summary = node.run(&STOP).map_err(fail)?;
    println!("{summary}");
    Ok(())
}
