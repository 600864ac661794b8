//! Configuration files: TOML into core types.
//!
//! A problem file (`configs/baxter-order.toml`) names a robot file (robot
//! and world, `configs/baxter.toml`) and holds the algorithm and simulation
//! parameters. Unknown keys are errors. Every error names the file, the key
//! and what was expected, with the line where the parser knows it.
//!
//! The configs of `configs/` are also compiled in, so the binary runs
//! without them on disk (`embedded:baxter-order.toml`).

use crate::space::AnySpace;
use bodyschema_core::evolve::EvolutionParams;
use bodyschema_core::exact::ExactParams;
use bodyschema_core::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Sphere, Vector};
use bodyschema_core::identify::{Params, StopRule, Strategy};
use bodyschema_core::kinematics::{
    Arm, Axis, Joint, JointKind, JointReading, JointVector, Link, Module, Robot,
};
use bodyschema_core::select::SelectParams;
use bodyschema_core::sensor::SensorPdf;
use bodyschema_core::space::{AxesSpace, OrderSpace};
use bodyschema_core::world::{Shape, World};
use nalgebra::{Translation3, UnitQuaternion};
use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// The configs shipped in `configs/`, by file name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("baxter.toml", include_str!("../../configs/baxter.toml")),
    (
        "baxter-order.toml",
        include_str!("../../configs/baxter-order.toml"),
    ),
    (
        "baxter-axes.toml",
        include_str!("../../configs/baxter-axes.toml"),
    ),
    ("arm4.toml", include_str!("../../configs/arm4.toml")),
    (
        "arm4-order.toml",
        include_str!("../../configs/arm4-order.toml"),
    ),
    (
        "paper-order.toml",
        include_str!("../../configs/paper-order.toml"),
    ),
    (
        "paper-axes.toml",
        include_str!("../../configs/paper-axes.toml"),
    ),
];

/// The prefix that selects an embedded config instead of a file.
pub const EMBEDDED_PREFIX: &str = "embedded:";

/// A config that could not be used: where, which key, what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    pub file: String,
    pub line: Option<usize>,
    /// Dotted path of the key (`algorithm.alpha`), empty for the whole file.
    pub key: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.key.is_empty() {
            write!(f, ": key `{}`", self.key)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ConfigError {}

/// Where a config's text came from.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    File(PathBuf),
    Embedded(&'static str),
}

impl Source {
    fn parse(spec: &str) -> Source {
        match spec.strip_prefix(EMBEDDED_PREFIX) {
            Some(name) => match EMBEDDED.iter().find(|(n, _)| *n == name) {
                Some((n, _)) => Source::Embedded(n),
                None => Source::File(PathBuf::from(spec)),
            },
            None => Source::File(PathBuf::from(spec)),
        }
    }

    fn name(&self) -> String {
        match self {
            Source::File(path) => path.display().to_string(),
            Source::Embedded(name) => format!("{EMBEDDED_PREFIX}{name}"),
        }
    }

    fn read(&self) -> Result<String, ConfigError> {
        match self {
            Source::File(path) => std::fs::read_to_string(path).map_err(|e| ConfigError {
                file: self.name(),
                line: None,
                key: String::new(),
                message: format!("cannot read the file: {e}"),
            }),
            Source::Embedded(name) => Ok(EMBEDDED
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, text)| text.to_string())
                .unwrap_or_default()),
        }
    }

    /// A file named in this one, relative to it.
    fn sibling(&self, name: &str) -> Source {
        match self {
            Source::File(path) => Source::File(path.parent().unwrap_or(Path::new(".")).join(name)),
            Source::Embedded(_) => Source::parse(&format!("{EMBEDDED_PREFIX}{name}")),
        }
    }
}

