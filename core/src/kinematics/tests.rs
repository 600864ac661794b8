use super::*;
use crate::capacity::{MAX_ARMS, MAX_MODULES};
use crate::geometry::{Point, Pose, Vector};
use crate::testing::{self, q};
use core::f32::consts::FRAC_PI_2;
use std::vec::Vec;

fn close(a: &Point, b: [f32; 3]) -> bool {
    (a - Point::new(b[0], b[1], b[2])).norm() < 1e-5
}

fn assert_capsule(posed: &PosedRobot, index: usize, a: [f32; 3], b: [f32; 3]) {
    let capsule = &posed.capsules[index].capsule;
    assert!(
        close(&capsule.a, a) && close(&capsule.b, b),
        "capsule {index}: {:?} - {:?}, expected {a:?} - {b:?}",
        capsule.a,
        capsule.b
    );
}

fn posed(robot: &Robot, model: &Model, values: &[f32]) -> PosedRobot {
    let mut out = PosedRobot::default();
    pose_robot(
        robot,
        model,
        &JointMotions::new(robot, &q(values)),
        &mut out,
    );
    out
}

/// Two straight links about X (0.3 m then 0.2 m) standing on (0, 0, 0.5).
fn two_links() -> Robot {
    testing::straight_robot(
        &[(Pose::translation(0.0, 0.0, 0.5), &[0.3, 0.2])],
        0.02,
        Axis::X,
        0.01,
        1,
    )
}

#[test]
fn forward_kinematics_of_two_links_with_a_right_angle() {
    let robot = two_links();
    let nominal = Model::nominal(&robot);

    let straight = posed(&robot, &nominal, &[0.0, 0.0]);
    assert_capsule(&straight, 0, [0.0, 0.0, 0.5], [0.0, 0.0, 0.8]);
    assert_capsule(&straight, 1, [0.0, 0.0, 0.8], [0.0, 0.0, 1.0]);

    // +90° about X turns z into -y.
    let elbow = posed(&robot, &nominal, &[0.0, FRAC_PI_2]);
    assert_capsule(&elbow, 0, [0.0, 0.0, 0.5], [0.0, 0.0, 0.8]);
    assert_capsule(&elbow, 1, [0.0, 0.0, 0.8], [0.0, -0.2, 0.8]);
    assert!(close(
        &Point::from(elbow.tips[0].translation.vector),
        [0.0, -0.2, 0.8]
    ));
    assert_eq!(elbow.joint_frames.len(), 2);
    assert!(close(
        &Point::from(elbow.joint_frames[1].0.translation.vector),
        [0.0, 0.0, 0.8]
    ));
    assert!((elbow.joint_frames[1].1 - Vector::x()).norm() < 1e-6);
    assert_eq!((elbow.capsules[1].arm, elbow.capsules[1].position), (0, 1));

    let shoulder = posed(&robot, &nominal, &[FRAC_PI_2, 0.0]);
    assert_capsule(&shoulder, 0, [0.0, 0.0, 0.5], [0.0, -0.3, 0.5]);
    assert_capsule(&shoulder, 1, [0.0, -0.3, 0.5], [0.0, -0.5, 0.5]);

    // Joint values travel with their module: module 1 (0.2 m, at π/2) now
    // sits first.
    let swapped = Model::from_slots(&[
        Slot {
            module: 1,
            axis: Axis::X,
        },
        Slot {
            module: 0,
            axis: Axis::X,
        },
    ])
    .unwrap();
    let moved = posed(&robot, &swapped, &[0.0, FRAC_PI_2]);
    assert_capsule(&moved, 0, [0.0, 0.0, 0.5], [0.0, -0.2, 0.5]);
    assert_capsule(&moved, 1, [0.0, -0.2, 0.5], [0.0, -0.5, 0.5]);
    assert_eq!(
        moved.capsules[0].position, 0,
        "chain position, not module index"
    );

    // About Y, +90° turns z into +x.
    let about_y = Model::from_slots(&[
        Slot {
            module: 0,
            axis: Axis::Y,
        },
        Slot {
            module: 1,
            axis: Axis::X,
        },
    ])
    .unwrap();
    let turned = posed(&robot, &about_y, &[FRAC_PI_2, 0.0]);
    assert_capsule(&turned, 0, [0.0, 0.0, 0.5], [0.3, 0.0, 0.5]);
    assert_capsule(&turned, 1, [0.3, 0.0, 0.5], [0.5, 0.0, 0.5]);
    assert!((turned.joint_frames[0].1 - Vector::y()).norm() < 1e-6);

    // Bounding spheres enclose their capsules.
    for posed in [&straight, &elbow, &shoulder, &moved, &turned] {
        for c in &posed.capsules {
            let reach = c.bound.radius - c.capsule.radius + 1e-6;
            assert!((c.capsule.a - c.bound.center).norm() <= reach);
            assert!((c.capsule.b - c.bound.center).norm() <= reach);
        }
    }
}

