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

/// An upright arm of four straight modules (0.15, 0.2, 0.25 and 0.3 m,
/// radius 0.04, joints about X, Y, X, Y, limits ±2 rad, Δq = 0.01) standing
/// on (0, 0, 0.2). Unlike [`robot`], whose links fold back toward its base,
/// it reaches out: with [`arm4_world`] about 8 % of joint vectors within
/// ±0.5 rad of zero touch something, for each of the 24 orders.
pub fn arm4() -> Robot {
    let modules: std::vec::Vec<Module> = [0.15, 0.2, 0.25, 0.3]
        .iter()
        .zip([Axis::X, Axis::Y, Axis::X, Axis::Y])
        .map(|(&length, axis)| {
            let mut module = straight_module(length, 0.04, axis, 0.01);
            module.joint.lower = -2.0;
            module.joint.upper = 2.0;
            module
        })
        .collect();
    let arm = Arm {
        mount: Pose::translation(0.0, 0.0, 0.2),
        first: 0,
        len: 4,
    };
    Robot::new(&modules, &[arm], 1).unwrap()
}

/// A floor and two walls, at x = 0.45 and y = -0.45, around [`arm4`]; every
/// order is free at q = 0.
pub fn arm4_world() -> World {
    World::new(&[
        Shape::HalfSpace(HalfSpace::new(Vector::z(), 0.0).unwrap()),
        Shape::HalfSpace(HalfSpace::new(-Vector::x(), -0.45).unwrap()),
        Shape::HalfSpace(HalfSpace::new(Vector::y(), -0.45).unwrap()),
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
