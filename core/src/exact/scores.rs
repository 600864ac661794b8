//! Where the exact strategy keeps its scores: one byte per candidate of
//! every arm. On a microcontroller a [`heapless::Vec`] of fixed capacity;
//! a driver with a heap can bring a store sized to the problem.
//!
//! Not here: what a score means ([`super::Exact`]).

/// One byte per candidate, empty until [`Scores::reset`].
pub trait Scores: Default {
    /// Holds `len` bytes, each `value`, from now on; `false`, and holds
    /// nothing, when it cannot hold that many.
    fn reset(&mut self, len: usize, value: u8) -> bool;
    /// The bytes held, one per candidate.
    fn as_slice(&self) -> &[u8];
    /// The bytes held, to score.
    fn as_mut_slice(&mut self) -> &mut [u8];
}

/// At most `N` candidates, in place: the store without a heap.
pub type InlineScores<const N: usize> = heapless::Vec<u8, N>;

impl<const N: usize> Scores for heapless::Vec<u8, N> {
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
