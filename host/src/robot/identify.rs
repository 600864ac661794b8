//! `identify` over a bus: the same [`HostIdentifier`] as `simulate`, with
//! the robot driver in place of the in-process plant.
//!
//! The loop is `simulate::run_trial`'s: ask the identifier for a test,
//! execute it, report the collision flag and the reading. Here executing
//! means streaming the move over CAN ([`Session::move_to`]), and the stop
//! rule is the confident one (a real robot has no known truth).

use super::config::{BusOverrides, DriverConfig};
use super::driver::{Discovery, DriverError, MoveReport};
use super::session::{FrameLog, Session, SessionSummary};
use crate::bus::Bus;
use crate::bus::timing::SpeedFactor;
use crate::config::Problem;
use crate::identifier::HostIdentifier;
use crate::seeds::TrialSeeds;
use bodyschema_core::identify::{Action, Identifier, Outcome, StopReason, StopRule};
use bodyschema_core::kinematics::{JointVector, Model};
use bodyschema_core::wire;
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// How to run `identify`, besides the problem and the bus.
pub struct IdentifyOptions {
    pub speed: SpeedFactor,
    pub overrides: BusOverrides,
    /// The identifier's seed is trial 0's of this run seed (as `simulate
    /// --seed` uses it); omitted: the problem's `simulation.seed`.
    pub seed: Option<u64>,
    /// Set it (Ctrl-C) to stop the run with the emergency stop.
    pub interrupt: Arc<AtomicBool>,
    pub log: Option<FrameLog>,
    /// Called after every test.
    pub progress: Option<ProgressFn>,
}

impl fmt::Debug for IdentifyOptions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("IdentifyOptions")
            .field("speed", &self.speed)
            .field("overrides", &self.overrides)
            .field("seed", &self.seed)
            .field("log", &self.log.is_some())
            .finish_non_exhaustive()
    }
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            speed: SpeedFactor::REAL_TIME,
            overrides: BusOverrides::default(),
            seed: None,
            interrupt: Arc::new(AtomicBool::new(false)),
            log: None,
            progress: None,
        }
    }
}

/// The progress callback of [`IdentifyOptions`].
pub type ProgressFn = Box<dyn FnMut(&Progress)>;

/// After each test.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    pub tests: u32,
    pub iteration: u32,
    pub max_iterations: u32,
    pub collided: bool,
    /// The fittest model at the end of an iteration, when one ended.
    pub fittest: Option<Model>,
}

/// A finished identification.
#[derive(Debug, Clone)]
pub struct IdentifyReport {
    pub outcome: Outcome,
    /// The identified model: the confident rule's when it fired, else the
    /// fittest of the last iteration.
    pub model: Model,
    /// Whether the confident stop rule fired.
    pub confident: bool,
    /// Models the tests could not tell from `model` (exact strategy): each
    /// differs from it in one arm and has as few mismatches.
    pub tied: Vec<Model>,
    /// Whether each tied model differs from `model` only in the order of
    /// neighbouring modules that commute (they move the rest of the arm
    /// alike).
    pub tied_commute: bool,
    pub discovery: Discovery,
    /// The start readings, in module order.
    pub start: JointVector,
    pub seed: u64,
    /// Joint-space distance travelled over all tests.
    pub test_length: f64,
    /// Wall time of each test.
    pub test_times: Vec<Duration>,
    pub control_periods: u64,
    pub wall: Duration,
    pub session: SessionSummary,
}

impl IdentifyReport {
    pub fn mean_test_time(&self) -> Duration {
        let n = self.test_times.len().max(1) as u32;
        self.test_times.iter().sum::<Duration>() / n
    }

    /// Frames sent and received per second of the session.
    pub fn frame_rate(&self) -> f64 {
        let stats = &self.session.stats;
        (stats.frames_sent + stats.frames_received) as f64
            / self.session.wall.as_secs_f64().max(1e-9)
    }
}

/// Why `identify` failed, with what the session had done by then.
#[derive(Debug)]
pub struct IdentifyError {
    pub error: IdentifyFailure,
    pub session: Option<Box<SessionSummary>>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum IdentifyFailure {
    Config(String),
    Driver(DriverError),
    Identifier(bodyschema_core::identify::Error),
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.error {
            IdentifyFailure::Config(message) => f.write_str(message)?,
            IdentifyFailure::Driver(e) => write!(f, "{e}")?,
            IdentifyFailure::Identifier(e) => write!(f, "identifier: {e}")?,
        }
        match &self.session {
            Some(session) if session.emergency_stop => {
                f.write_str("; the emergency stop was sent to every module")?;
            }
            // The driver sends it on every failure: the bus refused it.
            Some(_) if matches!(self.error, IdentifyFailure::Driver(_)) => f.write_str(
                "; the emergency stop could not be sent: the modules' watchdogs hold them",
            )?,
            _ => {}
        }
        Ok(())
    }
}

impl std::error::Error for IdentifyError {}

impl IdentifyError {
    pub fn driver_error(&self) -> Option<&DriverError> {
        match &self.error {
            IdentifyFailure::Driver(e) => Some(e),
            _ => None,
        }
    }
}

