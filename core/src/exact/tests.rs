use super::*;
use crate::capacity::Rank;
use crate::evolve::EvolutionParams;
use crate::identify::{Action, Identifier, Params, StopReason, StopRule, Strategy};
use crate::plant::Plant;
use crate::select::SelectParams;
use crate::sensor::SensorPdf;
use crate::space::{AxesSpace, OrderSpace};
use crate::testing;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

fn params(strategy: Strategy) -> Params {
    Params {
        population: 6,
        evolution: EvolutionParams {
            children_per_parent: 2,
            tournament: 6,
            seed_probability: 0.1,
            max_redraws: 20,
        },
        selection: SelectParams {
            proposals: 8,
            samples: 4,
            judges: 2,
            step_size: 0.5,
            sensor: SensorPdf::Uniform,
            path_checks: 2,
        },
        tests_per_iteration: 10,
        max_iterations: 30,
        confirm_tests: 20,
        stop_rule: StopRule::Confident,
        strategy,
        exact: ExactParams::DEFAULT,
    }
}

type Small<const E: usize> = Identifier<OrderSpace, 12, 512, InlineScores<E>>;

/// Runs arm4 with `truth` to the end; the outcome.
fn run_arm4(truth: Model, seed: u64) -> crate::identify::Outcome {
    run_order::<64>(&testing::arm4(), &testing::arm4_world(), truth, seed)
}

/// Runs the order problem of `robot` in `world` from all joints at zero,
/// with `truth`, to the end; the outcome.
fn run_order<const E: usize>(
    robot: &Robot,
    world: &World,
    truth: Model,
    seed: u64,
) -> crate::identify::Outcome {
    run_order_with::<InlineScores<E>>(robot, world, truth, seed, params(Strategy::Exact))
}

/// [`run_order`] with the scores in `T` and the parameters `params`.
fn run_order_with<T: Scores>(
    robot: &Robot,
    world: &World,
    truth: Model,
    seed: u64,
    params: Params,
) -> crate::identify::Outcome {
    let space = OrderSpace::new(robot).unwrap();
    run_watched::<_, T>(robot, world, space, truth, seed, params, |_| {})
}

/// Runs the problem `space` of `robot` in `world` like [`run_order_with`],
/// calling `before_each` with the exact strategy's state before each test
/// is made.
fn run_watched<S: ModelSpace, T: Scores>(
    robot: &Robot,
    world: &World,
    space: S,
    truth: Model,
    seed: u64,
    params: Params,
    mut before_each: impl FnMut(&Exact<T>),
) -> crate::identify::Outcome {
    let start = JointVector::zeros(robot.modules().len()).unwrap();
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
    let mut identifier = Identifier::<S, 12, 512, T>::new(
        robot.clone(),
        world.clone(),
        space,
        params,
        start,
        seed,
        None,
    )
    .unwrap();
    loop {
        match identifier.next_action() {
            Action::MoveTo(target) => {
                if let Some(exact) = identifier.exact() {
                    before_each(exact);
                }
                let moved = plant.execute(&target);
                identifier.observe(moved.collided, &moved.reading).unwrap();
            }
            Action::Finished(outcome) => return outcome,
        }
    }
}

#[test]
fn identifies_every_order_of_arm4_without_the_truth() {
    let space = OrderSpace::new(&testing::arm4()).unwrap();
    let mut tests = std::vec::Vec::new();
    for (seed, rank) in (0..space.size()).enumerate() {
        let truth = space.unrank(rank).unwrap();
        let outcome = run_arm4(truth, seed as u64);
        assert_eq!(outcome.strategy, Strategy::Exact);
        assert_eq!(outcome.reason, StopReason::Confident, "truth {truth}");
        assert_eq!(outcome.fittest, truth, "truth {truth}");
        assert_eq!(outcome.confident, Some((outcome.iterations, truth)));
        assert_eq!(outcome.confident_tests, Some(outcome.tests));
        assert_eq!(outcome.models_examined, 24);
        tests.push(outcome.tests);
    }
    tests.sort_unstable();
    std::println!("arm4 tests to confidence, sorted: {tests:?}");
    // 24 orders are log2 24 = 4.6 bits; a test gives at most one.
    assert!(tests[23] <= 12, "slowest {}", tests[23]);
}

/// A store on the heap that keeps the tests made, as a host's does.
#[derive(Clone, Debug, Default)]
struct KeptScores {
    scores: std::vec::Vec<u8>,
    recorded: std::vec::Vec<Recorded>,
}

impl Scores for KeptScores {
    const CAPACITY: usize = usize::MAX;
    const KEEPS_HISTORY: bool = true;

