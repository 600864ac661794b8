use super::*;
use crate::collision::touches_world;
use crate::geometry::{Cuboid, Point};
use crate::kinematics::{JointVector, pose_robot};
use crate::random::{below, chance, uniform, within_limits};
use crate::space::{AxesSpace, ModelSpace, OrderSpace};
use crate::testing;
use crate::world::Shape;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::vec::Vec;

/// How the models checked touched, found here from their capsules.
#[derive(Debug, Default)]
struct Seen {
    free: usize,
    /// An arm touches an obstacle or itself.
    arm: usize,
    /// Only two arms touch each other.
    across: usize,
    /// Free, with a free slice that found no room in the pool.
    unpooled: usize,
}

fn tally(robot: &Robot, world: &World, model: &Model, q: &JointVector, seen: &mut Seen) {
    let mut posed = PosedRobot::default();
    pose_robot(robot, model, &JointMotions::new(robot, q), &mut posed);
    let links = &posed.capsules;
    let skip = robot.neighbour_skip();
    let pairs = |same_arm: bool| {
        links.iter().enumerate().any(|(i, a)| {
            links[i + 1..].iter().any(|b| {
                let same = a.arm == b.arm;
                same == same_arm
                    && !(same && a.position.abs_diff(b.position) <= skip)
                    && capsules_touch(a, b)
            })
        })
    };
    if links.iter().any(|l| touches_world(world, l)) || pairs(true) {
        seen.arm += 1;
    } else if pairs(false) {
        seen.across += 1;
    } else {
        seen.free += 1;
    }
}

/// A joint vector on the way from `start` to a random one.
fn near(robot: &Robot, start: &JointVector, rng: &mut Xoshiro256PlusPlus) -> JointVector {
    let mut random = *start;
    within_limits(rng, robot, 0..robot.module_count(), &mut random);
    start.lerp(&random, uniform(rng, 0.0, 1.0))
}

/// Predictor verdicts against `model_collides` for families of models
/// of `space`, random member sets (in random order, with a slot that has
/// no model) and random undecided members, at joint vectors near `start`.
fn compare<const C: usize>(
    robot: &Robot,
    world: &World,
    space: &dyn ModelSpace,
    start: &JointVector,
    seed: u64,
) -> Seen {
    const P: usize = 48;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut scratch = PosedRobot::default();
    let mut seen = Seen::default();
    for _ in 0..12 {
        let (parents, children) = (1 + below(&mut rng, 8), below(&mut rng, 6));
        let models = testing::families(space, &mut rng, parents, children);
        let mut members: Vec<u16> = (0..models.len() as u16 + 1).collect();
        for i in (1..members.len()).rev() {
            members.swap(i, below(&mut rng, i + 1));
        }
        members.truncate(1 + below(&mut rng, members.len()));
        let mut predictor: Predictor<'_, P, C> = Predictor::new(robot, world, &models);
        predictor.plan(&members);
        assert_eq!(predictor.members(), &members[..]);
        for _ in 0..8 {
            let q = near(robot, start, &mut rng);
            let motions = JointMotions::new(robot, &q);
            let all = chance(&mut rng, 0.5);
            let before: Vec<bool> = members
                .iter()
                .map(|_| all || chance(&mut rng, 0.5))
                .collect();
            let mut undecided = before.clone();
            predictor.find_contacts(&motions, &mut undecided, &mut scratch);
            for (i, &slot) in members.iter().enumerate() {
                let expected = models
                    .get(usize::from(slot))
                    .is_some_and(|m| model_collides(robot, world, m, &motions, &mut scratch));
                assert_eq!(
                    undecided[i],
                    before[i] && !expected,
                    "member {i} (slot {slot}) at {q:?}"
                );
                if let (true, Some(model)) = (before[i], models.get(usize::from(slot))) {
                    tally(robot, world, model, &q, &mut seen);
                }
            }
            for (a, plan) in predictor.arms.iter().enumerate() {
                let Some(row) = pooled_row(predictor.last, a) else {
                    continue;
                };
                for (slice, state) in predictor.posed[row].iter().enumerate() {
                    let needed = predictor.needed[row][slice] && slice < plan.distinct.len();
                    if needed && matches!(state, Posed::Unpooled) {
                        seen.unpooled += 1;
                    }
                }
            }
        }
    }
    seen
}

