//! `soft_skin demo`: the main job on bundled defaults. The node with the coated Panda pushing a
//! box while a scripted ball comes and goes (urdf/panda_demo.scene.toml), ROS topics live, for
//! `--duration` seconds, recorded to demo.mcap; then a short summary and how to open the file.
//! The bundled files are compiled in, so the demo runs from any directory.

use super::bundled;
use super::node::{self, NodeArgs};
use super::CliError;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Sim seconds to run (paced to the wall clock).
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    pub duration: f64,
    /// Where the recording goes.
    #[arg(long, default_value = "demo.mcap", value_name = "OUT.mcap")]
    pub record: PathBuf,
    /// DDS on loopback only.
    #[arg(long)]
    pub loopback: bool,
    /// Real-time factor (1: wall-clock paced; 0: as fast as possible).
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub realtime_factor: f64,
}

/// The demo's scene, its Panda and coating taken from the binary.
fn scene() -> Result<crate::sim::scene::SceneFile, CliError> {
    let mut scene =
        crate::sim::scene::SceneFile::parse(bundled::PANDA_DEMO.1, std::path::Path::new("urdf"))?;
    scene.origin = bundled::PANDA_DEMO.0.into();
    for b in &mut scene.bodies {
        b.urdf_text = Some(bundled::PANDA.1.into());
        b.urdf = bundled::PANDA.0.into();
        b.coating_settings = Some(bundled::coating(bundled::PANDA_COATING)?);
        b.srdf = Some(bundled::PANDA_SRDF.0.into());
        b.srdf_text = Some(bundled::PANDA_SRDF.1.into());
    }
    Ok(scene)
}

pub fn run(a: DemoArgs) -> Result<(), CliError> {
    if !(a.duration > 0.0) || !a.duration.is_finite() {
        return Err(anyhow::anyhow!("--duration must be > 0 s, got {}", a.duration).into());
    }
    let world = crate::sim::world::World::new(&scene()?)?;
    eprintln!(
        "demo: the coated Panda pushing a box, a ball coming and going, for {} s; topics live \
         meanwhile (ros2 topic echo /joint_states, /contacts); recording to {}",
        a.duration,
        a.record.display()
    );
    node::serve(
        world,
        NodeArgs {
            scene: None,
            urdf: None,
            record: Some(a.record.clone()),
            duration: Some(a.duration),
            loopback: a.loopback,
            ros_args: vec![
                "-p".into(),
                format!("realtime_factor:={}", a.realtime_factor),
            ],
        },
    )?;
    println!(
        "open {} in Foxglove (File → Open local file), or `ros2 bag info {}` with ROS 2 installed",
        a.record.display(),
        a.record.display()
    );
    Ok(())
}
