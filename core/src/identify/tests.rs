use super::*;
use crate::capacity::Rank;
use crate::evolve::EvolutionParams;
use crate::exact::{ExactParams, InlineScores};
use crate::kinematics::Axis;
use crate::plant::{Plant, draw_truth};
use crate::select::SelectParams;
use crate::sensor::SensorPdf;
use crate::space::OrderSpace;
use crate::testing::{self, q};
use std::vec::Vec;

type Small = Identifier<OrderSpace, 12, 256, InlineScores<64>>;

fn params() -> Params {
    Params {
        population: 6,
        evolution: EvolutionParams {
            children_per_parent: 2,
            tournament: 2,
            seed_probability: 0.1,
            max_redraws: 20,
        },
        selection: SelectParams {
            proposals: 8,
            samples: 4,
            judges: 6,
            step_size: 0.5,
            sensor: SensorPdf::Uniform,
            path_checks: 2,
        },
        tests_per_iteration: 5,
        max_iterations: 30,
        confirm_tests: 10,
        stop_rule: StopRule::Truth,
        strategy: Strategy::Paper,
        exact: ExactParams::DEFAULT,
    }
}

/// One arm of 4 modules between a floor and two walls; 4! = 24 orders.
fn problem() -> (Robot, World, OrderSpace, JointVector) {
    let robot = testing::arm4();
    let space = OrderSpace::new(&robot).unwrap();
    (
        robot,
        testing::arm4_world(),
        space,
        JointVector::zeros(4).unwrap(),
    )
}

fn truth(seed: u64) -> Model {
    let (robot, world, space, start) = problem();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
    draw_truth(&space, &robot, &world, &start, &mut rng, 100).unwrap()
}

fn new_small(params: Params, start: JointVector, truth: Option<Model>) -> Result<Small, Error> {
    let (robot, world, space, _) = problem();
    Small::new(robot, world, space, params, start, 1, truth)
}

fn start() -> JointVector {
    JointVector::zeros(4).unwrap()
}

/// A whole run against a plant: the outcome, and for each reported
/// iteration end the number of tests observed when it came.
#[derive(Debug, PartialEq)]
struct Run {
    outcome: Outcome,
    ends: Vec<(u32, IterationEnd)>,
    targets: Vec<JointVector>,
}

fn run(params: Params, seed: u64, truth: Model, give_truth: bool) -> Run {
    run_built(params, seed, truth, give_truth, Small::new)
}

type Constructor =
    fn(Robot, World, OrderSpace, Params, JointVector, u64, Option<Model>) -> Result<Small, Error>;

fn run_built(params: Params, seed: u64, truth: Model, give_truth: bool, build: Constructor) -> Run {
    let (robot, world, space, start) = problem();
    let mut plant = Plant::new(
        robot.clone(),
        world.clone(),
        truth,
        start,
        0.01,
        SensorPdf::Uniform,
        seed,
    )
    .unwrap();
    let mut identifier = build(
        robot,
        world,
        space,
        params,
        start,
        seed,
        give_truth.then_some(truth),
    )
    .unwrap();
    let (mut ends, mut targets, mut observed) = (Vec::new(), Vec::new(), 0u32);
    loop {
        match identifier.next_action() {
            Action::MoveTo(target) => {
                assert_eq!(
                    identifier.next_action(),
                    Action::MoveTo(target),
                    "asking again: the same move"
                );
                assert!(identifier.robot().within_limits(&target));
                targets.push(target);
                let result = plant.execute(&target);
                let end = identifier
                    .observe(result.collided, &result.reading)
                    .unwrap();
                observed += 1;
                assert_eq!(identifier.q0(), &result.reading);
                if let Some(end) = end {
                    ends.push((observed, end));
                }
            }
            Action::Finished(outcome) => {
                assert!(identifier.is_finished());
                assert_eq!(identifier.outcome(), outcome);
                assert_eq!(identifier.next_action(), Action::Finished(outcome));
                assert_eq!(identifier.observe(false, &start), Err(Error::NotMoving));
                return Run {
                    outcome,
                    ends,
                    targets,
                };
            }
        }
        assert!(observed <= params.max_iterations * params.tests_per_iteration);
    }
}

fn assert_iteration_ends(run: &Run, params: &Params) {
    for (i, (observed, end)) in run.ends.iter().enumerate() {
        assert_eq!(end.iteration, i as u32 + 1);
        assert_eq!(
            *observed,
            (i as u32 + 1) * params.tests_per_iteration,
            "an end every tests_per_iteration tests"
        );
    }
    assert_eq!(run.ends.len() as u32, run.outcome.iterations);
    assert_eq!(
        run.outcome.tests,
        run.outcome.iterations * params.tests_per_iteration
    );
    assert_eq!(run.outcome.fittest, run.ends.last().unwrap().1.fittest);
}

