//! Small robots and worlds for the unit tests.
#![allow(
    clippy::unwrap_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::expect_used
)]

use crate::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Vector};
use crate::kinematics::{Arm, Axis, Joint, JointKind, Link, Module, Robot};
use crate::world::{Shape, World};

/// A planar-ish arm of `n` modules, each a 0.3 m link along its z axis,
/// joints about z, the next joint frame rotated by 90° about x.
pub fn module(length: f32) -> Module {
    let capsule = Capsule::new(
        Point::new(0.0, 0.0, 0.05),
        Point::new(0.0, 0.0, length - 0.05),
        0.04,
    );
    Module {
        joint: Joint {
            kind: JointKind::Revolute,
            axis: Axis::Z,
            lower: -2.0,
            upper: 2.0,
            max_velocity: 1.0,
            accuracy: 0.01,
        },
        link: Link {
            to_next: Pose::new(
                Vector::new(0.0, 0.0, length),
                Vector::new(core::f32::consts::FRAC_PI_2, 0.0, 0.0),
            ),
            capsules: heapless::Vec::from_slice(&[capsule]).unwrap(),
        },
    }
}

/// `arms` arms of `n` modules of different lengths, mounted 0.6 m apart.
pub fn robot(arms: usize, n: usize) -> Robot {
    let mut modules = std::vec::Vec::new();
    let mut mounts = std::vec::Vec::new();
    for a in 0..arms {
        for i in 0..n {
            modules.push(module(0.15 + 0.05 * i as f32));
        }
        mounts.push(Arm {
            mount: Pose::translation(0.0, 0.6 * a as f32, 0.5),
            first: (a * n) as u8,
            len: n as u8,
        });
    }
    Robot::new(&modules, &mounts, 1).unwrap()
}

/// A floor at z = 0 and a block in front.
pub fn world() -> World {
    World::new(&[
        Shape::HalfSpace(HalfSpace::new(Vector::z(), 0.0).unwrap()),
        Shape::Cuboid(Cuboid::from_corners(
            Point::new(0.5, -1.0, 0.0),
            Point::new(1.0, 1.0, 0.3),
        )),
    ])
    .unwrap()
}

/// [`robot`] with every encoder accuracy set to `accuracy`.
pub fn robot_with_accuracy(arms: usize, n: usize, accuracy: f32) -> Robot {
    let base = robot(arms, n);
    let modules: std::vec::Vec<Module> = base
        .modules()
        .iter()
        .map(|m| {
            let mut m = m.clone();
            m.joint.accuracy = accuracy;
            m
        })
        .collect();
    Robot::new(&modules, base.arms(), base.neighbour_skip()).unwrap()
}

/// A straight module for hand-checked geometry: the joint turns about `axis`
/// at the link's base, one capsule of `radius` runs from the joint to the
/// next joint `length` further along z, and the next joint frame is a pure
/// translation (no twist). Limits ±3 rad, accuracy `accuracy`.
pub fn straight_module(length: f32, radius: f32, axis: Axis, accuracy: f32) -> Module {
    let capsule = Capsule::new(Point::origin(), Point::new(0.0, 0.0, length), radius);
    Module {
        joint: Joint {
            kind: JointKind::Revolute,
            axis,
            lower: -3.0,
            upper: 3.0,
            max_velocity: 1.0,
            accuracy,
        },
        link: Link {
            to_next: Pose::translation(0.0, 0.0, length),
            capsules: heapless::Vec::from_slice(&[capsule]).unwrap(),
        },
    }
}

/// One arm per `(mount, module lengths)` of [`straight_module`]s about `axis`.
pub fn straight_robot(
    arms: &[(Pose, &[f32])],
    radius: f32,
    axis: Axis,
    accuracy: f32,
    neighbour_skip: u8,
) -> Robot {
    let mut modules = std::vec::Vec::new();
    let mut mounts = std::vec::Vec::new();
    for (mount, lengths) in arms {
        mounts.push(Arm {
            mount: *mount,
            first: modules.len() as u8,
            len: lengths.len() as u8,
        });
        for &length in *lengths {
            modules.push(straight_module(length, radius, axis, accuracy));
        }
    }
    Robot::new(&modules, &mounts, neighbour_skip).unwrap()
}

/// A joint vector from values.
pub fn q(values: &[f32]) -> crate::kinematics::JointVector {
    crate::kinematics::JointVector::from_slice(values).unwrap()
}
