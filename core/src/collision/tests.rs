use super::*;
use crate::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Sphere, Vector};
use crate::kinematics::{Arm, Axis, JointVector, Robot};
use crate::testing::{self, posed_capsule, q};
use crate::world::Shape;

const R: f32 = 0.03;

fn check(robot: &Robot, world: &World, values: &[f32]) -> bool {
    let mut scratch = PosedRobot::default();
    let motions = JointMotions::new(robot, &q(values));
    model_collides(robot, world, &Model::nominal(robot), &motions, &mut scratch)
}

fn empty() -> World {
    World::new(&[]).unwrap()
}

/// Links of 0.3, 0.1 and 0.3 m about X, standing on the origin. Straight
/// (q = 0) each link touches its neighbours at the joints but links 0
/// and 2 are 0.1 m apart; folded by 2.8 rad at joint 1, link 2 comes back
/// past link 0 at about 0.034 m (< 2R).
fn folding(skip: u8) -> Robot {
    testing::straight_robot(
        &[(Pose::identity(), &[0.3, 0.1, 0.3])],
        R,
        Axis::X,
        0.01,
        skip,
    )
}

#[test]
fn neighbour_skip_ignores_only_links_close_in_the_chain() {
    // Straight: only adjacent links touch.
    assert!(
        check(&folding(0), &empty(), &[0.0; 3]),
        "skip 0 checks neighbours"
    );
    assert!(
        !check(&folding(1), &empty(), &[0.0; 3]),
        "adjacent links overlap at the joint"
    );
    // Folded: links two apart touch.
    assert!(check(&folding(1), &empty(), &[0.0, 2.8, 0.0]));
    assert!(!check(&folding(2), &empty(), &[0.0, 2.8, 0.0]));
    // Folded less, they clear each other.
    assert!(!check(&folding(1), &empty(), &[0.0, 1.5, 0.0]));
}

#[test]
fn the_first_contact_names_the_link_and_what_it_touches() {
    let contact = |robot: &Robot, world: &World, values: &[f32]| {
        let mut scratch = PosedRobot::default();
        let motions = JointMotions::new(robot, &q(values));
        pose_robot(robot, &Model::nominal(robot), &motions, &mut scratch);
        first_contact(robot, world, &scratch)
    };
    // Folded: link 2 comes back onto link 0.
    assert_eq!(
        contact(&folding(1), &empty(), &[0.0, 2.8, 0.0]),
        Some(Contact::Links {
            a: (0, 0),
            b: (0, 2)
        })
    );
    assert_eq!(contact(&folding(1), &empty(), &[0.0; 3]), None);
    // A ball around the top of the last link only, second in the world.
    let far = Shape::Sphere(Sphere::new(Point::new(5.0, 5.0, 5.0), 0.1));
    let top = Shape::Sphere(Sphere::new(Point::new(0.0, 0.0, 0.7), 0.05));
    let world = World::new(&[far, top]).unwrap();
    assert_eq!(
        contact(&folding(1), &world, &[0.0; 3]),
        Some(Contact::World {
            arm: 0,
            position: 2,
            obstacle: 1
        })
    );
}

#[test]
fn the_skip_counts_chain_positions_not_module_numbers() {
    // Modules 0, 2, 1 in chain order: modules 0 and 2 are chain
    // neighbours, and touch at their joint.
    let model = Model::from_slots(&[
        crate::kinematics::Slot {
            module: 0,
            axis: Axis::X,
        },
        crate::kinematics::Slot {
            module: 2,
            axis: Axis::X,
        },
        crate::kinematics::Slot {
            module: 1,
            axis: Axis::X,
        },
    ])
    .unwrap();
    let mut scratch = PosedRobot::default();
    let straight = JointMotions::new(&folding(1), &JointVector::zeros(3).unwrap());
    assert!(!model_collides(
        &folding(1),
        &empty(),
        &model,
        &straight,
        &mut scratch
    ));
    let positions: std::vec::Vec<u8> = scratch.capsules.iter().map(|c| c.position).collect();
    assert_eq!(positions, [0, 1, 2]);
    assert!(model_collides(
        &folding(0),
        &empty(),
        &model,
        &straight,
        &mut scratch
    ));
}

