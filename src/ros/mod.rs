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
