//! Algorithm 1: propose α short motions, predict each candidate's collision
//! probability over β joint-sensor samples, keep the motion whose
//! predictions vary most among the γ fittest candidates.
//!
//! A prediction for one sample is "the straight joint-space path from `q0`
//! to the sample touches something", checked at `path_checks` evenly spaced
//! points, the end point first (`path_checks = 1` checks only the end point,
//! as the paper does). Ties between proposals keep the earlier one.
//!
//! The predictions are [`crate::predict`]'s: the verdicts of
//! [`crate::collision::model_collides`], with the work shared between models
//! that share arms.
//!
//! Stack: [`select_test`] keeps its [`Predictor`] (21 KB for μ+λ = 90, see
//! [`POOL_CAPSULES`]), the best proposal so far and the one being judged
//! (0.6 KB each) and the joint motions of one checked point (0.2 KB) on the
//! stack, besides the identifier itself: the points of a path are posed as
//! they are checked, not held.

use crate::evolve::Population;
use crate::kinematics::{JointMotions, JointVector, PosedRobot, Robot};
use crate::predict::Predictor;
use crate::random::within_limits;
use crate::sensor::SensorPdf;
use crate::world::World;
use rand_core::Rng;

/// Most joint-sensor samples per proposal (β).
pub const MAX_SAMPLES: usize = 8;
/// Most points checked along one sampled path.
pub const MAX_PATH_CHECKS: usize = 8;
/// Posed capsules a prediction keeps for the cross-arm checks (see
/// [`crate::predict`]): 12 KB, room for 28 distinct free arms of Baxter.
/// On the Baxter order problem 512 is no faster, 128 is 10 % slower.
pub const POOL_CAPSULES: usize = 256;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectParams {
    /// α: motions proposed. 1 makes every test a random motion.
    pub proposals: usize,
    /// β: joint-sensor samples per motion.
    pub samples: usize,
    /// γ: the fittest models whose disagreement is maximised.
    pub judges: usize,
    /// Joint-space length of a motion (rad, or m for prismatic joints).
    pub step_size: f32,
    pub sensor: SensorPdf,
    pub path_checks: usize,
}

/// The chosen test: where to move and what each model predicts.
#[derive(Clone, Debug)]
pub struct Selection<const P: usize> {
    pub target: JointVector,
    /// `c_m`: per population slot, the fraction of samples predicting contact.
    pub predicted: heapless::Vec<f32, P>,
    /// Variance of `predicted` over the γ fittest.
    pub variance: f32,
}

struct Proposal {
    target: JointVector,
    samples: heapless::Vec<JointVector, MAX_SAMPLES>,
}

impl Proposal {
    fn draw(robot: &Robot, q0: &JointVector, params: &SelectParams, rng: &mut dyn Rng) -> Proposal {
        let mut random = *q0;
        within_limits(rng, robot, 0..robot.module_count(), &mut random);
        let distance = q0.distance(&random);
        let t = if distance > params.step_size {
            params.step_size / distance
        } else {
            1.0
        };
        let target = robot.clamp(&q0.lerp(&random, t));
        let mut samples = heapless::Vec::new();
        for _ in 0..params.samples.clamp(1, MAX_SAMPLES) {
            let mut sample = target;
            for (value, module) in sample.as_mut_slice().iter_mut().zip(robot.modules()) {
                *value = module
                    .joint
                    .clamp(*value + params.sensor.sample(module.joint.accuracy, rng));
            }
            // The loop runs at most MAX_SAMPLES times: never refused.
            if samples.push(sample).is_err() {
                break;
            }
        }
        Proposal { target, samples }
    }
}

/// The checked points of every sample path of a proposal, posed once per
/// prediction and shared by all models. The samples differ in every joint
/// (each draws its own sensor error), so nothing carries over from one
/// sample to the next; one point's joint motions are held at a time.
struct CheckPoints<'p> {
    robot: &'p Robot,
    q0: &'p JointVector,
    proposal: &'p Proposal,
    per_sample: usize,
}

impl<'p> CheckPoints<'p> {
    fn new(
        robot: &'p Robot,
        q0: &'p JointVector,
        proposal: &'p Proposal,
        path_checks: usize,
    ) -> Self {
        CheckPoints {
            robot,
            q0,
            proposal,
            per_sample: path_checks.clamp(1, MAX_PATH_CHECKS),
        }
    }

