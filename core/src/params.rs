//! The identifier's parameters: what they are, the paper's Table I values,
//! and their ranges, with a typed error naming the parameter that is out
//! of range.
//!
//! Every range is checked before a run starts, the capacities `P` and `B`
//! too ([`Params::check_capacity`]), so a driver can refuse a bad
//! configuration before anything moves. Values that would make a run hang
//! (millions of proposals, redraws or tests) are out of range; the bounds
//! are the constants below and each error's text names them.
//!
//! This module does not know configuration files: a driver maps a
//! [`Parameter`] to its own key.

use crate::capacity::Rank;
use crate::evolve::EvolutionParams;
use crate::exact::{ExactParams, MAX_PROPOSALS, MAX_SAMPLE};
use crate::identify::{Error, StopRule, Strategy};
use crate::select::{MAX_PATH_CHECKS, MAX_SAMPLES, SelectParams};
use crate::sensor::SensorPdf;

/// Most motions Algorithm 1 proposes per test (α), as many as the exact
/// strategy's proposals.
pub const MAX_ALPHA: usize = MAX_PROPOSALS;
/// Most draws allowed to find a child not yet examined.
pub const MAX_REDRAWS: u32 = 100_000;
/// Most tests one run may make: `max_iterations × tests_per_iteration`
/// (Table I: 50 × 30 = 1,500).
pub const MAX_TESTS: u64 = 100_000;

/// Everything the method needs besides the robot, the world and the space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// μ + λ.
    pub population: usize,
    pub evolution: EvolutionParams,
    pub selection: SelectParams,
    pub tests_per_iteration: u32,
    pub max_iterations: u32,
    /// Tests the confident rule needs (0 disables it).
    pub confirm_tests: u32,
    pub stop_rule: StopRule,
    pub strategy: Strategy,
    /// The exact strategy's parameters (its motions use
    /// `selection.step_size`).
    pub exact: ExactParams,
}

/// The paper's two problems, whose Table I values differ in
/// `tests_per_iteration`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperProblem {
    /// The order of the modules: 30 tests per iteration.
    Order,
    /// The axes of the modules: 10 tests per iteration.
    Axes,
}

/// A parameter of [`Params`], named in [`Error::Parameter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// μ + λ ([`Error::PopulationSize`] and the space size say more).
    Population,
    /// λ/μ.
    ChildrenPerParent,
    Tournament,
    SeedProbability,
    MaxRedraws,
    /// α.
    Alpha,
    /// β.
    Beta,
    /// γ.
    Gamma,
    StepSize,
    PathChecks,
    TestsPerIteration,
    MaxIterations,
    /// The truth rule without a true model.
    StopRule,
    ExactProposals,
    ExactSample,
    ExactFlipProbability,
    ExactConfidence,
    ExactCheckSpacing,
    ExactAimedCheckSpacing,
    ExactPatience,
    ExactBarrenPatience,
    ExactSampledAbove,
    ExactSampleStart,
}

impl Parameter {
    /// The parameter's name as the paper or this crate spells it.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Population => "population",
            Parameter::ChildrenPerParent => "children_per_parent",
            Parameter::Tournament => "tournament",
            Parameter::SeedProbability => "seed_probability",
            Parameter::MaxRedraws => "max_redraws",
            Parameter::Alpha => "alpha",
            Parameter::Beta => "beta",
            Parameter::Gamma => "gamma",
            Parameter::StepSize => "step_size",
            Parameter::PathChecks => "path_checks",
            Parameter::TestsPerIteration => "tests_per_iteration",
            Parameter::MaxIterations => "max_iterations",
            Parameter::StopRule => "stop_rule",
            Parameter::ExactProposals => "exact.proposals",
            Parameter::ExactSample => "exact.sample",
            Parameter::ExactFlipProbability => "exact.flip_probability",
            Parameter::ExactConfidence => "exact.confidence",
            Parameter::ExactCheckSpacing => "exact.check_spacing",
            Parameter::ExactAimedCheckSpacing => "exact.aimed_check_spacing",
            Parameter::ExactPatience => "exact.patience",
            Parameter::ExactBarrenPatience => "exact.barren_patience",
            Parameter::ExactSampledAbove => "exact.sampled_above",
            Parameter::ExactSampleStart => "exact.sample_start",
        }
    }
}