#[test]
fn an_unseeded_identifier_runs_as_a_seeded_one() {
    for strategy in [Strategy::Paper, Strategy::Exact] {
        let mut params = params();
        params.strategy = strategy;
        params.stop_rule = StopRule::Confident;
        let truth = truth(3);
        let (robot, world, space, start) = problem();
        let unseeded = Small::unseeded(robot, world, space, params, start, 5, None).unwrap();
        assert_eq!(
            unseeded.population().len(),
            0,
            "{strategy:?}: nothing drawn yet"
        );
        assert_eq!(
            run_built(params, 5, truth, false, Small::unseeded),
            run(params, 5, truth, false),
            "{strategy:?}"
        );
    }
}

#[test]
fn finds_the_truth_of_a_small_problem() {
    let params = params();
    let mut truths = Vec::new();
    for seed in 0..4 {
        let truth = truth(seed);
        truths.push(truth);
        let run = run(params, seed, truth, true);
        assert_iteration_ends(&run, &params);
        let outcome = &run.outcome;
        assert_eq!(
            outcome.reason,
            StopReason::FoundTruth,
            "seed {seed}: {outcome:?}"
        );
        assert_eq!(outcome.fittest, truth);
        assert_eq!(outcome.truth_found_at, Some(outcome.iterations));
        assert!(outcome.iterations <= params.max_iterations);
        assert!(outcome.collisions > 0 && outcome.collisions < outcome.tests);
        assert!(outcome.models_examined <= 24);
    }
    // The seeds cover more than one truth, so the test is not one case
    // four times.
    assert!(truths.iter().any(|t| *t != truths[0]), "{truths:?}");
}

#[test]
fn the_confident_rule_needs_no_truth() {
    let mut params = params();
    params.stop_rule = StopRule::Confident;
    params.tests_per_iteration = 10;
    params.confirm_tests = 20;
    params.max_iterations = 20;
    let truth = truth(2);
    let run = run(params, 2, truth, false);
    assert_iteration_ends(&run, &params);
    assert_eq!(
        run.outcome.reason,
        StopReason::Confident,
        "{:?}",
        run.outcome
    );
    let (at, model) = run.outcome.confident.unwrap();
    assert_eq!(at, run.outcome.iterations);
    assert_eq!(model, truth);
    assert_eq!(run.outcome.truth_found_at, None, "no truth given");
}

#[test]
fn the_run_stops_at_max_iterations() {
    let mut params = params();
    params.stop_rule = StopRule::Confident;
    params.confirm_tests = 0; // never confident
    params.max_iterations = 4;
    params.tests_per_iteration = 3;
    let run = run(params, 7, truth(7), true);
    assert_iteration_ends(&run, &params);
    assert_eq!(run.outcome.reason, StopReason::MaxIterations);
    assert_eq!(run.outcome.iterations, 4);
    assert_eq!(run.outcome.tests, 12);
    assert_eq!(run.outcome.confident, None);
    // 6 seeded, then 4 new children in each of the 3 evolutions, unless
    // the 24 models ran out.
    assert!(run.outcome.models_examined <= 6 + 3 * 4);
    assert!(run.outcome.models_examined >= 6);
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let params = params();
    let truth = truth(3);
    let a = run(params, 3, truth, true);
    let b = run(params, 3, truth, true);
    assert_eq!(a, b);
    let c = run(params, 4, truth, true);
    assert_ne!(a.targets, c.targets, "another seed, other tests");
}