fn parse_toml<T: for<'de> Deserialize<'de>>(source: &Source) -> Result<T, ConfigError> {
    let text = source.read()?;
    let line_of = |offset: usize| text.get(..offset).map(|t| t.matches('\n').count() + 1);
    let deserializer = toml::de::Deserializer::parse(&text).map_err(|e| ConfigError {
        file: source.name(),
        line: e.span().and_then(|s| line_of(s.start)),
        key: String::new(),
        message: e.message().to_string(),
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError {
            file: source.name(),
            line: inner.span().and_then(|s| line_of(s.start)),
            key: if key == "." { String::new() } else { key },
            message: inner.message().to_string(),
        }
    })
}

// ---------------------------------------------------------------- files

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ProblemFile {
    /// The robot-and-world file, relative to this one.
    robot: String,
    problem: ProblemSection,
    algorithm: AlgorithmSection,
    #[serde(default)]
    exact: ExactSection,
    #[serde(default)]
    simulation: SimulationSection,
    #[serde(default)]
    bus: BusSection,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ProblemSection {
    space: SpaceName,
    /// Axes only: chain positions whose axis is known.
    #[serde(default)]
    known_axes: Option<Vec<usize>>,
    /// Which joint value drives a module a model moves; omitted: `module`.
    #[serde(default)]
    joints: JointsName,
}

/// `[problem] joints`: see [`JointReading`].
#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum JointsName {
    /// The joint value travels with its module (a real robot, commanded per
    /// module).
    #[default]
    Module,
    /// Joint `i` keeps `q_i` at chain position `i` (the paper's eq. 2).
    Position,
}

impl JointsName {
    /// As written in the config.
    pub fn label(self) -> &'static str {
        match self {
            JointsName::Module => "module",
            JointsName::Position => "position",
        }
    }

    pub fn reading(self) -> JointReading {
        match self {
            JointsName::Module => JointReading::Module,
            JointsName::Position => JointReading::Position,
        }
    }
}

#[derive(Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SpaceName {
    Order,
    Axes,
}

/// The keys of `[algorithm]` the core range-checks.
const ALGORITHM_KEYS: [&str; 10] = [
    "algorithm.alpha",
    "algorithm.beta",
    "algorithm.gamma",
    "algorithm.step_size",
    "algorithm.path_checks",
    "algorithm.tests_per_iteration",
    "algorithm.max_iterations",
    "algorithm.tournament",
    "algorithm.seed_probability",
    "algorithm.max_redraws",
];

/// The keys of `[exact]` the core range-checks.
const EXACT_KEYS: [&str; 6] = [
    "exact.proposals",
    "exact.sample",
    "exact.flip_probability",
    "exact.confidence",
    "exact.check_spacing",
    "exact.patience",
];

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
    /// Uninformative tests in a row after which the remaining candidates
    /// are reported indistinguishable.
    pub patience: u32,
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
            patience: d.patience,
        }
    }
}

