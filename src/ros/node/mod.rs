//! The simulation as a ROS 2 node (ros2-client over RustDDS, no ROS install): commands and
//! collision objects from topics and parameter changes applied between steps, through the same
//! [`Session`] as `simulate --scene` and `replay`; joint states, transforms, contacts, wrenches
//! and the skin published at their rates, and everything recorded.
//!
//! The library holds the whole node; the `soft_skin node` command only parses arguments,
//! installs the signal handlers and prints the [`Summary`]. Messages go through the `log`
//! facade (warnings throttled here: a flood of bad commands does not flood a terminal).

mod io;
mod pacing;
mod params;
mod recording;
mod skin;

pub use io::{context, qos};
pub use params::{parse_ros_args, Params, PARAMETERS};

use crate::ros::msg::{Clock, Time};
use crate::ros::outputs::{self, Snapshot};
use crate::ros::record::RecordError;
use crate::ros::session::{Input, Session};
use crate::sim::world::{Diverged, World};
use io::Io;
use pacing::Rates;
use recording::NodeRecording;
use ros2_client::ParameterValue;
use skin::SkinWorker;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::Instant;

/// How the node runs, besides its ROS parameters.
#[derive(Clone, Debug, Default)]
pub struct NodeOptions {
    /// Record every subscribed and published topic here (MCAP, rosbag2's layout); the
    /// `record_path` parameter is used when this is `None`.
    pub record: Option<PathBuf>,
    /// Stop after this much sim time (`None`: until stopped).
    pub duration: Option<f64>,
    /// DDS on the loopback interface only.
    pub loopback: bool,
    /// The DDS domain (ROS_DOMAIN_ID).
    pub domain: u16,
    /// The physics step from the `rate_hz` parameter (given), else the scene's.
    pub rate_given: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// A bad name, parameter or setting: the user's input.
    #[error("{0}")]
    Setup(String),
    /// DDS would not start (a participant, a topic): the machine's.
    #[error("{0}")]
    Dds(String),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error("{0}")]
    Diverged(#[from] Diverged),
}

/// What a run did, as the node prints it when it stops.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    pub t: f64,
    pub steps: u64,
    /// Steps that ended more than a step behind the wall clock, and the worst lag, s.
    pub late: u64,
    pub worst_lag: f64,
    pub rollbacks: u64,
    pub max_contacts: usize,
    pub skins_sent: u64,
    /// Skin and 100 Hz output times passed over for want of a subscriber or a recording.
    pub skins_skipped: u64,
    pub outputs_skipped: u64,
    pub wall: f64,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "node stopped at t = {:.3} s: {} steps ({} late by more than a step, at worst {:.2} \
             ms), {} rollbacks, max {} contacts, skin {} sent / {} skipped (no subscriber), \
             outputs {} skipped (no subscriber), {:.3} s wall, real-time factor {:.2}",
            self.t,
            self.steps,
            self.late,
            self.worst_lag * 1e3,
            self.rollbacks,
            self.max_contacts,
            self.skins_sent,
            self.skins_skipped,
            self.outputs_skipped,
            self.wall,
            self.t / self.wall.max(1e-9)
        )
    }
}

/// The node: its session, topics, skin thread, recording and pacing.
pub struct SimNode {
    session: Session,
    params: Params,
    io: Io,
    skin: SkinWorker,
    recording: Option<NodeRecording>,
    parameter_changes: Receiver<(String, ParameterValue)>,
    duration: f64,
    domain: u16,
    inputs: Vec<Input>,
    warned: usize,
}

/// A warning through the log, throttled (the first 20, then one in 1 000).
fn throttled(warned: &mut usize, m: String) {
    if *warned < 20 || *warned % 1000 == 0 {
        log::warn!("{m}");
    }
    *warned += 1;
}

impl SimNode {
    /// The node on `world`: DDS context, node and parameters, topics, recording, skin thread.
    pub fn new(
        mut world: World,
        params: Params,
        options: NodeOptions,
    ) -> Result<SimNode, NodeError> {
        if options.rate_given {
            world.set_dt(1.0 / params.rate_hz);
        }
        if let Some(g) = params.gravity {
            world.set_gravity(crate::dynamics::spatial::Vec3::from(g));
        }
        let gravity = world
            .bodies
            .first()
            .map(|b| b.model.gravity)
            .unwrap_or_default();
        let record = options.record.clone().or_else(|| {
            (!params.record_path.is_empty()).then(|| params.record_path.clone().into())
        });
        let context = io::context(options.domain, options.loopback)?;
        let (changes, parameter_changes) = std::sync::mpsc::channel();
        let record_str = record
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let node = io::ros_node(
            &context,
            &params,
            world.options.dt,
            [gravity.x, gravity.y, gravity.z],
            &record_str,
            changes,
        )?;
        let io = Io::new(node, &parameter_changes)?;
        // Fixed joints once, for late joiners too (transient local).
        let _ = io.tf_static.publish(outputs::static_transforms(&world));
        let recording = record.as_deref().map(NodeRecording::create).transpose()?;
        let skin = SkinWorker::start(
            &world,
            io.skin.clone(),
            recording.as_ref().map(|r| r.skin_sink()),
        );
        Ok(SimNode {
            session: Session::new(world, params.command_timeout_s),
            params,
            io,
            skin,
            recording,
            parameter_changes,
            duration: options.duration.unwrap_or(f64::INFINITY),
            domain: options.domain,
            inputs: Vec::new(),
            warned: 0,
        })
    }

