//! One model-space type for the drivers: order or axes, chosen by config.

use bodyschema_core::capacity::{MAX_ARMS, Rank};
use bodyschema_core::kinematics::Model;
use bodyschema_core::space::{AxesSpace, ModelSpace, OrderSpace, SpaceError};
use rand_core::Rng;

#[derive(Clone, Debug)]
pub enum AnySpace {
    Order(OrderSpace),
    Axes(AxesSpace),
}

impl AnySpace {
    /// The same space with its exchange operator's per-element probability
    /// set to `rate`, in (0, 1].
    pub fn with_mutation_rate(self, rate: f32) -> Result<AnySpace, SpaceError> {
        Ok(match self {
            AnySpace::Order(space) => AnySpace::Order(space.with_mutation_rate(rate)?),
            AnySpace::Axes(space) => AnySpace::Axes(space.with_mutation_rate(rate)?),
        })
    }

    /// The per-element probability of the exchange operator.
    pub fn mutation_rate(&self) -> f32 {
        match self {
            AnySpace::Order(space) => space.mutation_rate(),
            AnySpace::Axes(space) => space.mutation_rate(),
        }
    }

    fn inner(&self) -> &dyn ModelSpace {
        match self {
            AnySpace::Order(space) => space,
            AnySpace::Axes(space) => space,
        }
    }
}

impl ModelSpace for AnySpace {
    fn size(&self) -> Rank {
        self.inner().size()
    }
    fn elements(&self) -> usize {
        self.inner().elements()
    }
    fn random(&self, rng: &mut dyn Rng) -> Model {
        self.inner().random(rng)
    }
    fn mutate(&self, parent: &Model, rng: &mut dyn Rng) -> Model {
        self.inner().mutate(parent, rng)
    }
    fn rank(&self, model: &Model) -> Option<Rank> {
        self.inner().rank(model)
    }
    fn unrank(&self, rank: Rank) -> Option<Model> {
        self.inner().unrank(rank)
    }
    fn wrong_elements(&self, model: &Model, reference: &Model) -> usize {
        self.inner().wrong_elements(model, reference)
    }
    fn arm_sizes(&self) -> heapless::Vec<Rank, MAX_ARMS> {
        self.inner().arm_sizes()
    }
}
