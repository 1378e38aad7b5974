//! Torque commands from ROS messages, checked and applied to a [`World`] the same way by the node
//! and by `replay`: `/joint_commands` (sensor_msgs/JointState: names + `effort`) and
//! `/effort_controller/commands` (std_msgs/Float64MultiArray: one value per movable joint, in
//! URDF order, body after body). A command holds until the next one; one older than the timeout
//! gives zero torque.
//!
//! Bad commands (each case, what happens):
//! - an unknown joint name, a wrong array length, NaN or infinity, `effort` missing or shorter
//!   than `name`: the whole message is rejected (a warning names the problem); the previous
//!   command stays in force;
//! - a value beyond the URDF's effort limit: clamped to the limit (a warning names the joint).

use super::msg::{Float64MultiArray, JointState};
use super::Rejected;
use crate::sim::world::World;

/// Where each commandable joint lives: (body, velocity index, effort limit, its name as
/// commands give it).
#[derive(Clone, Debug)]
struct Joint {
    body: usize,
    v: usize,
    limit: f64,
    name: String,
}

/// The torque commands in force.
pub struct Commands {
    joints: Vec<Joint>,
    /// Commanded torque per joint (same order), and when the command came (sim time).
    torque: Vec<f64>,
    since: f64,
    pub timeout: f64,
    /// The scene's own constant torques, per body: a command replaces them for its joints.
    base: Vec<nalgebra::DVector<f64>>,
    commanded: bool,
}

impl Commands {
    pub fn new(world: &World, timeout: f64) -> Commands {
        let mut joints = Vec::new();
        for (bi, b) in world.bodies.iter().enumerate() {
            for j in &b.model.bodies {
                if j.nv() == 1 {
                    joints.push(Joint {
                        body: bi,
                        v: j.idx_v,
                        limit: j.limits.effort,
                        name: super::outputs::link_frame(world, bi, &j.joint),
                    });
                }
            }
        }
        Commands {
            torque: vec![0.0; joints.len()],
            joints,
            since: f64::NEG_INFINITY,
            timeout,
            base: world.bodies.iter().map(|b| b.torque.clone()).collect(),
            commanded: false,
        }
    }

    /// Checks `values` (one per entry of `names`' joints), clamps to the limits; the new
    /// command, or why not. Warnings for clamped values go to `warn`.
    fn set(
        &mut self,
        t: f64,
        pairs: &[(usize, f64)],
        what: &str,
        warn: &mut dyn FnMut(String),
    ) -> Result<(), Rejected> {
        if let Some((j, x)) = pairs.iter().find(|(_, x)| !x.is_finite()) {
            return Err(Rejected(format!(
                "{what}: joint '{}' has effort {x}: rejected",
                self.joints[*j].name
            )));
        }
        for &(j, x) in pairs {
            let jt = &self.joints[j];
            let lim = jt.limit;
            let y = if lim.is_finite() && x.abs() > lim {
                warn(format!(
                    "{what}: joint '{}' effort {x} beyond its URDF limit {lim}: clamped",
                    jt.name
                ));
                x.clamp(-lim, lim)
            } else {
                x
            };
            self.torque[j] = y;
        }
        self.since = t;
        self.commanded = true;
        Ok(())
    }

    /// A `/joint_commands` message received at sim time `t`.
    pub fn joint_state(
        &mut self,
        t: f64,
        m: &JointState,
        warn: &mut dyn FnMut(String),
    ) -> Result<(), Rejected> {
        let what = "/joint_commands";
        if m.effort.len() != m.name.len() {
            return Err(Rejected(format!(
                "{what}: {} names but {} efforts: rejected",
                m.name.len(),
                m.effort.len()
            )));
        }
        let mut pairs = Vec::with_capacity(m.name.len());
        for (n, x) in m.name.iter().zip(&m.effort) {
            let j = self
                .joints
                .iter()
                .position(|j| &j.name == n)
                .ok_or_else(|| {
                    format!(
                        "{what}: unknown joint '{n}' (joints: {}): rejected",
                        self.joints
                            .iter()
                            .map(|j| j.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?;
            pairs.push((j, *x));
        }
        // Joints the message does not name keep their command.
        self.set(t, &pairs, what, warn)
    }

    /// An `/effort_controller/commands` message received at sim time `t`.
    pub fn effort_array(
        &mut self,
        t: f64,
        m: &Float64MultiArray,
        warn: &mut dyn FnMut(String),
    ) -> Result<(), Rejected> {
        let what = "/effort_controller/commands";
        if m.data.len() != self.joints.len() {
            return Err(Rejected(format!(
                "{what}: {} values for {} joints: rejected (ros2_control's effort controller \
                 drops these too)",
                m.data.len(),
                self.joints.len()
            )));
        }
        let pairs: Vec<(usize, f64)> = m.data.iter().copied().enumerate().collect();
        self.set(t, &pairs, what, warn)
    }

    /// Puts the torques in force at the world's time into its bodies, for the next step: the
    /// command (zero once older than the timeout) replaces the scene's constant torques;
    /// before any command, the scene's torques.
    pub fn apply(&self, world: &mut World) {
        if !self.commanded {
            return;
        }
        let live = world.t - self.since <= self.timeout;
        for (b, base) in world.bodies.iter_mut().zip(&self.base) {
            b.torque.copy_from(base);
        }
        for (j, x) in self.joints.iter().zip(&self.torque) {
            world.bodies[j.body].torque[j.v] = if live { *x } else { 0.0 };
        }
        world.refresh_torques();
    }
}
