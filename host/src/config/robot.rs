//! The robot-and-world file: arms, modules, obstacles, start.

use super::ConfigError;
use super::source::{Parsed, Source, parse_toml};
use bodyschema_core::geometry::{Capsule, Cuboid, HalfSpace, Point, Pose, Sphere, Vector};
use bodyschema_core::kinematics::{Arm, Axis, Joint, JointKind, JointVector, Link, Module, Robot};
use bodyschema_core::world::{Shape, World};
use nalgebra::{Translation3, UnitQuaternion};
use serde::Deserialize;

/// Coordinates (m) and lengths must be finite and at most this large: a
/// robot's parts lie within a kilometre of its base.
const MAX_LENGTH: f32 = 1000.0;
/// Angles (rad) of a pose must be within ±2π.
const MAX_ANGLE: f32 = core::f32::consts::TAU;
/// Joint velocity limits (rad/s or m/s) must be at most this.
const MAX_VELOCITY: f32 = 1000.0;
/// Encoder accuracies (rad or m) must be at most this.
const MAX_ACCURACY: f32 = 1.0;

/// Exactly three numbers: `[x, y, z]` or `[roll, pitch, yaw]`.
#[derive(Deserialize, Debug, Clone, Copy, Default)]
#[serde(try_from = "Vec<f32>")]
struct Triple([f32; 3]);

impl TryFrom<Vec<f32>> for Triple {
    type Error = String;

    fn try_from(values: Vec<f32>) -> Result<Self, String> {
        <[f32; 3]>::try_from(values.as_slice())
            .map(Triple)
            .map_err(|_| format!("expected 3 values, found {}", values.len()))
    }
}

/// `Ok` if every value is finite and at most `bound` in magnitude.
fn check_values(values: &[f32], bound: f32, unit: &str) -> Result<(), String> {
    match values.iter().find(|v| !(v.is_finite() && v.abs() <= bound)) {
        Some(bad) => Err(format!(
            "expected finite values of at most {bound}{unit} in magnitude, found {bad}"
        )),
        None => Ok(()),
    }
}

/// `Ok` if `value` is finite and in `[low, high]`.
fn check_range(value: f32, low: f32, high: f32, what: &str) -> Result<(), String> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(format!("expected {what} in [{low}, {high}], found {value}"))
    }
}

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
    xyz: Triple,
    /// Roll, pitch, yaw (URDF: fixed axes x, y, z).
    #[serde(default)]
    rpy: Triple,
}

impl PoseEntry {
    /// On error: the field (`xyz` or `rpy`) and what was wrong.
    fn check(&self) -> Result<(), (&'static str, String)> {
        check_values(&self.xyz.0, MAX_LENGTH, " m").map_err(|m| ("xyz", m))?;
        check_values(&self.rpy.0, MAX_ANGLE, " rad").map_err(|m| ("rpy", m))
    }