    /// The world as it is now.
    pub fn world(&self) -> &World {
        &self.session.world
    }

    /// Runs until `stop` is set or the duration is reached; the recording is finished either
    /// way (a diverged state ends it with the last good outputs).
    pub fn run(mut self, stop: &AtomicBool) -> Result<Summary, NodeError> {
        let t0 = Instant::now();
        let mut rates = Rates::new(
            self.params.publish_rate_hz,
            self.params.skin_rate_hz,
            self.params.realtime_factor,
            t0,
        );
        let mut summary = Summary::default();
        let p = &self.params;
        let w = &self.session.world;
        log::info!(
            "soft_skin node {}{} on domain {}: {} bodies, {} obstacles, step {} s, publishing \
             at {} Hz, real-time factor {}",
            p.namespace.trim_end_matches('/'),
            format!("/{}", p.node_name),
            self.domain,
            w.bodies.len(),
            w.obstacles.len(),
            w.options.dt,
            p.publish_rate_hz,
            p.realtime_factor
        );
        let result = self.run_loop(stop, &mut rates, &mut summary);
        // The skin thread ends with its channel; then the recording is finished.
        self.skin.finish();
        let finished = match self.recording.take() {
            Some(r) => r.finish(),
            None => Ok(()),
        };
        result?;
        finished?;
        let w = &self.session.world;
        Ok(Summary {
            t: w.t,
            steps: w.stats.steps,
            late: rates.late,
            worst_lag: rates.worst_lag,
            rollbacks: w.stats.rollbacks,
            max_contacts: w.stats.max_contacts,
            skins_sent: self.skin.sent,
            wall: t0.elapsed().as_secs_f64(),
            ..summary
        })
    }

    fn run_loop(
        &mut self,
        stop: &AtomicBool,
        rates: &mut Rates,
        summary: &mut Summary,
    ) -> Result<(), NodeError> {
        while !stop.load(Ordering::SeqCst) {
            while let Ok((name, value)) = self.parameter_changes.try_recv() {
                log::info!("parameter {name} = {value:?}");
                params::apply_parameter(&name, &value, &mut self.session, rates);
            }
            self.take_inputs()?;
            self.session.set_torques();
            if self.session.due(rates.t_pub()) {
                rates.next_pub += 1;
                self.publish(summary)?;
            }
            if self.session.due(rates.t_skin()) {
                rates.next_skin += 1;
                // Tessellating the skin is the node's largest output cost (ms per message):
                // done only while someone subscribes to /skin or the run is recorded.
                if self.recording.is_some() || self.io.skin_wanted() {
                    self.skin.offer(&self.session.world);
                } else {
                    summary.skins_skipped += 1;
                }
            }
            if self.session.reached(self.duration) {
                break;
            }
            // Steps land on the next publish time, the time set exactly to it (as replay does:
            // a recording of this run replays bit for bit).
            let t_out = rates.t_pub().min(self.duration);
            self.session.advance_to(t_out, t_out)?;
            rates.pace(self.session.world.t, self.session.world.options.dt);
        }
        Ok(())
    }

    /// Inputs received since the last step: recorded as received, then applied in order.
    fn take_inputs(&mut self) -> Result<(), NodeError> {
        let warned = &mut self.warned;
        self.io
            .take_inputs(&mut self.inputs, &mut |m| throttled(warned, m));
        let now_ns = Time::from_secs(self.session.world.t).nanos();
        for m in self.inputs.drain(..) {
            if let Some(r) = self.recording.as_mut() {
                r.input(now_ns, &m)?;
            }
            let warned = &mut self.warned;
            let mut warn = |m: String| throttled(warned, m);
            if let Err(e) = self.session.apply(&m, &mut warn) {
                warn(e.0);
            }
        }
        Ok(())
    }

    /// The 100 Hz outputs, built only for someone: without a recording or any subscriber
    /// their messages are not even built (/clock, 8 bytes, always is: the node's own spinner
    /// reads it, and any use_sim_time peer needs it).
    fn publish(&mut self, summary: &mut Summary) -> Result<(), NodeError> {
        let world = &self.session.world;
        if self.recording.is_none() && !self.io.outputs_wanted() {
            summary.outputs_skipped += 1;
            let _ = self.io.clock.publish(Clock {
                clock: Time::from_secs(world.t),
            });
            return Ok(());
        }
        // Built once: recorded by reference, then handed to the publishers.
        let out = Snapshot::of(world);
        if let Some(r) = self.recording.as_mut() {
            r.outputs(world, &out)?;
        }
        let _ = self.io.clock.publish(out.clock);
        let _ = self.io.joint_states.publish(out.joint_states);
        let _ = self.io.tf.publish(out.tf);
        let _ = self.io.contacts.publish(out.contacts);
        let _ = self.io.wrenches.publish(out.wrenches);
        Ok(())
    }
}
