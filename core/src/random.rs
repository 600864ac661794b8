//! Small sampling helpers over any `rand_core::Rng`, so that every driver
//! draws the same numbers from the same seed, and the seeds of one trial.

use crate::kinematics::{JointVector, Robot};
use rand_core::Rng;

/// Uniform in `[0, 1)`, 24 bits of resolution.
#[inline]
pub fn unit<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// Uniform in `[lo, hi)`.
#[inline]
pub fn uniform<R: Rng + ?Sized>(rng: &mut R, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * unit(rng)
}

/// Uniform integer in `0..n` (`0` when `n == 0`), by widening multiply.
#[inline]
pub fn below<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    ((u64::from(rng.next_u32()) * n as u64) >> 32) as usize
}

/// `true` with probability `p`.
#[inline]
pub fn chance<R: Rng + ?Sized>(rng: &mut R, p: f32) -> bool {
    unit(rng) < p
}

/// Draws the values of `q`'s joints in `joints` (module indices) uniformly
/// within their limits, in index order; the other joints keep theirs.
pub fn within_limits<R: Rng + ?Sized>(
    rng: &mut R,
    robot: &Robot,
    joints: core::ops::Range<usize>,
    q: &mut JointVector,
) {
    for (index, (value, module)) in q.as_mut_slice().iter_mut().zip(robot.modules()).enumerate() {
        if joints.contains(&index) {
            *value = uniform(rng, module.joint.lower, module.joint.upper);
        }
    }
}

/// The seeds of one trial, derived from the run's seed and the trial index
/// (SplitMix64), so that a trial's result does not depend on thread count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialSeeds {
    pub truth: u64,
    pub identifier: u64,
    pub plant: u64,
}

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl TrialSeeds {
    pub fn new(seed: u64, trial: usize) -> TrialSeeds {
        let mut state = seed ^ (trial as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
        TrialSeeds {
            truth: splitmix64(&mut state),
            identifier: splitmix64(&mut state),
            plant: splitmix64(&mut state),
        }
    }
}