    fn reset(&mut self, len: usize, value: u8) -> bool {
        self.scores = std::vec![value; len];
        self.recorded.clear();
        true
    }

    fn as_slice(&self) -> &[u8] {
        &self.scores
    }

    fn as_mut_slice(&mut self) -> &mut [u8] {
        &mut self.scores
    }

    fn record(&mut self, test: Recorded) -> bool {
        self.recorded.push(test);
        true
    }

    fn recorded(&self) -> &[Recorded] {
        &self.recorded
    }
}

/// arm4's order problem with its arm sampled: 3 of its 24 orders scored
/// from the first test (`sample_start`), more as the tests go.
fn sampled_arm4(store_keeps_history: bool, truth: Model, seed: u64) -> crate::identify::Outcome {
    let (robot, world) = (testing::arm4(), testing::arm4_world());
    let mut params = params(Strategy::Exact);
    params.exact.sampled_above = 6;
    params.exact.sample_start = 3;
    if store_keeps_history {
        run_order_with::<KeptScores>(&robot, &world, truth, seed, params)
    } else {
        run_order_with::<InlineScores<64>>(&robot, &world, truth, seed, params)
    }
}

#[test]
fn a_sampled_arm_is_identified_from_a_few_candidates_and_their_neighbours() {
    let robot = testing::arm4();
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = params(Strategy::Exact).exact;
    exact.sampled_above = 6;
    exact.sample_start = 3;
    // Before the first test: every 8th order of 24 scored, no more.
    let start = Exact::<KeptScores>::new(&space, &robot, exact).unwrap();
    assert_eq!((start.candidates(), start.live()), (3, 3));
    assert!(!start.confident());
    for (seed, rank) in (0..space.size()).enumerate() {
        let truth = space.unrank(rank).unwrap();
        let outcome = sampled_arm4(true, truth, seed as u64);
        assert_eq!(outcome.strategy, Strategy::Exact);
        assert_eq!(outcome.reason, StopReason::Confident, "truth {truth}");
        assert_eq!(outcome.fittest, truth, "truth {truth}");
        assert!(outcome.models_examined <= 24);
    }
}

/// A sampled arm's closure is local: once likely and closed, its best is
/// tested against uniform draws of the arm, and the arm is identified only
/// after the best survived SAMPLED_CONFIRMATIONS such tests in a row.
#[test]
fn a_sampled_arm_is_identified_only_after_its_best_survived_the_confirming_tests() {
    let (robot, world) = (testing::arm4(), testing::arm4_world());
    let space = OrderSpace::new(&robot).unwrap();
    let mut params = params(Strategy::Exact);
    params.exact.sampled_above = 6;
    params.exact.sample_start = 3;
    for (seed, rank) in (0..space.size()).enumerate() {
        let truth = space.unrank(rank).unwrap();
        // Confirming tests in a row just before the end.
        let mut streak = 0;
        let outcome = run_watched::<_, KeptScores>(
            &robot,
            &world,
            space.clone(),
            truth,
            seed as u64,
            params,
            |exact| {
                streak = if exact.confirming(0) { streak + 1 } else { 0 };
                assert!(!exact.confident(), "truth {truth}: confident while testing");
            },
        );
        assert_eq!(outcome.reason, StopReason::Confident, "truth {truth}");
        assert_eq!(outcome.fittest, truth, "truth {truth}");
        assert!(
            streak >= usize::from(SAMPLED_CONFIRMATIONS),
            "truth {truth}: {streak} confirming tests before the end"
        );
    }
}

#[test]
fn an_arm_is_sampled_only_with_a_store_that_keeps_the_tests() {
    let truth = OrderSpace::new(&testing::arm4())
        .unwrap()
        .unrank(5)
        .unwrap();
    assert_eq!(sampled_arm4(false, truth, 1).strategy, Strategy::Paper);
    assert_eq!(sampled_arm4(true, truth, 1).strategy, Strategy::Exact);
}

#[test]
fn falls_back_to_the_paper_strategy_when_the_space_does_not_fit() {
    let robot = testing::arm4();
    let world = testing::arm4_world();
    let start = JointVector::zeros(4).unwrap();
    let space = || OrderSpace::new(&robot).unwrap();
    let exact = params(Strategy::Exact);
    let fits =
        Small::<24>::new(robot.clone(), world.clone(), space(), exact, start, 1, None).unwrap();
    assert_eq!(fits.outcome().strategy, Strategy::Exact);
    assert!(fits.population().is_empty());
    let small =
        Small::<23>::new(robot.clone(), world.clone(), space(), exact, start, 1, None).unwrap();
    assert_eq!(small.outcome().strategy, Strategy::Paper);
    assert_eq!(small.population().len(), 6);
    let paper = params(Strategy::Paper);
    let chosen = Small::<64>::new(robot.clone(), world, space(), paper, start, 1, None).unwrap();
    assert_eq!(chosen.outcome().strategy, Strategy::Paper);
}

