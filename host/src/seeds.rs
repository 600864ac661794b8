//! The seeds of a run: one run seed and a trial index give the seeds of
//! the trial's hidden truth, its identifier and its plant, so that a
//! result depends on neither the thread count nor the driver (`simulate`,
//! `identify`, the module simulator all derive theirs the same way).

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
