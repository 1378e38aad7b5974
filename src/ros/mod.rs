//! ROS 2: the messages (CDR), their `.msg` schemas, MCAP recordings in rosbag2's layout, and
//! the simulation's outputs as messages.

pub mod inputs;
pub mod msg;
pub mod objects;
pub mod outputs;
pub mod record;
pub mod schema;