#[test]
fn arm_factors_of_two_arm_spaces() {
    let robot = testing::robot(2, 3);
    let order = OrderSpace::new(&robot).unwrap();
    assert_eq!(order.arm_sizes().as_slice(), &[6, 6]);
    let axes = AxesSpace::new(&robot, &[0]).unwrap();
    assert_eq!(axes.arm_sizes().as_slice(), &[9, 27]);
    for space in [&order as &dyn ModelSpace, &axes] {
        let sizes = space.arm_sizes();
        for first in 0..sizes[0] {
            for second in 0..sizes[1] {
                let model = space.unrank(first * sizes[1] + second).unwrap();
                let alone = space.unrank(first * sizes[1]).unwrap();
                let other = space.unrank(second).unwrap();
                assert_eq!(model.slots()[..3], alone.slots()[..3]);
                assert_eq!(model.slots()[3..], other.slots()[3..]);
            }
        }
    }
    let exact = Exact::<InlineScores<12>>::new(&order, &robot, ExactParams::DEFAULT).unwrap();
    assert_eq!(exact.candidates(), 12);
    assert!(Exact::<InlineScores<11>>::new(&order, &robot, ExactParams::DEFAULT).is_none());
}

#[test]
fn posterior_follows_the_mismatches_and_far_candidates_are_dropped() {
    let robot = testing::arm4();
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = Exact::<InlineScores<24>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    // ρ = 0.02/0.98: ρ^5 = 3.5e-9, ρ^6 = 7.2e-11 <= 1e-9.
    assert_eq!(exact.margin(), 6);
    assert!((exact.arm_posterior(0) - 1.0 / 24.0).abs() < 1e-6);
    assert!(!exact.confident());
    // Candidate 5 right everywhere, candidate 9 one mismatch behind, the
    // others seven behind.
    for (i, score) in exact.scores.iter_mut().enumerate() {
        *score = match i {
            5 => 0,
            9 => 1,
            _ => 7,
        };
    }
    exact.rescore(0);
    assert_eq!(exact.live(), 2);
    assert_eq!(exact.mismatches(0, 5), Some((0, 0)));
    assert_eq!(exact.mismatches(0, 9), Some((1, 0)));
    assert_eq!(exact.mismatches(0, 0), None, "dropped");
    let rho = 0.02f32 / 0.98;
    let expected = 1.0 / (1.0 + rho + 22.0 * rho.powi(6));
    assert!((exact.arm_posterior(0) - expected).abs() < 1e-6);
    assert!(!exact.confident(), "{} < 0.999", exact.arm_posterior(0));
    assert_eq!(exact.best(&space), space.unrank(5));
    exact.scores[9] = 3;
    exact.rescore(0);
    assert!(exact.confident());
}

