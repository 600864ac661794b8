//! In-process trials: the identifier against the simulated true robot
//! (the core's plant), many trials in parallel, deterministic per seed.

use crate::config::Problem;
use crate::identifier::HostIdentifier;
use crate::seeds::TrialSeeds;
use bodyschema_core::capacity::Rank;
use bodyschema_core::identify::{Action, Identifier, Outcome, Params, StopReason};
use bodyschema_core::kinematics::Model;
use bodyschema_core::plant::{Plant, PlantError, draw_truth};
use bodyschema_core::space::ModelSpace;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::fmt;

/// Draws of a true model allowed before giving up on a start in collision.
const TRUTH_ATTEMPTS: u32 = 100_000;

#[derive(Debug, Clone, PartialEq)]
pub enum TrialError {
    /// No true model is free at the start configuration; what the first
    /// one drawn touches there.
    NoFreeTruth {
        example: String,
    },
    Identifier(bodyschema_core::identify::Error),
    Plant(PlantError),
}

impl fmt::Display for TrialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrialError::NoFreeTruth { example } => {
                write!(
                    f,
                    "no true model drawn in {TRUTH_ATTEMPTS} attempts is free at the start \
                     configuration (for example, {example}): change `start` or the obstacles"
                )
            }
            TrialError::Identifier(e) => write!(f, "identifier: {e}"),
            TrialError::Plant(e) => write!(f, "plant: {e}"),
        }
    }
}

impl std::error::Error for TrialError {}

/// Collision-sensor error rates that replace a problem file's
/// (`--false-contact-rate`, `--missed-contact-rate`); `None` keeps the
/// file's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoiseOverride {
    pub false_contact_rate: Option<f32>,
    pub missed_contact_rate: Option<f32>,
}

impl NoiseOverride {
    /// The rates of `--false-contact-rate` and `--missed-contact-rate`,
    /// checked: an error names the flag and its value.
    pub fn from_flags(
        false_contact_rate: Option<f32>,
        missed_contact_rate: Option<f32>,
    ) -> Result<NoiseOverride, String> {
        for (flag, rate) in [
            ("--false-contact-rate", false_contact_rate),
            ("--missed-contact-rate", missed_contact_rate),
        ] {
            if let Some(rate) = rate
                && !(0.0..=1.0).contains(&rate)
            {
                return Err(format!("{flag} {rate}: expected a probability from 0 to 1"));
            }
        }
        Ok(NoiseOverride {
            false_contact_rate,
            missed_contact_rate,
        })
    }

    /// Sets the given rates in `problem`.
    pub fn apply(self, problem: &mut Problem) {
        if let Some(rate) = self.false_contact_rate {
            problem.simulation.false_contact_rate = rate;
        }
        if let Some(rate) = self.missed_contact_rate {
            problem.simulation.missed_contact_rate = rate;
        }
    }
}

/// The hidden true model of a trial.
pub fn trial_truth(problem: &Problem, seed: u64) -> Result<Model, TrialError> {
    let setup = &problem.setup;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    draw_truth(
        &problem.space,
        &setup.robot,
        &setup.world,
        &setup.start,
        &mut rng,
        TRUTH_ATTEMPTS,
    )
    .ok_or_else(|| {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let model = problem.space.random(&mut rng);
        let example = crate::check::contact_at(setup, &model, &setup.start).map_or_else(
            || "nothing found".to_string(),
            |contact| crate::check::describe_contact(setup, &model, &contact),
        );
        TrialError::NoFreeTruth { example }
    })
}

/// One finished trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub trial: usize,
    pub truth: Model,
    pub outcome: Outcome,
    /// h_abs(φ_g).
    pub wrong_elements: usize,
    /// Joint-space distance travelled by the robot over the trial.
    pub test_length: f64,
    /// h_abs of the fittest model at the end of each iteration.
    pub fittest_wrong_by_iteration: Vec<usize>,
    /// Tests whose contact flag the simulated sensor got wrong.
    pub sensor_errors: u32,
    /// Whether the truth was among the models the run could not tell from
    /// the one it reported (exact strategy; the reported one included).
    pub truth_tied: bool,
    /// Whether models were tied with the reported one and each differed
    /// from it only in the order of neighbouring modules that commute
    /// ([`bodyschema_core::exact::Exact::ties_commute`]).
    pub ties_commute: bool,
}

impl TrialResult {
    pub fn success(&self) -> bool {
        self.wrong_elements == 0
    }

