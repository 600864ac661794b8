use super::*;
use crate::capacity::Rank;
use crate::geometry::{HalfSpace, Pose, Vector};
use crate::kinematics::{Axis, Model, Slot};
use crate::random::uniform;
use crate::testing;
use crate::world::Shape;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::vec::Vec;

const P: usize = 4;

/// One straight 0.5 m link from the origin, limits ±3 rad, Δq = 0.01,
/// and a wall filling x >= 0.3. About X the link swings in the y-z plane
/// and never reaches the wall; about Y it does once 0.5 sin q + 0.03 >=
/// 0.3, i.e. q >= 0.57 rad.
fn wall_case() -> (Robot, World) {
    let robot = testing::straight_robot(&[(Pose::identity(), &[0.5])], 0.03, Axis::X, 0.01, 1);
    let wall = HalfSpace::new(-Vector::x(), -0.3).unwrap();
    (robot, World::new(&[Shape::HalfSpace(wall)]).unwrap())
}

fn about(axis: Axis) -> Model {
    Model::from_slots(&[Slot { module: 0, axis }]).unwrap()
}

/// A population of one-joint models about `axes`, with errors `h`
/// (multiples of 0.5) entered through eq. 4.
fn population(axes: &[Axis], h: &[f32]) -> Population<P> {
    let mut population = Population::new();
    for (rank, &axis) in axes.iter().enumerate() {
        assert!(population.push(about(axis), rank as Rank));
    }
    let mut left = h.to_vec();
    while left.iter().any(|&e| e > 0.0) {
        let step: Vec<f32> = left.iter().map(|&e| e.min(1.0)).collect();
        let predicted: Vec<f32> = step.iter().map(|s| 1.0 - s).collect();
        population.record(true, &predicted);
        left.iter_mut().zip(&step).for_each(|(e, s)| *e -= s);
    }
    assert_eq!(population.error(), h);
    population
}

fn params(proposals: usize, judges: usize) -> SelectParams {
    SelectParams {
        proposals,
        samples: 4,
        judges,
        step_size: 1.0,
        sensor: SensorPdf::Uniform,
        path_checks: 1,
    }
}

fn run(
    case: &(Robot, World),
    population: &Population<P>,
    params: &SelectParams,
    rng: &mut Xoshiro256PlusPlus,
) -> Selection<P> {
    let q0 = testing::q(&[0.0]);
    let mut scratch = PosedRobot::default();
    select_test(&case.0, &case.1, population, &q0, params, rng, &mut scratch)
}

/// The proposals that α = `count` would draw, one by one (α = 1 draws
/// exactly one proposal, so the rng stream lines up).
fn proposals_one_by_one(
    case: &(Robot, World),
    population: &Population<P>,
    judges: usize,
    seed: u64,
    count: usize,
) -> Vec<Selection<P>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..count)
        .map(|_| run(case, population, &params(1, judges), &mut rng))
        .collect()
}

fn variance_of(values: &[f32]) -> f32 {
    let mean = values.iter().sum::<f32>() / values.len() as f32;
    values.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / values.len() as f32
}

/// The γ fittest slots by (h, slot), computed here independently.
fn judges_of(h: &[f32], gamma: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..h.len()).collect();
    order.sort_by(|&a, &b| h[a].total_cmp(&h[b]).then(a.cmp(&b)));
    order.truncate(gamma);
    order
}

fn assert_fractions(predicted: &[f32], beta: usize) {
    for &p in predicted {
        let scaled = p * beta as f32;
        assert!(
            (0.0..=1.0).contains(&p) && (scaled - libm::roundf(scaled)).abs() < 1e-5,
            "prediction {p} is not a multiple of 1/{beta} in [0, 1]"
        );
    }
}

fn assert_selection_consistent(selection: &Selection<P>, population: &Population<P>, gamma: usize) {
    assert_eq!(selection.predicted.len(), population.len());
    assert_fractions(&selection.predicted, 4);
    let judged: Vec<f32> = judges_of(population.error(), gamma)
        .iter()
        .map(|&s| selection.predicted[s])
        .collect();
    assert_eq!(
        selection.variance,
        variance_of(&judged),
        "variance over the γ fittest"
    );
}

