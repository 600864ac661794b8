use super::{ModelSpace, SpaceError};
use crate::capacity::{MAX_ARMS, MAX_MODULES, Rank};
use crate::kinematics::{Model, Robot};
use crate::random::{below, chance};
use rand_core::Rng;

/// Module order: each arm's modules in any order, each keeping its own axis.
/// M = Π (N_arm!). Mutation: each position swaps, with the mutation rate,
/// with another random position of its arm (the modules of each arm are
/// known). The rate defaults to the paper's 1/N, N the modules of the whole
/// model (1/14 for Baxter).
#[derive(Clone, Debug)]
pub struct OrderSpace {
    nominal: Model,
    /// (first position, length) of each arm.
    arms: heapless::Vec<(usize, usize), MAX_ARMS>,
    size: Rank,
    mutation_rate: f32,
}

fn factorial(n: usize) -> Option<u64> {
    (1..=n as u64).try_fold(1u64, |acc, k| acc.checked_mul(k))
}

impl OrderSpace {
    pub fn new(robot: &Robot) -> Result<Self, SpaceError> {
        let mut arms = heapless::Vec::new();
        let mut size: Rank = 1;
        for arm in robot.arms() {
            let (first, len) = (usize::from(arm.first), usize::from(arm.len));
            let count = factorial(len).ok_or(SpaceError::TooLarge)?;
            size = size
                .checked_mul(Rank::from(count))
                .ok_or(SpaceError::TooLarge)?;
            // A robot has at most MAX_ARMS arms, so this is never refused.
            arms.push((first, len)).map_err(|_| SpaceError::TooLarge)?;
        }
        if size <= 1 {
            return Err(SpaceError::Empty);
        }
        Ok(OrderSpace {
            nominal: Model::nominal(robot),
            arms,
            size,
            mutation_rate: 1.0 / robot.module_count() as f32,
        })
    }

    /// The same space with each position swapping with probability `rate`,
    /// which must be in (0, 1].
    pub fn with_mutation_rate(mut self, rate: f32) -> Result<Self, SpaceError> {
        self.mutation_rate = super::check_mutation_rate(rate)?;
        Ok(self)
    }

    /// The probability that a position starts a swap in [`ModelSpace::mutate`].
    pub fn mutation_rate(&self) -> f32 {
        self.mutation_rate
    }

    /// Each module's axis as built: it travels with the module.
    fn axis_of(&self, module: u8) -> crate::kinematics::Axis {
        self.nominal
            .slot(usize::from(module))
            .map_or(crate::kinematics::Axis::Z, |s| s.axis)
    }

    fn restore_axes(&self, model: &mut Model) {
        for slot in model.slots_mut() {
            slot.axis = self.axis_of(slot.module);
        }
    }
}

impl ModelSpace for OrderSpace {
    fn size(&self) -> Rank {
        self.size
    }

    fn elements(&self) -> usize {
        self.nominal.len()
    }

    fn random(&self, rng: &mut dyn Rng) -> Model {
        let mut model = self.nominal;
        let slots = model.slots_mut();
        for &(first, len) in &self.arms {
            let Some(arm) = slots.get_mut(first..first + len) else {
                continue;
            };
            for i in (1..len).rev() {
                arm.swap(i, below(rng, i + 1));
            }
        }
        model
    }

    fn mutate(&self, parent: &Model, rng: &mut dyn Rng) -> Model {
        let mut child = *parent;
        let slots = child.slots_mut();
        for &(first, len) in &self.arms {
            let Some(arm) = slots.get_mut(first..first + len) else {
                continue;
            };
            for i in 0..len {
                if len > 1 && chance(rng, self.mutation_rate) {
                    // Another position: uniform over the other len - 1.
                    let mut j = below(rng, len - 1);
                    if j >= i {
                        j += 1;
                    }
                    arm.swap(i, j);
                }
            }
        }
        self.restore_axes(&mut child);
        child
    }

    /// Mixed radix over arms of each arm's Lehmer code.
    fn rank(&self, model: &Model) -> Option<Rank> {
        if model.len() != self.nominal.len() {
            return None;
        }
        let mut rank: Rank = 0;
        for &(first, len) in &self.arms {
            let arm = model.slots().get(first..first + len)?;
            let mut seen = [false; MAX_MODULES];
            let mut code: u64 = 0;
            for (i, slot) in arm.iter().enumerate() {
                let local = usize::from(slot.module)
                    .checked_sub(first)
                    .filter(|&m| m < len)?;
                if seen.get(local).copied().unwrap_or(true)
                    || slot.axis != self.axis_of(slot.module)
                {
                    return None;
                }
                let smaller_unseen = seen.iter().take(local).filter(|s| !**s).count() as u64;
                *seen.get_mut(local)? = true;
                code = code * (len - i) as u64 + smaller_unseen;
            }
            rank = rank
                .checked_mul(Rank::from(factorial(len)?))?
                .checked_add(Rank::from(code))?;
        }
        Some(rank)
    }

    fn unrank(&self, rank: Rank) -> Option<Model> {
        if rank >= self.size {
            return None;
        }
        let mut model = self.nominal;
        let mut rest = rank;
        // Arms were combined first-major: peel off the last arm first.
        for &(first, len) in self.arms.iter().rev() {
            let count = Rank::from(factorial(len)?);
            // Below one arm's factorial, which is a u64.
            #[allow(
                clippy::useless_conversion,
                reason = "a Rank is a u64 without large-robots"
            )]
            let mut code = u64::try_from(rest % count).ok()?;
            rest /= count;
            // Digits of the Lehmer code, last position first.
            let mut digits = [0usize; MAX_MODULES];
            for i in (0..len).rev() {
                let radix = (len - i) as u64;
                *digits.get_mut(i)? = (code % radix) as usize;
                code /= radix;
            }
            let mut unused = [true; MAX_MODULES];
            for i in 0..len {
                let digit = *digits.get(i)?;
                let local = (0..len)
                    .filter(|&m| unused.get(m).copied().unwrap_or(false))
                    .nth(digit)?;
                *unused.get_mut(local)? = false;
                model.slots_mut().get_mut(first + i)?.module = (first + local) as u8;
            }
        }
        self.restore_axes(&mut model);
        Some(model)
    }

    fn wrong_elements(&self, model: &Model, reference: &Model) -> usize {
        model.count_differing(reference, |a, b| a.module == b.module)
    }

    fn arm_sizes(&self) -> heapless::Vec<Rank, MAX_ARMS> {
        self.arms
            .iter()
            .map(|&(_, len)| factorial(len).map_or(Rank::MAX, Rank::from))
            .collect()
    }
}
