//! The one stepping driver of `simulate --scene`, `replay` and the node: a world with the
//! commands and collision objects in force, inputs applied between steps, steps landing exactly
//! on output times. Replay's bit-for-bit promise rests on these three sharing this code.

use super::inputs::Commands;
use super::msg::{from_cdr, CdrError, CollisionObject, Float64MultiArray, JointState};
use super::objects::CollisionObjects;
use super::Rejected;
use crate::sim::world::{Diverged, World};

/// The topics a session takes input from (the recorder's input channels, in this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputTopic {
    JointCommands,
    EffortCommands,
    CollisionObject,
}

impl InputTopic {
    pub const ALL: [InputTopic; 3] = [
        Self::JointCommands,
        Self::EffortCommands,
        Self::CollisionObject,
    ];

    /// The topic's name (absolute, as recorded).
    pub fn topic(self) -> &'static str {
        match self {
            Self::JointCommands => "/joint_commands",
            Self::EffortCommands => "/effort_controller/commands",
            Self::CollisionObject => "/collision_object",
        }
    }

    /// Its message type, as rosbag2 names it.
    pub fn type_name(self) -> &'static str {
        match self {
            Self::JointCommands => "sensor_msgs/msg/JointState",
            Self::EffortCommands => "std_msgs/msg/Float64MultiArray",
            Self::CollisionObject => "moveit_msgs/msg/CollisionObject",
        }
    }

    /// The input topic named `topic`, if it is one.
    pub fn of(topic: &str) -> Option<InputTopic> {
        Self::ALL.into_iter().find(|t| t.topic() == topic)
    }
}

/// One input message.
#[derive(Clone, Debug)]
pub enum Input {
    JointCommands(JointState),
    EffortCommands(Float64MultiArray),
    CollisionObject(CollisionObject),
}

impl Input {
    /// Decodes a CDR payload of `topic`.
    pub fn from_cdr(topic: InputTopic, data: &[u8]) -> Result<Input, CdrError> {
        Ok(match topic {
            InputTopic::JointCommands => Input::JointCommands(from_cdr(data)?),
            InputTopic::EffortCommands => Input::EffortCommands(from_cdr(data)?),
            InputTopic::CollisionObject => Input::CollisionObject(from_cdr(data)?),
        })
    }

    pub fn topic(&self) -> InputTopic {
        match self {
            Input::JointCommands(_) => InputTopic::JointCommands,
            Input::EffortCommands(_) => InputTopic::EffortCommands,
            Input::CollisionObject(_) => InputTopic::CollisionObject,
        }
    }
}

/// A world and the inputs in force on it.
pub struct Session {
    pub world: World,
    pub commands: Commands,
    pub objects: CollisionObjects,
}

impl Session {
    /// A command older than `command_timeout` s gives zero torque.
    pub fn new(world: World, command_timeout: f64) -> Session {
        Session {
            commands: Commands::new(&world, command_timeout),
            objects: CollisionObjects::default(),
            world,
        }
    }

    /// Times closer than this are one (sums of steps round), s.
    pub fn snap(&self) -> f64 {
        1e-6 * self.world.options.dt
    }

    /// Whether something due at `t` (an input, an output) is due now.
    pub fn due(&self, t: f64) -> bool {
        t <= self.world.t + self.snap()
    }

    /// Whether the world's time has reached `t` (an end, an output time).
    pub fn reached(&self, t: f64) -> bool {
        self.world.t >= t - self.snap()
    }

    /// One input, at the world's time: `Err` says why it was rejected (the world unchanged).
    pub fn apply(&mut self, input: &Input, warn: &mut dyn FnMut(String)) -> Result<(), Rejected> {
        let t = self.world.t;
        match input {
            Input::JointCommands(m) => self.commands.joint_state(t, m, warn),
            Input::EffortCommands(m) => self.commands.effort_array(t, m, warn),
            Input::CollisionObject(m) => self.objects.apply(&mut self.world, m, warn),
        }
    }

    /// The torques in force from now on into the world, so that a state output now shows them
    /// as applied (call after the inputs due, before the outputs).
    pub fn set_torques(&mut self) {
        self.commands.apply(&mut self.world);
    }

    /// One accepted step towards `t_out`, no longer than to `limit` (≤ `t_out`: an input's
    /// time); the time is set exactly to `t_out` when the step lands within a snap of it, but
    /// never to an input's (ns-rounded) time, so that a recording replays bit for bit.
    pub fn advance_to(&mut self, t_out: f64, limit: f64) -> Result<(), Diverged> {
        let snap = self.snap();
        let target = t_out.min(limit);
        let stepped = self.world.step_at_most((target - self.world.t).max(snap));
        if self.reached(t_out) {
            self.world.t = t_out;
        }
        stepped.map(|_| ())
    }
}