#[test]
fn capsules_of_one_link_never_collide_with_each_other() {
    let mut module = testing::straight_module(0.3, R, Axis::X, 0.01);
    module
        .link
        .capsules
        .push(Capsule::new(
            Point::new(0.0, 0.0, 0.1),
            Point::new(0.1, 0.0, 0.1),
            R,
        ))
        .unwrap();
    let arm = Arm {
        mount: Pose::identity(),
        first: 0,
        len: 1,
    };
    let robot = Robot::new(&[module], &[arm], 0).unwrap();
    assert!(!check(&robot, &empty(), &[0.0]));
}

#[test]
fn links_of_different_arms_are_always_checked() {
    for skip in [1, 255] {
        let close = testing::straight_robot(
            &[
                (Pose::identity(), &[0.3]),
                (Pose::translation(0.05, 0.0, 0.0), &[0.3]),
            ],
            R,
            Axis::X,
            0.01,
            skip,
        );
        assert!(check(&close, &empty(), &[0.0, 0.0]), "skip {skip}");
        let apart = testing::straight_robot(
            &[
                (Pose::identity(), &[0.3]),
                (Pose::translation(0.5, 0.0, 0.0), &[0.3]),
            ],
            R,
            Axis::X,
            0.01,
            skip,
        );
        assert!(!check(&apart, &empty(), &[0.0, 0.0]));
        // Arm 1 turned about X by 90° lies along -y at x = 0.5: still apart.
        assert!(!check(&apart, &empty(), &[0.0, 1.5]));
    }
    // The second link of one arm against the first of the other.
    let crossing = testing::straight_robot(
        &[
            (Pose::identity(), &[0.3, 0.3]),
            (Pose::translation(0.0, -0.2, 0.4), &[0.3]),
        ],
        R,
        Axis::X,
        0.01,
        255,
    );
    assert!(!check(&crossing, &empty(), &[0.0, 0.0, 0.0]));
    // Arm 0's link 1 turned to -y at z = 0.3 passes under arm 1 (z from 0.4)
    // clear; arm 1 pointing down to z = 0.1 crosses it.
    let right = core::f32::consts::FRAC_PI_2;
    assert!(!check(&crossing, &empty(), &[0.0, right, 0.0]));
    assert!(check(&crossing, &empty(), &[0.0, right, 3.0]));
}

#[test]
fn obstacles_are_detected_on_every_link() {
    let robot = testing::straight_robot(
        &[(Pose::translation(0.0, 0.0, 0.5), &[0.3, 0.3])],
        R,
        Axis::X,
        0.01,
        1,
    );
    let ball = |center: Point, radius: f32| {
        World::new(&[Shape::Sphere(Sphere::new(center, radius))]).unwrap()
    };
    // Next to link 0 (z 0.5 to 0.8), then next to link 1 (z 0.8 to 1.1).
    assert!(check(
        &robot,
        &ball(Point::new(0.1, 0.0, 0.65), 0.08),
        &[0.0, 0.0]
    ));
    assert!(!check(
        &robot,
        &ball(Point::new(0.2, 0.0, 0.65), 0.08),
        &[0.0, 0.0]
    ));
    assert!(check(
        &robot,
        &ball(Point::new(0.1, 0.0, 1.0), 0.08),
        &[0.0, 0.0]
    ));
    // Link 1 swung out of the way to -y.
    assert!(!check(
        &robot,
        &ball(Point::new(0.1, 0.0, 1.0), 0.08),
        &[0.0, 1.5]
    ));
    // A box and a floor.
    let table = World::new(&[Shape::Cuboid(Cuboid::from_corners(
        Point::new(-0.5, -0.5, 0.0),
        Point::new(0.5, -0.3, 0.6),
    ))])
    .unwrap();
    assert!(!check(&robot, &table, &[0.0, 0.0]));
    // Link 0 tipped to -y by 1.5 rad sweeps over the table top at z ≈ 0.52.
    assert!(check(&robot, &table, &[1.5, 0.0]));
    let floor = World::new(&[Shape::HalfSpace(HalfSpace::new(Vector::z(), 0.0).unwrap())]).unwrap();
    assert!(!check(&robot, &floor, &[0.0, 0.0]));
    assert!(
        check(&robot, &floor, &[3.0, 0.0]),
        "the arm hangs down past z = 0"
    );
    // The test robot stands at z = 0.5, clear of the floor and the block.
    assert!(!check(&testing::robot(1, 3), &testing::world(), &[0.0; 3]));
}

