//! Every fixed capacity of the core, chosen in one place.
//!
//! The population and the model bank are const generics of the identifier;
//! the sizes here bound the robot description and the world.

/// Joints (modules) in the whole robot, over all arms.
pub const MAX_MODULES: usize = 16;
/// Independent serial chains mounted on the base.
pub const MAX_ARMS: usize = 2;
/// Collision capsules attached to one module's link.
pub const MAX_LINK_CAPSULES: usize = 3;
/// Capsules of the whole robot.
pub const MAX_CAPSULES: usize = MAX_MODULES * MAX_LINK_CAPSULES;
/// Fixed obstacles in the world (torso, table, wall, ...).
pub const MAX_OBSTACLES: usize = 12;
