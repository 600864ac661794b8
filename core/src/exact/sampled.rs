//! The arms too large to score every candidate of on every test
//! ([`super::ExactParams::sampled_above`]): from the first test on, only
//! `sample_start` of their candidates, evenly spaced in rank, are scored;
//! after each test of such an arm, more of its candidates are scored on
//! every test kept: the unscored neighbours of those that matter first,
//! then uniform draws. The arm is closed once every neighbour of those
//! that matter has been scored; [`super::Exact`] then confirms its best on
//! tests chosen against uniform draws of the arm before the arm counts as
//! identified.
//!
//! A neighbour differs from its candidate by one exchange within the arm:
//! two slots swapped, one slot moved elsewhere in the arm, or one axis
//! changed. Those not in the model space are skipped.
//!
//! Not here: scoring on the test just made, and the stop rule
//! ([`super::Exact`]).

use super::{
    DRAWS_SCORED, Exact, MAX_SAMPLE, NEIGHBOURS_SCORED, Needs, StillDraw, UNSCORED, Verdict,
    predict_path,
};
use super::{DROPPED, MOST_MISMATCHES, Scores, slices::ArmSlices};
use crate::capacity::Rank;
use crate::collision::ScreenedWorld;
use crate::kinematics::{Arm, Axis, Model, Robot};
use crate::random::below;
use crate::space::ModelSpace;
use core::ops::Range;
use rand_core::Rng;

/// Unscored candidates of one arm waiting to be scored together.
type Batch = heapless::Vec<usize, MAX_SAMPLE>;

impl<T: Scores> Exact<T> {
    /// After a test of the sampled arm `arm`: scores up to
    /// [`NEIGHBOURS_SCORED`] unscored neighbours of the candidates that
    /// matter (from a random one on), then up to [`DRAWS_SCORED`] uniform
    /// draws, on every test kept. The arm is closed when every neighbour of
    /// those that matter was scored and none scored now matters.
    pub(super) fn explore<S: ModelSpace>(
        &mut self,
        space: &S,
        robot: &Robot,
        world: &ScreenedWorld<'_>,
        arm: usize,
        rng: &mut dyn Rng,
    ) {
        let Some(factor) = self.factors.get(arm).copied() else {
            return;
        };
        let range = robot.arms().get(arm).map_or(0..0, Arm::positions);
        let deepest = self.deepest_relevant();
        let mut batch = Batch::new();
        let mut scored = 0usize;
        let mut closed = true;
        let start = below(rng, factor.size.max(1));
        for step in 0..factor.size {
            let index = (start + step) % factor.size;
            let matters = self
                .scores
                .as_slice()
                .get(factor.offset + index)
                .is_some_and(|&s| s < UNSCORED && s.saturating_sub(factor.best) <= deepest);
            if !matters {
                continue;
            }
            if scored >= NEIGHBOURS_SCORED {
                closed = false;
                break;
            }
            let Some(model) = space.unrank(index as Rank * factor.weight) else {
                continue;
            };
            if batch.len() > MAX_SAMPLE / 2 {
                scored += batch.len();
                closed &= !self.score_late(space, robot, world, arm, &batch, rng);
                batch.clear();
            }
            neighbours(&model, range.clone(), |neighbour| {
                let Some(next) = space
                    .rank(&neighbour)
                    .map(|rank| (rank / factor.weight.max(1)) as usize % factor.size.max(1))
                else {
                    return;
                };
                let unscored = self.scores.as_slice().get(factor.offset + next) == Some(&UNSCORED);
                // A neighbour left out this time: the arm is not closed.
                if unscored && !batch.contains(&next) && batch.push(next).is_err() {
                    closed = false;
                }
            });
        }
        closed &= !self.score_late(space, robot, world, arm, &batch, rng);
        batch.clear();
        for _ in 0..DRAWS_SCORED {
            let index = below(rng, factor.size.max(1));
            let unscored = self.scores.as_slice().get(factor.offset + index) == Some(&UNSCORED);
            if unscored && !batch.contains(&index) && batch.push(index).is_err() {
                break;
            }
        }
        closed &= !self.score_late(space, robot, world, arm, &batch, rng);
        self.rescore(arm);
        if let Some(factor) = self.factors.get_mut(arm) {
            factor.closed = closed;
        }
    }

