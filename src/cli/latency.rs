//! `soft_skin bench latency`: the ROS 2 loopback latency of the node, from a second participant.

use super::{runtime_error, CliError};
use crate::ros::msg::JointState;
use crate::ros::node::qos;
use crate::ros::record::Qos;
use anyhow::anyhow;
use clap::Args;
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, Publisher};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Args, Debug)]
pub struct LatencyArgs {
    /// The robot the node simulates.
    #[arg(long, value_name = "FILE", default_value = "urdf/pendulum.urdf")]
    pub urdf: PathBuf,
    /// Or a whole scene (e.g. urdf/panda_demo.scene.toml: the coated Panda, 1.8 MB skins).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Record everything meanwhile (to a scratch file), as `--record` does.
    #[arg(long)]
    pub record: bool,
    /// Commands sent (one every 10 ms).
    #[arg(long, default_value_t = 300)]
    pub commands: usize,
    /// DDS domain for the measurement (kept apart from other traffic).
    #[arg(long, default_value_t = 77)]
    pub domain: u16,
}

/// `bench latency`: the node in a child process at 1 kHz (physics and joint states), this
/// process a second ROS 2 participant on loopback that commands a torque and waits for the
/// first /joint_states whose effort shows it.
pub fn latency(a: LatencyArgs) -> Result<(), CliError> {
    use std::process::{Command, Stdio};
    if a.commands == 0 {
        return Err(anyhow!("--commands must be ≥ 1").into());
    }
    let exe = std::env::current_exe().map_err(anyhow::Error::from)?;
    let scratch = tempfile::tempdir().map_err(anyhow::Error::from)?;
    let mut cmd = Command::new(exe);
    cmd.arg("node");
    match &a.scene {
        Some(s) => cmd.arg("--scene").arg(s),
        None => cmd.arg("--urdf").arg(&a.urdf),
    };
    if a.record {
        cmd.arg("--record").arg(scratch.path().join("latency.mcap"));
    }
    let child = cmd
        .args([
            "--loopback",
            "--ros-args",
            "-p",
            "publish_rate_hz:=1000",
            "-p",
            "rate_hz:=1000",
            "-p",
            "realtime_factor:=1",
        ])
        .env("ROS_DOMAIN_ID", a.domain.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| runtime_error(anyhow!("cannot start the node: {e}")))?;
    let result = measure(&a);
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let out = child.wait_with_output().map_err(anyhow::Error::from)?;
    let (mut lat, lost) = result?;
    if lat.is_empty() {
        return Err(runtime_error(anyhow!("no command came back")));
    }
    lat.sort_by(f64::total_cmp);
    let pct = |p: f64| lat[((lat.len() as f64 - 1.0) * p).round() as usize];
    let summary = String::from_utf8_lossy(&out.stdout);
    println!(
        "latency_ms median={:.3} p99={:.3} max={:.3} commands={} lost={lost} physics=1000Hz \
         node: {}",
        pct(0.5),
        pct(0.99),
        lat[lat.len() - 1],
        a.commands,
        summary.trim()
    );
    Ok(())
}

/// A second ROS 2 participant on loopback: waits for the node's first joint state, then sends
/// `a.commands` torque commands 10 ms apart and times each until a joint state shows it.
/// The latencies (ms) and how many never came back.
fn measure(a: &LatencyArgs) -> Result<(Vec<f64>, usize), CliError> {
    let dp = ros2_client::dds::rustdds::DomainParticipantBuilder::new(a.domain)
        .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
        .build()
        .map_err(|e| runtime_error(anyhow!("DDS participant: {e:?}")))?;
    let context = Context::from_domain_participant(dp)
        .map_err(|e| runtime_error(anyhow!("ROS 2 context: {e:?}")))?;
    let mut node = context
        .new_node(
            NodeName::new("/", "soft_skin_latency").map_err(|e| anyhow!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| runtime_error(anyhow!("ROS 2 node: {e:?}")))?;
    let q = qos(Qos::DEFAULT);
    let t_cmd = node
        .create_topic(
            &Name::new("/", "joint_commands").map_err(|e| anyhow!("{e:?}"))?,
            MessageTypeName::new("sensor_msgs", "JointState"),
            &q,
        )
        .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
    let t_js = node
        .create_topic(
            &Name::new("/", "joint_states").map_err(|e| anyhow!("{e:?}"))?,
            MessageTypeName::new("sensor_msgs", "JointState"),
            &q,
        )
        .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
    let pubr: Publisher<JointState> = node
        .create_publisher(&t_cmd, Some(q.clone()))
        .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
    let sub = node
        .create_subscription::<JointState>(&t_js, Some(q))
        .map_err(|e| runtime_error(anyhow!("{e:?}")))?;
    // The first joint state: the node is up and matched.
    let t0 = Instant::now();
    let name = loop {
        if let Ok(Some((m, _))) = sub.take() {
            if let Some(n) = m.name.first() {
                break n.clone();
            }
        }
        if t0.elapsed() > Duration::from_secs(20) {
            return Err(runtime_error(anyhow!(
                "no /joint_states from the node in 20 s"
            )));
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    // Let the node's subscription match ours (volatile topics drop earlier samples).
    std::thread::sleep(Duration::from_millis(500));
    // Commands alternate ±0.5 N·m on the first joint; a joint state shows one when its
    // effort moved by the step between them (±1 N·m, within 0.25): the scene's own torques
    // (gravity compensation, a hold) drift far less than that within a few ms.
    let effort_of = |m: &JointState| m.effort.first().copied();
    let send = |x: f64| {
        let _ = pubr.publish(JointState {
            name: vec![name.clone()],
            effort: vec![x],
            ..Default::default()
        });
    };
    send(-0.5);
    std::thread::sleep(Duration::from_millis(200));
    let mut last = None;
    let mut lat = Vec::with_capacity(a.commands);
    let mut lost = 0;
    for k in 0..a.commands {
        let effort = if k % 2 == 0 { 0.5 } else { -0.5 };
        while let Ok(Some((m, _))) = sub.take() {
            last = effort_of(&m).or(last);
        }
        let Some(before) = last else {
            lost += 1;
            continue;
        };
        let sent = Instant::now();
        send(effort);
        let step = 2.0 * effort;
        let got = loop {
            if let Ok(Some((m, _))) = sub.take() {
                if let Some(e) = effort_of(&m) {
                    last = Some(e);
                    if (e - before - step).abs() < 0.25 {
                        break Some(sent.elapsed());
                    }
                }
            }
            if sent.elapsed() > Duration::from_millis(200) {
                break None;
            }
            std::thread::sleep(Duration::from_micros(50));
        };
        match got {
            Some(d) => lat.push(d.as_secs_f64() * 1e3),
            None => lost += 1,
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ok((lat, lost))
}