    /// Whether the confident stop rule fired, and if so whether on the truth.
    pub fn confident_verdict(&self) -> Option<bool> {
        self.outcome.confident.map(|(_, model)| model == self.truth)
    }

    /// The trial's record in `simulate --json`'s `per_trial`: how it ended
    /// and after how many tests, so that two runs of the same seed can be
    /// compared trial by trial. `confident_on_truth` is null where the
    /// confident rule did not fire.
    pub fn to_json(&self) -> serde_json::Value {
        let end = match self.outcome.reason {
            StopReason::FoundTruth => "found_truth",
            StopReason::Confident => "confident",
            StopReason::Indistinguishable => "indistinguishable",
            StopReason::MaxIterations => "max_iterations",
        };
        serde_json::json!({
            "trial": self.trial,
            "end": end,
            "tests": self.outcome.tests,
            "collisions": self.outcome.collisions,
            "confident_on_truth": self.confident_verdict(),
            "wrong_elements": self.wrong_elements,
            "truth": self.truth.to_string(),
            "reported": self.outcome.fittest.to_string(),
            "truth_tied": self.truth_tied,
            "ties_commute": self.ties_commute,
            "sensor_errors": self.sensor_errors,
            "test_length": self.test_length,
        })
    }
}

/// Everything one trial runs: its hidden truth, the simulated robot and the
/// identifier, seeded from the run's seed and the trial index.
#[derive(Debug)]
pub struct Trial {
    pub truth: Model,
    pub plant: Plant,
    pub identifier: Box<HostIdentifier>,
}

impl Trial {
    pub fn new(
        problem: &Problem,
        params: &Params,
        seed: u64,
        trial: usize,
    ) -> Result<Trial, TrialError> {
        let seeds = TrialSeeds::new(seed, trial);
        let truth = trial_truth(problem, seeds.truth)?;
        let setup = &problem.setup;
        let plant = Plant::new(
            setup.robot.clone(),
            setup.world.clone(),
            truth,
            setup.start,
            problem.simulation.plant_increment,
            problem.sensor_pdf(),
            seeds.plant,
        )
        .map_err(TrialError::Plant)?
        .with_noise(
            problem
                .sensor_noise()
                .map_err(|_| TrialError::Plant(PlantError::BadNoiseRate))?,
        );
        let identifier = Box::new(
            Identifier::new(
                setup.robot.clone(),
                setup.world.clone(),
                problem.space.clone(),
                *params,
                setup.start,
                seeds.identifier,
                Some(truth),
            )
            .map_err(TrialError::Identifier)?,
        );
        Ok(Trial {
            truth,
            plant,
            identifier,
        })
    }
}

/// Runs trial `trial` of a run seeded with `seed`.
pub fn run_trial(
    problem: &Problem,
    params: &Params,
    seed: u64,
    trial: usize,
) -> Result<TrialResult, TrialError> {
    let Trial {
        truth,
        mut plant,
        mut identifier,
    } = Trial::new(problem, params, seed, trial)?;
    let mut test_length = 0.0f64;
    let mut by_iteration = Vec::new();
    let mut sensor_errors = 0u32;
    let outcome = loop {
        match identifier.next_action() {
            Action::Finished(outcome) => break outcome,
            Action::MoveTo(target) => {
                let moved = plant.execute(&target);
                test_length += f64::from(moved.travelled);
                sensor_errors += u32::from(moved.sensor_error);
                if let Some(end) = identifier
                    .observe(moved.collided, &moved.reading)
                    .map_err(TrialError::Identifier)?
                {
                    by_iteration.push(problem.space.wrong_elements(&end.fittest, &truth));
                }
            }
        }
    };
    let truth_tied = identifier
        .exact()
        .is_some_and(|exact| exact.ties_best(&problem.space, &truth));
    let ties_commute = identifier
        .exact()
        .is_some_and(|exact| exact.ties_commute(&problem.space, &problem.setup.robot));
    Ok(TrialResult {
        trial,
        truth,
        wrong_elements: problem.space.wrong_elements(&outcome.fittest, &truth),
        outcome,
        test_length,
        fittest_wrong_by_iteration: by_iteration,
        sensor_errors,
        truth_tied,
        ties_commute,
    })
}

/// Runs `trials` trials on the current rayon pool; `progress` is called
/// once per finished trial. Results are in trial order.
pub fn run_trials(
    problem: &Problem,
    params: &Params,
    seed: u64,
    trials: usize,
    progress: &(dyn Fn(&TrialResult) + Sync),
) -> Result<Vec<TrialResult>, TrialError> {
    (0..trials)
        .into_par_iter()
        .map(|trial| {
            let result = run_trial(problem, params, seed, trial)?;
            progress(&result);
            Ok(result)
        })
        .collect()
}

