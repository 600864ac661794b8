//! The identifier every host driver runs (`simulate`, `experiment`,
//! `identify`): the core's [`Identifier`] over any of the host's model
//! spaces, with the host's capacities.
//!
//! This module only fixes the type; it runs nothing. The simulation runner
//! is in [`crate::simulate`], the bus driver in [`crate::robot`].

use crate::space::AnySpace;
use bodyschema_core::identify::Identifier;

/// Largest μ + λ the host accepts.
pub const POPULATION_CAPACITY: usize = 256;
/// Most models one run may examine.
pub const BANK_CAPACITY: usize = 16384;
/// Most candidates the exact strategy scores, over all arms: the orders of
/// two arms of 8 modules (2 × 8!), or up to 3^10 axes choices in all.
/// Larger spaces fall back to the paper's strategy.
pub const EXACT_CAPACITY: usize = 2 * 40_320;

/// The identifier every host driver runs.
pub type HostIdentifier = Identifier<AnySpace, POPULATION_CAPACITY, BANK_CAPACITY, EXACT_CAPACITY>;