#[test]
fn new_validates_the_parameters() {
    let ok = params();
    let model = truth(1);
    let truth = Some(model);
    assert!(new_small(ok, start(), truth).is_ok());
    let with = |change: &dyn Fn(&mut Params)| {
        let mut p = ok;
        change(&mut p);
        new_small(p, start(), truth).err()
    };
    let size = |population| {
        Some(Error::PopulationSize {
            population,
            capacity: 12,
            per_family: 3,
        })
    };
    assert_eq!(
        with(&|p| p.population = 7),
        size(7),
        "not a multiple of 1 + λ/μ"
    );
    assert_eq!(
        with(&|p| p.population = 15),
        size(15),
        "above the capacity P"
    );
    assert_eq!(with(&|p| p.population = 0), size(0));
    assert_eq!(
        with(&|p| p.max_iterations = 100),
        Some(Error::BankTooSmall {
            needed: 6 + 4 * 99,
            capacity: 256
        })
    );
    let parameter = |change: &dyn Fn(&mut Params), parameter: Parameter| {
        assert_eq!(
            with(change),
            Some(Error::Parameter(parameter)),
            "{parameter}"
        )
    };
    parameter(&|p| p.selection.proposals = 0, Parameter::Alpha);
    parameter(
        &|p| p.selection.proposals = crate::params::MAX_ALPHA + 1,
        Parameter::Alpha,
    );
    parameter(
        &|p| p.selection.samples = crate::select::MAX_SAMPLES + 1,
        Parameter::Beta,
    );
    parameter(&|p| p.selection.samples = 0, Parameter::Beta);
    parameter(&|p| p.selection.judges = 7, Parameter::Gamma);
    parameter(&|p| p.selection.judges = 0, Parameter::Gamma);
    parameter(&|p| p.selection.step_size = 0.0, Parameter::StepSize);
    parameter(&|p| p.selection.step_size = f32::NAN, Parameter::StepSize);
    parameter(&|p| p.selection.path_checks = 0, Parameter::PathChecks);
    parameter(
        &|p| p.selection.path_checks = crate::select::MAX_PATH_CHECKS + 1,
        Parameter::PathChecks,
    );
    parameter(&|p| p.tests_per_iteration = 0, Parameter::TestsPerIteration);
    parameter(&|p| p.max_iterations = 0, Parameter::MaxIterations);
    parameter(&|p| p.evolution.tournament = 0, Parameter::Tournament);
    parameter(
        &|p| p.evolution.seed_probability = 1.5,
        Parameter::SeedProbability,
    );
    parameter(
        &|p| p.evolution.seed_probability = f32::NAN,
        Parameter::SeedProbability,
    );
    parameter(&|p| p.evolution.max_redraws = 0, Parameter::MaxRedraws);
    parameter(
        &|p| p.evolution.children_per_parent = 0,
        Parameter::ChildrenPerParent,
    );
    parameter(&|p| p.exact.proposals = 0, Parameter::ExactProposals);

    // The truth must be a model of the space.
    let mut turned = model;
    turned.slots_mut()[0].axis = Axis::Z;
    assert_eq!(
        new_small(ok, start(), Some(turned)).err(),
        Some(Error::TruthNotInSpace)
    );
    let short = Model::nominal(&testing::robot(1, 3));
    assert_eq!(
        new_small(ok, start(), Some(short)).err(),
        Some(Error::TruthNotInSpace)
    );
    // The truth rule needs a truth.
    assert_eq!(
        new_small(ok, start(), None).err(),
        Some(Error::Parameter(Parameter::StopRule))
    );
    let mut confident = ok;
    confident.stop_rule = StopRule::Confident;
    assert!(new_small(confident, start(), None).is_ok());
    // The start must be inside the limits.
    for bad in [
        q(&[0.0, 2.5, 0.0, 0.0]),
        q(&[0.0; 3]),
        q(&[f32::NAN, 0.0, 0.0, 0.0]),
    ] {
        assert_eq!(
            new_small(ok, bad, truth).err(),
            Some(Error::StartOutsideLimits)
        );
    }
}

#[test]
fn new_refuses_a_population_larger_than_the_space() {
    let (robot, world, space, start) = problem();
    let mut params = params();
    params.population = 30;
    params.selection.judges = 30;
    let err = Identifier::<OrderSpace, 48, 4096, InlineScores<0>>::new(
        robot, world, space, params, start, 1, None,
    )
    .err();
    assert_eq!(
        err,
        Some(Error::PopulationExceedsSpace {
            population: 30,
            models: 24
        })
    );
}

#[test]
fn new_never_panics_on_extreme_parameters() {
    let truth = Some(truth(1));
    let mut p = params();
    p.evolution.children_per_parent = usize::MAX;
    assert!(matches!(
        new_small(p, start(), truth).err(),
        Some(Error::PopulationSize { .. })
    ));
    let mut p = params();
    p.max_iterations = u32::MAX;
    assert!(matches!(
        new_small(p, start(), truth).err(),
        Some(Error::BankTooSmall { .. })
    ));
    let mut p = params();
    p.population = usize::MAX - usize::MAX % 3;
    assert!(matches!(
        new_small(p, start(), truth).err(),
        Some(Error::PopulationSize { .. })
    ));
}

#[test]
fn the_whole_space_fits_in_the_first_population() {
    // μ + λ = M: seeding must find every model.
    let (robot, world, space, start) = problem();
    let mut params = params();
    params.population = 24;
    params.selection.judges = 24;
    params.max_iterations = 2;
    params.stop_rule = StopRule::Confident;
    let identifier = Identifier::<OrderSpace, 24, 256, InlineScores<0>>::new(
        robot, world, space, params, start, 1, None,
    )
    .unwrap();
    let mut ranks = identifier.population().ranks().to_vec();
    ranks.sort_unstable();
    assert_eq!(ranks, (0..24).collect::<Vec<Rank>>());
}

