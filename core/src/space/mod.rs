//! Model spaces: which assemblies are candidates, how to draw and mutate one,
//! and a compact integer rank that names each (for the model bank).
//!
//! [`OrderSpace`] permutes the modules of each arm; [`AxesSpace`] picks X, Y
//! or Z for every joint axis not known in advance. Others (both at once,
//! mounting flips) implement [`ModelSpace`] the same way.

mod axes;
mod order;

pub use axes::AxesSpace;
pub use order::OrderSpace;

use crate::capacity::{MAX_ARMS, Rank};
#[cfg(test)]
use crate::kinematics::Axis;
use crate::kinematics::Model;
use rand_core::Rng;

/// Why a model space could not be built for a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpaceError {
    /// The number of models does not fit in a [`Rank`].
    TooLarge,
    /// A known axis names a position the robot does not have.
    UnknownPosition { position: usize },
    /// Every element is known: there is nothing to identify.
    Empty,
    /// A mutation rate outside (0, 1].
    BadMutationRate,
}

impl core::fmt::Display for SpaceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SpaceError::TooLarge => {
                write!(f, "the model space has more than 2^{} models", Rank::BITS)
            }
            SpaceError::UnknownPosition { position } => {
                write!(f, "chain position {position} does not exist")
            }
            SpaceError::Empty => f.write_str("nothing is unknown: the model space has one model"),
            SpaceError::BadMutationRate => f.write_str("expected a mutation rate in (0, 1]"),
        }
    }
}

/// `rate` if it is a probability in (0, 1].
fn check_mutation_rate(rate: f32) -> Result<f32, SpaceError> {
    if rate > 0.0 && rate <= 1.0 {
        Ok(rate)
    } else {
        Err(SpaceError::BadMutationRate)
    }
}

/// A discrete set of candidate models.
pub trait ModelSpace {
    /// How many models there are: M.
    fn size(&self) -> Rank;

    /// How many elements a model has that can be wrong (for `h_abs`).
    fn elements(&self) -> usize;

    /// A model drawn uniformly from the space.
    fn random(&self, rng: &mut dyn Rng) -> Model;

    /// A child of `parent` by the space's exchange operator. It may equal the
    /// parent; the caller redraws.
    fn mutate(&self, parent: &Model, rng: &mut dyn Rng) -> Model;

    /// The rank of `model` in `0..size()`; `None` if it is not in the space.
    fn rank(&self, model: &Model) -> Option<Rank>;

    /// The model of rank `rank`; `None` for `rank >= size()`.
    fn unrank(&self, rank: Rank) -> Option<Model>;

    /// `h_abs`: how many elements of `model` differ from `reference`.
    fn wrong_elements(&self, model: &Model, reference: &Model) -> usize;

    /// The space as a product over the robot's arms: the number of choices
    /// of each arm, in arm order. The rank is their mixed radix, first arm
    /// most significant, and the slots of an arm depend on its digit alone.
    fn arm_sizes(&self) -> heapless::Vec<Rank, MAX_ARMS>;
}

#[cfg(test)]
mod tests;