#[test]
fn algorithm_1_picks_the_first_proposal_of_greatest_variance() {
    let case = wall_case();
    let population = population(&[Axis::X, Axis::Y], &[0.0, 0.0]);
    for seed in 0..20 {
        let alpha = 12;
        let each = proposals_one_by_one(&case, &population, 2, seed, alpha);
        for selection in &each {
            assert_selection_consistent(selection, &population, 2);
            // The hand-computed physics: the X model never touches the
            // wall, the Y model does past about 0.57 rad.
            let q = selection.target.get(0);
            assert_eq!(selection.predicted[0], 0.0);
            if q > 0.6 {
                assert_eq!(selection.predicted[1], 1.0, "q = {q}");
            } else if q < 0.54 {
                assert_eq!(selection.predicted[1], 0.0, "q = {q}");
            }
        }
        let best = each
            .iter()
            .map(|s| s.variance)
            .fold(f32::NEG_INFINITY, f32::max);
        let first_best = each.iter().position(|s| s.variance == best).unwrap();

        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let chosen = run(&case, &population, &params(alpha, 2), &mut rng);
        assert_selection_consistent(&chosen, &population, 2);
        assert_eq!(chosen.variance, best, "seed {seed}");
        assert_eq!(
            chosen.target, each[first_best].target,
            "seed {seed}: not the first best"
        );
        assert_eq!(chosen.predicted, each[first_best].predicted);
        if each.iter().any(|s| s.target.get(0) > 0.6) {
            // Disagreement 0 vs 1 between two models: variance 1/4.
            assert_eq!(chosen.variance, 0.25, "seed {seed}");
            assert!(chosen.target.get(0) > 0.5);
        }
    }
}

#[test]
fn ties_keep_the_earlier_proposal_and_only_the_gamma_fittest_count() {
    let case = wall_case();
    // Slot 1 (about Y) is the worst: with γ = 2 the judges are the two
    // X models, which always agree; with γ = 3 the Y model counts too.
    let population = population(&[Axis::X, Axis::Y, Axis::X], &[0.5, 1.5, 0.0]);
    let mut premise_seen = false;
    for seed in 0..20 {
        let alpha = 10;
        let each = proposals_one_by_one(&case, &population, 3, seed, alpha);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let two = run(&case, &population, &params(alpha, 2), &mut rng);
        assert_selection_consistent(&two, &population, 2);
        assert_eq!(two.variance, 0.0);
        assert_eq!(two.target, each[0].target, "a tie keeps the first proposal");
        // The non-judge is still predicted, for the chosen motion.
        assert_eq!(two.predicted, each[0].predicted);

        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let three = run(&case, &population, &params(alpha, 3), &mut rng);
        assert_selection_consistent(&three, &population, 3);
        let best = each
            .iter()
            .map(|s| s.variance)
            .fold(f32::NEG_INFINITY, f32::max);
        let first_best = each.iter().position(|s| s.variance == best).unwrap();
        assert_eq!(three.variance, best);
        assert_eq!(three.target, each[first_best].target);
        if best > 0.0 && first_best > 0 {
            premise_seen = true;
            assert_ne!(two.target, three.target);
        }
    }
    assert!(premise_seen, "no seed where γ changed the choice");
}

