//! Small robots and worlds for the unit tests.

use crate::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Vector};
use crate::kinematics::{Arm, Axis, Joint, JointKind, Link, Module, PosedCapsule, Robot};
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

/// One Baxter-like module: a revolute joint about z with limits
/// `(lower, upper)`, the next joint frame at `next` turned by roll, pitch,
/// yaw `rpy`, and capsules `(a, b, radius)` in the link frame.
fn twisted_module(
    (lower, upper): (f32, f32),
    next: [f32; 3],
    rpy: [f32; 3],
    capsules: &[([f32; 3], [f32; 3], f32)],
) -> Module {
    let [x, y, z] = next;
    let [roll, pitch, yaw] = rpy;
    Module {
        joint: Joint {
            kind: JointKind::Revolute,
            axis: Axis::Z,
            lower,
            upper,
            max_velocity: 1.5,
            accuracy: 0.0087,
        },
        link: Link {
            to_next: Pose::from_parts(
                nalgebra::Translation3::new(x, y, z),
                nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            ),
            capsules: capsules
                .iter()
                .map(|&(a, b, r)| Capsule::new(Point::from(a), Point::from(b), r))
                .collect(),
        },
    }
}

/// Two arms of seven twisted modules, after Baxter's (configs/baxter.toml:
/// the URDF's joint frames and limits, the mesh-enclosing capsules),
/// mounted 0.52 m apart and turned 45° outward, neighbour skip 2. Start at
/// [`baxter_like_start`].
pub fn baxter_like() -> Robot {
    use core::f32::consts::FRAC_PI_2 as R;
    let arm = || {
        [
            twisted_module(
                (-1.70168, 1.70168),
                [0.069, 0.0, 0.27035],
                [-R, 0.0, 0.0],
                &[
                    ([0.0, 0.0, 0.096], [0.0, 0.0, 0.262], 0.098),
                    ([0.05, -0.126, 0.127], [0.05, 0.126, 0.127], 0.02),
                ],
            ),
            twisted_module(
                (-2.147, 1.047),
                [0.102, 0.0, 0.0],
                [R, 0.0, R],
                &[([0.0, 0.0, -0.094], [0.0, 0.0, 0.094], 0.114)],
            ),
            twisted_module(
                (-3.05418, 3.05418),
                [0.069, 0.0, 0.26242],
                [-R, -R, 0.0],
                &[([0.0, 0.0, 0.053], [0.0, 0.0, 0.259], 0.096)],
            ),
            twisted_module(
                (-0.05, 2.618),
                [0.10359, 0.0, 0.0],
                [R, 0.0, R],
                &[([0.0, 0.0, -0.066], [0.0, 0.0, 0.066], 0.072)],
            ),
            twisted_module(
                (-3.059, 3.059),
                [0.01, 0.0, 0.2707],
                [-R, -R, 0.0],
                &[([0.0, 0.0, -0.003], [0.0, 0.0, 0.147], 0.086)],
            ),
            twisted_module(
                (-R, 2.094),
                [0.115975, 0.0, 0.0],
                [R, 0.0, R],
                &[([0.0, 0.0, -0.054], [0.0, 0.0, 0.051], 0.063)],
            ),
            twisted_module(
                (-3.059, 3.059),
                [0.0, 0.0, 0.27125],
                [0.0, 0.0, 0.0],
                &[
                    ([0.0, 0.0, -0.037], [0.0, 0.0, 0.086], 0.076),
                    ([0.0, 0.0, 0.13355], [0.0, 0.0, 0.23555], 0.055),
                ],
            ),
        ]
    };
    let mut modules = std::vec::Vec::new();
    modules.extend(arm());
    modules.extend(arm());
    let mount = |side: f32| Arm {
        mount: Pose::new(
            Vector::new(0.064027, 0.259027 * side, 0.129626),
            Vector::new(0.0, 0.0, core::f32::consts::FRAC_PI_4 * side),
        ),
        first: if side > 0.0 { 0 } else { 7 },
        len: 7,
    };
    Robot::new(&modules, &[mount(1.0), mount(-1.0)], 2).unwrap()
}

/// Baxter's "neutral" pose, arms raised in front: free for every order.
pub fn baxter_like_start() -> crate::kinematics::JointVector {
    let arm = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0];
    let mut values = std::vec::Vec::new();
    values.extend(arm);
    values.extend(arm);
    q(&values)
}

/// Baxter's torso, head and pedestal, the floor, a table in front and a
/// wall on its right.
pub fn baxter_like_world() -> World {
    let cuboid = |min: [f32; 3], max: [f32; 3]| {
        Shape::Cuboid(Cuboid::from_corners(Point::from(min), Point::from(max)))
    };
    World::new(&[
        cuboid([-0.218, -0.10, -0.0615], [0.123, 0.10, 0.60]),
        Shape::Sphere(crate::geometry::Sphere::new(
            Point::new(0.04, 0.0, 0.75),
            0.22,
        )),
        cuboid([-0.162, -0.162, -0.65], [0.162, 0.162, -0.0615]),
        cuboid([-0.502, -0.416, -0.924], [0.417, 0.416, -0.65]),
        Shape::HalfSpace(HalfSpace::new(Vector::z(), -0.924).unwrap()),
        cuboid([0.55, -0.80, -0.924], [1.45, 0.80, -0.155]),
        Shape::HalfSpace(HalfSpace::new(Vector::y(), -1.10).unwrap()),
    ])
    .unwrap()
}

/// `parents` random models of `space`, each followed by `children`
/// mutations of it or of its previous child: models that share arms and
/// prefixes the way an evolved population does.
pub fn families(
    space: &dyn crate::space::ModelSpace,
    rng: &mut dyn rand_core::Rng,
    parents: usize,
    children: usize,
) -> std::vec::Vec<crate::kinematics::Model> {
    let mut models = std::vec::Vec::new();
    for _ in 0..parents {
        let parent = space.random(rng);
        models.push(parent);
        let mut last = parent;
        for _ in 0..children {
            let from = if crate::random::chance(rng, 0.5) {
                parent
            } else {
                last
            };
            last = space.mutate(&from, rng);
            models.push(last);
        }
    }
    models
}

/// A capsule from `a` to `b` of `radius`, posed as a link of arm 0.
pub fn posed_capsule(a: [f32; 3], b: [f32; 3], radius: f32) -> PosedCapsule {
    let capsule = Capsule {
        a: Point::new(a[0], a[1], a[2]),
        b: Point::new(b[0], b[1], b[2]),
        radius,
    };
    PosedCapsule {
        bound: capsule.bounding_sphere(),
        capsule,
        arm: 0,
        position: 0,
    }
}
