//! `[algorithm]` (the paper's method) and `[exact]` (the exact strategy).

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

/// The method's parameters (Table I and Algorithm 1).
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AlgorithmSection {
    /// `exact` (the default) or `paper`.
    #[serde(default = "default_strategy")]
    pub strategy: StrategyName,
    /// μ + λ.
    pub population: usize,
    /// λ/μ.
    pub children_per_parent: usize,
    /// Deterministic tournament size; omitted: μ + λ (Table I).
    #[serde(default)]
    pub tournament: Option<usize>,
    pub tests_per_iteration: u32,
    pub max_iterations: u32,
    /// α.
    pub alpha: usize,
    /// β.
    pub beta: usize,
    /// γ; omitted: (μ + λ)/3 (Table I).
    #[serde(default)]
    pub gamma: Option<usize>,
    pub step_size: f32,
    #[serde(default = "default_sensor_pdf")]
    pub sensor_pdf: SensorPdfName,
    #[serde(default = "default_path_checks")]
    pub path_checks: usize,
    pub seed_probability: f32,
    #[serde(default = "default_max_redraws")]
    pub max_redraws: u32,
    /// Tests the confident stop rule needs; omitted: 3 iterations' worth.
    #[serde(default)]
    pub confirm_tests: Option<u32>,
    /// Per-element probability of the exchange operator, in (0, 1];
    /// omitted: the paper's, 1/N over all N modules (order) or 1/(unknown
    /// axes) (axes).
    #[serde(default)]
    pub mutation_rate: Option<f32>,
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

fn default_strategy() -> StrategyName {
    StrategyName::Exact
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

fn default_sensor_pdf() -> SensorPdfName {
    SensorPdfName::Uniform
}
fn default_path_checks() -> usize {
    1
}
fn default_max_redraws() -> u32 {
    1000
}

#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SensorPdfName {
    Uniform,
    Gaussian,
}
