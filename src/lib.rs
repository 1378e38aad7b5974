//! soft_skin: robots whose rigid skeleton is coated with deformable flesh (Gascuel, Verroust &
//! Puech 1991), simulated for ROS 2 users.
//!
//! Stages, one module each: [`model`] (URDF → kinematic tree), [`dynamics`] (spatial algebra,
//! ABA, RNEA, CRBA, integrators), [`flesh`] (springs, elements, skin, the automatic coating),
//! [`collision`] (geometric queries, the broad phase), [`sim`] (scenes and the world that steps
//! them), [`ros`] (messages, recordings, the stepping driver shared by every shell, the node).
//! The command-line shells are in `cli` (the `cli` feature, on by default). See ARCHITECTURE.md for the data flow of one step.

#[cfg(feature = "cli")]
pub mod cli;
pub mod collision;
pub mod dynamics;
pub mod flesh;
pub mod model;
pub mod ros;
pub mod sim;
