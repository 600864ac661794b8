use super::{ModelSpace, SpaceError};
use crate::capacity::{MAX_ARMS, Rank};
use crate::kinematics::{Axis, Model, Robot};
use crate::random::{below, chance};
use rand_core::Rng;

/// Joint axes: every position not in `known` turns about X, Y or Z of its
/// joint frame; modules stay in the built order. M = 3^(unknown). Mutation:
/// each unknown axis becomes one of the other two with the mutation rate,
/// by default the paper's 1/(unknown) (its 1/(N − 1), axes 2 through N).
#[derive(Clone, Debug)]
pub struct AxesSpace {
    nominal: Model,
    /// Bit `p` set: position `p`'s axis is known (its nominal axis).
    known: u32,
    unknown: usize,
    size: Rank,
    /// Unknown axes on each arm.
    unknown_per_arm: heapless::Vec<u32, MAX_ARMS>,
    mutation_rate: f32,
}

impl AxesSpace {
    /// `known`: chain positions whose axis is given (the paper: the first).
    pub fn new(robot: &Robot, known: &[usize]) -> Result<Self, SpaceError> {
        let nominal = Model::nominal(robot);
        let mut mask = 0u32;
        for &position in known {
            if position >= nominal.len() {
                return Err(SpaceError::UnknownPosition { position });
            }
            mask |= 1 << position;
        }
        let unknown = nominal.len() - mask.count_ones() as usize;
        if unknown == 0 {
            return Err(SpaceError::Empty);
        }
        let size = Rank::from(3u8)
            .checked_pow(unknown as u32)
            .ok_or(SpaceError::TooLarge)?;
        let unknown_per_arm = robot
            .arms()
            .iter()
            .map(|arm| arm.positions().filter(|&p| mask & (1 << p) == 0).count() as u32)
            .collect();
        Ok(AxesSpace {
            nominal,
            known: mask,
            unknown,
            size,
            unknown_per_arm,
            mutation_rate: 1.0 / unknown as f32,
        })
    }

    /// The same space with each unknown axis changing with probability
    /// `rate`, which must be in (0, 1].
    pub fn with_mutation_rate(mut self, rate: f32) -> Result<Self, SpaceError> {
        self.mutation_rate = super::check_mutation_rate(rate)?;
        Ok(self)
    }

    /// The probability that an unknown axis changes in [`ModelSpace::mutate`].
    pub fn mutation_rate(&self) -> f32 {
        self.mutation_rate
    }

    /// Whether chain position `position`'s axis is given (not searched).
    pub fn is_known(&self, position: usize) -> bool {
        self.known & (1 << position) != 0
    }
}

impl ModelSpace for AxesSpace {
    fn size(&self) -> Rank {
        self.size
    }

    fn elements(&self) -> usize {
        self.unknown
    }

    fn random(&self, rng: &mut dyn Rng) -> Model {
        let mut model = self.nominal;
        for (position, slot) in model.slots_mut().iter_mut().enumerate() {
            if !self.is_known(position) {
                slot.axis = Axis::from_index(below(rng, 3)).unwrap_or(Axis::Z);
            }
        }
        model
    }

    fn mutate(&self, parent: &Model, rng: &mut dyn Rng) -> Model {
        let mut child = *parent;
        for (position, slot) in child.slots_mut().iter_mut().enumerate() {
            if !self.is_known(position) && chance(rng, self.mutation_rate) {
                let shift = 1 + below(rng, 2);
                slot.axis = Axis::from_index((slot.axis.index() + shift) % 3).unwrap_or(Axis::Z);
            }
        }
        child
    }

    /// Base 3, first unknown position most significant.
    fn rank(&self, model: &Model) -> Option<Rank> {
        if model.len() != self.nominal.len() {
            return None;
        }
        let mut rank: Rank = 0;
        for (position, (slot, nominal)) in
            model.slots().iter().zip(self.nominal.slots()).enumerate()
        {
            if slot.module != nominal.module {
                return None;
            }
            if self.is_known(position) {
                if slot.axis != nominal.axis {
                    return None;
                }
            } else {
                rank = rank * 3 + slot.axis.index() as Rank;
            }
        }
        Some(rank)
    }

    fn unrank(&self, rank: Rank) -> Option<Model> {
        if rank >= self.size {
            return None;
        }
        let mut model = self.nominal;
        let mut rest = rank;
        for (position, slot) in model.slots_mut().iter_mut().enumerate().rev() {
            if !self.is_known(position) {
                slot.axis = Axis::from_index((rest % 3) as usize)?;
                rest /= 3;
            }
        }
        Some(model)
    }

    fn wrong_elements(&self, model: &Model, reference: &Model) -> usize {
        model.count_differing(reference, |a, b| a.axis == b.axis)
    }

    fn arm_sizes(&self) -> heapless::Vec<Rank, MAX_ARMS> {
        self.unknown_per_arm
            .iter()
            .map(|&n| Rank::from(3u8).saturating_pow(n))
            .collect()
    }
}