#[test]
fn alpha_one_is_one_random_proposal() {
    let case = wall_case();
    let robot = testing::robot_with_accuracy(2, 4, 0.02);
    let world = testing::world();
    let mut scratch = PosedRobot::default();
    for sensor in [SensorPdf::Uniform, SensorPdf::Gaussian] {
        for seed in 0..10 {
            let mut params = params(1, 2);
            params.sensor = sensor;
            // The wall case, and a bigger robot.
            let population = population(&[Axis::X, Axis::Y], &[0.0, 0.5]);
            let mut a = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut b = a.clone();
            let selection = run(&case, &population, &params, &mut a);
            let proposal = Proposal::draw(&case.0, &testing::q(&[0.0]), &params, &mut b);
            assert_eq!(selection.target, proposal.target);
            assert_eq!(
                a.next_u64(),
                b.next_u64(),
                "select_test drew more than one proposal"
            );

            let mut big: Population<P> = Population::new();
            big.push(Model::nominal(&robot), 0);
            let mut swapped = Model::nominal(&robot);
            swapped.slots_mut().swap(0, 3);
            big.push(swapped, 1);
            let q0 = JointVector::zeros(8).unwrap();
            let mut a = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut b = a.clone();
            let selection = select_test(&robot, &world, &big, &q0, &params, &mut a, &mut scratch);
            let proposal = Proposal::draw(&robot, &q0, &params, &mut b);
            assert_eq!(selection.target, proposal.target);
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }
}

#[test]
fn proposals_step_toward_a_random_point_within_limits() {
    let robot = testing::robot_with_accuracy(2, 4, 0.05);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut far = 0;
    let mut near = 0;
    for case in 0..2000 {
        // Near the limits as well, where samples must be clamped.
        let mut q0 = JointVector::zeros(8).unwrap();
        for (value, module) in q0.as_mut_slice().iter_mut().zip(robot.modules()) {
            let (lo, hi) = (module.joint.lower, module.joint.upper);
            *value = if case % 4 == 0 {
                hi
            } else {
                uniform(&mut rng, lo, hi)
            };
        }
        let step = [0.1, 1.0, 3.0, 20.0][case % 4];
        let mut params = params(1, 1);
        params.step_size = step;
        params.samples = 1 + case % MAX_SAMPLES;
        params.sensor = if case % 2 == 0 {
            SensorPdf::Uniform
        } else {
            SensorPdf::Gaussian
        };
        // Replay the random point the proposal aims at.
        let mut replay = rng.clone();
        let random: Vec<f32> = robot
            .modules()
            .iter()
            .map(|m| uniform(&mut replay, m.joint.lower, m.joint.upper))
            .collect();
        let random = testing::q(&random);
        let proposal = Proposal::draw(&robot, &q0, &params, &mut rng);
        let target = proposal.target;
        assert!(robot.within_limits(&target));
        let distance = q0.distance(&random);
        if distance > step {
            far += 1;
            let travelled = q0.distance(&target);
            assert!(
                (travelled - step).abs() <= 1e-4 * step.max(1.0),
                "{travelled} vs {step}"
            );
            // On the segment toward the random point.
            let expected = q0.lerp(&random, step / distance);
            assert!(target.distance(&expected) < 1e-5);
        } else {
            near += 1;
            assert!(
                target.distance(&random) < 1e-5,
                "closer than a step: go there"
            );
        }
        assert_eq!(proposal.samples.len(), params.samples);
        for sample in &proposal.samples {
            assert!(robot.within_limits(sample));
            for ((s, t), m) in sample
                .as_slice()
                .iter()
                .zip(target.as_slice())
                .zip(robot.modules())
            {
                assert!(
                    (s - t).abs() <= m.joint.accuracy * (1.0 + 1e-4),
                    "{s} vs {t}"
                );
            }
        }
    }
    assert!(
        far > 100 && near > 100,
        "premise: both cases seen ({far}, {near})"
    );
}

#[test]
fn sample_count_is_capped() {
    let robot = testing::robot(1, 3);
    let mut params = params(1, 1);
    params.samples = 100;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let proposal = Proposal::draw(&robot, &JointVector::zeros(3).unwrap(), &params, &mut rng);
    assert_eq!(proposal.samples.len(), MAX_SAMPLES);
    params.samples = 0;
    let proposal = Proposal::draw(&robot, &JointVector::zeros(3).unwrap(), &params, &mut rng);
    assert_eq!(proposal.samples.len(), 1);
}

#[test]
fn sensor_pdfs_stay_within_the_accuracy() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(8);
    for pdf in [SensorPdf::Uniform, SensorPdf::Gaussian] {
        let mut sum = 0.0f64;
        let mut squares = 0.0f64;
        let n = 20_000;
        for _ in 0..n {
            let e = pdf.sample(0.02, &mut rng);
            assert!(e.abs() <= 0.02, "{pdf:?}: {e}");
            sum += f64::from(e);
            squares += f64::from(e) * f64::from(e);
        }
        let mean = sum / n as f64;
        let sd = (squares / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 5e-4, "{pdf:?}: mean {mean}");
        // Uniform on ±0.02: sd 0.02/√3 = 0.0115; normal with σ = 0.01
        // truncated at 2σ: sd 0.0088.
        let expected = match pdf {
            SensorPdf::Uniform => 0.02 / 3f64.sqrt(),
            SensorPdf::Gaussian => 0.0088,
        };
        assert!((sd - expected).abs() < 4e-4, "{pdf:?}: sd {sd}");
        assert_eq!(pdf.sample(0.0, &mut rng), 0.0);
    }
}