fn assert_covered(seen: &Seen, across: bool, unpooled: bool) {
    assert!(seen.free > 50 && seen.arm > 50, "premise: {seen:?}");
    assert!(
        !across || seen.across > 5,
        "premise: arms touch each other: {seen:?}"
    );
    assert_eq!(unpooled, seen.unpooled > 0, "{seen:?}");
}

#[test]
fn order_space_verdicts_are_those_of_model_collides() {
    let robot = testing::baxter_like();
    let world = testing::baxter_like_world();
    // Families as diverse as the coverage premises were set for.
    let space = OrderSpace::new(&robot)
        .unwrap()
        .with_mutation_rate(1.0 / 7.0)
        .unwrap();
    let start = testing::baxter_like_start();
    let open = World::new(&[]).unwrap();
    for seed in 0..4 {
        assert_covered(
            &compare::<512>(&robot, &world, &space, &start, seed),
            false,
            false,
        );
        // Room for one arm: the other models are posed whole.
        assert_covered(
            &compare::<9>(&robot, &world, &space, &start, seed),
            false,
            true,
        );
        // Without obstacles the arms reach each other more often.
        assert_covered(
            &compare::<512>(&robot, &open, &space, &start, seed),
            true,
            false,
        );
    }
}

#[test]
fn axes_space_verdicts_are_those_of_model_collides() {
    let robot = testing::baxter_like();
    let world = testing::baxter_like_world();
    let space = AxesSpace::new(&robot, &[0, 7]).unwrap();
    let start = testing::baxter_like_start();
    let open = World::new(&[]).unwrap();
    for seed in 0..4 {
        assert_covered(
            &compare::<512>(&robot, &world, &space, &start, seed),
            false,
            false,
        );
        assert_covered(
            &compare::<9>(&robot, &world, &space, &start, seed),
            false,
            true,
        );
        assert_covered(
            &compare::<512>(&robot, &open, &space, &start, seed),
            true,
            false,
        );
    }
}

#[test]
fn other_robots_verdicts_are_those_of_model_collides() {
    // Two folding arms near each other, skip 1; one arm alone.
    let robot = testing::robot(2, 4);
    let space = OrderSpace::new(&robot).unwrap();
    let start = JointVector::zeros(8).unwrap();
    for seed in 0..3 {
        let seen = compare::<512>(&robot, &testing::world(), &space, &start, seed);
        assert_covered(&seen, false, false);
    }
    let robot = testing::arm4();
    let start = JointVector::zeros(4).unwrap();
    for space in [
        &OrderSpace::new(&robot).unwrap() as &dyn ModelSpace,
        &AxesSpace::new(&robot, &[0]).unwrap(),
    ] {
        let seen = compare::<4>(&robot, &testing::arm4_world(), space, &start, 5);
        assert_covered(&seen, false, false);
        assert_eq!(seen.across, 0);
    }
}

/// Random sets of links, near the origin and 1 km from it, from
/// overlapping to 1.5 m apart: reaches that are apart have no
/// overlapping bounding spheres between them.
#[test]
fn apart_reaches_have_no_overlapping_bounds() {
    use crate::geometry::{Capsule, Point, Vector};
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let link = |rng: &mut Xoshiro256PlusPlus, at: Vector| {
        let v = |rng: &mut Xoshiro256PlusPlus| {
            Vector::new(
                uniform(rng, -0.3, 0.3),
                uniform(rng, -0.3, 0.3),
                uniform(rng, -0.3, 0.3),
            )
        };
        let a = Point::from(at + v(rng));
        let capsule = Capsule::new(a, a + v(rng), uniform(rng, 0.0, 0.1));
        PosedCapsule {
            bound: capsule.bounding_sphere(),
            capsule,
            arm: 0,
            position: 0,
        }
    };
    let (mut apart, mut close) = (0, 0);
    for case in 0..4000 {
        let origin = Vector::x() * [0.0, 1000.0][case % 2];
        let first: Vec<PosedCapsule> = (0..1 + case % 4).map(|_| link(&mut rng, origin)).collect();
        let second: Vec<PosedCapsule> = (0..1 + case % 3)
            .map(|_| {
                let at = origin + Vector::y() * uniform(&mut rng, 0.0, 1.5);
                link(&mut rng, at)
            })
            .collect();
        let overlapping = first
            .iter()
            .any(|x| second.iter().any(|y| x.bound.overlaps(&y.bound)));
        let is_apart = Reach::of(&first).apart(&Reach::of(&second));
        assert!(!(is_apart && overlapping), "{first:?} {second:?}");
        apart += usize::from(is_apart);
        close += usize::from(!is_apart && !overlapping);
    }
    assert!(Reach::of(&[]).apart(&Reach::of(&[link(&mut rng, Vector::zeros())])));
    assert!(
        apart > 500 && close > 200,
        "premise: {apart} apart, {close} close but apart"
    );
}

