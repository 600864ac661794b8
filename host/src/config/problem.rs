//! The problem file: which robot, which space, the parameters; and the
//! loaded [`Problem`].

use super::ConfigError;
use super::algorithm::{
    AlgorithmFile, AlgorithmSection, ExactSection, SensorPdfName, parameter_key,
};
use super::bus::BusSection;
use super::robot::{RobotSetup, load_robot};
use super::source::{Parsed, Source, parse_toml};
use crate::identifier::{BANK_CAPACITY, POPULATION_CAPACITY};
use crate::space::AnySpace;
use bodyschema_core::evolve::EvolutionParams;
use bodyschema_core::identify::{Params, StopRule};
use bodyschema_core::kinematics::JointReading;
use bodyschema_core::plant::{MIN_INCREMENT, SensorNoise};
use bodyschema_core::select::SelectParams;
use bodyschema_core::sensor::SensorPdf;
use bodyschema_core::space::ModelSpace;
use bodyschema_core::space::{AxesSpace, OrderSpace};
use serde::Deserialize;

/// Most trials one run may make (`simulation.trials`, `--trials`).
pub const MAX_TRIALS: usize = 100_000;
/// Largest joint change between two contact checks of the simulated robot.
const MAX_INCREMENT: f32 = 1.0;

/// `Ok` for a trial count in `1..=MAX_TRIALS`; otherwise what was expected.
pub fn check_trials(trials: usize) -> Result<(), String> {
    if (1..=MAX_TRIALS).contains(&trials) {
        Ok(())
    } else {
        Err(format!(
            "expected between 1 and {MAX_TRIALS} trials, found {trials}"
        ))
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ProblemFile {
    /// The robot-and-world file, relative to this one.
    robot: String,
    problem: ProblemSection,
    #[serde(default)]
    algorithm: AlgorithmFile,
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
    /// Chance that the simulated collision sensor reports a contact on a
    /// free move (`bodyschema-sim` and `simulate`'s plant).
    #[serde(default)]
    pub false_contact_rate: f32,
    /// Chance that it misses the contact of a move that touches.
    #[serde(default)]
    pub missed_contact_rate: f32,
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
            false_contact_rate: 0.0,
            missed_contact_rate: 0.0,
        }
    }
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
        let parsed: Parsed<ProblemFile> = parse_toml(&source)?;
        let error = |key: &str, message: String| parsed.error(key, message);
        let file = &parsed.value;
        let robot_source = source.sibling(&file.robot);
        let mut setup = load_robot(&robot_source)?;
        setup.robot = setup
            .robot
            .with_joint_reading(file.problem.joints.reading());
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
        let models = usize::try_from(space.size()).unwrap_or(usize::MAX);
        let algorithm = file.algorithm.resolve(file.problem.space, models);
        let problem = Problem {
            source: source.name(),
            setup,
            space_name: file.problem.space,
            joints: file.problem.joints,
            space,
            algorithm,
            exact: file.exact.clone(),
            simulation: file.simulation.clone(),
            bus: file.bus.clone(),
        };
        problem
            .params(StopRule::Truth)
            .map_err(|(key, message)| error(key, message))?;
        let increment = problem.simulation.plant_increment;
        if !(increment.is_finite() && (MIN_INCREMENT..=MAX_INCREMENT).contains(&increment)) {
            return Err(error(
                "simulation.plant_increment",
                format!(
                    "expected a joint change in [{MIN_INCREMENT}, {MAX_INCREMENT}] between \
                     contact checks, found {increment}"
                ),
            ));
        }
        check_trials(problem.simulation.trials)
            .map_err(|message| error("simulation.trials", message))?;
        problem
            .sensor_noise()
            .map_err(|(key, message)| error(key, message))?;
        problem
            .bus
            .validate(problem.setup.robot.module_count())
            .map_err(|(key, message)| error(key, message))?;
        Ok(problem)
    }

    /// The core parameters, with Table I's derived values for what the file
    /// omits, checked against the core's ranges and the host identifier's
    /// capacities. On error: the offending key and what was expected.
    pub fn params(&self, stop_rule: StopRule) -> Result<Params, (&'static str, String)> {
        let a = &self.algorithm;
        let params = Params {
            population: a.population,
            evolution: EvolutionParams {
                children_per_parent: a.children_per_parent,
                tournament: a
                    .tournament
                    .unwrap_or(Params::table1_tournament(a.population)),
                seed_probability: a.seed_probability,
                max_redraws: a.max_redraws,
            },
            selection: SelectParams {
                proposals: a.alpha,
                samples: a.beta,
                judges: a.gamma.unwrap_or(Params::table1_gamma(a.population)),
                step_size: a.step_size,
                sensor: self.sensor_pdf(),
                path_checks: a.path_checks,
            },
            tests_per_iteration: a.tests_per_iteration,
            max_iterations: a.max_iterations,
            confirm_tests: a
                .confirm_tests
                .unwrap_or(Params::default_confirm_tests(a.tests_per_iteration)),
            stop_rule,
            strategy: a.strategy.core(),
            exact: self.exact.params(),
        };
        params
            .check()
            .and_then(|()| {
                params.check_capacity(POPULATION_CAPACITY, BANK_CAPACITY, self.space.size())
            })
            .map_err(|e| (parameter_key(&e), e.to_string()))?;
        Ok(params)
    }

    /// The simulated collision sensor's error rates; on error the key
    /// whose value is not a probability.
    pub fn sensor_noise(&self) -> Result<SensorNoise, (&'static str, String)> {
        let s = &self.simulation;
        for (key, rate) in [
            ("simulation.false_contact_rate", s.false_contact_rate),
            ("simulation.missed_contact_rate", s.missed_contact_rate),
        ] {
            if !(0.0..=1.0).contains(&rate) {
                return Err((
                    key,
                    format!("expected a probability from 0 to 1, found {rate}"),
                ));
            }
        }
        SensorNoise::new(s.false_contact_rate, s.missed_contact_rate)
            .map_err(|e| ("simulation.false_contact_rate", e.to_string()))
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