#[test]
fn predictions_are_fractions_of_the_samples() {
    let robot = testing::robot_with_accuracy(2, 4, 0.05);
    let world = testing::world();
    let space = crate::space::OrderSpace::new(&robot).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let mut population: Population<P> = Population::new();
    for rank in 0..P as Rank {
        population.push(
            crate::space::ModelSpace::unrank(&space, rank * 131).unwrap(),
            rank,
        );
    }
    let mut scratch = PosedRobot::default();
    let mut fractional = 0;
    for beta in 1..=MAX_SAMPLES {
        for path_checks in [1, 3] {
            let params = SelectParams {
                proposals: 3,
                samples: beta,
                judges: 3,
                step_size: 1.5,
                sensor: SensorPdf::Uniform,
                path_checks,
            };
            for _ in 0..20 {
                let mut q0 = JointVector::zeros(8).unwrap();
                within_limits(&mut rng, &robot, 0..robot.module_count(), &mut q0);
                let s = select_test(
                    &robot,
                    &world,
                    &population,
                    &q0,
                    &params,
                    &mut rng,
                    &mut scratch,
                );
                assert_eq!(s.predicted.len(), P);
                assert_fractions(&s.predicted, beta);
                fractional += s.predicted.iter().filter(|&&p| p > 0.0 && p < 1.0).count();
            }
        }
    }
    assert!(
        fractional > 0,
        "premise: some prediction strictly between 0 and 1"
    );
}

/// Algorithm 1 as first written, the reference for `select_test`: every
/// model posed whole and checked by `model_collides` at every point.
fn naive_select_test<const N: usize>(
    robot: &Robot,
    world: &World,
    population: &Population<N>,
    q0: &JointVector,
    params: &SelectParams,
    rng: &mut dyn Rng,
    scratch: &mut PosedRobot,
) -> Selection<N> {
    let checks = params.path_checks.clamp(1, MAX_PATH_CHECKS);
    let predict = |proposal: &Proposal, model: &Model, scratch: &mut PosedRobot| {
        let hits = proposal
            .samples
            .iter()
            .filter(|sample| {
                (1..=checks).rev().any(|k| {
                    let point = q0.lerp(sample, k as f32 / checks as f32);
                    let motions = JointMotions::new(robot, &point);
                    crate::collision::model_collides(robot, world, model, &motions, scratch)
                })
            })
            .count();
        hits as f32 / proposal.samples.len().max(1) as f32
    };
    let models = population.models();
    let mut judges = [0u16; N];
    let judge_count = population.fittest_k(params.judges.max(1), &mut judges);
    let judges = &judges[..judge_count];
    let mut predicted: heapless::Vec<f32, N> = models.iter().map(|_| f32::NAN).collect();
    let mut best: Option<(Proposal, f32)> = None;
    let mut judged = [0.0f32; N];
    for _ in 0..params.proposals.max(1) {
        let proposal = Proposal::draw(robot, q0, params, rng);
        for (&slot, out) in judges.iter().zip(judged.iter_mut()) {
            *out = predict(&proposal, &models[usize::from(slot)], scratch);
        }
        let spread = variance(judged.iter().take(judge_count).copied());
        if best.as_ref().is_none_or(|(_, v)| spread > *v) {
            for (&slot, &value) in judges.iter().zip(judged.iter()) {
                predicted[usize::from(slot)] = value;
            }
            best = Some((proposal, spread));
        }
    }
    let (proposal, spread) = best.unwrap();
    for (slot, (model, out)) in models.iter().zip(predicted.iter_mut()).enumerate() {
        if !judges.contains(&(slot as u16)) {
            *out = predict(&proposal, model, scratch);
        }
    }
    Selection {
        target: proposal.target,
        predicted,
        variance: spread,
    }
}