/// Random capsules about rotated boxes, near the origin and 1 km from
/// it, many within a hair of touching: the screened world answers as
/// the plain tests, and its screen rejects links that the box's bounding
/// sphere lets through.
#[test]
fn the_box_screen_answers_as_the_plain_tests() {
    use crate::random::{chance, uniform};
    use rand_core::SeedableRng;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    let (mut touching, mut near, mut bound_passed, mut screened) = (0, 0, 0, 0);
    let v = |rng: &mut rand_xoshiro::Xoshiro256PlusPlus, scale: f32| {
        Vector::new(
            uniform(rng, -scale, scale),
            uniform(rng, -scale, scale),
            uniform(rng, -scale, scale),
        )
    };
    for case in 0..300 {
        let centre = Vector::x() * [0.0, 3.0, 1000.0][case % 3] + v(&mut rng, 1.0);
        let half = v(&mut rng, 0.6).abs();
        let cuboid = Cuboid::new(Pose::new(centre, v(&mut rng, 3.0)), half);
        let world = World::new(&[
            Shape::Cuboid(cuboid),
            Shape::Sphere(Sphere::new(Point::from(centre + v(&mut rng, 1.0)), 0.2)),
            Shape::HalfSpace(HalfSpace::new(v(&mut rng, 1.0), -2.0).unwrap()),
        ])
        .unwrap();
        let plain = World::new(&[Shape::Cuboid(cuboid)]).unwrap();
        let screen = ScreenedWorld::new(&world);
        for _ in 0..300 {
            let radius = uniform(&mut rng, 0.0, 0.2);
            // A point on the box's surface, pushed out along a face
            // normal by the radius and a gap from -1 mm to 1 m, half the
            // time a hair's breadth.
            let mut local = Vector::new(
                uniform(&mut rng, -half.x, half.x),
                uniform(&mut rng, -half.y, half.y),
                uniform(&mut rng, -half.z, half.z),
            );
            let axis = crate::random::below(&mut rng, 3);
            let side = if chance(&mut rng, 0.5) { 1.0 } else { -1.0 };
            let gap = match crate::random::below(&mut rng, 4) {
                0 | 1 => uniform(&mut rng, -1e-6, 1e-5),
                2 => uniform(&mut rng, -1e-3, 0.1),
                _ => uniform(&mut rng, 0.1, 1.0),
            };
            local[axis] = side * (half[axis] + radius + gap);
            let a = cuboid.pose() * Point::from(local);
            let b = a + v(&mut rng, 0.4);
            let capsule = Capsule::new(a, b, radius);
            let link = PosedCapsule {
                bound: capsule.bounding_sphere(),
                capsule,
                arm: 0,
                position: 0,
            };
            assert_eq!(
                screen.touches(&link),
                touches_world(&world, &link),
                "{link:?} and {cuboid:?}"
            );
            let touches = touches_world(&plain, &link);
            touching += usize::from(touches);
            near += usize::from(gap.abs() < 1e-5);
            let box_screen = screen.screens[0];
            if !touches && Sphere::overlaps(&cuboid.bounding_sphere(), &link.bound) {
                bound_passed += 1;
                screened +=
                    usize::from(box_screen.clears(&link.bound, Screen::link_margin(&link.bound)));
            }
            assert!(!(touches && box_screen.clears(&link.bound, 0.0)));
        }
    }
    assert!(
        touching > 10_000 && near > 20_000 && screened > 3_000,
        "premise: {touching} touching, {near} near, {screened} of {bound_passed} screened"
    );
}

#[test]
fn a_margin_moves_the_distance_at_which_capsules_touch() {
    // Parallel segments 0.10 apart, radii 0.03 each: a gap of 0.04.
    let a = posed_capsule([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.03);
    let b = posed_capsule([0.0, 0.10, 0.0], [1.0, 0.10, 0.0], 0.03);
    assert!(!capsules_touch(&a, &b));
    assert!(
        !capsules_touch_within(&a, &b, 0.0),
        "no margin: as capsules_touch"
    );
    assert!(!capsules_touch_within(&a, &b, 0.039));
    assert!(capsules_touch_within(&a, &b, 0.041));
    // A negative margin takes the radii away, never below zero.
    let c = posed_capsule([0.0, 0.05, 0.0], [1.0, 0.05, 0.0], 0.03);
    assert!(capsules_touch(&a, &c));
    assert!(capsules_touch_within(&a, &c, -0.009));
    assert!(!capsules_touch_within(&a, &c, -0.011));
    assert!(!capsules_touch_within(&a, &c, -1.0));
}