#[test]
fn prismatic_joints_slide_along_their_axis() {
    let mut modules: Vec<Module> = two_links().modules().to_vec();
    modules[0].joint.kind = JointKind::Prismatic;
    modules[0].joint.axis = Axis::Z;
    let robot = Robot::new(&modules, two_links().arms(), 1).unwrap();
    let out = posed(&robot, &Model::nominal(&robot), &[0.1, FRAC_PI_2]);
    assert_capsule(&out, 0, [0.0, 0.0, 0.6], [0.0, 0.0, 0.9]);
    assert_capsule(&out, 1, [0.0, 0.0, 0.9], [0.0, -0.2, 0.9]);
}

#[test]
fn joint_values_follow_the_module_or_the_chain_position() {
    // Two straight links about X on (0, 0, 0.5), 0.3 m (module 0) then
    // 0.2 m (module 1); a link turned by q about X points along
    // (0, -sin q, cos q). The swapped model puts module 1 first.
    let by_module = two_links();
    assert_eq!(by_module.joint_reading(), JointReading::Module);
    let by_position = two_links().with_joint_reading(JointReading::Position);
    assert_eq!(by_position.joint_reading(), JointReading::Position);
    let mut swapped = Model::nominal(&by_module);
    swapped.slots_mut().swap(0, 1);
    let (first, second) = (swapped.slots()[0], swapped.slots()[1]);
    assert_eq!(
        (
            by_module.joint_index(0, &first),
            by_module.joint_index(1, &second)
        ),
        (1, 0)
    );
    assert_eq!(
        (
            by_position.joint_index(0, &first),
            by_position.joint_index(1, &second)
        ),
        (0, 1)
    );
    let values = [FRAC_PI_2, 0.0];

    // Module: q_0 = π/2 travels with module 0 to position 1. Module 1 stands
    // straight up (q_1 = 0), module 0 then turns to -y.
    let out = posed(&by_module, &swapped, &values);
    assert_capsule(&out, 0, [0.0, 0.0, 0.5], [0.0, 0.0, 0.7]);
    assert_capsule(&out, 1, [0.0, 0.0, 0.7], [0.0, -0.3, 0.7]);

    // Position: q_0 = π/2 stays at position 0 and turns module 1 there to
    // -y; module 0 at position 1 keeps q_1 = 0 and carries straight on.
    let out = posed(&by_position, &swapped, &values);
    assert_capsule(&out, 0, [0.0, 0.0, 0.5], [0.0, -0.2, 0.5]);
    assert_capsule(&out, 1, [0.0, -0.2, 0.5], [0.0, -0.5, 0.5]);
    assert!((out.tips[0].translation.vector - Vector::new(0.0, -0.5, 0.5)).norm() < 1e-5);

    // As built, both readings are one kinematics.
    let nominal = Model::nominal(&by_module);
    for values in [[0.3, -1.1], [FRAC_PI_2, 0.7]] {
        let (a, b) = (
            posed(&by_module, &nominal, &values),
            posed(&by_position, &nominal, &values),
        );
        assert_eq!(a.capsules, b.capsules);
    }

    // On a second arm the index is the global chain position: swapping the
    // modules of arm 1 (positions 2 and 3) leaves q_2 at position 2.
    let arms = [
        (Pose::translation(0.0, 0.0, 0.5), &[0.3, 0.2][..]),
        (Pose::translation(0.0, 1.0, 0.5), &[0.3, 0.2][..]),
    ];
    let two_arms = testing::straight_robot(&arms, 0.02, Axis::X, 0.01, 1);
    let two_arms_by_position = two_arms.clone().with_joint_reading(JointReading::Position);
    let mut swapped = Model::nominal(&two_arms);
    swapped.slots_mut().swap(2, 3);
    let values = [0.0, 0.0, FRAC_PI_2, 0.0];
    let out = posed(&two_arms_by_position, &swapped, &values);
    assert_capsule(&out, 2, [0.0, 1.0, 0.5], [0.0, 0.8, 0.5]);
    assert_capsule(&out, 3, [0.0, 0.8, 0.5], [0.0, 0.5, 0.5]);
    let out = posed(&two_arms, &swapped, &values);
    assert_capsule(&out, 2, [0.0, 1.0, 0.5], [0.0, 1.0, 0.7]);
    assert_capsule(&out, 3, [0.0, 1.0, 0.7], [0.0, 0.7, 0.7]);
}