/// Whether the one arm of `robot`, posed at `values` as its nominal model,
/// touches itself, posed and tested by `stack`.
fn arm_touches(robot: &Robot, values: &[f32], stack: ArmStack) -> bool {
    arm_touches_in(robot, &World::new(&[]).unwrap(), values, stack)
}

/// [`arm_touches`], in `world`.
fn arm_touches_in(robot: &Robot, world: &World, values: &[f32], mut stack: ArmStack) -> bool {
    let screened = ScreenedWorld::new(world);
    let model = Model::nominal(robot);
    let motions = JointMotions::new(robot, &testing::q(values));
    stack.reset(robot.arms()[0].mount);
    stack.advance(robot, &screened, 0, model.slots(), 0, &motions)
}

/// Capsules as built.
fn as_built() -> ArmStack {
    ArmStack::new()
}

/// Every capsule grown by `margin`, or shrunk by it when negative (graded,
/// with steps so large that the whole margin is taken off everywhere).
fn whole(margin: f32) -> ArmStack {
    if margin < 0.0 {
        return graded(margin, [10.0; MAX_MODULES]);
    }
    ArmStack {
        margin: Some(margin),
        ..ArmStack::new()
    }
}

/// Grown (shrunk) by `margin` and graded with joints moving by
/// `half_steps` between checked points.
fn graded(margin: f32, half_steps: [f32; MAX_MODULES]) -> ArmStack {
    ArmStack::with_graded_margin(GradedMargin { margin, half_steps })
}

/// The smallest margin, to a tenth of a millimetre, at which `robot` at
/// `values` touches itself grown (`grow`) or stops touching shrunk.
fn margin_at_contact(robot: &Robot, values: &[f32], grow: bool) -> f32 {
    let sign = if grow { 1.0 } else { -1.0 };
    let (mut below, mut above) = (0.0f32, 0.2f32);
    while above - below > 1e-4 {
        let mid = 0.5 * (below + above);
        if arm_touches(robot, values, whole(sign * mid)) == grow {
            above = mid;
        } else {
            below = mid;
        }
    }
    0.5 * (below + above)
}

#[test]
fn links_few_joints_apart_meet_with_the_error_of_the_joints_between() {
    // Links of 0.3, 0.1 and 0.3 m, joints of accuracy 0.01; folded at
    // joint 1, link 2 comes back towards link 0 (the only pair the
    // neighbour skip of 1 tests). Their relative pose depends on joints 1
    // and 2: an error of 0.01·√2 over the 0.43 m from joint 1 to the far
    // end of link 2, about 6 mm, far below twice a margin of 1.3 cm.
    let robot = testing::straight_robot(
        &[(Pose::identity(), &[0.3, 0.1, 0.3])],
        0.03,
        crate::kinematics::Axis::X,
        0.01,
        1,
    );
    let still = [0.0f32; MAX_MODULES];
    let fold = [0.0, 2.2, 0.0];
    assert!(
        !arm_touches(&robot, &fold, as_built()),
        "premise: free as built"
    );
    let gap = 2.0 * margin_at_contact(&robot, &fold, true);
    assert!(gap > 0.015 && gap < 0.03, "premise: a gap of {gap}");
    let margin = 0.6 * gap;
    assert!(
        arm_touches(&robot, &fold, whole(margin)),
        "the whole margin: 1.2 gaps"
    );
    assert!(
        !arm_touches(&robot, &fold, graded(margin, still)),
        "graded: about 6 mm"
    );
    // Steps of joints 1 and 2 of 0.1 between checked points add what they
    // can move link 2 against link 0: 0.05 · (0.4 + 0.3) m, over the gap.
    let mut moving = still;
    moving[1] = 0.05;
    moving[2] = 0.05;
    assert!(arm_touches(&robot, &fold, graded(margin, moving)));
    // Shrunk, a pair needs to overlap by its graded margin only.
    let overlap = [0.0, 2.9, 0.0];
    let depth = 2.0 * margin_at_contact(&robot, &overlap, false);
    assert!(depth > 0.015 && depth < 0.05, "premise: a depth of {depth}");
    let margin = 0.6 * depth;
    assert!(
        !arm_touches(&robot, &overlap, whole(-margin)),
        "the whole margin: 1.2 depths"
    );
    assert!(arm_touches(&robot, &overlap, graded(-margin, still)));
}

