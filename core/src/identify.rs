//! The identifier: a sans-IO state machine that runs the whole method.
//!
//! A driver asks [`Identifier::next_action`] where to move, makes the move on
//! a real or simulated robot, and reports the collision flag and the encoder
//! reading with [`Identifier::observe`]. The identifier never sleeps, reads a
//! clock or touches a bus. Each iteration runs `tests_per_iteration` tests
//! (Algorithm 1 and eq. 4), then checks the stop rules, then evolves the
//! population (section III-A).
//!
//! Two strategies sit behind the one API: [`Strategy::Paper`], the paper's
//! evolution strategy with Algorithm 1, and [`Strategy::Exact`]
//! ([`crate::exact`]), which scores every candidate of each arm over every
//! test and falls back to the paper's method for spaces too large for its
//! store of scores `T`.
//!
//! Stop rules, both always evaluated and reported, at the end of each
//! iteration:
//! - truth (simulation only): the fittest model equals the hidden truth;
//! - confident (needs no truth): for the paper's strategy, the same model
//!   has been the unique fittest with no missed prediction for
//!   `confirm_tests` consecutive tests; for the exact strategy, the
//!   identified model's posterior has reached `exact.confidence` (checked
//!   after every test).

use crate::capacity::Rank;
use crate::evolve::{BankKey, EvolutionStats, ModelBank, Population, evolve};
use crate::exact::{Exact, ExactTest, Scores};
use crate::kinematics::{JointVector, Model, PosedRobot, Robot};
pub use crate::params::{PaperProblem, Parameter, Params};
use crate::select::{Selection, select_test};
use crate::space::ModelSpace;
use crate::world::World;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// How candidates are searched and tests chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// The paper's: a (μ+λ) evolution strategy scored on the last
    /// iteration's tests, tests by Algorithm 1.
    Paper,
    /// Every candidate of each arm scored over all tests, tests chosen for
    /// their expected information ([`crate::exact`]); the paper's method
    /// where the space does not fit.
    Exact,
}

/// Which rule ends the run. Both are reported either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopRule {
    /// Stop when the fittest model equals the truth (simulation only).
    Truth,
    /// Stop when the confident rule fires (for a real robot).
    Confident,
}

/// Why [`Identifier::new`] or [`Identifier::observe`] refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// μ + λ is zero, above the population capacity `P`, or not a multiple
    /// of `1 + λ/μ`.
    PopulationSize {
        population: usize,
        capacity: usize,
        per_family: usize,
    },
    /// μ + λ exceeds the number of models M.
    PopulationExceedsSpace {
        population: usize,
        models: Rank,
    },
    /// The bank cannot hold μ + λ + λ·(max_iterations − 1) models.
    BankTooSmall {
        needed: usize,
        capacity: usize,
    },
    /// The space has more models than the bank's key type can rank.
    RanksTooWide {
        models: Rank,
    },
    /// A parameter is out of range.
    Parameter(Parameter),
    /// The truth or the start is not a model of the space / not a valid
    /// configuration.
    TruthNotInSpace,
    StartOutsideLimits,
    /// `observe` without a pending `MoveTo`, or after the run finished.
    NotMoving,
    /// The reading has the wrong length or non-finite values.
    BadReading,
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::PopulationSize {
                population,
                capacity,
                per_family,
            } => write!(
                f,
                "population {population} must be between 1 and {capacity} and a multiple of {per_family} (1 + children per parent)"
            ),
            Error::PopulationExceedsSpace { population, models } => {
                write!(
                    f,
                    "population {population} is larger than the {models} models of the space"
                )
            }
            Error::BankTooSmall { needed, capacity } => {
                write!(
                    f,
                    "the model bank holds {capacity} models but the run may examine {needed}"
                )
            }
            Error::RanksTooWide { models } => write!(
                f,
                "the model bank's keys cannot hold the ranks of {models} models \
                 (the paper's strategy ranks each model it examines; the exact \
                 strategy, which scores each arm apart, does not)"
            ),
            Error::Parameter(parameter) => write!(f, "{parameter}"),
            Error::TruthNotInSpace => f.write_str("the true model is not in the model space"),
            Error::StartOutsideLimits => {
                f.write_str("the start configuration is outside the joint limits")
            }
            Error::NotMoving => f.write_str("observe() without a pending move"),
            Error::BadReading => {
                f.write_str("the joint reading has the wrong length or a non-finite value")
            }
        }
    }
}