#[test]
fn a_copy_of_the_leader_is_no_rival_for_the_confident_rule() {
    // When no unseen child is found, evolve() re-examines the parent:
    // the population then holds the same model twice, with the same h.
    // The confident rule wants a unique fittest *model*.
    let mut params = params();
    params.stop_rule = StopRule::Confident;
    params.tests_per_iteration = 10;
    params.confirm_tests = 20;
    let fresh = || new_small(params, start(), None).unwrap();
    let mut identifier = fresh();
    let models = identifier.population().models().to_vec();
    let ranks = identifier.population().ranks().to_vec();
    let fill = |identifier: &mut Small, slots: &[usize], h: &[f32]| {
        identifier.population.clear();
        for &s in slots {
            assert!(identifier.population.push(models[s], ranks[s]));
        }
        let predicted: Vec<f32> = h.to_vec();
        identifier.population.record(false, &predicted);
        identifier.test_in_iteration = 10;
    };
    // Slots 0 and 1: the same model, right; the others wrong.
    for _ in 0..2 {
        fill(
            &mut identifier,
            &[0, 0, 1, 2, 3, 4],
            &[0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
        );
        identifier.update_confidence(0);
    }
    assert_eq!(identifier.confident, Some((1, models[0])));

    // Another model as good as the leader is a rival.
    let mut identifier = fresh();
    for _ in 0..2 {
        fill(
            &mut identifier,
            &[0, 1, 2, 3, 4, 5],
            &[0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
        );
        identifier.update_confidence(0);
    }
    assert_eq!(identifier.confident, None);
    // And a unique leader for 20 tests is confident.
    for _ in 0..2 {
        fill(
            &mut identifier,
            &[0, 1, 2, 3, 4, 5],
            &[0.0, 1.0, 1.0, 1.0, 1.0, 1.0],
        );
        identifier.update_confidence(0);
    }
    assert_eq!(identifier.confident, Some((1, models[0])));
}

#[test]
fn observe_refuses_without_a_move_and_bad_readings() {
    let mut identifier = new_small(params(), start(), Some(truth(1))).unwrap();
    assert_eq!(identifier.observe(false, &start()), Err(Error::NotMoving));
    let Action::MoveTo(target) = identifier.next_action() else {
        panic!("a move first")
    };
    assert_eq!(
        identifier.observe(false, &q(&[0.0; 3])),
        Err(Error::BadReading)
    );
    assert_eq!(
        identifier.observe(false, &q(&[0.0; 5])),
        Err(Error::BadReading)
    );
    assert_eq!(
        identifier.observe(true, &q(&[0.0, f32::NAN, 0.0, 0.0])),
        Err(Error::BadReading)
    );
    assert_eq!(
        identifier.observe(true, &q(&[0.0, f32::INFINITY, 0.0, 0.0])),
        Err(Error::BadReading)
    );
    assert_eq!(
        identifier.outcome().tests,
        0,
        "refused readings are not tests"
    );
    // Still moving: a good reading is taken.
    assert_eq!(identifier.next_action(), Action::MoveTo(target));
    assert_eq!(identifier.observe(false, &target), Ok(None));
    assert_eq!(identifier.outcome().tests, 1);
    assert_eq!(identifier.observe(false, &target), Err(Error::NotMoving));
    // A reading past the limits is clamped into them.
    let Action::MoveTo(_) = identifier.next_action() else {
        panic!()
    };
    identifier
        .observe(false, &q(&[9.0, 0.0, 0.0, 0.0]))
        .unwrap();
    assert_eq!(identifier.q0(), &q(&[2.0, 0.0, 0.0, 0.0]));
}

#[test]
fn identifier_size_for_baxter_order_fits_budget() {
    let size = size_of::<Identifier<OrderSpace, 90, 4096, InlineScores<0>>>();
    std::println!(
        "size_of::<Identifier<OrderSpace, 90, 4096, InlineScores<0>>>() = {size} bytes \
         (bank {}, population {}, robot {}, world {}, scratch {}, state {})",
        size_of::<ModelBank<4096>>(),
        size_of::<Population<90>>(),
        size_of::<Robot>(),
        size_of::<World>(),
        size_of::<PosedRobot>(),
        size_of::<State<90>>(),
    );
    assert!(size < 65536, "{size} bytes");
}