#[test]
fn twisted_test_modules_and_two_arms() {
    // testing::module: capsule from 0.05 to L - 0.05 along z, the next
    // joint frame L up and turned +90° about x.
    let robot = testing::robot(2, 2);
    let out = posed(&robot, &Model::nominal(&robot), &[0.0; 4]);
    assert_eq!(out.capsules.len(), 4);
    assert_eq!(out.tips.len(), 2);
    assert_capsule(&out, 0, [0.0, 0.0, 0.55], [0.0, 0.0, 0.6]);
    assert_capsule(&out, 1, [0.0, -0.05, 0.65], [0.0, -0.15, 0.65]);
    // The second arm stands 0.6 m along y.
    assert_capsule(&out, 2, [0.0, 0.6, 0.55], [0.0, 0.6, 0.6]);
    assert_capsule(&out, 3, [0.0, 0.55, 0.65], [0.0, 0.45, 0.65]);
    let places: Vec<(u8, u8)> = out.capsules.iter().map(|c| (c.arm, c.position)).collect();
    assert_eq!(places, [(0, 0), (0, 1), (1, 0), (1, 1)]);
    // Joint 1 (about its z, now world -y) spins link 1 about its own axis.
    let spun = posed(&robot, &Model::nominal(&robot), &[0.0, 1.0, 0.0, 0.0]);
    assert_capsule(&spun, 1, [0.0, -0.05, 0.65], [0.0, -0.15, 0.65]);
    // Joint 0 (about world z) swings it.
    let swung = posed(&robot, &Model::nominal(&robot), &[FRAC_PI_2, 0.0, 0.0, 0.0]);
    assert_capsule(&swung, 1, [0.05, 0.0, 0.65], [0.15, 0.0, 0.65]);
}

#[test]
fn joint_vector_helpers() {
    assert!(JointVector::zeros(MAX_MODULES).is_some());
    assert!(JointVector::zeros(MAX_MODULES + 1).is_none());
    assert!(JointVector::from_slice(&[0.0; MAX_MODULES + 1]).is_none());
    let empty = JointVector::zeros(0).unwrap();
    assert!(empty.is_empty() && empty.as_slice().is_empty());

    let a = q(&[3.0, 4.0]);
    assert_eq!(a.len(), 2);
    assert_eq!(a.as_slice(), &[3.0, 4.0]);
    assert_eq!(a.get(1), 4.0);
    assert_eq!(a.get(2), 0.0, "past the end");
    assert_eq!(a.get(usize::MAX), 0.0);
    let origin = JointVector::zeros(2).unwrap();
    assert_eq!(a.distance(&origin), 5.0);
    assert_eq!(origin.distance(&a), 5.0);
    // Over the common length only.
    assert_eq!(a.distance(&q(&[0.0, 0.0, 9.0])), 5.0);

    assert_eq!(origin.lerp(&a, 0.0), origin);
    assert_eq!(origin.lerp(&a, 1.0), a);
    assert_eq!(origin.lerp(&a, 0.5), q(&[1.5, 2.0]));
    assert_eq!(
        a.lerp(&q(&[5.0]), 0.5).as_slice(),
        &[4.0, 4.0],
        "missing values stay"
    );

    assert!(a.is_finite());
    assert!(!q(&[0.0, f32::NAN]).is_finite());
    assert!(!q(&[f32::INFINITY]).is_finite());
    let mut b = a;
    b.as_mut_slice()[0] = -1.0;
    assert_eq!(b.as_mut_slice().len(), 2);
    assert_eq!(b.get(0), -1.0);
    assert_ne!(a, b);
}

