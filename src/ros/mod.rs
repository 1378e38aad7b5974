//! ROS 2: the messages (CDR), their `.msg` schemas, MCAP recordings in rosbag2's layout, and
//! the simulation's outputs as messages, and the stepping driver ([`session`]) the node, replay
//! and `simulate --scene` share.

pub mod inputs;
pub mod msg;
pub mod node;
pub mod objects;
pub mod outputs;
pub mod record;
pub mod schema;
pub mod session;

/// Why an input message was rejected, naming the message and what is wrong (the world is
/// unchanged): said to the user as a warning, and the node keeps running.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Rejected(pub String);

impl From<String> for Rejected {
    fn from(reason: String) -> Self {
        Rejected(reason)
    }
}

impl From<msg::CdrError> for Rejected {
    fn from(e: msg::CdrError) -> Self {
        Rejected(e.0)
    }
}