#[test]
fn an_expected_gain_that_leaves_a_tie_of_the_best_as_it_was_counts_toward_patience() {
    let robot = testing::arm4();
    let world = testing::arm4_world();
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = Exact::<InlineScores<24>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    let q0 = JointVector::zeros(4).unwrap();
    // Standing still: every candidate predicts no contact, so observing it
    // changes no candidate's level.
    let still = ExactTest {
        target: q0,
        arm: 0,
        gain: 0.5,
        spacing: ExactParams::DEFAULT.check_spacing,
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut observe_with_best = |exact: &mut Exact<InlineScores<24>>, best: &[usize]| {
        for (i, score) in exact.scores.iter_mut().enumerate() {
            *score = if best.contains(&i) { 0 } else { 1 };
        }
        exact.rescore(0);
        exact.observe(&space, &robot, &world, &q0, &still, false, &mut rng);
        exact.uninformative
    };
    // Candidates 5 and 9 tied: the tie stays, so the test counts as one
    // without information, however much it was expected to tell.
    assert_eq!(observe_with_best(&mut exact, &[5, 9]), 1);
    assert_eq!(observe_with_best(&mut exact, &[5, 9]), 2);
    // One best: an expected gain counts, as before.
    assert_eq!(observe_with_best(&mut exact, &[5]), 0);
}

#[test]
fn a_test_is_observed_at_the_spacing_it_was_chosen_with() {
    let robot = testing::arm4();
    let world = testing::arm4_world();
    let screened = ScreenedWorld::new(&world);
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = Exact::<InlineScores<24>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    let factor = *exact.factors.first().unwrap();
    let mut slices = ArmSlices::new();
    for index in 0..factor.size {
        slices
            .push(&Exact::<InlineScores<24>>::slice(
                &space, &robot, &factor, 0, index,
            ))
            .unwrap();
    }
    let bounds = exact.bounds(&robot, 0);
    let coarse = ExactParams::DEFAULT.check_spacing;
    let fine = ExactParams::DEFAULT.aimed_check_spacing;
    let q0 = JointVector::zeros(4).unwrap();
    // A motion that some candidate would make near enough to a contact to
    // be uncertain when checked coarsely (its margin covers the half
    // steps), yet surely free when checked finely.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut found = None;
    for _ in 0..2000 {
        let target = propose(&robot, 0, &q0, 2.0, &mut rng);
        let at = |spacing| {
            let mut verdicts = [Verdict::Free; 24];
            predict_path(
                &bounds,
                &screened,
                0,
                &slices,
                &q0,
                &target,
                spacing,
                None,
                Needs::All,
                &mut verdicts,
            );
            verdicts
        };
        let (coarsely, finely) = (at(coarse), at(fine));
        let parted =
            (0..24).find(|&i| coarsely[i] == Verdict::Uncertain && finely[i] == Verdict::Free);
        if let Some(index) = parted {
            found = Some((target, index));
            break;
        }
    }
    let (target, index) = found.expect("a motion checked differently at the two spacings");
    let mut observed = |spacing| {
        exact.scores.iter_mut().for_each(|score| *score = 0);
        exact.rescore(0);
        let test = ExactTest {
            target,
            arm: 0,
            gain: 0.5,
            spacing,
        };
        exact.observe(&space, &robot, &world, &q0, &test, true, &mut rng);
        exact.mismatches(0, index).map(|(m, _)| m)
    };
    // A contact contradicts a free verdict only: the candidate is scored by
    // the spacing the test carries.
    assert_eq!(observed(fine), Some(1));
    assert_eq!(observed(coarse), Some(0));
}

#[test]
fn the_models_tied_with_the_best_differ_from_it_in_one_arm() {
    let robot = testing::robot(2, 3);
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = Exact::<InlineScores<12>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    // Arm 0: candidates 1 and 4 without a mismatch; arm 1: candidate 2 alone.
    for (i, score) in exact.scores.iter_mut().enumerate() {
        *score = match i {
            1 | 4 | 8 => 0,
            _ => 2,
        };
    }
    exact.rescore(0);
    exact.rescore(1);
    let best = exact.best(&space).unwrap();
    assert_eq!(space.rank(&best), Some(6 + 2));
    let tied: std::vec::Vec<Rank> = exact
        .tied(&space)
        .map(|m| space.rank(&m).unwrap())
        .collect();
    assert_eq!(tied, [4 * 6 + 2]);
    assert!(exact.ties_best(&space, &best));
    assert!(exact.ties_best(&space, &space.unrank(4 * 6 + 2).unwrap()));
    assert!(!exact.ties_best(&space, &space.unrank(4 * 6 + 3).unwrap()));
    assert!(!exact.ties_best(&space, &space.unrank(0).unwrap()));
}

#[test]
fn the_same_seed_gives_the_same_tests() {
    let robot = testing::arm4();
    let space = OrderSpace::new(&robot).unwrap();
    let truth = space.unrank(17).unwrap();
    assert_eq!(run_arm4(truth, 3), run_arm4(truth, 3));
}

#[test]
fn a_path_is_checked_at_every_point_once_the_end_first() {
    for points in 1..=MAX_CHECKS {
        let order: heapless::Vec<usize, MAX_CHECKS> = coarse_to_fine(points).collect();
        assert_eq!(order.first(), Some(&points));
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert!(sorted.iter().copied().eq(1..=points), "{points} points");
        if points >= 4 {
            // Then the middle, before any of its neighbours.
            assert_eq!(order[1], points.next_power_of_two() / 2);
        }
    }
}

#[test]
fn a_motion_moves_only_one_arm_within_its_limits() {
    let robot = testing::robot(2, 3);
    let q0 = JointVector::zeros(6).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for arm in 0..2 {
        for _ in 0..200 {
            let target = propose(&robot, arm, &q0, 0.5, &mut rng);
            assert!(robot.within_limits(&target));
            for (i, (&t, &z)) in target.as_slice().iter().zip(q0.as_slice()).enumerate() {
                if !robot.arms()[arm].positions().contains(&i) {
                    assert_eq!(t, z, "joint {i} of the other arm moved");
                }
            }
        }
    }
}

#[test]
#[cfg_attr(
    feature = "large-robots",
    ignore = "sized for a microcontroller: `cargo test -p bodyschema-core` runs it"
)]
fn memory_at_baxter_scale() {
    // Baxter's order problem: 2 × 7! = 10,080 candidates, one byte each,
    // plus which still candidates the last test was judged against (an
    // index, an arm and a level each; posed again when it is observed).
    let size = size_of::<Exact<InlineScores<10_080>>>();
    std::println!(
        "size_of::<Exact<InlineScores<10080>>>() = {size} bytes (still candidates drawn {}, posed {}, test {})",
        size_of::<StillDraw>(),
        size_of::<Option<Still>>(),
        size_of::<ExactTest>()
    );
    assert!(size < 15 * 1024, "{size} bytes");
}

