//! The identifier every host driver runs (`simulate`, `experiment`,
//! `identify`): the core's [`Identifier`] over any of the host's model
//! spaces, with the host's capacities.
//!
//! This module only fixes the type; it runs nothing. The simulation runner
//! is in [`crate::simulate`], the bus driver in [`crate::robot`].

use crate::space::AnySpace;
use bodyschema_core::exact::Scores;
use bodyschema_core::identify::Identifier;

/// Largest μ + λ the host accepts.
pub const POPULATION_CAPACITY: usize = 256;
/// Most models one run may examine.
pub const BANK_CAPACITY: usize = 16384;
/// Most candidates the exact strategy scores, over all arms: the orders of
/// two arms of 9 modules (2 × 9!; one arm of 10 has 10! = 3.6 million, a
/// minute of scoring per test at first), or up to 3^12 axes choices in
/// all. Larger spaces fall back to the paper's strategy.
pub const EXACT_CAPACITY: usize = 2 * 362_880;

/// The exact strategy's scores on the heap, as many as the problem has
/// candidates, up to [`EXACT_CAPACITY`].
#[derive(Clone, Default)]
pub struct HeapScores(Vec<u8>);

impl Scores for HeapScores {
    fn reset(&mut self, len: usize, value: u8) -> bool {
        self.0.clear();
        if len > EXACT_CAPACITY {
            return false;
        }
        self.0.resize(len, value);
        true
    }

    fn as_slice(&self) -> &[u8] {
        &self.0
    }

    fn as_mut_slice(&mut self) -> &mut [u8] {
        &mut self.0
    }
}

/// The number of scores, not each of them.
impl std::fmt::Debug for HeapScores {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "HeapScores({} candidates)", self.0.len())
    }
}

/// The identifier every host driver runs.
pub type HostIdentifier = Identifier<AnySpace, POPULATION_CAPACITY, BANK_CAPACITY, HeapScores>;