    /// The checked points of one sample's path, end point first: it is the
    /// likeliest to touch.
    fn path<'s>(&'s self, sample: &'s JointVector) -> impl Iterator<Item = JointMotions> + 's {
        (1..=self.per_sample).rev().map(move |k| {
            let point = self.q0.lerp(sample, k as f32 / self.per_sample as f32);
            JointMotions::new(self.robot, &point)
        })
    }

    /// `c_m` of each of the predictor's members, into `out`: the fraction
    /// of samples whose path touches. A path stops being checked for a
    /// model at its first contact.
    fn predict<const P: usize, const C: usize>(
        &self,
        predictor: &mut Predictor<'_, P, C>,
        scratch: &mut PosedRobot,
        out: &mut [f32],
    ) {
        let members = predictor.members().len();
        let mut hits = [0u8; P];
        for sample in &self.proposal.samples {
            let mut undecided = [false; P];
            let undecided = undecided.get_mut(..members).unwrap_or_default();
            undecided.fill(true);
            for motions in self.path(sample) {
                predictor.find_contacts(&motions, undecided, scratch);
                if !undecided.contains(&true) {
                    break;
                }
            }
            for (hit, &free) in hits.iter_mut().zip(undecided.iter()) {
                *hit += u8::from(!free);
            }
        }
        let samples = self.proposal.samples.len();
        for (value, &hit) in out.iter_mut().zip(hits.iter()) {
            *value = f32::from(hit) / samples.max(1) as f32;
        }
    }
}

fn variance(values: impl Iterator<Item = f32> + Clone) -> f32 {
    let (n, sum) = values
        .clone()
        .fold((0u32, 0.0f32), |(n, s), v| (n + 1, s + v));
    if n == 0 {
        return 0.0;
    }
    let mean = sum / n as f32;
    values.map(|v| (v - mean) * (v - mean)).sum::<f32>() / n as f32
}

/// Algorithm 1 over `population` from the configuration `q0`. Never
/// inlined: its stack is not added to its callers' (see the module doc).
#[inline(never)]
pub fn select_test<const P: usize>(
    robot: &Robot,
    world: &World,
    population: &Population<P>,
    q0: &JointVector,
    params: &SelectParams,
    rng: &mut dyn Rng,
    scratch: &mut PosedRobot,
) -> Selection<P> {
    let models = population.models();
    let mut judges = [0u16; P];
    let judge_count = population.fittest_k(params.judges.max(1), &mut judges);
    let judges = judges.get(..judge_count).unwrap_or_default();

    let mut predicted: heapless::Vec<f32, P> = models.iter().map(|_| f32::NAN).collect();
    let mut best: Option<(Proposal, f32)> = None;
    let mut judged = [0.0f32; P];
    let mut predictor: Predictor<'_, P, POOL_CAPSULES> = Predictor::new(robot, world, models);
    predictor.plan(judges);
    for _ in 0..params.proposals.max(1) {
        let proposal = Proposal::draw(robot, q0, params, rng);
        let points = CheckPoints::new(robot, q0, &proposal, params.path_checks);
        points.predict(&mut predictor, scratch, &mut judged);
        let spread = variance(judged.iter().take(judge_count).copied());
        if best.as_ref().is_none_or(|(_, v)| spread > *v) {
            for (&slot, &value) in judges.iter().zip(judged.iter()) {
                if let Some(p) = predicted.get_mut(usize::from(slot)) {
                    *p = value;
                }
            }
            best = Some((proposal, spread));
        }
    }
    let Some((proposal, spread)) = best else {
        return Selection {
            target: *q0,
            predicted,
            variance: 0.0,
        };
    };
    // The other models only need predicting for the chosen motion.
    let others: heapless::Vec<u16, P> = (0..models.len() as u16)
        .filter(|slot| !judges.contains(slot))
        .collect();
    predictor.plan(&others);
    let mut values = [0.0f32; P];
    let points = CheckPoints::new(robot, q0, &proposal, params.path_checks);
    points.predict(&mut predictor, scratch, &mut values);
    for (&slot, &value) in others.iter().zip(values.iter()) {
        if let Some(p) = predicted.get_mut(usize::from(slot)) {
            *p = value;
        }
    }
    Selection {
        target: proposal.target,
        predicted,
        variance: spread,
    }
}

#[cfg(test)]
mod tests;