    fn pose(&self) -> Pose {
        let [x, y, z] = self.xyz.0;
        let [r, p, w] = self.rpy.0;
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
    a: Triple,
    b: Triple,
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
    min: Triple,
    max: Triple,
    /// Rotation about the box centre; omitted: axis-aligned.
    #[serde(default)]
    rpy: Triple,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct SphereEntry {
    center: Triple,
    radius: f32,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct HalfSpaceEntry {
    /// Points out of the solid, into free space.
    normal: Triple,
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

fn vector(v: Triple) -> Vector {
    let [x, y, z] = v.0;
    Vector::new(x, y, z)
}

fn point(v: Triple) -> Point {
    let [x, y, z] = v.0;
    Point::new(x, y, z)
}

/// The first name that appears twice, with its two indices.
fn duplicate<'a>(names: impl Iterator<Item = &'a str>) -> Option<(usize, usize, &'a str)> {
    let names: Vec<&str> = names.collect();
    names.iter().enumerate().find_map(|(j, name)| {
        names
            .iter()
            .take(j)
            .position(|other| other == name)
            .map(|i| (i, j, *name))
    })
}

pub(super) fn load_robot(source: &Source) -> Result<RobotSetup, ConfigError> {
    let parsed: Parsed<RobotFile> = parse_toml(source)?;
    let file = &parsed.value;
    let error = |key: String, message: String| parsed.error(key, message);
    if let Some(accuracy) = file.defaults.accuracy {
        check_range(accuracy, 0.0, MAX_ACCURACY, "an encoder accuracy")
            .map_err(|m| error("defaults.accuracy".into(), m))?;
    }
    if let Some((i, j, name)) = duplicate(file.arm.iter().map(|a| a.name.as_str())) {
        return Err(error(
            format!("arm[{j}].name"),
            format!("arm name `{name}` is already the name of arm[{i}]; names must be distinct"),
        ));
    }
    let all_modules = file
        .arm
        .iter()
        .enumerate()
        .flat_map(|(a, arm)| arm.module.iter().enumerate().map(move |(m, e)| (a, m, e)));
    if let Some((i, j, name)) = duplicate(all_modules.clone().map(|(_, _, e)| e.name.as_str())) {
        let at = |k: usize| {
            all_modules
                .clone()
                .nth(k)
                .map(|(a, m, _)| format!("arm[{a}].module[{m}]"))
                .unwrap_or_default()
        };
        return Err(error(
            format!("{}.name", at(j)),
            format!(
                "module name `{name}` is already the name of {}; names must be distinct",
                at(i)
            ),
        ));
    }
    let mut modules = Vec::new();
    let mut module_names = Vec::new();
    let mut arms = Vec::new();
    for (a, arm) in file.arm.iter().enumerate() {
        arm.mount
            .check()
            .map_err(|(field, m)| error(format!("arm[{a}].mount.{field}"), m))?;
        let first = modules.len();
        for (m, entry) in arm.module.iter().enumerate() {
            let key = |field: &str| format!("arm[{a}].module[{m}].{field}");
            let j = &entry.joint;
            let accuracy = match (j.accuracy, file.defaults.accuracy) {
                (Some(accuracy), _) => {
                    check_range(accuracy, 0.0, MAX_ACCURACY, "an encoder accuracy")
                        .map_err(|m| error(key("joint.accuracy"), m))?;
                    accuracy
                }
                (None, Some(accuracy)) => accuracy,
                (None, None) => {
                    return Err(error(
                        key("joint.accuracy"),
                        "expected an encoder accuracy here or in [defaults]".into(),
                    ));
                }
            };
            for (field, value) in [("joint.lower", j.lower), ("joint.upper", j.upper)] {
                check_values(&[value], MAX_LENGTH, " rad or m")
                    .map_err(|m| error(key(field), m))?;
            }
            if j.lower > j.upper {
                return Err(error(
                    key("joint.upper"),
                    format!("expected upper >= lower ({}), found {}", j.lower, j.upper),
                ));
            }
            if !(j.velocity.is_finite() && j.velocity > 0.0 && j.velocity <= MAX_VELOCITY) {
                return Err(error(
                    key("joint.velocity"),
                    format!(
                        "expected a velocity limit in (0, {MAX_VELOCITY}], found {}",
                        j.velocity
                    ),
                ));
            }
            entry
                .next
                .check()
                .map_err(|(field, m)| error(key(&format!("next.{field}")), m))?;
            for (c, capsule) in entry.capsules.iter().enumerate() {
                let field = |f: &str| key(&format!("capsules[{c}].{f}"));
                check_values(&capsule.a.0, MAX_LENGTH, " m").map_err(|m| error(field("a"), m))?;
                check_values(&capsule.b.0, MAX_LENGTH, " m").map_err(|m| error(field("b"), m))?;
                check_range(capsule.radius, 0.0, MAX_LENGTH, "a radius")
                    .map_err(|m| error(field("radius"), m))?;
            }
            let capsules = entry
                .capsules
                .iter()
                .map(|c| Capsule::new(point(c.a), point(c.b), c.radius))
                .collect::<Vec<_>>();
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
                format!(
                    "expected {} values, one per module, found {}",
                    robot.module_count(),
                    file.start.len()
                ),
            )
        })?;
    if let Some((i, value)) = robot
        .modules()
        .iter()
        .zip(start.as_slice())
        .enumerate()
        .find(|(_, (module, q))| {
            !(q.is_finite() && (module.joint.lower..=module.joint.upper).contains(*q))
        })
        .map(|(i, (_, q))| (i, *q))
    {
        let name = module_names.get(i).map_or("", String::as_str);
        return Err(error(
            "start".into(),
            format!(
                "expected every value within its joint's limits; value {} ({value}, module `{name}`) is outside",
                i + 1
            ),
        ));
    }
    if let Some((i, j, name)) = duplicate(file.obstacle.iter().map(|o| o.name.as_str())) {
        return Err(error(
            format!("obstacle[{j}].name"),
            format!(
                "obstacle name `{name}` is already the name of obstacle[{i}]; names must be distinct"
            ),
        ));
    }
    let mut shapes = Vec::new();
    let mut obstacle_names = Vec::new();
    for (i, o) in file.obstacle.iter().enumerate() {
        let key = |field: &str| format!("obstacle[{i}].{field}");
        let shape = match (&o.cuboid, &o.sphere, &o.half_space) {
            (Some(b), None, None) => {
                check_values(&b.min.0, MAX_LENGTH, " m").map_err(|m| error(key("box.min"), m))?;
                check_values(&b.max.0, MAX_LENGTH, " m").map_err(|m| error(key("box.max"), m))?;
                check_values(&b.rpy.0, MAX_ANGLE, " rad").map_err(|m| error(key("box.rpy"), m))?;
                let (lo, hi) = (vector(b.min), vector(b.max));
                if lo.iter().zip(hi.iter()).any(|(l, h)| l > h) {
                    return Err(error(
                        key("box"),
                        "expected min <= max on every axis".into(),
                    ));
                }
                let center = (lo + hi) * 0.5;
                let [r, p, y] = b.rpy.0;
                let pose = Pose::from_parts(
                    Translation3::from(center),
                    UnitQuaternion::from_euler_angles(r, p, y),
                );
                Shape::Cuboid(Cuboid::new(pose, (hi - lo) * 0.5))
            }
            (None, Some(s), None) => {
                check_values(&s.center.0, MAX_LENGTH, " m")
                    .map_err(|m| error(key("sphere.center"), m))?;
                check_range(s.radius, 0.0, MAX_LENGTH, "a radius")
                    .map_err(|m| error(key("sphere.radius"), m))?;
                Shape::Sphere(Sphere::new(point(s.center), s.radius))
            }
            (None, None, Some(h)) => {
                check_values(&h.normal.0, MAX_LENGTH, "")
                    .map_err(|m| error(key("half_space.normal"), m))?;
                check_values(&[h.offset], MAX_LENGTH, " m")
                    .map_err(|m| error(key("half_space.offset"), m))?;
                Shape::HalfSpace(HalfSpace::new(vector(h.normal), h.offset).ok_or_else(|| {
                    error(
                        key("half_space.normal"),
                        "expected a non-zero normal".into(),
                    )
                })?)
            }
            _ => {
                return Err(error(
                    format!("obstacle[{i}]"),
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