#[test]
fn robot_clamps_and_checks_limits() {
    let robot = testing::robot(1, 3); // limits ±2
    assert_eq!(robot.clamp(&q(&[3.0, -3.0, 1.0])), q(&[2.0, -2.0, 1.0]));
    assert_eq!(
        robot.clamp(&q(&[f32::NAN, 0.5, 0.5])),
        q(&[-2.0, 0.5, 0.5]),
        "NaN to the lower limit"
    );
    assert_eq!(
        robot.clamp(&q(&[1.0])),
        q(&[1.0, -2.0, -2.0]),
        "missing values: lower limit"
    );
    assert_eq!(
        robot.clamp(&q(&[1.0, 1.0, 1.0, 1.0])),
        q(&[1.0; 3]),
        "extra values dropped"
    );
    assert!(robot.within_limits(&q(&[2.0, -2.0, 0.0])));
    assert!(!robot.within_limits(&q(&[2.01, 0.0, 0.0])));
    assert!(!robot.within_limits(&q(&[0.0, 0.0])));
    assert!(!robot.within_limits(&q(&[0.0, f32::NAN, 0.0])));
    assert!(robot.within_limits(&robot.clamp(&q(&[f32::INFINITY, f32::NEG_INFINITY]))));
}

#[test]
fn robot_new_validates_the_description() {
    let modules: Vec<Module> = testing::robot(1, 3).modules().to_vec();
    let arm = |first, len| Arm {
        mount: Pose::identity(),
        first,
        len,
    };
    assert!(Robot::new(&modules, &[arm(0, 3)], 1).is_ok());
    assert!(Robot::new(&modules, &[arm(0, 1), arm(1, 2)], 1).is_ok());
    for arms in [
        &[arm(0, 2)][..],
        &[arm(1, 2)],
        &[arm(0, 1), arm(2, 1)],
        &[arm(0, 0), arm(0, 3)],
        &[],
    ] {
        assert_eq!(
            Robot::new(&modules, arms, 1),
            Err(RobotError::ArmsDoNotCoverModules),
            "{arms:?}"
        );
    }
    let one_each: Vec<Module> = (0..MAX_ARMS + 1).map(|_| modules[0].clone()).collect();
    let arms: Vec<Arm> = (0..=MAX_ARMS as u8).map(|a| arm(a, 1)).collect();
    assert!(Robot::new(&one_each[..MAX_ARMS], &arms[..MAX_ARMS], 1).is_ok());
    assert_eq!(
        Robot::new(&one_each, &arms, 1),
        Err(RobotError::TooManyArms)
    );
    let many: Vec<Module> = (0..MAX_MODULES + 1).map(|_| modules[0].clone()).collect();
    assert_eq!(
        Robot::new(&many, &[arm(0, MAX_MODULES as u8 + 1)], 1),
        Err(RobotError::TooManyModules)
    );
    let mut bad = modules.clone();
    bad[2].joint.lower = 3.0;
    assert_eq!(
        Robot::new(&bad, &[arm(0, 3)], 1),
        Err(RobotError::BadJoint { module: 2 })
    );
    let mut bad = modules.clone();
    bad[1].joint.accuracy = f32::NAN;
    assert_eq!(
        Robot::new(&bad, &[arm(0, 3)], 1),
        Err(RobotError::BadJoint { module: 1 })
    );
    let mut bad = modules;
    bad[0].joint.max_velocity = -1.0;
    assert_eq!(
        Robot::new(&bad, &[arm(0, 3)], 1),
        Err(RobotError::BadJoint { module: 0 })
    );
}