/// Three copies of [`testing::arm4`], 1.2 m apart along y, each with a wall
/// 0.45 m in front of it and one 0.45 m to its right, over a floor.
#[cfg(feature = "large-robots")]
fn three_arm4() -> (Robot, World) {
    use crate::geometry::{Cuboid, HalfSpace, Point, Pose, Vector};
    use crate::world::Shape;
    let one = testing::arm4();
    let mut modules = std::vec::Vec::new();
    let mut arms = std::vec::Vec::new();
    let mut shapes = std::vec![
        Shape::HalfSpace(HalfSpace::new(Vector::z(), 0.0).unwrap()),
        Shape::HalfSpace(HalfSpace::new(-Vector::x(), -0.45).unwrap()),
    ];
    for a in 0..3u8 {
        let y = 1.2 * f32::from(a);
        modules.extend_from_slice(one.modules());
        arms.push(Arm {
            mount: Pose::translation(0.0, y, 0.2),
            first: 4 * a,
            len: 4,
        });
        shapes.push(Shape::Cuboid(Cuboid::from_corners(
            Point::new(-1.0, y - 0.55, 0.0),
            Point::new(0.45, y - 0.45, 1.5),
        )));
    }
    (
        Robot::new(&modules, &arms, 1).unwrap(),
        World::new(&shapes).unwrap(),
    )
}

#[test]
#[cfg(feature = "large-robots")]
fn identifies_the_orders_of_three_arms() {
    let (robot, world) = three_arm4();
    let space = OrderSpace::new(&robot).unwrap();
    assert_eq!(space.arm_sizes().as_slice(), &[24, 24, 24]);
    // Six truths spread over the 24^3 ranks, every arm's digit changing.
    for k in 0..6u64 {
        let truth = space.unrank(Rank::from(k) * 5_000 % space.size()).unwrap();
        let outcome = run_order::<72>(&robot, &world, truth, k);
        assert_eq!(outcome.strategy, Strategy::Exact);
        assert_eq!(outcome.reason, StopReason::Confident, "truth {truth}");
        assert_eq!(outcome.fittest, truth);
        std::println!("truth {truth}: {} tests", outcome.tests);
    }
}

