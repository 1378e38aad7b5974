//! `soft_skin replay`: the torque commands and collision objects of an MCAP file (from rosbag2, Foxglove or this
//! program), fed to the simulation at their log times, no DDS involved; the outputs and the
//! inputs written to another MCAP file. Deterministic: the same input gives the same bytes.

use super::{runtime_error, warn_all, CliError};
use crate::ros::outputs::RecordedOutputs;
use crate::ros::record::{Qos, Recorder, Sink};
use crate::ros::session::{Input, InputTopic, Session};
use crate::ros::Rejected;
use anyhow::{anyhow, Context};
use clap::Args;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The recording whose commands drive the simulation.
    #[arg(long, value_name = "IN.mcap")]
    pub input: PathBuf,
    /// Where the replay's outputs (and the inputs, re-logged at sim time) go.
    #[arg(long, value_name = "OUT.mcap")]
    pub output: PathBuf,
    /// The scene to simulate (bodies, obstacles, step).
    #[arg(long, value_name = "FILE", required_unless_present = "urdf")]
    pub scene: Option<PathBuf>,
    /// Or one fixed-base robot, coated, with no obstacles.
    #[arg(long, value_name = "FILE", conflicts_with = "scene")]
    pub urdf: Option<PathBuf>,
    /// Sim time to run (default: up to the input's last command).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Record the outputs every this many seconds of sim time.
    #[arg(long, default_value_t = 0.01, value_name = "S")]
    pub record_every: f64,
    /// A command older than this gives zero torque.
    #[arg(long, default_value_t = 0.5, value_name = "S")]
    pub command_timeout: f64,
}

/// One input read from the file: sim time (s, from the file's first message), log time
/// (ns, as in the file), topic and payload.
struct Logged {
    t: f64,
    log_ns: u64,
    topic: InputTopic,
    data: Vec<u8>,
}

/// The commands of `path`, in log-time order; a truncated or corrupt tail ends the list with a
/// warning saying where.
fn read_inputs(
    path: &Path,
    warnings: &mut Vec<String>,
    may_be_empty: bool,
) -> Result<Vec<Logged>, CliError> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let stream = mcap::MessageStream::new(&bytes)
        .map_err(|e| anyhow!("{}: not an MCAP file: {e}", path.display()))?;
    let mut raw = Vec::new();
    let mut t0 = u64::MAX;
    let mut topics_seen: Vec<String> = Vec::new();
    for (k, m) in stream.enumerate() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                if k == 0 {
                    return Err(anyhow!("{}: no readable message: {e}", path.display()).into());
                }
                warnings.push(format!(
                    "{}: stopped reading after {k} messages: {e} (replaying what was read)",
                    path.display()
                ));
                break;
            }
        };
        t0 = t0.min(m.log_time);
        if !topics_seen.contains(&m.channel.topic) {
            topics_seen.push(m.channel.topic.clone());
        }
        let Some(i) = InputTopic::of(&m.channel.topic) else {
            continue;
        };
        let ty = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.as_str())
            .unwrap_or("");
        if ty != i.type_name() || m.channel.message_encoding != "cdr" {
            warnings.push(format!(
                "{}: topic {} has type '{ty}' ({}), not {} in CDR: ignored",
                path.display(),
                i.topic(),
                m.channel.message_encoding,
                i.type_name()
            ));
            continue;
        }
        raw.push((m.log_time, i, m.data.into_owned()));
    }
    if raw.is_empty() && may_be_empty {
        warnings.push(format!(
            "{}: no commands or collision objects: the scene runs on its own",
            path.display()
        ));
        return Ok(Vec::new());
    }
    if raw.is_empty() {
        return Err(anyhow!(
            "{}: no /joint_commands (sensor_msgs/msg/JointState), /effort_controller/commands \
             (std_msgs/msg/Float64MultiArray) or /collision_object (moveit_msgs/msg/CollisionObject) \
             messages; topics in it: {}",
            path.display(),
            if topics_seen.is_empty() {
                "none".to_string()
            } else {
                topics_seen.join(", ")
            }
        )
        .into());
    }
    // Stable: messages logged at the same time keep their file order.
    raw.sort_by_key(|r| r.0);
    Ok(raw
        .into_iter()
        .map(|(log_ns, topic, data)| Logged {
            t: (log_ns - t0) as f64 * 1e-9,
            log_ns: log_ns - t0,
            topic,
            data,
        })
        .collect())
}

pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    if !(a.command_timeout > 0.0) || !(a.record_every > 0.0) {
        return Err(anyhow!("--command-timeout and --record-every must be > 0 s").into());
    }
    let mut warnings = Vec::new();
    // With --duration a recording without inputs replays too (the scene on its own).
    let inputs = read_inputs(&a.input, &mut warnings, a.duration.is_some())?;
    warn_all(&warnings);
    let world = super::world_from(a.scene.as_deref(), a.urdf.as_deref())?;
    warn_all(&world.warnings);
    let last = inputs.last().map(|i| i.t).unwrap_or(0.0);
    let duration = a.duration.unwrap_or(last);
    if !(duration >= 0.0) || !duration.is_finite() {
        return Err(anyhow!("--duration must be ≥ 0 s, got {duration}").into());
    }
    let mut session = Session::new(world, a.command_timeout);
    let mut rec = Recorder::create(&a.output).map_err(anyhow::Error::from)?;
    let outputs = RecordedOutputs::new(&mut rec).map_err(anyhow::Error::from)?;
    let mut in_channels = Vec::new();
    for topic in InputTopic::ALL {
        in_channels.push(
            rec.channel(topic.topic(), topic.type_name(), Qos::DEFAULT)
                .map_err(anyhow::Error::from)?,
        );
    }
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length(inputs.len() as u64);
    let t_wall = std::time::Instant::now();
    let (mut next_in, mut next_rec) = (0usize, 0u64);
    let (mut rejected, mut applied) = (0usize, 0usize);
    let mut warned = 0usize;
    let mut warn = |m: String| {
        // Throttled: a flood of bad commands does not flood the terminal.
        if warned < 20 {
            eprintln!("warning: {m}");
        } else if warned == 20 {
            eprintln!("warning: (further command warnings not shown)");
        }
        warned += 1;
    };
    loop {
        // Inputs due by now, in order.
        while next_in < inputs.len() && session.due(inputs[next_in].t) {
            let i = &inputs[next_in];
            rec.write_raw(in_channels[i.topic as usize], i.log_ns, &i.data)
                .map_err(anyhow::Error::from)?;
            let r = Input::from_cdr(i.topic, &i.data)
                .map_err(Rejected::from)
                .and_then(|m| session.apply(&m, &mut warn));
            match r {
                Ok(()) => applied += 1,
                Err(e) => {
                    rejected += 1;
                    warn(format!("at {:.6} s: {e}", i.t));
                }
            }
            next_in += 1;
            if next_in % 256 == 0 {
                if t_wall.elapsed().as_secs_f64() > 2.0 && bar.is_hidden() {
                    bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                }
                bar.set_position(next_in as u64);
            }
        }
        session.set_torques();
        if session.due(next_rec as f64 * a.record_every) {
            outputs
                .write(&mut rec, &session.world)
                .map_err(anyhow::Error::from)?;
            next_rec += 1;
        }
        if session.reached(duration) {
            break;
        }
        let t_in = inputs.get(next_in).map(|i| i.t).unwrap_or(f64::INFINITY);
        let t_out = (next_rec as f64 * a.record_every).min(duration);
        if let Err(e) = session.advance_to(t_out, t_in) {
            rec.finish().map_err(anyhow::Error::from)?;
            return Err(runtime_error(anyhow!("{e} (the output ends before it)")));
        }
    }
    bar.finish_and_clear();
    rec.finish().map_err(anyhow::Error::from)?;
    println!(
        "replayed {} inputs ({applied} applied, {rejected} rejected) over {:.3} s in {:.3} s: \
         {} steps, {} rollbacks; wrote {}",
        inputs.len(),
        session.world.t,
        t_wall.elapsed().as_secs_f64(),
        session.world.stats.steps,
        session.world.stats.rollbacks,
        a.output.display()
    );
    Ok(())
}