impl core::fmt::Display for Parameter {
    /// The name and what the parameter must be.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let name = self.name();
        match self {
            Parameter::Population
            | Parameter::ChildrenPerParent
            | Parameter::Tournament
            | Parameter::ExactPatience
            | Parameter::ExactBarrenPatience
            | Parameter::ExactSampledAbove
            | Parameter::ExactSampleStart => write!(f, "{name} must be at least 1"),
            Parameter::SeedProbability => write!(f, "{name} must be in [0, 1]"),
            Parameter::MaxRedraws => write!(f, "{name} must be between 1 and {MAX_REDRAWS}"),
            Parameter::Alpha => write!(f, "{name} must be between 1 and {MAX_ALPHA}"),
            Parameter::Beta => write!(f, "{name} must be between 1 and {MAX_SAMPLES}"),
            Parameter::Gamma => write!(f, "{name} must be between 1 and the population (μ + λ)"),
            Parameter::StepSize
            | Parameter::ExactCheckSpacing
            | Parameter::ExactAimedCheckSpacing => {
                write!(f, "{name} must be a positive number")
            }
            Parameter::PathChecks => write!(f, "{name} must be between 1 and {MAX_PATH_CHECKS}"),
            Parameter::TestsPerIteration | Parameter::MaxIterations => write!(
                f,
                "{name} must be at least 1, with at most {MAX_TESTS} tests in all \
                 (max_iterations × tests_per_iteration)"
            ),
            Parameter::StopRule => {
                write!(f, "{name} must be confident when no true model is given")
            }
            Parameter::ExactProposals => write!(f, "{name} must be between 1 and {MAX_PROPOSALS}"),
            Parameter::ExactSample => write!(f, "{name} must be between 1 and {MAX_SAMPLE}"),
            Parameter::ExactFlipProbability => write!(f, "{name} must be in (0, 0.5)"),
            Parameter::ExactConfidence => write!(f, "{name} must be in (0, 1)"),
        }
    }
}

impl Params {
    /// The paper's Table I for a population of `population` (μ + λ) and
    /// `alpha` proposals per test: λ/μ = 5, a tournament of μ + λ,
    /// β = 5, γ = (μ + λ)/3, 50 iterations of 30 (order) or 10 (axes)
    /// tests, the truth rule and the paper's strategy. The values the paper
    /// does not give are this crate's: 2 rad motions, 4 points checked per
    /// path, a uniform joint-sensor PDF, a 1 % chance of a fresh random
    /// child, 1,000 redraws, and a confident rule over 3 iterations.
    pub fn table1(problem: PaperProblem, population: usize, alpha: usize) -> Params {
        let tests_per_iteration = match problem {
            PaperProblem::Order => 30,
            PaperProblem::Axes => 10,
        };
        Params {
            population,
            evolution: EvolutionParams {
                children_per_parent: 5,
                tournament: Params::table1_tournament(population),
                seed_probability: 0.01,
                max_redraws: 1000,
            },
            selection: SelectParams {
                proposals: alpha,
                samples: 5,
                judges: Params::table1_gamma(population),
                step_size: 2.0,
                sensor: SensorPdf::Uniform,
                path_checks: 4,
            },
            tests_per_iteration,
            max_iterations: 50,
            confirm_tests: Params::default_confirm_tests(tests_per_iteration),
            stop_rule: StopRule::Truth,
            strategy: Strategy::Paper,
            exact: ExactParams::DEFAULT,
        }
    }

    /// Table I's γ: (μ + λ)/3, at least 1.
    pub fn table1_gamma(population: usize) -> usize {
        (population / 3).max(1)
    }

    /// Table I's tournament size: μ + λ (the parents are the fittest).
    pub fn table1_tournament(population: usize) -> usize {
        population
    }

    /// Tests the confident rule needs unless set: three iterations' worth.
    pub fn default_confirm_tests(tests_per_iteration: u32) -> u32 {
        tests_per_iteration.saturating_mul(3)
    }