impl ExactSection {
    fn params(&self) -> ExactParams {
        ExactParams {
            proposals: self.proposals,
            sample: self.sample,
            flip_probability: self.flip_probability,
            confidence: self.confidence,
            check_spacing: self.check_spacing,
            patience: self.patience,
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

/// How simulated trials are run.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    #[serde(default = "default_trials")]
    pub trials: usize,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Largest joint change between two contact checks of the true robot.
    #[serde(default = "default_increment")]
    pub plant_increment: f32,
}

fn default_trials() -> usize {
    100
}
fn default_seed() -> u64 {
    1
}
fn default_increment() -> f32 {
    0.01
}

impl Default for SimulationSection {
    fn default() -> Self {
        SimulationSection {
            trials: default_trials(),
            seed: default_seed(),
            plant_increment: default_increment(),
        }
    }
}

/// How `identify` and `bodyschema-sim` talk over CAN (`[bus]`, optional).
/// Durations are in seconds of robot time: a speed factor S divides them
/// (see `bus::timing`), except `discovery_timeout`, which is wall-clock.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BusSection {
    /// CAN node id (1..=62) of each module, in module order; omitted:
    /// module index + 1.
    #[serde(default)]
    pub nodes: Option<Vec<u8>>,
    /// Setpoints per second per module; one setpoint is one control period.
    #[serde(default = "default_control_rate")]
    pub control_rate: f64,
    /// Fraction of each joint's velocity limit the host moves at.
    #[serde(default = "default_speed_fraction")]
    pub speed_fraction: f64,
    /// Wall-clock seconds the host waits for every module's heartbeat.
    #[serde(default = "default_discovery_timeout")]
    pub discovery_timeout: f64,
    /// A module must answer each setpoint within this time.
    #[serde(default = "default_reply_timeout")]
    pub reply_timeout: f64,
    /// A module whose heartbeat is missing this long is lost.
    #[serde(default = "default_heartbeat_timeout")]
    pub heartbeat_timeout: f64,
    /// The modules' watchdog: no setpoint for this long while tracking
    /// makes a module hold and report a fault.
    #[serde(default = "default_watchdog")]
    pub watchdog: f64,
}

fn default_control_rate() -> f64 {
    100.0
}
fn default_speed_fraction() -> f64 {
    0.5
}
fn default_discovery_timeout() -> f64 {
    3.0
}
fn default_reply_timeout() -> f64 {
    0.1
}
fn default_heartbeat_timeout() -> f64 {
    0.3
}
fn default_watchdog() -> f64 {
    0.1
}

impl Default for BusSection {
    fn default() -> Self {
        BusSection {
            nodes: None,
            control_rate: default_control_rate(),
            speed_fraction: default_speed_fraction(),
            discovery_timeout: default_discovery_timeout(),
            reply_timeout: default_reply_timeout(),
            heartbeat_timeout: default_heartbeat_timeout(),
            watchdog: default_watchdog(),
        }
    }
}

impl BusSection {
    /// The node id of each of `modules` modules.
    pub fn node_ids(&self, modules: usize) -> Vec<u8> {
        match &self.nodes {
            Some(nodes) => nodes.clone(),
            None => (1..=modules).map(|n| n.min(255) as u8).collect(),
        }
    }

