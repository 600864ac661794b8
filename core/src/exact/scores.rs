//! Where the exact strategy keeps its scores: one byte per candidate of
//! every arm, and, for an arm it samples, the tests made so far. On a
//! microcontroller a [`heapless::Vec`] of fixed capacity, without a
//! history; a driver with a heap can bring a store sized to the problem.
//!
//! Not here: what a score means ([`super::Exact`]).

use crate::kinematics::JointVector;

/// A test made: the motion from `q0` to `target` of arm `arm`, and whether
/// it touched. Kept so that a candidate first scored late is scored on
/// every test before it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recorded {
    pub q0: JointVector,
    pub target: JointVector,
    pub arm: u8,
    pub collided: bool,
    /// The spacing of its checked points ([`super::ExactTest::spacing`]).
    pub spacing: f32,
}

/// One byte per candidate, empty until [`Scores::reset`], and optionally
/// the tests made since.
pub trait Scores: Default {
    /// The most bytes [`Scores::reset`] holds.
    const CAPACITY: usize;
    /// Holds `len` bytes, each `value`, and no tests, from now on; `false`,
    /// and holds nothing, when it cannot hold that many.
    fn reset(&mut self, len: usize, value: u8) -> bool;
    /// The bytes held, one per candidate.
    fn as_slice(&self) -> &[u8];
    /// The bytes held, to score.
    fn as_mut_slice(&mut self) -> &mut [u8];
    /// Whether [`Scores::record`] keeps tests. Without, an arm with more
    /// candidates than are scored every test cannot be sampled (and the
    /// code that samples one is not built in).
    const KEEPS_HISTORY: bool = false;
    /// Keeps `test`; `false` when it is not kept.
    fn record(&mut self, test: Recorded) -> bool {
        let _ = test;
        false
    }
    /// The tests kept, oldest first.
    fn recorded(&self) -> &[Recorded] {
        &[]
    }
}

/// At most `N` candidates, in place: the store without a heap.
pub type InlineScores<const N: usize> = heapless::Vec<u8, N>;

impl<const N: usize> Scores for heapless::Vec<u8, N> {
    const CAPACITY: usize = N;

    fn reset(&mut self, len: usize, value: u8) -> bool {
        self.clear();
        self.resize(len, value).is_ok()
    }

    fn as_slice(&self) -> &[u8] {
        self
    }

    fn as_mut_slice(&mut self) -> &mut [u8] {
        self
    }
}