/// What the driver should do next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Move along the straight joint-space line to this target (within the
    /// joint limits), stop at contact and go back, then call `observe`.
    MoveTo(JointVector),
    Finished(Outcome),
}

/// Why the run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    FoundTruth,
    Confident,
    /// Exact strategy, confident rule: for `exact.patience` tests no motion
    /// could tell the candidates that still matter apart (for
    /// `exact.barren_patience` tests, no configuration could part the tied
    /// best); the fittest is one of several models no contact distinguishes.
    Indistinguishable,
    MaxIterations,
}

/// The result of a run; also available while running.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub reason: StopReason,
    /// The strategy that ran (the paper's where the exact one does not fit).
    pub strategy: Strategy,
    /// φ_g: the fittest model of the last iteration.
    pub fittest: Model,
    pub iterations: u32,
    pub tests: u32,
    pub collisions: u32,
    /// Distinct models examined (the bank's size).
    pub models_examined: usize,
    /// Iteration at whose end the truth rule held first, if it did.
    pub truth_found_at: Option<u32>,
    /// The first time the confident rule fired: iteration and model.
    pub confident: Option<(u32, Model)>,
    /// Tests performed when the confident rule first fired.
    pub confident_tests: Option<u32>,
    pub evolution: EvolutionStats,
}

/// Reported by `observe` when an iteration ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationEnd {
    pub iteration: u32,
    pub fittest: Model,
    /// h of the fittest model.
    pub fittest_error: f32,
}

#[derive(Clone, Debug)]
enum State<const P: usize> {
    /// Built by [`Identifier::unseeded`]: the first `next_action` seeds.
    Unseeded,
    Ready,
    Moving(Pending<P>),
    Finished(StopReason),
}

/// The test being made, as the strategy chose it.
#[derive(Clone, Debug)]
enum Pending<const P: usize> {
    Evolution(Selection<P>),
    Exact(ExactTest),
}

impl<const P: usize> Pending<P> {
    fn target(&self) -> JointVector {
        match self {
            Pending::Evolution(selection) => selection.target,
            Pending::Exact(test) => test.target,
        }
    }
}

/// The state only one strategy needs: the paper's bank of examined models,
/// or the exact strategy's scores. One is held at a time, so the identifier
/// takes the larger of the two, not their sum.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // no heap to box the larger one in
enum Search<const B: usize, T, K> {
    /// Built by [`Identifier::unseeded`]: neither yet.
    Unseeded,
    Paper(ModelBank<B, K>),
    Exact(Exact<T>),
}

/// The identifier for a population of at most `P` models and a bank of `B`
/// ranks stored as `K` (the paper's strategy), or the scores of every
/// candidate over all arms in `T` (the exact one; a [`heapless::Vec`] of
/// `u8` holds as many as its capacity).
#[derive(Clone, Debug)]
pub struct Identifier<S, const P: usize, const B: usize, T, K = u64> {
    robot: Robot,
    world: World,
    space: S,
    params: Params,
    truth: Option<Model>,
    population: Population<P>,
    search: Search<B, T, K>,
    rng: Xoshiro256PlusPlus,
    scratch: PosedRobot,
    q0: JointVector,
    state: State<P>,
    iteration: u32,
    test_in_iteration: u32,
    tests: u32,
    collisions: u32,
    truth_found_at: Option<u32>,
    confident: Option<(u32, Model)>,
    confident_tests: Option<u32>,
    leader: Option<(Rank, u32)>,
    last_fittest: Option<Model>,
    evolution: EvolutionStats,
}