/// Mean and sample standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stat {
    pub mean: f64,
    pub std: f64,
}

impl Stat {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stat {
        let values: Vec<f64> = values.into_iter().collect();
        let n = values.len() as f64;
        if values.is_empty() {
            return Stat {
                mean: f64::NAN,
                std: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / n;
        let var = if values.len() > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Stat {
            mean,
            std: var.sqrt(),
        }
    }
}

impl fmt::Display for Stat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let precision = f.precision().unwrap_or(2);
        write!(
            f,
            "{:.*} ± {:.*}",
            precision, self.mean, precision, self.std
        )
    }
}

/// A Table II row and more, over a set of trials.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    pub config: String,
    pub space: String,
    pub population: usize,
    pub alpha: usize,
    /// `[problem] joints`: `module` or `position`.
    pub joints: String,
    /// Per-element probability of the exchange operator.
    pub mutation_rate: f64,
    pub trials: usize,
    pub seed: u64,
    pub success_rate: f64,
    pub h_abs: Stat,
    pub models: Stat,
    /// Models examined / M, as a fraction.
    pub model_rate: f64,
    pub model_space_size: Rank,
    pub tests: Stat,
    pub test_length: Stat,
    pub test_length_per_test: f64,
    pub collision_rate: f64,
    pub iterations: Stat,
    /// The strategy that ran (`paper` where `exact` does not fit).
    pub strategy: String,
    /// Median and largest tests performed.
    pub tests_median: f64,
    pub tests_max: u32,
    /// Trials that ended as indistinguishable (exact strategy, confident
    /// rule), and in how many of them the truth was among the models left.
    pub indistinguishable: usize,
    pub indistinguishable_truth_left: usize,
    /// Of those, the trials whose models left all differed from the
    /// reported one only in the order of neighbouring modules that commute.
    pub indistinguishable_commuting: usize,
    /// Trials in which the confident rule fired, and how often on the truth.
    pub confident_fired: usize,
    pub confident_agreed: usize,
    pub reexamined: u64,
    /// The simulated sensor's error rates, and the share of all tests
    /// whose flag it got wrong.
    pub false_contact_rate: f64,
    pub missed_contact_rate: f64,
    pub sensor_error_rate: f64,
    pub wall_s: f64,
    /// Mean h_abs of the fittest model at the end of each iteration (a
    /// finished trial keeps its last value).
    pub mean_fittest_wrong_by_iteration: Vec<f64>,
}

