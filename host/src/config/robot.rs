//! The robot-and-world file: arms, modules, obstacles, start.

use super::ConfigError;
use super::source::{Source, parse_toml};
use bodyschema_core::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Sphere, Vector};
use bodyschema_core::kinematics::{Arm, Axis, Joint, JointKind, JointVector, Link, Module, Robot};
use bodyschema_core::world::{Shape, World};
use nalgebra::{Translation3, UnitQuaternion};
use serde::Deserialize;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    neighbour_skip: u8,
    start: Vec<f32>,
    #[serde(default)]
    defaults: Defaults,
    arm: Vec<ArmEntry>,
    #[serde(default)]
    obstacle: Vec<ObstacleEntry>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct Defaults {
    accuracy: Option<f32>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ArmEntry {
    name: String,
    mount: PoseEntry,
    module: Vec<ModuleEntry>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct PoseEntry {
    xyz: [f32; 3],
    /// Roll, pitch, yaw (URDF: fixed axes x, y, z).
    #[serde(default)]
    rpy: [f32; 3],
}

impl PoseEntry {
    fn pose(&self) -> Pose {
        let [x, y, z] = self.xyz;
        let [r, p, w] = self.rpy;
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, p, w),
        )
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ModuleEntry {
    name: String,
    joint: JointEntry,
    next: PoseEntry,
    capsules: Vec<CapsuleEntry>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    kind: KindName,
    axis: AxisName,
    lower: f32,
    upper: f32,
    velocity: f32,
    #[serde(default)]
    accuracy: Option<f32>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum KindName {
    Revolute,
    Prismatic,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum AxisName {
    X,
    Y,
    Z,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct CapsuleEntry {
    a: [f32; 3],
    b: [f32; 3],
    radius: f32,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ObstacleEntry {
    name: String,
    #[serde(rename = "box")]
    cuboid: Option<BoxEntry>,
    sphere: Option<SphereEntry>,
    half_space: Option<HalfSpaceEntry>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct BoxEntry {
    min: [f32; 3],
    max: [f32; 3],
    /// Rotation about the box centre; omitted: axis-aligned.
    #[serde(default)]
    rpy: [f32; 3],
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct SphereEntry {
    center: [f32; 3],
    radius: f32,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct HalfSpaceEntry {
    /// Points out of the solid, into free space.
    normal: [f32; 3],
    offset: f32,
}

// ---------------------------------------------------------------- result

/// The robot, its world and the names of their parts.
#[derive(Debug, Clone)]
pub struct RobotSetup {
    pub robot: Robot,
    pub world: World,
    pub start: JointVector,
    pub module_names: Vec<String>,
    pub arm_names: Vec<String>,
    pub obstacle_names: Vec<String>,
}

fn vector(v: [f32; 3]) -> Vector {
    Vector::new(v[0], v[1], v[2])
}

fn point(v: [f32; 3]) -> Point {
    Point::new(v[0], v[1], v[2])
}

/// Loads a robot-and-world file.
pub fn load_robot_file(spec: &str) -> Result<RobotSetup, ConfigError> {
    load_robot(&Source::parse(spec))
}

pub(super) fn load_robot(source: &Source) -> Result<RobotSetup, ConfigError> {
    let file: RobotFile = parse_toml(source)?;
    let error = |key: String, message: String| ConfigError {
        file: source.name(),
        line: None,
        key,
        message,
    };
    let mut modules = Vec::new();
    let mut module_names = Vec::new();
    let mut arms = Vec::new();
    for (a, arm) in file.arm.iter().enumerate() {
        let first = modules.len();
        for (m, entry) in arm.module.iter().enumerate() {
            let key = |field: &str| format!("arm[{a}].module[{m}].{field}");
            let j = &entry.joint;
            let accuracy = j.accuracy.or(file.defaults.accuracy).ok_or_else(|| {
                error(
                    key("joint.accuracy"),
                    "expected an encoder accuracy here or in [defaults]".into(),
                )
            })?;
            let capsules = entry
                .capsules
                .iter()
                .map(|c| Capsule::new(point(c.a), point(c.b), c.radius))
                .collect::<Vec<_>>();
            if capsules
                .iter()
                .any(|c| !(c.radius.is_finite() && c.radius >= 0.0))
            {
                return Err(error(key("capsules"), "expected radii >= 0".into()));
            }
            let capsules = heapless::Vec::from_slice(&capsules).map_err(|_| {
                error(
                    key("capsules"),
                    format!(
                        "at most {} capsules per module",
                        bodyschema_core::capacity::MAX_LINK_CAPSULES
                    ),
                )
            })?;
            modules.push(Module {
                joint: Joint {
                    kind: match j.kind {
                        KindName::Revolute => JointKind::Revolute,
                        KindName::Prismatic => JointKind::Prismatic,
                    },
                    axis: match j.axis {
                        AxisName::X => Axis::X,
                        AxisName::Y => Axis::Y,
                        AxisName::Z => Axis::Z,
                    },
                    lower: j.lower,
                    upper: j.upper,
                    max_velocity: j.velocity,
                    accuracy,
                },
                link: Link {
                    to_next: entry.next.pose(),
                    capsules,
                },
            });
            module_names.push(entry.name.clone());
        }
        let len = modules.len() - first;
        arms.push(Arm {
            mount: arm.mount.pose(),
            first: first as u8,
            len: len.min(255) as u8,
        });
    }
    let robot = Robot::new(&modules, &arms, file.neighbour_skip).map_err(|e| {
        let key = match e {
            bodyschema_core::kinematics::RobotError::BadJoint { module } => {
                let (a, m) = locate(&file.arm, module);
                format!("arm[{a}].module[{m}].joint")
            }
            _ => "arm".into(),
        };
        error(key, e.to_string())
    })?;
    let start = JointVector::from_slice(&file.start)
        .filter(|s| s.len() == robot.module_count())
        .ok_or_else(|| {
            error(
                "start".into(),
                format!("expected {} values, one per module", robot.module_count()),
            )
        })?;
    if !robot.within_limits(&start) {
        return Err(error(
            "start".into(),
            "expected every value within its joint's limits".into(),
        ));
    }
    let mut shapes = Vec::new();
    let mut obstacle_names = Vec::new();
    for (i, o) in file.obstacle.iter().enumerate() {
        let key = format!("obstacle[{i}]");
        let shape = match (&o.cuboid, &o.sphere, &o.half_space) {
            (Some(b), None, None) => {
                let (lo, hi) = (vector(b.min), vector(b.max));
                if lo.iter().zip(hi.iter()).any(|(l, h)| l > h) {
                    return Err(error(
                        key + ".box",
                        "expected min <= max on every axis".into(),
                    ));
                }
                let center = (lo + hi) * 0.5;
                let [r, p, y] = b.rpy;
                let pose = Pose::from_parts(
                    Translation3::from(center),
                    UnitQuaternion::from_euler_angles(r, p, y),
                );
                Shape::Cuboid(Cuboid::new(pose, (hi - lo) * 0.5))
            }
            (None, Some(s), None) => {
                if !(s.radius.is_finite() && s.radius >= 0.0) {
                    return Err(error(
                        key + ".sphere.radius",
                        "expected a radius >= 0".into(),
                    ));
                }
                Shape::Sphere(Sphere::new(point(s.center), s.radius))
            }
            (None, None, Some(h)) => {
                Shape::HalfSpace(HalfSpace::new(vector(h.normal), h.offset).ok_or_else(|| {
                    error(
                        key.clone() + ".half_space.normal",
                        "expected a non-zero normal".into(),
                    )
                })?)
            }
            _ => {
                return Err(error(
                    key,
                    "expected exactly one of `box`, `sphere`, `half_space`".into(),
                ));
            }
        };
        shapes.push(shape);
        obstacle_names.push(o.name.clone());
    }
    let world = World::new(&shapes).ok_or_else(|| {
        error(
            "obstacle".into(),
            format!(
                "at most {} obstacles",
                bodyschema_core::capacity::MAX_OBSTACLES
            ),
        )
    })?;
    Ok(RobotSetup {
        robot,
        world,
        start,
        module_names,
        arm_names: file.arm.iter().map(|a| a.name.clone()).collect(),
        obstacle_names,
    })
}

/// (arm, module-in-arm) of a module index.
fn locate(arms: &[ArmEntry], mut module: usize) -> (usize, usize) {
    for (a, arm) in arms.iter().enumerate() {
        if module < arm.module.len() {
            return (a, module);
        }
        module -= arm.module.len();
    }
    (arms.len(), module)
}