impl<S: ModelSpace, const P: usize, const B: usize, T: Scores, K: BankKey>
    Identifier<S, P, B, T, K>
{
    /// A new run from the start configuration `start`. `truth` is the hidden
    /// true model, known only in simulation.
    pub fn new(
        robot: Robot,
        world: World,
        space: S,
        params: Params,
        start: JointVector,
        seed: u64,
        truth: Option<Model>,
    ) -> Result<Self, Error> {
        let mut built = Self::unseeded(robot, world, space, params, start, seed, truth);
        if let Ok(identifier) = &mut built {
            identifier.seed();
        }
        built
    }

    /// [`Identifier::new`] without the first population drawn or the exact
    /// scores set up: that happens in place, at the first
    /// [`Identifier::next_action`], with the same result. For a caller that
    /// builds the identifier where it keeps it (a static on a
    /// microcontroller): nothing large is built on the stack before. Out
    /// of line, like the selections: its frame is not added to its
    /// caller's.
    #[inline(never)]
    pub fn unseeded(
        robot: Robot,
        world: World,
        space: S,
        params: Params,
        start: JointVector,
        seed: u64,
        truth: Option<Model>,
    ) -> Result<Self, Error> {
        params.check_capacity(P, B, space.size())?;
        // The bank ranks models for the paper's strategy: where the exact
        // one runs, a space may have more models than its keys count.
        let ranked = ModelBank::<B, K>::holds_ranks_of(space.size())
            || (params.strategy == Strategy::Exact
                && Exact::<T>::fits(&space, &robot, &params.exact));
        if !ranked {
            return Err(Error::RanksTooWide {
                models: space.size(),
            });
        }
        params.check()?;
        if truth.is_some_and(|t| space.rank(&t).is_none()) {
            return Err(Error::TruthNotInSpace);
        }
        if params.stop_rule == StopRule::Truth && truth.is_none() {
            return Err(Error::Parameter(Parameter::StopRule));
        }
        if !robot.within_limits(&start) {
            return Err(Error::StartOutsideLimits);
        }
        Ok(Identifier {
            robot,
            world,
            space,
            params,
            truth,
            population: Population::new(),
            search: Search::Unseeded,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            scratch: PosedRobot::default(),
            q0: start,
            state: State::Unseeded,
            iteration: 1,
            test_in_iteration: 0,
            tests: 0,
            collisions: 0,
            truth_found_at: None,
            confident: None,
            confident_tests: None,
            leader: None,
            last_fittest: None,
            evolution: EvolutionStats::default(),
        })
    }

    /// Sets up the exact scores (the paper's strategy when the space is not
    /// a product over arms or too large for them), or draws the first
    /// population, in place.
    fn seed(&mut self) {
        if !matches!(self.state, State::Unseeded) {
            return;
        }
        self.state = State::Ready;
        if self.params.strategy == Strategy::Exact {
            self.search = Search::Exact(Exact::empty(self.params.exact));
            if let Search::Exact(exact) = &mut self.search
                && exact.init(&self.space, &self.robot)
            {
                return;
            }
        }
        self.search = Search::Paper(ModelBank::new());
        if let Search::Paper(bank) = &mut self.search {
            seed_population(
                &self.space,
                &self.params,
                &mut self.population,
                bank,
                &mut self.rng,
            );
        }
    }

    /// The next thing to do. Computing a new test runs Algorithm 1 (the
    /// expensive part); asking again before `observe` returns the same move.
    pub fn next_action(&mut self) -> Action {
        self.seed();
        match &self.state {
            State::Finished(reason) => Action::Finished(self.outcome_with(*reason)),
            State::Moving(pending) => Action::MoveTo(pending.target()),
            State::Unseeded | State::Ready => {
                if let Search::Exact(exact) = &mut self.search {
                    let test = exact.select(
                        &self.space,
                        &self.robot,
                        &self.world,
                        &self.q0,
                        self.params.selection.step_size,
                        &mut self.rng,
                    );
                    self.state = State::Moving(Pending::Exact(test));
                    return Action::MoveTo(test.target);
                }
                let selection = select_test(
                    &self.robot,
                    &self.world,
                    &self.population,
                    &self.q0,
                    &self.params.selection,
                    &mut self.rng,
                    &mut self.scratch,
                );
                let target = selection.target;
                self.state = State::Moving(Pending::Evolution(selection));
                Action::MoveTo(target)
            }
        }
    }

    /// The result of the pending move: whether the collision sensor fired on
    /// the way, and the encoder reading once the robot has stopped (at the
    /// target, or back at the start after a contact).
    pub fn observe(
        &mut self,
        collided: bool,
        reading: &JointVector,
    ) -> Result<Option<IterationEnd>, Error> {
        let State::Moving(pending) = &self.state else {
            return Err(Error::NotMoving);
        };
        if reading.len() != self.robot.module_count() || !reading.is_finite() {
            return Err(Error::BadReading);
        }
        match (pending, &mut self.search) {
            (Pending::Evolution(selection), _) => {
                self.population.record(collided, &selection.predicted)
            }
            (Pending::Exact(test), Search::Exact(exact)) => exact.observe(
                &self.space,
                &self.robot,
                &self.world,
                &self.q0,
                test,
                collided,
                &mut self.rng,
            ),
            (Pending::Exact(_), Search::Paper(_) | Search::Unseeded) => {}
        }
        self.q0 = self.robot.clamp(reading);
        self.tests = self.tests.saturating_add(1);
        self.collisions = self.collisions.saturating_add(u32::from(collided));
        self.test_in_iteration += 1;
        self.state = State::Ready;
        if matches!(self.search, Search::Exact(_)) {
            return Ok(self.after_exact_test());
        }
        if self.test_in_iteration < self.params.tests_per_iteration {
            return Ok(None);
        }
        Ok(self.end_iteration())
    }

    /// The exact strategy after each test: the confident rule, then the end
    /// of an iteration.
    fn after_exact_test(&mut self) -> Option<IterationEnd> {
        let Search::Exact(exact) = &self.search else {
            return None;
        };
        let best = exact.best(&self.space)?;
        if self.confident.is_none() && exact.confident() {
            self.confident = Some((self.iteration, best));
            self.confident_tests = Some(self.tests);
        }
        let by_confidence = self.params.stop_rule == StopRule::Confident;
        let confident_stop = by_confidence && self.confident.is_some();
        let stuck_stop = by_confidence && !confident_stop && exact.stuck();
        if !confident_stop
            && !stuck_stop
            && self.test_in_iteration < self.params.tests_per_iteration
        {
            return None;
        }
        let end = IterationEnd {
            iteration: self.iteration,
            fittest: best,
            fittest_error: exact.best_mismatches() as f32,
        };
        self.last_fittest = Some(best);
        if self.truth_found_at.is_none() && self.truth == Some(best) {
            self.truth_found_at = Some(self.iteration);
        }
        let stop = match self.params.stop_rule {
            _ if confident_stop => Some(StopReason::Confident),
            _ if stuck_stop => Some(StopReason::Indistinguishable),
            StopRule::Truth if self.truth_found_at.is_some() => Some(StopReason::FoundTruth),
            _ if self.iteration >= self.params.max_iterations => Some(StopReason::MaxIterations),
            _ => None,
        };
        match stop {
            Some(reason) => self.state = State::Finished(reason),
            None => {
                self.iteration += 1;
                self.test_in_iteration = 0;
            }
        }
        Some(end)
    }

    fn end_iteration(&mut self) -> Option<IterationEnd> {
        let slot = self.population.fittest()?;
        let fittest = *self.population.models().get(slot)?;
        let error = self.population.error().get(slot).copied().unwrap_or(0.0);
        let end = IterationEnd {
            iteration: self.iteration,
            fittest,
            fittest_error: error,
        };
        self.last_fittest = Some(fittest);

        if self.truth_found_at.is_none() && self.truth == Some(fittest) {
            self.truth_found_at = Some(self.iteration);
        }
        self.update_confidence(slot);

        let stop = match self.params.stop_rule {
            StopRule::Truth if self.truth_found_at.is_some() => Some(StopReason::FoundTruth),
            StopRule::Confident if self.confident.is_some() => Some(StopReason::Confident),
            _ if self.iteration >= self.params.max_iterations => Some(StopReason::MaxIterations),
            _ => None,
        };
        if let Some(reason) = stop {
            self.state = State::Finished(reason);
            return Some(end);
        }
        let parents =
            self.params.population / self.params.evolution.children_per_parent.saturating_add(1);
        let Search::Paper(bank) = &mut self.search else {
            return Some(end);
        };
        evolve(
            &self.space,
            &mut self.population,
            bank,
            parents,
            &self.params.evolution,
            &mut self.rng,
            &mut self.evolution,
        );
        self.iteration += 1;
        self.test_in_iteration = 0;
        Some(end)
    }

    fn update_confidence(&mut self, slot: usize) {
        let error = self.population.error();
        let ranks = self.population.ranks();
        let h = error.get(slot).copied().unwrap_or(f32::INFINITY);
        let rank = ranks.get(slot).copied();
        // Unique as a model: a re-examined copy of it is no rival.
        let unique = error
            .iter()
            .zip(ranks)
            .enumerate()
            .all(|(i, (&other, &r))| i == slot || Some(r) == rank || other > h);
        let clean = self.population.misses().get(slot) == Some(&0);
        self.leader = match (unique && clean, rank, self.leader) {
            (true, Some(rank), Some((leader, tests))) if leader == rank => {
                Some((rank, tests.saturating_add(self.test_in_iteration)))
            }
            (true, Some(rank), _) => Some((rank, self.test_in_iteration)),
            _ => None,
        };
        if let Some((rank, tests)) = self.leader {
            let confirm = self.params.confirm_tests;
            if confirm > 0
                && tests >= confirm
                && self.confident.is_none()
                && let Some(model) = self.space.unrank(rank)
            {
                self.confident = Some((self.iteration, model));
                self.confident_tests = Some(self.tests);
            }
        }
    }

    fn outcome_with(&self, reason: StopReason) -> Outcome {
        let fittest = self
            .last_fittest
            .or_else(|| self.exact().and_then(|e| e.best(&self.space)))
            .or_else(|| {
                self.population
                    .fittest()
                    .and_then(|s| self.population.models().get(s).copied())
            })
            .unwrap_or_else(|| Model::nominal(&self.robot));
        Outcome {
            reason,
            strategy: match self.search {
                Search::Exact(_) => Strategy::Exact,
                Search::Paper(_) => Strategy::Paper,
                Search::Unseeded => self.params.strategy,
            },
            fittest,
            iterations: self.iteration,
            tests: self.tests,
            collisions: self.collisions,
            models_examined: match &self.search {
                Search::Paper(bank) => bank.len(),
                Search::Exact(exact) => exact.candidates(),
                Search::Unseeded => 0,
            },
            truth_found_at: self.truth_found_at,
            confident: self.confident,
            confident_tests: self.confident_tests,
            evolution: self.evolution,
        }
    }

    /// The run so far, as if it stopped now at the iteration limit.
    pub fn outcome(&self) -> Outcome {
        match self.state {
            State::Finished(reason) => self.outcome_with(reason),
            _ => self.outcome_with(StopReason::MaxIterations),
        }
    }

    pub fn is_finished(&self) -> bool {
        matches!(self.state, State::Finished(_))
    }

    /// The configuration the identifier believes the robot is at.
    pub fn q0(&self) -> &JointVector {
        &self.q0
    }

    pub fn iteration(&self) -> u32 {
        self.iteration
    }

    pub fn population(&self) -> &Population<P> {
        &self.population
    }

    /// The exact strategy's scores, when it runs.
    pub fn exact(&self) -> Option<&Exact<T>> {
        match &self.search {
            Search::Exact(exact) => Some(exact),
            Search::Paper(_) | Search::Unseeded => None,
        }
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn space(&self) -> &S {
        &self.space
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
}

/// μ + λ distinct random models (the space holds at least that many),
/// each entered in the bank.
fn seed_population<S: ModelSpace, const P: usize, const B: usize, K: BankKey>(
    space: &S,
    params: &Params,
    population: &mut Population<P>,
    bank: &mut ModelBank<B, K>,
    rng: &mut Xoshiro256PlusPlus,
) {
    let attempts = params
        .population
        .saturating_mul(params.evolution.max_redraws.max(1) as usize);
    for _ in 0..attempts.max(params.population) {
        if population.len() == params.population {
            break;
        }
        let model = space.random(rng);
        if let Some(rank) = space.rank(&model)
            && let Ok(true) = bank.insert(rank)
        {
            population.push(model, rank);
        }
    }
    // Nearly exhausted tiny spaces: fill by rank order.
    let mut rank = 0;
    while population.len() < params.population && rank < space.size() {
        if let (Some(model), Ok(true)) = (space.unrank(rank), bank.insert(rank)) {
            population.push(model, rank);
        }
        rank += 1;
    }
}

#[cfg(test)]
mod tests;