impl Summary {
    pub fn new(
        problem: &Problem,
        params: &Params,
        seed: u64,
        results: &[TrialResult],
        wall_s: f64,
    ) -> Summary {
        let trials = results.len();
        let models = Stat::of(results.iter().map(|r| r.outcome.models_examined as f64));
        let tests = Stat::of(results.iter().map(|r| f64::from(r.outcome.tests)));
        let total_tests: f64 = results.iter().map(|r| f64::from(r.outcome.tests)).sum();
        let total_collisions: f64 = results
            .iter()
            .map(|r| f64::from(r.outcome.collisions))
            .sum();
        let total_length: f64 = results.iter().map(|r| r.test_length).sum();
        let iterations = params.max_iterations as usize;
        let curve = (0..iterations)
            .map(|i| {
                let sum: usize = results
                    .iter()
                    .map(|r| {
                        r.fittest_wrong_by_iteration
                            .get(i)
                            .or(r.fittest_wrong_by_iteration.last())
                            .copied()
                            .unwrap_or(0)
                    })
                    .sum();
                sum as f64 / trials.max(1) as f64
            })
            .collect();
        let mut sorted_tests: Vec<u32> = results.iter().map(|r| r.outcome.tests).collect();
        sorted_tests.sort_unstable();
        let n = sorted_tests.len();
        let at = |i: usize| sorted_tests.get(i).map_or(f64::NAN, |&t| f64::from(t));
        let tests_median = if n % 2 == 1 {
            at(n / 2)
        } else {
            (at((n / 2).saturating_sub(1)) + at(n / 2)) / 2.0
        };
        Summary {
            strategy: results.first().map_or(String::new(), |r| {
                format!("{:?}", r.outcome.strategy).to_lowercase()
            }),
            tests_median,
            tests_max: sorted_tests.last().copied().unwrap_or(0),
            indistinguishable: results
                .iter()
                .filter(|r| r.outcome.reason == StopReason::Indistinguishable)
                .count(),
            indistinguishable_truth_left: results
                .iter()
                .filter(|r| r.outcome.reason == StopReason::Indistinguishable && r.truth_tied)
                .count(),
            indistinguishable_commuting: results
                .iter()
                .filter(|r| r.outcome.reason == StopReason::Indistinguishable && r.ties_commute)
                .count(),
            config: problem.name(),
            space: format!("{:?}", problem.space_name).to_lowercase(),
            population: params.population,
            alpha: params.selection.proposals,
            joints: problem.joints.label().into(),
            mutation_rate: f64::from(problem.space.mutation_rate()),
            trials,
            seed,
            success_rate: results.iter().filter(|r| r.success()).count() as f64
                / trials.max(1) as f64,
            h_abs: Stat::of(results.iter().map(|r| r.wrong_elements as f64)),
            model_rate: models.mean / problem.space.size() as f64,
            model_space_size: problem.space.size(),
            models,
            tests,
            test_length: Stat::of(results.iter().map(|r| r.test_length)),
            test_length_per_test: total_length / total_tests.max(1.0),
            collision_rate: total_collisions / total_tests.max(1.0),
            iterations: Stat::of(results.iter().map(|r| f64::from(r.outcome.iterations))),
            confident_fired: results
                .iter()
                .filter(|r| r.confident_verdict().is_some())
                .count(),
            confident_agreed: results
                .iter()
                .filter(|r| r.confident_verdict() == Some(true))
                .count(),
            reexamined: results.iter().map(|r| r.outcome.evolution.reexamined).sum(),
            false_contact_rate: f64::from(problem.simulation.false_contact_rate),
            missed_contact_rate: f64::from(problem.simulation.missed_contact_rate),
            sensor_error_rate: results
                .iter()
                .map(|r| f64::from(r.sensor_errors))
                .sum::<f64>()
                / total_tests.max(1.0),
            wall_s,
            mean_fittest_wrong_by_iteration: curve,
        }
    }

    /// The flat JSON record of `simulate --json`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "config": self.config,
            "strategy": self.strategy,
            "tests_median": self.tests_median,
            "tests_max": self.tests_max,
            "indistinguishable": self.indistinguishable,
            "indistinguishable_truth_left": self.indistinguishable_truth_left,
            "indistinguishable_commuting": self.indistinguishable_commuting,
            "space": self.space,
            "population": self.population,
            "alpha": self.alpha,
            "joints": self.joints,
            "mutation_rate": self.mutation_rate,
            "trials": self.trials,
            "seed": self.seed,
            "success_rate": self.success_rate,
            "h_abs_mean": self.h_abs.mean,
            "h_abs_std": self.h_abs.std,
            "models_mean": self.models.mean,
            "models_std": self.models.std,
            "model_rate": self.model_rate,
            "model_space_size": count_value(self.model_space_size),
            "tests_mean": self.tests.mean,
            "tests_std": self.tests.std,
            "test_length_mean": self.test_length.mean,
            "test_length_std": self.test_length.std,
            "test_length_per_test": self.test_length_per_test,
            "collision_rate": self.collision_rate,
            "iterations_mean": self.iterations.mean,
            "confident_fired": self.confident_fired,
            "confident_agreed": self.confident_agreed,
            "confident_agreement_rate": if self.confident_fired > 0 { self.confident_agreed as f64 / self.confident_fired as f64 } else { f64::NAN },
            "reexamined": self.reexamined,
            "false_contact_rate": self.false_contact_rate,
            "missed_contact_rate": self.missed_contact_rate,
            "sensor_error_rate": self.sensor_error_rate,
            "wall_s": self.wall_s,
            "mean_fittest_h_abs_by_iteration": self.mean_fittest_wrong_by_iteration,
        })
    }

    /// The Table II columns as one line.
    pub fn table_row(&self) -> String {
        format!(
            "| {} | {} | {} | {:.0} | {:.2} | {:.0} | {:.4} | {:.1} | {:.1} |",
            self.space,
            self.population,
            self.alpha,
            self.success_rate * 100.0,
            self.h_abs,
            self.models,
            self.model_rate * 100.0,
            self.tests,
            self.test_length,
        )
    }
}

/// A count as a JSON number: exact up to 2^64, beyond it (orders of three
/// arms of 10 modules) the nearest double.
fn count_value(count: Rank) -> serde_json::Value {
    u64::try_from(count).map_or_else(|_| serde_json::json!(count as f64), serde_json::Value::from)
}
