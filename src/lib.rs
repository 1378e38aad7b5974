//! soft_skin: robots whose rigid skeleton is coated with deformable flesh (Gascuel, Verroust &
//! Puech 1991), simulated for ROS 2 users.
//!
//! Stages, one module each: [`model`] (URDF → kinematic tree), [`dynamics`] (spatial algebra,
//! ABA, RNEA, CRBA, integrators), and the command-line shells in [`cli`].

pub mod cli;
pub mod collision;
pub mod dynamics;
pub mod flesh;
pub mod model;
pub mod ros;
pub mod sim;
