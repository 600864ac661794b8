//! The identifier every host driver runs (`simulate`, `experiment`,
//! `identify`): the core's [`Identifier`] over any of the host's model
//! spaces, with the host's capacities.
//!
//! This module only fixes the type; it runs nothing. The simulation runner
//! is in [`crate::simulate`], the bus driver in [`crate::robot`].

use crate::space::AnySpace;
use bodyschema_core::exact::{Recorded, Scores};
use bodyschema_core::identify::Identifier;

/// Largest μ + λ the host accepts.
pub const POPULATION_CAPACITY: usize = 256;
/// Most models one run may examine.
pub const BANK_CAPACITY: usize = 16384;
/// Most candidates the exact strategy keeps a score of, over all arms:
/// three arms of 10 modules (3 × 10!), or up to 3^14 axes choices in all.
/// Larger spaces fall back to the paper's strategy. An arm of more than
/// `exact.sampled_above` candidates (by default, 10 modules or more) is
/// sampled: a score is kept for each of its candidates, but not all are
/// scored.
pub const EXACT_CAPACITY: usize = 3 * 3_628_800;

/// The exact strategy's scores on the heap, as many as the problem has
/// candidates, up to [`EXACT_CAPACITY`], and the tests made.
#[derive(Clone, Default)]
pub struct HeapScores {
    scores: Vec<u8>,
    recorded: Vec<Recorded>,
}

impl Scores for HeapScores {
    const CAPACITY: usize = EXACT_CAPACITY;
    const KEEPS_HISTORY: bool = true;

    fn reset(&mut self, len: usize, value: u8) -> bool {
        self.scores.clear();
        self.recorded.clear();
        if len > EXACT_CAPACITY {
            return false;
        }
        self.scores.resize(len, value);
        true
    }

    fn as_slice(&self) -> &[u8] {
        &self.scores
    }

    fn as_mut_slice(&mut self) -> &mut [u8] {
        &mut self.scores
    }

    fn record(&mut self, test: Recorded) -> bool {
        self.recorded.push(test);
        true
    }

    fn recorded(&self) -> &[Recorded] {
        &self.recorded
    }
}

/// The number of scores, not each of them.
impl std::fmt::Debug for HeapScores {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "HeapScores({} candidates, {} tests)",
            self.scores.len(),
            self.recorded.len()
        )
    }
}

/// The identifier every host driver runs.
pub type HostIdentifier = Identifier<AnySpace, POPULATION_CAPACITY, BANK_CAPACITY, HeapScores>;
