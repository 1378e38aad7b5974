//! The node's recording: the outputs written by reference from the physics loop, every input
//! as received, and the skin from its thread, all through one writer thread.

use super::NodeError;
use crate::ros::outputs::{RecordedOutputs, Snapshot};
use crate::ros::record::{Channel, Qos, RecordSender, Recorder, RecorderThread, Sink};
use crate::ros::session::{Input, InputTopic};
use crate::sim::world::World;
use std::path::Path;

pub(super) struct NodeRecording {
    thread: RecorderThread,
    outputs: RecordedOutputs,
    /// One channel per input topic, in [`InputTopic::ALL`]'s order.
    inputs: Vec<Channel>,
    sender: RecordSender,
    buf: Vec<u8>,
}

impl NodeRecording {
    pub(super) fn create(path: &Path) -> Result<NodeRecording, NodeError> {
        let mut r = Recorder::create(path)?;
        // The skin is recorded by the skin thread, not here.
        let outputs = RecordedOutputs::with_skin_every(&mut r, 0)?;
        let mut inputs = Vec::new();
        for topic in InputTopic::ALL {
            inputs.push(r.channel(topic.topic(), topic.type_name(), Qos::DEFAULT)?);
        }
        // Written on its own thread: the physics loop only hands it encoded messages.
        let thread = RecorderThread::start(r);
        Ok(NodeRecording {
            sender: thread.sender(),
            thread,
            outputs,
            inputs,
            buf: Vec::new(),
        })
    }

    /// Where the skin thread writes.
    pub(super) fn skin_sink(&self) -> (RecordSender, Channel) {
        (self.thread.sender(), self.outputs.skin_channel())
    }

    /// A received input, as received, at `ns`.
    pub(super) fn input(&mut self, ns: u64, m: &Input) -> Result<(), NodeError> {
        let to = |e: crate::ros::msg::CdrError| {
            NodeError::Setup(format!("encoding an input to record it: {e}"))
        };
        let ch = self.inputs[m.topic() as usize];
        match m {
            Input::JointCommands(m) => crate::ros::msg::to_cdr(m, &mut self.buf).map_err(to)?,
            Input::EffortCommands(m) => crate::ros::msg::to_cdr(m, &mut self.buf).map_err(to)?,
            Input::CollisionObject(m) => crate::ros::msg::to_cdr(m, &mut self.buf).map_err(to)?,
        }
        self.sender.write_raw(ch, ns, &self.buf)?;
        Ok(())
    }

    pub(super) fn outputs(&mut self, world: &World, out: &Snapshot) -> Result<(), NodeError> {
        self.outputs
            .write_snapshot(&mut self.sender, world, out)
            .map_err(NodeError::from)
    }

    pub(super) fn finish(self) -> Result<(), NodeError> {
        drop(self.sender);
        self.thread.finish().map_err(NodeError::from)
    }
}