#[test]
fn a_link_thinner_than_the_margin_surely_touches_only_what_it_overlaps() {
    // Links of 0.3, 0.1 and 0.3 m and 5 mm radius, joints of accuracy
    // 0.001; folded at joint 1 by π − φ, link 2 comes back beside link 0,
    // their axes 0.1 · sin φ apart. Shrunk by a margin of 3 cm, six times
    // their radius, the pair's graded margin (joints 1 and 2 over 0.43 m:
    // 0.6 mm) is all that is taken off their radii: they surely touch only
    // where they overlap by more than that.
    let robot = testing::straight_robot(
        &[(Pose::identity(), &[0.3, 0.1, 0.3])],
        0.005,
        crate::kinematics::Axis::X,
        0.001,
        1,
    );
    let fold = |axes_apart: f32| [0.0, core::f32::consts::PI - (axes_apart / 0.1).asin(), 0.0];
    let shrunk = || graded(-0.03, [0.0; MAX_MODULES]);
    // 2 cm clear: neither as built nor shrunk.
    assert!(
        !arm_touches(&robot, &fold(0.03), as_built()),
        "premise: free as built"
    );
    assert!(
        !arm_touches(&robot, &fold(0.03), shrunk()),
        "2 cm clear is no sure touch"
    );
    // Overlapping by 8 mm: as built and shrunk.
    assert!(
        arm_touches(&robot, &fold(0.002), as_built()),
        "premise: overlapping"
    );
    assert!(arm_touches(&robot, &fold(0.002), shrunk()), "a sure touch");
    // Overlapping by less than the pair's margin: not sure.
    assert!(
        arm_touches(&robot, &fold(0.0097), as_built()),
        "premise: 0.3 mm"
    );
    assert!(
        !arm_touches(&robot, &fold(0.0097), shrunk()),
        "within the margin"
    );
}

#[test]
fn a_link_thinner_than_its_pose_error_surely_touches_the_world_only_that_deep_inside() {
    // One link of 0.3 m and 1 mm radius along z, its joint of accuracy
    // 0.02: against the world its graded margin is 0.5 · 0.3 · 0.02 = 3 mm,
    // so shrunk by a margin of 3 cm its radius is 1 − 3 = −2 mm, and it
    // surely touches a box only where its axis reaches 2 mm inside.
    let robot = testing::straight_robot(
        &[(Pose::identity(), &[0.3])],
        0.001,
        crate::kinematics::Axis::X,
        0.02,
        1,
    );
    let shrunk = || graded(-0.03, [0.0; MAX_MODULES]);
    // A box whose face at x = −depth the link's axis (x = 0) crosses.
    let box_with_axis_inside = |depth: f32| {
        let corners = (
            Point::new(-depth, -0.1, 0.1),
            Point::new(0.2 - depth, 0.1, 0.2),
        );
        World::new(&[Shape::Cuboid(Cuboid::from_corners(corners.0, corners.1))]).unwrap()
    };
    for depth in [0.001, 0.003] {
        assert!(
            arm_touches_in(&robot, &box_with_axis_inside(depth), &[0.0], as_built()),
            "premise: {depth} inside touches as built"
        );
    }
    assert!(
        !arm_touches_in(&robot, &box_with_axis_inside(0.001), &[0.0], shrunk()),
        "1 mm inside is within the pose error"
    );
    assert!(
        arm_touches_in(&robot, &box_with_axis_inside(0.003), &[0.0], shrunk()),
        "3 mm inside is a sure touch"
    );
}