#[test]
fn models_and_axes() {
    let robot = testing::robot(1, 3);
    let nominal = Model::nominal(&robot);
    assert_eq!(nominal.len(), 3);
    assert_eq!(
        nominal.slot(2),
        Some(Slot {
            module: 2,
            axis: Axis::Z
        })
    );
    assert_eq!(nominal.slot(3), None);
    let mut model = nominal;
    model.slots_mut()[0].axis = Axis::X;
    model.slots_mut().swap(1, 2);
    assert_eq!(std::format!("{model}"), "[0x 2z 1z]");
    assert_eq!(Model::from_slots(model.slots()), Some(model));
    assert!(
        Model::from_slots(
            &[Slot {
                module: 0,
                axis: Axis::Z
            }; MAX_MODULES + 1]
        )
        .is_none()
    );
    for (i, axis) in Axis::ALL.iter().enumerate() {
        assert_eq!(Axis::from_index(i), Some(*axis));
        assert_eq!(axis.index(), i);
    }
    assert_eq!(Axis::from_index(3), None);
    let joint = robot.modules()[0].joint;
    assert_eq!(joint.clamp(f32::NAN), joint.lower);
    assert_eq!(joint.clamp(9.0), joint.upper);
}

#[test]
fn motions_of_some_joints_are_those_of_all_and_the_rest_at_rest() {
    let robot = testing::baxter_like();
    let values: Vec<f32> = (0..robot.module_count())
        .map(|i| 0.3 * i as f32 - 1.0)
        .collect();
    let q = q(&values);
    let all = JointMotions::new(&robot, &q);
    let some = JointMotions::of_joints(&robot, &q, 0b1010_0110);
    for joint in 0..robot.module_count() {
        for axis in Axis::ALL {
            let motion = some.motion(joint, axis);
            if 0b1010_0110u32 >> joint & 1 == 1 {
                assert_eq!(motion, all.motion(joint, axis), "joint {joint}");
            } else {
                assert_eq!(motion, Pose::identity(), "joint {joint}");
            }
        }
    }
}

#[test]
fn a_module_is_axial_when_it_moves_about_its_link_axis_and_passes_it_on() {
    let module = |kind, axis, to_next| Module {
        joint: Joint {
            kind,
            axis,
            lower: -1.0,
            upper: 1.0,
            max_velocity: 1.0,
            accuracy: 0.001,
        },
        link: Link {
            to_next,
            capsules: heapless::Vec::new(),
        },
    };
    // A link 0.2 m long, then turned by `rotation` (axis times angle).
    let next = |x, rotation| Pose::new(Vector::new(x, 0.0, 0.2), rotation);
    let along_z = next(0.0, Vector::zeros());
    let twisted = next(0.0, Vector::new(0.0, 0.0, 1.5));
    assert!(module(JointKind::Revolute, Axis::Z, along_z).is_axial());
    assert!(module(JointKind::Prismatic, Axis::Z, along_z).is_axial());
    // A twist about the link axis keeps it.
    assert!(module(JointKind::Revolute, Axis::Z, twisted).is_axial());
    assert!(!module(JointKind::Revolute, Axis::Y, along_z).is_axial());
    // The same module as the axes space may turn it: about z only.
    let pitch = module(JointKind::Revolute, Axis::Y, along_z);
    assert!(pitch.is_axial_about(Axis::Z) && !pitch.is_axial_about(Axis::X));
    let offset = next(0.03, Vector::zeros());
    assert!(!module(JointKind::Revolute, Axis::Z, offset).is_axial());
    let pitched = next(0.0, Vector::new(0.3, 0.0, 0.0));
    assert!(!module(JointKind::Revolute, Axis::Z, pitched).is_axial());
    let flipped = next(0.0, Vector::new(core::f32::consts::PI, 0.0, 0.0));
    assert!(!module(JointKind::Revolute, Axis::Z, flipped).is_axial());
}
