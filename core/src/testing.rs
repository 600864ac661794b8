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