/// Wire readings as a joint vector; the driver has one per module, at
/// most `MAX_MODULES`.
fn reading_vector(reading: &[i32]) -> Result<JointVector, IdentifyFailure> {
    let values: Vec<f32> = reading
        .iter()
        .map(|&micro| wire::position_from_micro(micro))
        .collect();
    JointVector::from_slice(&values).ok_or(IdentifyFailure::Identifier(
        bodyschema_core::identify::Error::BadReading,
    ))
}

/// Identifies `problem`'s robot on `bus`.
pub fn identify(
    problem: &Problem,
    bus: Box<dyn Bus>,
    mut options: IdentifyOptions,
) -> Result<IdentifyReport, IdentifyError> {
    let started = Instant::now();
    let fail = |error, session: Option<SessionSummary>| IdentifyError {
        error,
        session: session.map(Box::new),
    };
    let config = DriverConfig::new(problem, options.speed, &options.overrides)
        .map_err(|e| fail(IdentifyFailure::Config(e), None))?;
    let params = problem
        .params(StopRule::Confident)
        .map_err(|(key, message)| {
            let message = format!("{}: key `{key}`: {message}", problem.source);
            fail(IdentifyFailure::Config(message), None)
        })?;
    let seed = options.seed.unwrap_or(problem.simulation.seed);
    let mut session = Session::start(bus, config, options.log.take(), options.interrupt.clone());

    let (discovery, start) = match session.discover() {
        Ok(found) => found,
        Err(e) => return Err(fail(IdentifyFailure::Driver(e), Some(session.finish()))),
    };
    let start = match reading_vector(&start) {
        Ok(start) => start,
        Err(e) => return Err(fail(e, Some(session.abort(DriverError::BadTarget)))),
    };
    let setup = &problem.setup;
    let identifier = Identifier::new(
        setup.robot.clone(),
        setup.world.clone(),
        problem.space.clone(),
        params,
        setup.robot.clamp(&start),
        TrialSeeds::new(seed, 0).identifier,
        None,
    );
    let mut identifier: Box<HostIdentifier> = match identifier {
        Ok(identifier) => Box::new(identifier),
        Err(e) => {
            let summary = session.abort(DriverError::Aborted(format!("identifier: {e}")));
            return Err(fail(IdentifyFailure::Identifier(e), Some(summary)));
        }
    };

    let mut test_length = 0.0;
    let mut test_times = Vec::new();
    let mut control_periods = 0u64;
    let outcome = loop {
        match identifier.next_action() {
            Action::Finished(outcome) => break outcome,
            Action::MoveTo(target) => {
                let moved: MoveReport = match session.move_to(&target) {
                    Ok(moved) => moved,
                    Err(e) => {
                        return Err(fail(IdentifyFailure::Driver(e), Some(session.finish())));
                    }
                };
                test_length += moved.travelled;
                test_times.push(moved.wall);
                control_periods += u64::from(moved.periods);
                let reading = match reading_vector(&moved.reading) {
                    Ok(reading) => reading,
                    Err(e) => return Err(fail(e, Some(session.abort(DriverError::BadTarget)))),
                };
                match identifier.observe(moved.collided, &reading) {
                    Ok(end) => {
                        if let Some(progress) = options.progress.as_mut() {
                            progress(&Progress {
                                tests: test_times.len() as u32,
                                iteration: identifier.iteration(),
                                max_iterations: params.max_iterations,
                                collided: moved.collided,
                                fittest: end.map(|e| e.fittest),
                            });
                        }
                    }
                    Err(e) => {
                        let reason = DriverError::Aborted(format!("identifier: {e}"));
                        let summary = session.abort(reason);
                        return Err(fail(IdentifyFailure::Identifier(e), Some(summary)));
                    }
                }
            }
        }
    };
    let summary = session.finish();
    let confident = outcome.reason == StopReason::Confident;
    let model = outcome.confident.map_or(outcome.fittest, |(_, m)| m);
    let (tied, tied_commute) = match identifier.exact() {
        Some(exact) if !confident => (
            exact.tied(&problem.space).collect(),
            exact.ties_commute(&problem.space, &problem.setup.robot),
        ),
        _ => (Vec::new(), false),
    };
    Ok(IdentifyReport {
        outcome,
        model,
        confident,
        tied,
        tied_commute,
        discovery,
        start,
        seed,
        test_length,
        test_times,
        control_periods,
        wall: started.elapsed(),
        session: summary,
    })
}

/// The model with module names in chain order, arm by arm:
/// `left: left_s0 left_e0 left_s1 left_e1`, with the axis after each name
/// where the space identifies axes (`left_s1:x`).
pub fn describe_model(problem: &Problem, model: &Model, with_axes: bool) -> Vec<String> {
    let setup = &problem.setup;
    setup
        .robot
        .arms()
        .iter()
        .enumerate()
        .map(|(a, arm)| {
            let names: Vec<String> = arm
                .positions()
                .filter_map(|p| model.slot(p))
                .map(|slot| {
                    let name = setup
                        .module_names
                        .get(usize::from(slot.module))
                        .cloned()
                        .unwrap_or_else(|| format!("module {}", slot.module));
                    if with_axes {
                        let axis = ["x", "y", "z"].get(slot.axis.index()).unwrap_or(&"?");
                        format!("{name}:{axis}")
                    } else {
                        name
                    }
                })
                .collect();
            let arm_name = setup
                .arm_names
                .get(a)
                .cloned()
                .unwrap_or_else(|| format!("arm {a}"));
            format!("{arm_name}: {}", names.join(" "))
        })
        .collect()
}