    /// On error: the offending key and what was expected.
    pub fn validate(&self, modules: usize) -> Result<(), (&'static str, String)> {
        let nodes = self.node_ids(modules);
        if nodes.len() != modules {
            return Err((
                "bus.nodes",
                format!(
                    "expected {modules} node ids, one per module, found {}",
                    nodes.len()
                ),
            ));
        }
        if let Some(bad) = nodes.iter().find(|n| !(1..=62).contains(*n)) {
            return Err((
                "bus.nodes",
                format!("expected node ids in 1..=62, found {bad}"),
            ));
        }
        let mut sorted = nodes.clone();
        sorted.sort_unstable();
        if let Some(pair) = sorted.windows(2).find(|w| w.first() == w.get(1)) {
            return Err((
                "bus.nodes",
                format!(
                    "expected distinct node ids, found {} twice",
                    pair.first().copied().unwrap_or(0)
                ),
            ));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(self.control_rate) && self.control_rate <= 10_000.0) {
            return Err((
                "bus.control_rate",
                "expected a rate in (0, 10000] Hz".into(),
            ));
        }
        if !(positive(self.speed_fraction) && self.speed_fraction <= 1.0) {
            return Err(("bus.speed_fraction", "expected a fraction in (0, 1]".into()));
        }
        for (key, value) in [
            ("bus.discovery_timeout", self.discovery_timeout),
            ("bus.reply_timeout", self.reply_timeout),
            ("bus.heartbeat_timeout", self.heartbeat_timeout),
            ("bus.watchdog", self.watchdog),
        ] {
            if !(positive(value) && value <= 3600.0) {
                return Err((
                    key,
                    "expected a positive number of seconds (at most 3600)".into(),
                ));
            }
        }
        Ok(())
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    neighbour_skip: u8,
    start: Vec<f32>,
    #[serde(default)]
    defaults: Defaults,
    arm: Vec<ArmEntry>,
    #[serde(default)]
    obstacle: Vec<ObstacleEntry>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct Defaults {
    accuracy: Option<f32>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ArmEntry {
    name: String,
    mount: PoseEntry,
    module: Vec<ModuleEntry>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct PoseEntry {
    xyz: [f32; 3],
    /// Roll, pitch, yaw (URDF: fixed axes x, y, z).
    #[serde(default)]
    rpy: [f32; 3],
}

impl PoseEntry {
    fn pose(&self) -> Pose {
        let [x, y, z] = self.xyz;
        let [r, p, w] = self.rpy;
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ModuleEntry {
    name: String,
    joint: JointEntry,
    next: PoseEntry,
    capsules: Vec<CapsuleEntry>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    kind: KindName,
    axis: AxisName,
    lower: f32,
    upper: f32,
    velocity: f32,
    #[serde(default)]
    accuracy: Option<f32>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum KindName {
    Revolute,
    Prismatic,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum AxisName {
    X,
    Y,
    Z,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct CapsuleEntry {
    a: [f32; 3],
    b: [f32; 3],
    radius: f32,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ObstacleEntry {
    name: String,
    #[serde(rename = "box")]
    cuboid: Option<BoxEntry>,
    sphere: Option<SphereEntry>,
    half_space: Option<HalfSpaceEntry>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct BoxEntry {
    min: [f32; 3],
    max: [f32; 3],
    /// Rotation about the box centre; omitted: axis-aligned.
    #[serde(default)]
    rpy: [f32; 3],
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct SphereEntry {
    center: [f32; 3],
    radius: f32,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct HalfSpaceEntry {
    /// Points out of the solid, into free space.
    normal: [f32; 3],
    offset: f32,
}

// ---------------------------------------------------------------- result

/// The robot, its world and the names of their parts.
#[derive(Debug, Clone)]
pub struct RobotSetup {
    pub robot: Robot,
    pub world: World,
    pub start: JointVector,
    pub module_names: Vec<String>,
    pub arm_names: Vec<String>,
    pub obstacle_names: Vec<String>,
}

/// Everything a run needs, from one problem file.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The problem file, as given.
    pub source: String,
    pub setup: RobotSetup,
    pub space_name: SpaceName,
    /// `[problem] joints`; the robot carries it as its [`JointReading`].
    pub joints: JointsName,
    pub space: AnySpace,
    pub algorithm: AlgorithmSection,
    pub exact: ExactSection,
    pub simulation: SimulationSection,
    /// How to reach the modules over CAN.
    pub bus: BusSection,
}

impl Problem {
    /// Loads `spec`: a path, or `embedded:NAME` for a shipped config.
    pub fn load(spec: &str) -> Result<Problem, ConfigError> {
        let source = Source::parse(spec);
        let file: ProblemFile = parse_toml(&source)?;
        let robot_source = source.sibling(&file.robot);
        let mut setup = load_robot(&robot_source)?;
        setup.robot = setup
            .robot
            .with_joint_reading(file.problem.joints.reading());
        let error = |key: &str, message: String| ConfigError {
            file: source.name(),
            line: None,
            key: key.into(),
            message,
        };
        let space = match file.problem.space {
            SpaceName::Order => {
                if file.problem.known_axes.is_some() {
                    return Err(error(
                        "problem.known_axes",
                        "only the axes space has known axes".into(),
                    ));
                }
                OrderSpace::new(&setup.robot).map(AnySpace::Order)
            }
            SpaceName::Axes => {
                let known = file.problem.known_axes.clone().unwrap_or_else(|| vec![0]);
                AxesSpace::new(&setup.robot, &known).map(AnySpace::Axes)
            }
        }
        .map_err(|e| error("problem.space", e.to_string()))?;
        let space = match file.algorithm.mutation_rate {
            Some(rate) => space
                .with_mutation_rate(rate)
                .map_err(|e| error("algorithm.mutation_rate", format!("{e}, found {rate}")))?,
            None => space,
        };
        let problem = Problem {
            source: source.name(),
            setup,
            space_name: file.problem.space,
            joints: file.problem.joints,
            space,
            algorithm: file.algorithm,
            exact: file.exact,
            simulation: file.simulation,
            bus: file.bus,
        };
        problem
            .params(StopRule::Truth)
            .map_err(|(key, message)| error(key, message))?;
        if !(problem.simulation.plant_increment.is_finite()
            && problem.simulation.plant_increment > 0.0)
        {
            return Err(error(
                "simulation.plant_increment",
                "expected a positive number".into(),
            ));
        }
        problem
            .bus
            .validate(problem.setup.robot.module_count())
            .map_err(|(key, message)| error(key, message))?;
        Ok(problem)
    }

    /// The core parameters, with Table I's derived values for what the file
    /// omits. On error: the offending key and what was expected.
    pub fn params(&self, stop_rule: StopRule) -> Result<Params, (&'static str, String)> {
        let a = &self.algorithm;
        let per_family = a.children_per_parent + 1;
        if a.population == 0 || !a.population.is_multiple_of(per_family) {
            return Err((
                "algorithm.population",
                format!(
                    "expected a positive multiple of {per_family} (1 + children_per_parent), found {}",
                    a.population
                ),
            ));
        }
        let gamma = a.gamma.unwrap_or((a.population / 3).max(1));
        let params = Params {
            population: a.population,
            evolution: EvolutionParams {
                children_per_parent: a.children_per_parent,
                tournament: a.tournament.unwrap_or(a.population),
                seed_probability: a.seed_probability,
                max_redraws: a.max_redraws,
            },
            selection: SelectParams {
                proposals: a.alpha,
                samples: a.beta,
                judges: gamma,
                step_size: a.step_size,
                sensor: self.sensor_pdf(),
                path_checks: a.path_checks,
            },
            tests_per_iteration: a.tests_per_iteration,
            max_iterations: a.max_iterations,
            confirm_tests: a.confirm_tests.unwrap_or(3 * a.tests_per_iteration),
            stop_rule,
            strategy: a.strategy.core(),
            exact: self.exact.params(),
        };
        params.exact.check().map_err(|message| {
            let name = message.split(' ').next().unwrap_or_default();
            let key = EXACT_KEYS
                .iter()
                .find(|key| key.trim_start_matches("exact.") == name)
                .copied()
                .unwrap_or("exact");
            (key, message.to_string())
        })?;
        // The core checks the ranges; its messages start with the name.
        params.check().map_err(|e| {
            let message = match e {
                bodyschema_core::identify::Error::Parameter(message) => message,
                _ => "out of range",
            };
            let key = ALGORITHM_KEYS
                .iter()
                .find(|key| {
                    message.starts_with(&format!("{} ", key.trim_start_matches("algorithm.")))
                })
                .copied()
                .unwrap_or("algorithm");
            (key, message.to_string())
        })?;
        Ok(params)
    }

    pub fn sensor_pdf(&self) -> SensorPdf {
        match self.algorithm.sensor_pdf {
            SensorPdfName::Uniform => SensorPdf::Uniform,
            SensorPdfName::Gaussian => SensorPdf::Gaussian,
        }
    }

    /// A short name: the problem file's stem.
    pub fn name(&self) -> String {
        let base = self
            .source
            .rsplit(['/', ':'])
            .next()
            .unwrap_or(&self.source);
        base.trim_end_matches(".toml").to_string()
    }
}

fn vector(v: [f32; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

fn point(v: [f32; 3]) -> Point {
    Point::new(v[0], v[1], v[2])
}

/// Loads a robot-and-world file.
pub fn load_robot_file(spec: &str) -> Result<RobotSetup, ConfigError> {
    load_robot(&Source::parse(spec))
}

fn load_robot(source: &Source) -> Result<RobotSetup, ConfigError> {
    let file: RobotFile = parse_toml(source)?;
    let error = |key: String, message: String| ConfigError {
        file: source.name(),
        line: None,
        key,
        message,
    };
    let mut modules = Vec::new();
    let mut module_names = Vec::new();
    let mut arms = Vec::new();
    for (a, arm) in file.arm.iter().enumerate() {
        let first = modules.len();
        for (m, entry) in arm.module.iter().enumerate() {
            let key = |field: &str| format!("arm[{a}].module[{m}].{field}");
            let j = &entry.joint;
            let accuracy = j.accuracy.or(file.defaults.accuracy).ok_or_else(|| {
                error(
                    key("joint.accuracy"),
                    "expected an encoder accuracy here or in [defaults]".into(),
                )
            })?;
            let capsules = entry
                .capsules
                .iter()
                .map(|c| Capsule::new(point(c.a), point(c.b), c.radius))
                .collect::<Vec<_>>();
            if capsules
                .iter()
                .any(|c| !(c.radius.is_finite() && c.radius >= 0.0))
            {
                return Err(error(key("capsules"), "expected radii >= 0".into()));
            }
            let capsules = heapless::Vec::from_slice(&capsules).map_err(|_| {
                error(
                    key("capsules"),
                    format!(
                        "at most {} capsules per module",
                        bodyschema_core::capacity::MAX_LINK_CAPSULES
                    ),
                )
            })?;
            modules.push(Module {
                joint: Joint {
                    kind: match j.kind {
                        KindName::Revolute => JointKind::Revolute,
                        KindName::Prismatic => JointKind::Prismatic,
                    },
                    axis: match j.axis {
                        AxisName::X => Axis::X,
                        AxisName::Y => Axis::Y,
                        AxisName::Z => Axis::Z,
                    },
                    lower: j.lower,
                    upper: j.upper,
                    max_velocity: j.velocity,
                    accuracy,
                },
                link: Link {
                    to_next: entry.next.pose(),
                    capsules,
                },
            });
            module_names.push(entry.name.clone());
        }
        let len = modules.len() - first;
        arms.push(Arm {
            mount: arm.mount.pose(),
            first: first as u8,
            len: len.min(255) as u8,
        });
    }
    let robot = Robot::new(&modules, &arms, file.neighbour_skip).map_err(|e| {
        let key = match e {
            bodyschema_core::kinematics::RobotError::BadJoint { module } => {
                let (a, m) = locate(&file.arm, module);
                format!("arm[{a}].module[{m}].joint")
            }
            _ => "arm".into(),
        };
        error(key, e.to_string())
    })?;
    let start = JointVector::from_slice(&file.start)
        .filter(|s| s.len() == robot.module_count())
        .ok_or_else(|| {
            error(
                "start".into(),
                format!("expected {} values, one per module", robot.module_count()),
            )
        })?;
    if !robot.within_limits(&start) {
        return Err(error(
            "start".into(),
            "expected every value within its joint's limits".into(),
        ));
    }
    let mut shapes = Vec::new();
    let mut obstacle_names = Vec::new();
    for (i, o) in file.obstacle.iter().enumerate() {
        let key = format!("obstacle[{i}]");
        let shape = match (&o.cuboid, &o.sphere, &o.half_space) {
            (Some(b), None, None) => {
                let (lo, hi) = (vector(b.min), vector(b.max));
                if lo.iter().zip(hi.iter()).any(|(l, h)| l > h) {
                    return Err(error(
                        key + ".box",
                        "expected min <= max on every axis".into(),
                    ));
                }
                let center = (lo + hi) * 0.5;
                let [r, p, y] = b.rpy;
                let pose = Pose::from_parts(
                    Translation3::from(center),
                    UnitQuaternion::from_euler_angles(r, p, y),
                );
                Shape::Cuboid(Cuboid::new(pose, (hi - lo) * 0.5))
            }
            (None, Some(s), None) => {
                if !(s.radius.is_finite() && s.radius >= 0.0) {
                    return Err(error(
                        key + ".sphere.radius",
                        "expected a radius >= 0".into(),
                    ));
                }
                Shape::Sphere(Sphere::new(point(s.center), s.radius))
            }
            (None, None, Some(h)) => {
                Shape::HalfSpace(HalfSpace::new(vector(h.normal), h.offset).ok_or_else(|| {
                    error(
                        key.clone() + ".half_space.normal",
                        "expected a non-zero normal".into(),
                    )
                })?)
            }
            _ => {
                return Err(error(
                    key,
                    "expected exactly one of `box`, `sphere`, `half_space`".into(),
                ));
            }
        };
        shapes.push(shape);
        obstacle_names.push(o.name.clone());
    }
    let world = World::new(&shapes).ok_or_else(|| {
        error(
            "obstacle".into(),
            format!(
                "at most {} obstacles",
                bodyschema_core::capacity::MAX_OBSTACLES
            ),
        )
    })?;
    Ok(RobotSetup {
        robot,
        world,
        start,
        module_names,
        arm_names: file.arm.iter().map(|a| a.name.clone()).collect(),
        obstacle_names,
    })
}

/// (arm, module-in-arm) of a module index.
fn locate(arms: &[ArmEntry], mut module: usize) -> (usize, usize) {
    for (a, arm) in arms.iter().enumerate() {
        if module < arm.module.len() {
            return (a, module);
        }
        module -= arm.module.len();
    }
    (arms.len(), module)
}

#[cfg(test)]
mod tests {
    #![allow(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )]
    use super::*;

    /// Writes `problem` (and `robot`, as robot.toml) into a fresh folder.
    fn write(name: &str, problem: &str, robot: Option<&str>) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("bodyschema-config-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let robot = robot.map_or_else(|| embedded("arm4.toml").to_string(), str::to_string);
        std::fs::write(dir.join("robot.toml"), robot).unwrap();
        let path = dir.join("problem.toml");
        std::fs::write(&path, problem).unwrap();
        path
    }

    fn embedded(name: &str) -> &'static str {
        EMBEDDED.iter().find(|(n, _)| *n == name).unwrap().1
    }

    fn shipped_problem() -> String {
        embedded("arm4-order.toml").replace("robot = \"arm4.toml\"", "robot = \"robot.toml\"")
    }

    fn load_error(name: &str, problem: &str, robot: Option<&str>) -> ConfigError {
        let path = write(name, problem, robot);
        Problem::load(path.to_str().unwrap()).expect_err("the config should be refused")
    }

    #[test]
    fn every_shipped_config_loads() {
        for name in [
            "baxter-order.toml",
            "baxter-axes.toml",
            "arm4-order.toml",
            "paper-order.toml",
            "paper-axes.toml",
        ] {
            let problem = Problem::load(&format!("{EMBEDDED_PREFIX}{name}")).unwrap();
            assert!(problem.params(StopRule::Truth).is_ok(), "{name}");
        }
        let baxter = Problem::load("embedded:baxter-order.toml").unwrap();
        assert_eq!(baxter.setup.robot.module_count(), 14);
        assert_eq!(baxter.setup.module_names[7], "right_s0");
        assert_eq!(baxter.setup.obstacle_names.len(), 7);
    }

    #[test]
    fn a_wrong_type_names_file_line_and_key() {
        let problem = shipped_problem().replace("alpha = 5", "alpha = \"five\"");
        let line = problem
            .lines()
            .position(|l| l.starts_with("alpha"))
            .unwrap()
            + 1;
        let error = load_error("type", &problem, None);
        assert!(error.file.ends_with("problem.toml"), "{error}");
        assert_eq!(error.key, "algorithm.alpha");
        assert_eq!(error.line, Some(line));
        assert!(error.to_string().contains("expected usize"), "{error}");
    }

    #[test]
    fn an_unknown_key_is_an_error() {
        let problem = shipped_problem().replace("alpha = 5", "alpha = 5\nalfa = 5");
        let error = load_error("unknown", &problem, None);
        assert!(error.key.starts_with("algorithm"), "{error}");
        assert!(error.message.contains("alfa"), "{error}");
    }

    #[test]
    fn semantic_errors_name_the_key_and_what_was_expected() {
        let error = load_error(
            "population",
            &shipped_problem().replace("population = 6", "population = 7"),
            None,
        );
        assert_eq!(error.key, "algorithm.population");
        assert!(error.message.contains("multiple of 6"), "{error}");

        let error = load_error(
            "beta",
            &shipped_problem().replace("beta = 5", "beta = 99"),
            None,
        );
        assert_eq!(error.key, "algorithm.beta");

        let robot = EMBEDDED[3]
            .1
            .replace("start = [0.0, -0.55, 0.0, 0.75]", "start = [0.0, -0.55]");
        let error = load_error("start", &shipped_problem(), Some(&robot));
        assert!(error.file.ends_with("robot.toml"), "{error}");
        assert_eq!(error.key, "start");
        assert!(error.message.contains("expected 4 values"), "{error}");

        let robot = embedded("arm4.toml").replace(
            "sphere = { center = [0.04, 0.0, 0.75], radius = 0.22 }",
            "sphere = { center = [0.04, 0.0, 0.75], radius = 0.22 }\nhalf_space = { normal = [0.0, 0.0, 1.0], offset = 0.0 }",
        );
        let error = load_error("shapes", &shipped_problem(), Some(&robot));
        assert_eq!(error.key, "obstacle[1]");
        assert!(error.message.contains("exactly one of"), "{error}");
    }

    #[test]
    fn joints_and_mutation_rate_default_to_the_module_reading_and_the_papers_rate() {
        let load = |name: &str| Problem::load(&format!("{EMBEDDED_PREFIX}{name}")).unwrap();
        let order = load("baxter-order.toml");
        assert_eq!(order.joints, JointsName::Module);
        assert_eq!(order.setup.robot.joint_reading(), JointReading::Module);
        assert_eq!(order.space.mutation_rate(), 1.0 / 14.0, "1/N, N = 14");
        assert_eq!(load("baxter-axes.toml").space.mutation_rate(), 1.0 / 13.0);
        assert_eq!(load("arm4-order.toml").space.mutation_rate(), 1.0 / 4.0);
        for name in ["paper-order.toml", "paper-axes.toml"] {
            let paper = load(name);
            assert_eq!(paper.joints, JointsName::Position, "{name}");
            assert_eq!(paper.setup.robot.joint_reading(), JointReading::Position);
        }
        assert_eq!(load("paper-order.toml").space.mutation_rate(), 1.0 / 14.0);
        assert_eq!(load("paper-axes.toml").space.mutation_rate(), 1.0 / 13.0);

        let with = |problem: &str, algorithm: &str| {
            shipped_problem()
                .replace(
                    "space = \"order\"",
                    &format!("space = \"order\"\n{problem}"),
                )
                .replace(
                    "max_redraws = 100",
                    &format!("max_redraws = 100\n{algorithm}"),
                )
        };
        let path = write(
            "joints-position",
            &with("joints = \"position\"", "mutation_rate = 0.5"),
            None,
        );
        let problem = Problem::load(path.to_str().unwrap()).unwrap();
        assert_eq!(problem.setup.robot.joint_reading(), JointReading::Position);
        assert_eq!(problem.space.mutation_rate(), 0.5);

        let error = load_error("joints-bad", &with("joints = \"node\"", ""), None);
        assert_eq!(error.key, "problem.joints");
        assert!(error.message.contains("position"), "{error}");
        for rate in ["0.0", "-0.25", "1.5", "nan"] {
            let error = load_error(
                "rate-bad",
                &with("", &format!("mutation_rate = {rate}")),
                None,
            );
            assert_eq!(error.key, "algorithm.mutation_rate", "{rate}: {error}");
            assert!(error.message.contains("(0, 1]"), "{error}");
        }
    }

    #[test]
    fn a_missing_file_says_so() {
        let error = Problem::load("/nonexistent/bodyschema.toml").unwrap_err();
        assert_eq!(error.file, "/nonexistent/bodyschema.toml");
        assert!(error.message.contains("cannot read the file"), "{error}");
        let error = load_error(
            "robot-missing",
            &shipped_problem().replace("robot.toml", "nothere.toml"),
            None,
        );
        assert!(error.file.ends_with("nothere.toml"), "{error}");
    }
}
