use crate::capacity::Rank;

/// [`ModelBank::insert`] on a full bank, or with a rank too wide for its
/// key type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BankFull;

impl core::fmt::Display for BankFull {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("the model bank is full")
    }
}

/// How the bank stores one rank: `u64` for spaces of at most 2^64 models,
/// `u32` halves the bank for spaces of at most 2^32 (Baxter's order has
/// 25.4 million). A larger space (a [`Rank`] is a `u128` with the
/// `large-robots` feature) runs the exact strategy, which needs no bank.
pub trait BankKey: Copy + Ord + core::fmt::Debug {
    /// The key of `rank`, `None` when it does not fit.
    fn from_rank(rank: Rank) -> Option<Self>;
}

impl BankKey for u64 {
    #[allow(
        clippy::useless_conversion,
        reason = "a Rank is a u64 without large-robots"
    )]
    fn from_rank(rank: Rank) -> Option<Self> {
        u64::try_from(rank).ok()
    }
}

impl BankKey for u32 {
    fn from_rank(rank: Rank) -> Option<Self> {
        u32::try_from(rank).ok()
    }
}

/// The ranks of every model that has entered the population: a sorted,
/// fixed-capacity set of `B` keys of type `K`. A model is examined at most
/// once; when the bank is full, [`ModelBank::insert`] refuses and the caller
/// decides.
#[derive(Clone, Debug)]
pub struct ModelBank<const B: usize, K = u64> {
    ranks: heapless::Vec<K, B>,
}

impl<const B: usize, K: BankKey> Default for ModelBank<B, K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const B: usize, K: BankKey> ModelBank<B, K> {
    pub fn new() -> Self {
        ModelBank {
            ranks: heapless::Vec::new(),
        }
    }

    /// Whether every rank of a space of `models` models fits the key type.
    pub fn holds_ranks_of(models: Rank) -> bool {
        K::from_rank(models.saturating_sub(1)).is_some()
    }

    pub fn contains(&self, rank: Rank) -> bool {
        K::from_rank(rank).is_some_and(|key| self.ranks.binary_search(&key).is_ok())
    }

    /// `Ok(true)` if added, `Ok(false)` if already there, `Err(BankFull)` if
    /// full and not there, or if `rank` does not fit the key type.
    pub fn insert(&mut self, rank: Rank) -> Result<bool, BankFull> {
        let key = K::from_rank(rank).ok_or(BankFull)?;
        match self.ranks.binary_search(&key) {
            Ok(_) => Ok(false),
            Err(at) => self
                .ranks
                .insert(at, key)
                .map(|()| true)
                .map_err(|_| BankFull),
        }
    }

    /// How many distinct models have been examined.
    pub fn len(&self) -> usize {
        self.ranks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ranks.is_empty()
    }

    pub fn is_full(&self) -> bool {
        self.ranks.is_full()
    }

    pub const fn capacity(&self) -> usize {
        B
    }
}
