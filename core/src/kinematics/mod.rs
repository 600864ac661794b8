//! Modules, candidate chains and forward kinematics.
//!
//! A [`Module`] is one joint plus the rigid link after it. A [`Model`]
//! assembles the robot's modules into chains: which module sits at each chain
//! position and which local axis its joint turns about. Forward kinematics
//! ([`pose_robot`]) writes the world capsules of a model at a joint vector
//! into a fixed buffer. Which joint value drives a moved module is the
//! robot's [`JointReading`]: the module's own (the default) or the one of the
//! chain position it sits at (the paper's eq. 2).
//!
//! Not here: collision checks ([`crate::collision`]) or which models are
//! candidates ([`crate::space`]).

mod chain;
mod joints;
mod model;
mod module;
mod robot;

pub use chain::{JointMotions, PosedCapsule, PosedRobot, pose_robot};
pub use joints::JointVector;
pub use model::{Model, Slot};
pub use module::{Axis, Joint, JointKind, Link, Module};
pub use robot::{Arm, JointReading, Robot, RobotError};

#[cfg(test)]
mod tests;