/// `select_test` against the reference on populations of families
/// (with errors from random outcomes) of the Baxter-like robot, for
/// both spaces, both sensor PDFs, one and three checks per path: the
/// same target, predictions and variance to the bit, and the same draws.
#[test]
fn select_test_is_the_reference_algorithm_to_the_bit() {
    const N: usize = 48;
    let robot = testing::baxter_like();
    let world = testing::baxter_like_world();
    let start = testing::baxter_like_start();
    let order = crate::space::OrderSpace::new(&robot).unwrap();
    let axes = crate::space::AxesSpace::new(&robot, &[0, 7]).unwrap();
    let mut scratch = PosedRobot::default();
    let (mut contacts, mut spread) = (0, 0);
    for (case, space) in [&order as &dyn crate::space::ModelSpace, &axes]
        .into_iter()
        .cycle()
        .take(24)
        .enumerate()
    {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(case as u64);
        let mut population: Population<N> = Population::new();
        for model in testing::families(space, &mut rng, 8, 5) {
            population.push(model, space.rank(&model).unwrap());
        }
        for _ in 0..case % 4 {
            let predicted: Vec<f32> = (0..population.len())
                .map(|_| [0.0, 0.4, 1.0][crate::random::below(&mut rng, 3)])
                .collect();
            population.record(crate::random::chance(&mut rng, 0.5), &predicted);
        }
        let params = SelectParams {
            proposals: 5,
            samples: 5,
            judges: 16,
            step_size: 1.5,
            sensor: [SensorPdf::Uniform, SensorPdf::Gaussian][case / 2 % 2],
            path_checks: [1, 3][case / 4 % 2],
        };
        let mut a = Xoshiro256PlusPlus::seed_from_u64(100 + case as u64);
        let mut b = a.clone();
        let fast = select_test(
            &robot,
            &world,
            &population,
            &start,
            &params,
            &mut a,
            &mut scratch,
        );
        let reference = naive_select_test(
            &robot,
            &world,
            &population,
            &start,
            &params,
            &mut b,
            &mut scratch,
        );
        assert_eq!(fast.target, reference.target, "case {case}");
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        assert_eq!(
            bits(&fast.predicted),
            bits(&reference.predicted),
            "case {case}"
        );
        assert_eq!(
            fast.variance.to_bits(),
            reference.variance.to_bits(),
            "case {case}"
        );
        assert_eq!(a.next_u64(), b.next_u64(), "case {case}");
        contacts += fast.predicted.iter().filter(|&&p| p > 0.0).count();
        spread += usize::from(fast.variance > 0.0);
    }
    assert!(
        contacts > 300 && spread > 20,
        "premise: {contacts} contacts, {spread} spread"
    );
}

#[test]
#[cfg_attr(
    feature = "large-robots",
    ignore = "sized for a microcontroller: `cargo test -p bodyschema-core` runs it"
)]
fn the_selection_of_the_baxter_problem_takes_a_few_tens_of_kb_of_stack() {
    let predictor = size_of::<Predictor<'static, 90, POOL_CAPSULES>>();
    let point = size_of::<JointMotions>();
    let proposals = size_of::<Proposal>();
    let total = predictor + 2 * proposals + point;
    std::println!(
        "select_test for P = 90: predictor {predictor} bytes (pool {}), proposal \
         {proposals} bytes twice, one point's motions {point} bytes: {total} bytes",
        size_of::<heapless::Vec<crate::kinematics::PosedCapsule, POOL_CAPSULES>>(),
    );
    assert!(predictor < 22 * 1024 && total < 24 * 1024, "{total} bytes");
}
