//! `[algorithm]` (the paper's method) and `[exact]` (the exact strategy).

use super::problem::SpaceName;
use bodyschema_core::exact::ExactParams;
use bodyschema_core::identify::{Error, Parameter, Strategy};
use serde::Deserialize;

/// The config key of the parameter a core error names.
pub(super) fn parameter_key(error: &Error) -> &'static str {
    match error {
        Error::PopulationSize { .. } | Error::PopulationExceedsSpace { .. } => {
            "algorithm.population"
        }
        Error::BankTooSmall { .. } => "algorithm.max_iterations",
        Error::RanksTooWide { .. } => "problem.space",
        Error::Parameter(parameter) => match parameter {
            Parameter::Population => "algorithm.population",
            Parameter::ChildrenPerParent => "algorithm.children_per_parent",
            Parameter::Tournament => "algorithm.tournament",
            Parameter::SeedProbability => "algorithm.seed_probability",
            Parameter::MaxRedraws => "algorithm.max_redraws",
            Parameter::Alpha => "algorithm.alpha",
            Parameter::Beta => "algorithm.beta",
            Parameter::Gamma => "algorithm.gamma",
            Parameter::StepSize => "algorithm.step_size",
            Parameter::PathChecks => "algorithm.path_checks",
            Parameter::TestsPerIteration => "algorithm.tests_per_iteration",
            Parameter::MaxIterations => "algorithm.max_iterations",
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
        },
        Error::TruthNotInSpace
        | Error::StartOutsideLimits
        | Error::NotMoving
        | Error::BadReading => "algorithm",
    }
}

/// The method's parameters (Table I and Algorithm 1), every key given:
/// [`Problem::load`](super::Problem::load) fills in what the file omits.
#[derive(Debug, Clone, PartialEq)]
pub struct AlgorithmSection {
    /// `exact` (the default) or `paper`.
    pub strategy: StrategyName,
    /// μ + λ.
    pub population: usize,
    /// λ/μ.
    pub children_per_parent: usize,
    /// Deterministic tournament size; `None`: μ + λ (Table I).
    pub tournament: Option<usize>,
    pub tests_per_iteration: u32,
    pub max_iterations: u32,
    /// α.
    pub alpha: usize,
    /// β.
    pub beta: usize,
    /// γ; `None`: (μ + λ)/3 (Table I).
    pub gamma: Option<usize>,
    pub step_size: f32,
    pub sensor_pdf: SensorPdfName,
    pub path_checks: usize,
    pub seed_probability: f32,
    pub max_redraws: u32,
    /// Tests the confident stop rule needs; `None`: 3 iterations' worth.
    pub confirm_tests: Option<u32>,
    /// Per-element probability of the exchange operator, in (0, 1];
    /// `None`: the paper's, 1/N over all N modules (order) or 1/(unknown
    /// axes) (axes).
    pub mutation_rate: Option<f32>,
}

/// `[algorithm]` as written: any key may be omitted, or the whole section.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct AlgorithmFile {
    strategy: Option<StrategyName>,
    population: Option<usize>,
    children_per_parent: Option<usize>,
    tournament: Option<usize>,
    tests_per_iteration: Option<u32>,
    max_iterations: Option<u32>,
    alpha: Option<usize>,
    beta: Option<usize>,
    gamma: Option<usize>,
    step_size: Option<f32>,
    sensor_pdf: Option<SensorPdfName>,
    path_checks: Option<usize>,
    seed_probability: Option<f32>,
    max_redraws: Option<u32>,
    confirm_tests: Option<u32>,
    pub(super) mutation_rate: Option<f32>,
}