    /// Scores the unscored candidates `batch` of arm `arm` on every test of
    /// the arm kept, each until it is more than the margin behind the
    /// arm's best (then dropped); whether one of them matters.
    fn score_late<S: ModelSpace>(
        &mut self,
        space: &S,
        robot: &Robot,
        world: &ScreenedWorld<'_>,
        arm: usize,
        batch: &[usize],
        rng: &mut dyn Rng,
    ) -> bool {
        let Some(factor) = self.factors.get(arm).copied() else {
            return false;
        };
        if batch.is_empty() {
            return false;
        }
        let limit = factor.best.saturating_add(self.margin);
        let mut mismatches = [0u8; MAX_SAMPLE];
        let mut members: heapless::Vec<usize, MAX_SAMPLE> = heapless::Vec::new();
        let mut slices = ArmSlices::new();
        let mut verdicts = [Verdict::Free; MAX_SAMPLE];
        let mut drawn = StillDraw::new();
        let mut still = None;
        self.draw_still(robot, arm, rng, &mut drawn);
        let bounds = self.bounds(robot, arm);
        for t in 0..self.scores.recorded().len() {
            let Some(test) = self.scores.recorded().get(t).copied() else {
                break;
            };
            if usize::from(test.arm) != arm {
                continue;
            }
            members.clear();
            slices.clear();
            for (k, (&index, &m)) in batch.iter().zip(&mismatches).enumerate() {
                // As many as `batch`, at most MAX_SAMPLE: never refused.
                if m <= limit
                    && (members.push(k).is_err()
                        || slices
                            .push(&Self::slice(space, robot, &factor, arm, index))
                            .is_err())
                {
                    break;
                }
            }
            if members.is_empty() {
                break;
            }
            self.pose_still(space, robot, world, &test.q0, &drawn, &mut still);
            let verdicts = verdicts.get_mut(..slices.len()).unwrap_or_default();
            predict_path(
                &bounds,
                world,
                arm,
                &slices,
                &test.q0,
                &test.target,
                test.spacing,
                still.as_ref(),
                Needs::for_flag(test.collided),
                verdicts,
            );
            for (&k, verdict) in members.iter().zip(verdicts.iter()) {
                if let Some(m) = mismatches.get_mut(k)
                    && verdict.contradicts(test.collided)
                {
                    *m = m.saturating_add(1).min(MOST_MISMATCHES);
                }
            }
        }
        let deepest = self.deepest_relevant();
        let mut matters = false;
        for (&index, &m) in batch.iter().zip(&mismatches) {
            let Some(score) = self.scores.as_mut_slice().get_mut(factor.offset + index) else {
                continue;
            };
            *score = if m > limit { DROPPED } else { m };
            matters |= m <= limit && m.saturating_sub(factor.best) <= deepest;
        }
        // Counted again by the rescore that ends the exploration.
        matters
    }
}

/// Calls `each` with every model that differs from `model` by one exchange
/// within the positions `arm`: two slots swapped, one slot moved to another
/// position (the slots between shift by one), or one axis changed.
fn neighbours(model: &Model, arm: Range<usize>, mut each: impl FnMut(Model)) {
    for i in arm.clone() {
        for j in arm.clone() {
            let mut next = *model;
            let slots = next.slots_mut();
            if i < j {
                slots.swap(i, j);
                each(next);
            }
            // A move to the next position is the swap above.
            if i + 1 < j {
                let mut moved = *model;
                if let Some(run) = moved.slots_mut().get_mut(i..=j) {
                    run.rotate_left(1);
                }
                each(moved);
                let mut moved = *model;
                if let Some(run) = moved.slots_mut().get_mut(i..=j) {
                    run.rotate_right(1);
                }
                each(moved);
            }
        }
        for axis in Axis::ALL {
            let mut next = *model;
            if let Some(slot) = next.slots_mut().get_mut(i)
                && slot.axis != axis
            {
                slot.axis = axis;
                each(next);
            }
        }
    }
}