#[test]
fn only_an_identified_still_arm_is_touched_for_sure_and_only_beyond_its_margin() {
    // Two still candidates side by side along x, 1 m apart: the identified
    // model of its arm (margin 0.02) at y = 0, a rival at y = 1.
    use crate::testing::posed_capsule;
    let mut still = Still::new();
    let known = [posed_capsule([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.05)];
    let rival = [posed_capsule([0.0, 1.0, 0.0], [1.0, 1.0, 0.0], 0.05)];
    still.add(&known, 1.0, Some(0.02)).unwrap();
    still.add(&rival, 0.5, None).unwrap();
    // A moving capsule of radius 0.05 parallel to each, at a gap `gap`.
    let beside = |y: f32, gap: f32| {
        [posed_capsule(
            [0.0, y + 0.1 + gap, 0.0],
            [1.0, y + 0.1 + gap, 0.0],
            0.05,
        )]
    };
    assert!(
        still.touches_known(&beside(0.0, -0.03)),
        "into the known model beyond its margin"
    );
    assert!(
        !still.touches_known(&beside(0.0, -0.01)),
        "within its margin: not for sure"
    );
    assert!(!still.touches_known(&beside(0.0, 0.01)), "apart");
    assert!(
        !still.touches_known(&beside(1.0, -0.03)),
        "into the rival: not for sure"
    );
    // Where it is not sure, the candidate is near: uncertain, not scored.
    assert!(still.near(&beside(0.0, -0.01), |_| 0.0));
    assert!(!still.near(&beside(0.0, 0.01), |_| 0.0));
    // A capsule that may move 2 cm from where it was posed is near.
    assert!(still.near(&beside(0.0, 0.01), |_| 0.02));
}

#[test]
fn tied_models_commute_when_they_differ_only_in_neighbouring_axial_modules() {
    use crate::kinematics::{Arm, Axis, Slot};
    use crate::testing::straight_module;
    // Straight modules: those about z turn about their own link axis.
    let modules = [
        straight_module(0.2, 0.04, Axis::Z, 0.001),
        straight_module(0.3, 0.04, Axis::Z, 0.001),
        straight_module(0.25, 0.04, Axis::Y, 0.001),
        straight_module(0.15, 0.04, Axis::Z, 0.001),
    ];
    let arm = Arm {
        mount: Pose::identity(),
        first: 0,
        len: 4,
    };
    let robot = Robot::new(&modules, &[arm], 1).unwrap();
    let space = OrderSpace::new(&robot).unwrap();
    let order = |modules: [u8; 4]| {
        let slots = modules.map(|module| Slot {
            module,
            axis: robot.module(usize::from(module)).unwrap().joint.axis,
        });
        Model::from_slots(&slots).unwrap()
    };
    let mut exact = Exact::<InlineScores<64>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    let tie = |exact: &mut Exact<InlineScores<64>>, models: &[[u8; 4]]| {
        exact.scores.as_mut_slice().fill(1);
        for &m in models {
            let rank = space.rank(&order(m)).unwrap() as usize;
            exact.scores.as_mut_slice()[rank] = 0;
        }
        exact.rescore(0);
    };
    tie(&mut exact, &[[0, 1, 2, 3]]);
    assert!(!exact.ties_commute(&space, &robot), "nothing tied");
    tie(&mut exact, &[[0, 1, 2, 3], [1, 0, 2, 3]]);
    assert!(exact.ties_commute(&space, &robot));
    // Module 3 is axial too, but the pitch between keeps it apart.
    tie(&mut exact, &[[0, 1, 2, 3], [1, 0, 2, 3], [0, 1, 3, 2]]);
    assert!(!exact.ties_commute(&space, &robot));
    tie(
        &mut exact,
        &[[2, 0, 1, 3], [2, 1, 0, 3], [2, 3, 1, 0], [2, 0, 3, 1]],
    );
    assert!(exact.ties_commute(&space, &robot), "a run of three");
}

/// A straight module of `length` about `axis`, its joint within ±2 rad.
fn straight_module_within_two(
    length: f32,
    axis: crate::kinematics::Axis,
) -> crate::kinematics::Module {
    let mut module = testing::straight_module(length, 0.04, axis, 0.01);
    module.joint.lower = -2.0;
    module.joint.upper = 2.0;
    module
}

/// Two identical rolls about their own link axis, next to each other:
/// swapped, they pose every link where it was, so no contact can tell the
/// truth from its twin.
fn arm5_with_twin_rolls() -> Robot {
    let modules: std::vec::Vec<crate::kinematics::Module> = [
        (0.15, crate::kinematics::Axis::X),
        (0.2, crate::kinematics::Axis::Z),
        (0.2, crate::kinematics::Axis::Z),
        (0.25, crate::kinematics::Axis::Y),
        (0.3, crate::kinematics::Axis::X),
    ]
    .iter()
    .map(|&(length, axis)| straight_module_within_two(length, axis))
    .collect();
    let arm = Arm {
        mount: Pose::translation(0.0, 0.0, 0.2),
        first: 0,
        len: 5,
    };
    Robot::new(&modules, &[arm], 1).unwrap()
}

/// Runs seeds 1 and 2 on `robot` with `truth`, and checks that each ends
/// indistinguishable at `truth` or `twin`, after at least `least` tests
/// and fewer than `patience`.
fn assert_ends_at_the_twins(robot: &Robot, truth: Model, twin: Model, least: u32) {
    let world = testing::arm4_world();
    for seed in 1..=2 {
        let outcome = run_order::<128>(robot, &world, truth, seed);
        assert_eq!(outcome.reason, StopReason::Indistinguishable, "seed {seed}");
        assert!(
            outcome.fittest == truth || outcome.fittest == twin,
            "seed {seed}: {}",
            outcome.fittest
        );
        assert!(
            outcome.tests >= least && outcome.tests < ExactParams::DEFAULT.patience,
            "seed {seed}: {} tests",
            outcome.tests
        );
    }
}

#[test]
fn a_true_twin_is_reported_indistinguishable_after_barren_patience_not_patience() {
    let robot = arm5_with_twin_rolls();
    let space = OrderSpace::new(&robot).unwrap();
    let truth = space.unrank(0).unwrap();
    let slots = truth.slots();
    let twin = Model::from_slots(&[slots[0], slots[2], slots[1], slots[3], slots[4]]).unwrap();
    let defaults = ExactParams::DEFAULT;
    assert!(
        defaults.barren_patience < defaults.patience / 4,
        "premise: {defaults:?}"
    );
    // Every test of the barren streak moved the arm: at least that many,
    // and far fewer than `patience` uninformative tests in a row.
    assert_ends_at_the_twins(&robot, truth, twin, defaults.barren_patience);
}

#[test]
fn a_true_twin_beside_another_arm_is_reported_indistinguishable_after_barren_patience_for_each_arm()
{
    // arm5_with_twin_rolls, and an arm of three distinct modules beyond its
    // reach: the twin rolls of the first arm are parted by no configuration
    // of the robot, wherever the second arm is held.
    let first = arm5_with_twin_rolls();
    let mut modules: std::vec::Vec<crate::kinematics::Module> = first.modules().to_vec();
    for (length, axis) in [
        (0.2, crate::kinematics::Axis::X),
        (0.25, crate::kinematics::Axis::Y),
        (0.15, crate::kinematics::Axis::X),
    ] {
        modules.push(straight_module_within_two(length, axis));
    }
    let arms = [
        first.arms()[0],
        Arm {
            mount: Pose::translation(-1.5, 1.5, 0.2),
            first: 5,
            len: 3,
        },
    ];
    let robot = Robot::new(&modules, &arms, 1).unwrap();
    let space = OrderSpace::new(&robot).unwrap();
    let truth = space.unrank(0).unwrap();
    let mut twin_slots = truth.slots().to_vec();
    twin_slots.swap(1, 2);
    let twin = Model::from_slots(&twin_slots).unwrap();
    // A barren streak of `barren_patience` for each of the two arms.
    assert_ends_at_the_twins(
        &robot,
        truth,
        twin,
        2 * ExactParams::DEFAULT.barren_patience,
    );
}

#[test]
fn a_tie_of_all_nine_candidates_that_nothing_parts_ends_after_barren_patience() {
    // The axes problem of a three-module arm that cannot touch anything:
    // no obstacle, no link pair checked against each other. Its 9
    // candidates stay tied at every test, more than FOCUS_CANDIDATES.
    let modules: std::vec::Vec<crate::kinematics::Module> = [0.15, 0.2, 0.25]
        .iter()
        .map(|&length| straight_module_within_two(length, crate::kinematics::Axis::X))
        .collect();
    let arm = Arm {
        mount: Pose::translation(0.0, 0.0, 0.2),
        first: 0,
        len: 3,
    };
    let robot = Robot::new(&modules, &[arm], 2).unwrap();
    let world = World::new(&[]).unwrap();
    let space = AxesSpace::new(&robot, &[0]).unwrap();
    assert!(space.size() as usize > FOCUS_CANDIDATES, "premise");
    let barren_patience = ExactParams::DEFAULT.barren_patience;
    for (seed, rank) in [(1, 1), (2, 2)] {
        let truth = space.unrank(rank).unwrap();
        let outcome = run_watched::<_, InlineScores<16>>(
            &robot,
            &world,
            space.clone(),
            truth,
            seed,
            params(Strategy::Exact),
            |_| {},
        );
        assert_eq!(outcome.reason, StopReason::Indistinguishable, "seed {seed}");
        assert!(
            outcome.tests >= barren_patience && outcome.tests < 2 * barren_patience,
            "seed {seed}: {} tests",
            outcome.tests
        );
    }
}

#[test]
fn only_a_tie_among_few_judged_or_of_all_judged_is_looked_at_for_barrenness() {
    let robot = testing::arm4();
    let space = OrderSpace::new(&robot).unwrap();
    let mut exact = Exact::<InlineScores<64>>::new(&space, &robot, ExactParams::DEFAULT).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    // Mismatches by rank (5 is live but too far behind to be judged).
    let mut looked_at = |mismatches: &dyn Fn(usize) -> u8, poses: usize| {
        for (rank, score) in exact.scores.as_mut_slice().iter_mut().enumerate() {
            *score = mismatches(rank);
        }
        exact.rescore(0);
        let mut sample = heapless::Vec::new();
        exact.likeliest(0, ExactParams::DEFAULT.sample, &mut rng, &mut sample);
        exact.tie_may_be_barren(&exact.factors[0], &sample, poses)
    };
    let poses = 2048;
    let beside = |others: usize| {
        move |rank: usize| match rank {
            0 | 1 => 0,
            r if r < 2 + others => 1,
            _ => 5,
        }
    };
    assert!(
        !looked_at(&|rank| if rank == 0 { 0 } else { 5 }, poses),
        "no tie"
    );
    assert!(looked_at(&beside(6), poses), "a tie among 8 judged");
    assert!(!looked_at(&beside(7), poses), "a tie among 9 judged");
    assert!(looked_at(&|_| 0, poses), "a tie of all 24");
    assert!(
        !looked_at(&|_| 0, 23 * MIN_BARREN_DRAWS),
        "a tie of 24, too few poses for it"
    );
}

#[test]
fn a_free_verdict_holds_between_the_checked_points() {
    // arm4's links and axes with encoders of 0.03°, so that what a free
    // verdict must cover is the motion between checked points. Small balls
    // are placed where a random point of a random link passes at a random
    // moment of a motion of every joint, pushed out by up to 2 cm: a
    // verdict is free only if no pose along the path (every 10⁻⁴ of it)
    // touches the ball.
    let modules: std::vec::Vec<crate::kinematics::Module> = [0.15, 0.2, 0.25, 0.3]
        .iter()
        .zip({
            use crate::kinematics::Axis::{X, Y};
            [X, Y, X, Y]
        })
        .map(|(&length, axis)| testing::straight_module(length, 0.04, axis, 0.0005))
        .collect();
    let arm = Arm {
        mount: Pose::translation(0.0, 0.0, 0.2),
        first: 0,
        len: 4,
    };
    let robot = Robot::new(&modules, &[arm], 1).unwrap();
    let nominal = Model::nominal(&robot);
    let mut slices = ArmSlices::new();
    slices.push(nominal.slots()).unwrap();
    let spacing = ExactParams::DEFAULT.check_spacing;
    let bounds = Bounds {
        robot: &robot,
        margin: 0.5 * robot.arm_reach(0) * 0.5 * spacing,
    };
    let q0 = testing::q(&[0.3, -0.2, 0.4, 0.1]);
    let target = testing::q(&[1.3, 0.9, -0.6, 1.2]);
    let posed_at = |t: f32, world: &ScreenedWorld<'_>| {
        let mut stack = ArmStack::new();
        stack.reset(arm.mount);
        let motions = JointMotions::new(&robot, &q0.lerp(&target, t));
        let touches = stack.advance(&robot, world, 0, nominal.slots(), 0, &motions);
        (touches, stack.capsules)
    };
    let empty = World::new(&[]).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let (mut free, mut touched) = (0, 0);
    for _ in 0..400 {
        // Midway between two points `spacing` apart in the joint that
        // moves most, where a link is farthest from where it is checked.
        let between = 0.5 + (rng.next_u64() % 22) as f32;
        let (_, capsules) = posed_at(between / 22.0, &ScreenedWorld::new(&empty));
        let capsule = capsules[rng.next_u64() as usize % capsules.len()].capsule;
        let along = crate::random::unit(&mut rng);
        let point = capsule.a + (capsule.b - capsule.a) * along;
        let direction = crate::geometry::Vector::new(
            uniform(&mut rng, -1.0, 1.0),
            uniform(&mut rng, -1.0, 1.0),
            uniform(&mut rng, -1.0, 1.0),
        )
        .normalize();
        let ball = 0.01;
        let out = capsule.radius + ball + uniform(&mut rng, 0.0, 0.02);
        let world = World::new(&[crate::world::Shape::Sphere(crate::geometry::Sphere::new(
            point + direction * out,
            ball,
        ))])
        .unwrap();
        let screened = ScreenedWorld::new(&world);
        let mut verdict = [Verdict::Free];
        predict_path(
            &bounds,
            &screened,
            0,
            &slices,
            &q0,
            &target,
            spacing,
            None,
            Needs::All,
            &mut verdict,
        );
        let touches = (0..=10_000).any(|k| posed_at(k as f32 / 10_000.0, &screened).0);
        if touches {
            touched += 1;
            assert_ne!(
                verdict[0],
                Verdict::Free,
                "a ball at {:?}",
                point + direction * out
            );
        } else if verdict[0] == Verdict::Free {
            free += 1;
        }
    }
    // Premise: most balls are touched, and some paths that miss theirs are
    // told free.
    assert!(touched > 200 && free > 25, "touched {touched}, free {free}");
}
