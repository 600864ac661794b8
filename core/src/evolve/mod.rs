//! The (μ+λ) evolution strategy of section III-A: a fixed-size population
//! with its error vector h (eq. 4), the bank of every model examined, and the
//! step that turns one population into the next.

mod bank;
mod population;
mod strategy;

pub use bank::{BankFull, BankKey, ModelBank};
pub use population::Population;
pub use strategy::{EvolutionParams, EvolutionStats, evolve};

#[cfg(test)]
mod tests;