impl AlgorithmFile {
    /// The section with Table I's values for `space` where a key is
    /// omitted (μ + λ = 90 and 30 tests an iteration for order, 60 and 10
    /// for axes; λ/μ = 5, 50 iterations, α = β = 5), μ + λ cut to the
    /// largest multiple of 1 + λ/μ within the space's `models` (with λ/μ
    /// omitted and fewer than 6 models: all of them, one parent), the
    /// shipped configs' 2 rad step and seed probability 0.01, the exact
    /// strategy, a uniform joint-sensor PDF, 1 path check and 1,000 redraws.
    pub(super) fn resolve(&self, space: SpaceName, models: usize) -> AlgorithmSection {
        let (table_population, table_tests) = match space {
            SpaceName::Order => (90, 30),
            SpaceName::Axes => (60, 10),
        };
        let (population, children_per_parent) = match (self.population, self.children_per_parent) {
            (Some(population), children) => (population, children.unwrap_or(5)),
            (None, children) => {
                let group = children.unwrap_or(5) + 1;
                let most = table_population.min(models.max(1));
                match most / group * group {
                    0 if children.is_none() => (most, most - 1),
                    0 => (group, group - 1),
                    population => (population, group - 1),
                }
            }
        };
        AlgorithmSection {
            strategy: self.strategy.unwrap_or(StrategyName::Exact),
            population,
            children_per_parent,
            tournament: self.tournament,
            tests_per_iteration: self.tests_per_iteration.unwrap_or(table_tests),
            max_iterations: self.max_iterations.unwrap_or(50),
            alpha: self.alpha.unwrap_or(5),
            beta: self.beta.unwrap_or(5),
            gamma: self.gamma,
            step_size: self.step_size.unwrap_or(2.0),
            sensor_pdf: self.sensor_pdf.unwrap_or(SensorPdfName::Uniform),
            path_checks: self.path_checks.unwrap_or(1),
            seed_probability: self.seed_probability.unwrap_or(0.01),
            max_redraws: self.max_redraws.unwrap_or(1000),
            confirm_tests: self.confirm_tests,
            mutation_rate: self.mutation_rate,
        }
    }
}

/// The identification strategies, by config and command-line name.
#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum StrategyName {
    /// Every candidate of each arm scored over all tests; tests chosen for
    /// their expected information (the paper's method where the space is
    /// too large).
    Exact,
    /// The paper's evolution strategy with Algorithm 1.
    Paper,
}

impl StrategyName {
    pub fn core(self) -> Strategy {
        match self {
            StrategyName::Exact => Strategy::Exact,
            StrategyName::Paper => Strategy::Paper,
        }
    }
}

/// The exact strategy's parameters; omitted keys take the core's defaults.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExactSection {
    /// Motions proposed per test.
    pub proposals: usize,
    /// Candidates of the moving arm each proposal is judged on.
    pub sample: usize,
    /// ε: how often a contact flag (or the true model's prediction) is wrong.
    pub flip_probability: f32,
    /// Posterior of the identified model at which the confident rule fires.
    pub confidence: f32,
    /// Largest joint change between checked points of a path.
    pub check_spacing: f32,
    /// The same for motions aimed where the few candidates left disagree.
    pub aimed_check_spacing: f32,
    /// Uninformative tests in a row after which the remaining candidates
    /// are reported indistinguishable.
    pub patience: u32,
    /// The same, for each arm of the robot, for tests at which every open
    /// arm's best was tied and no configuration drawn parted the tie.
    pub barren_patience: u32,
    /// An arm with more candidates than this is sampled.
    pub sampled_above: usize,
    /// Candidates of a sampled arm scored from the first test.
    pub sample_start: usize,
}

impl Default for ExactSection {
    fn default() -> Self {
        let d = ExactParams::DEFAULT;
        ExactSection {
            proposals: d.proposals,
            sample: d.sample,
            flip_probability: d.flip_probability,
            confidence: d.confidence,
            check_spacing: d.check_spacing,
            aimed_check_spacing: d.aimed_check_spacing,
            patience: d.patience,
            barren_patience: d.barren_patience,
            sampled_above: d.sampled_above,
            sample_start: d.sample_start,
        }
    }
}

impl ExactSection {
    pub(super) fn params(&self) -> ExactParams {
        ExactParams {
            proposals: self.proposals,
            sample: self.sample,
            flip_probability: self.flip_probability,
            confidence: self.confidence,
            check_spacing: self.check_spacing,
            aimed_check_spacing: self.aimed_check_spacing,
            patience: self.patience,
            barren_patience: self.barren_patience,
            sampled_above: self.sampled_above,
            sample_start: self.sample_start,
        }
    }
}

#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SensorPdfName {
    Uniform,
    Gaussian,
}
