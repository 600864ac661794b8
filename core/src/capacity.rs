//! The fixed capacities of the robot description and the world.
//!
//! The population and the model bank are const generics of the
//! identifier, the exact strategy's store of scores a type parameter. The
//! bounds of a test's work sit with the code they size: Algorithm 1's
//! samples, path checks and pose pool in [`crate::select`]
//! ([`MAX_SAMPLES`](crate::select::MAX_SAMPLES),
//! [`MAX_PATH_CHECKS`](crate::select::MAX_PATH_CHECKS),
//! [`POOL_CAPSULES`](crate::select::POOL_CAPSULES)), the exact strategy's in
//! [`crate::exact`] ([`MAX_SAMPLE`](crate::exact::MAX_SAMPLE),
//! [`MAX_CHECKS`](crate::exact::MAX_CHECKS),
//! [`MAX_PROPOSALS`](crate::exact::MAX_PROPOSALS)).

/// Joints (modules) in the whole robot, over all arms: 16 for a
/// microcontroller, 32 with the `large-robots` feature (a host).
#[cfg(not(feature = "large-robots"))]
pub const MAX_MODULES: usize = 16;
/// Joints (modules) in the whole robot, over all arms: 16 for a
/// microcontroller, 32 with the `large-robots` feature (a host).
#[cfg(feature = "large-robots")]
pub const MAX_MODULES: usize = 32;
/// Independent serial chains mounted on the base: 2 for a microcontroller,
/// 4 with the `large-robots` feature.
#[cfg(not(feature = "large-robots"))]
pub const MAX_ARMS: usize = 2;
/// Independent serial chains mounted on the base: 2 for a microcontroller,
/// 4 with the `large-robots` feature.
#[cfg(feature = "large-robots")]
pub const MAX_ARMS: usize = 4;
/// Collision capsules attached to one module's link.
pub const MAX_LINK_CAPSULES: usize = 3;
/// Capsules of the whole robot.
pub const MAX_CAPSULES: usize = MAX_MODULES * MAX_LINK_CAPSULES;
/// Fixed obstacles in the world (torso, table, wall, ...).
pub const MAX_OBSTACLES: usize = 12;
/// A model's rank in its space ([`crate::space::ModelSpace::rank`]):
/// `u64` for a microcontroller, `u128` with the `large-robots` feature,
/// whose orders of three arms of 10 modules number (10!)³ ≈ 4.8 · 10¹⁹,
/// more than 2⁶⁴.
#[cfg(not(feature = "large-robots"))]
pub type Rank = u64;
/// A model's rank in its space ([`crate::space::ModelSpace::rank`]):
/// `u64` for a microcontroller, `u128` with the `large-robots` feature,
/// whose orders of three arms of 10 modules number (10!)³ ≈ 4.8 · 10¹⁹,
/// more than 2⁶⁴.
#[cfg(feature = "large-robots")]
pub type Rank = u128;