    /// Checks every parameter's range except what depends on the
    /// capacities and the space ([`Params::check_capacity`]).
    pub fn check(&self) -> Result<(), Error> {
        let s = &self.selection;
        let e = &self.evolution;
        let tests = u64::from(self.max_iterations) * u64::from(self.tests_per_iteration);
        let checks: [(bool, Parameter); 12] = [
            (self.population >= 1, Parameter::Population),
            (e.children_per_parent >= 1, Parameter::ChildrenPerParent),
            ((1..=MAX_ALPHA).contains(&s.proposals), Parameter::Alpha),
            ((1..=MAX_SAMPLES).contains(&s.samples), Parameter::Beta),
            ((1..=self.population).contains(&s.judges), Parameter::Gamma),
            (
                s.step_size.is_finite() && s.step_size > 0.0,
                Parameter::StepSize,
            ),
            (
                (1..=MAX_PATH_CHECKS).contains(&s.path_checks),
                Parameter::PathChecks,
            ),
            (
                self.tests_per_iteration >= 1 && u64::from(self.tests_per_iteration) <= MAX_TESTS,
                Parameter::TestsPerIteration,
            ),
            (
                self.max_iterations >= 1 && tests <= MAX_TESTS,
                Parameter::MaxIterations,
            ),
            (e.tournament >= 1, Parameter::Tournament),
            (
                (0.0..=1.0).contains(&e.seed_probability),
                Parameter::SeedProbability,
            ),
            (
                (1..=MAX_REDRAWS).contains(&e.max_redraws),
                Parameter::MaxRedraws,
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, parameter)) => Err(Error::Parameter(*parameter)),
            None => self.exact.check().map_err(Error::Parameter),
        }
    }

    /// Checks what depends on the population capacity `capacity` (P), the
    /// bank capacity `bank` (B) and the number of models `models` of the
    /// space: μ + λ fits P and the space and is a multiple of 1 + λ/μ, and
    /// the bank holds every model the run may examine.
    pub fn check_capacity(&self, capacity: usize, bank: usize, models: Rank) -> Result<(), Error> {
        let population = self.population;
        let per_family = self.evolution.children_per_parent.saturating_add(1);
        if population == 0 || population > capacity || !population.is_multiple_of(per_family) {
            return Err(Error::PopulationSize {
                population,
                capacity,
                per_family,
            });
        }
        if population as Rank > models {
            return Err(Error::PopulationExceedsSpace { population, models });
        }
        let children = population - population / per_family;
        let later = self.max_iterations.saturating_sub(1) as usize;
        let needed = children.saturating_mul(later).saturating_add(population);
        if needed > bank {
            return Err(Error::BankTooSmall {
                needed,
                capacity: bank,
            });
        }
        Ok(())
    }
}

impl ExactParams {
    /// The first parameter out of range.
    pub fn check(&self) -> Result<(), Parameter> {
        let checks: [(bool, Parameter); 10] = [
            (
                (1..=MAX_PROPOSALS).contains(&self.proposals),
                Parameter::ExactProposals,
            ),
            (
                (1..=MAX_SAMPLE).contains(&self.sample),
                Parameter::ExactSample,
            ),
            (
                self.flip_probability > 0.0 && self.flip_probability < 0.5,
                Parameter::ExactFlipProbability,
            ),
            (
                self.confidence > 0.0 && self.confidence < 1.0,
                Parameter::ExactConfidence,
            ),
            (
                self.check_spacing.is_finite() && self.check_spacing > 0.0,
                Parameter::ExactCheckSpacing,
            ),
            (
                self.aimed_check_spacing.is_finite() && self.aimed_check_spacing > 0.0,
                Parameter::ExactAimedCheckSpacing,
            ),
            (self.patience >= 1, Parameter::ExactPatience),
            (self.barren_patience >= 1, Parameter::ExactBarrenPatience),
            (self.sampled_above >= 1, Parameter::ExactSampledAbove),
            (self.sample_start >= 1, Parameter::ExactSampleStart),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, parameter)) => Err(*parameter),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests;
