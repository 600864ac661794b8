/// [`ModelBank::insert`] on a full bank.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BankFull;

impl core::fmt::Display for BankFull {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("the model bank is full")
    }
}

/// The ranks of every model that has entered the population: a sorted,
/// fixed-capacity set. A model is examined at most once; when the bank is
/// full, [`ModelBank::insert`] refuses and the caller decides.
#[derive(Clone, Debug, Default)]
pub struct ModelBank<const B: usize> {
    ranks: heapless::Vec<u64, B>,
}

impl<const B: usize> ModelBank<B> {
    pub fn new() -> Self {
        ModelBank {
            ranks: heapless::Vec::new(),
        }
    }

    pub fn contains(&self, rank: u64) -> bool {
        self.ranks.binary_search(&rank).is_ok()
    }

    /// `Ok(true)` if added, `Ok(false)` if already there, `Err(BankFull)` if
    /// full and not there.
    pub fn insert(&mut self, rank: u64) -> Result<bool, BankFull> {
        match self.ranks.binary_search(&rank) {
            Ok(_) => Ok(false),
            Err(at) => self
                .ranks
                .insert(at, rank)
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
