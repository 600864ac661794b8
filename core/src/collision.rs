//! The collision check of a posed robot: links against obstacles, then links
//! against links of the same robot.
//!
//! Links of modules within the robot's neighbour skip of each other on one arm
//! are not checked (they overlap at their joints by construction). The check
//! stops at the first contact found. Both the predictions of candidate models
//! and the simulated true robot use this one function.

use crate::geometry::query::capsule_capsule_exact;
use crate::kinematics::{JointMotions, Model, PosedRobot, Robot, pose_robot};
use crate::world::World;

/// Whether the posed robot touches an obstacle or itself.
pub fn collides(robot: &Robot, world: &World, posed: &PosedRobot) -> bool {
    let links = posed.capsules.as_slice();
    for link in links {
        if world
            .obstacles()
            .iter()
            .any(|obstacle| obstacle.touches(link))
        {
            return true;
        }
    }
    let skip = robot.neighbour_skip();
    for (i, a) in links.iter().enumerate() {
        for b in links.get(i + 1..).unwrap_or_default() {
            if a.arm == b.arm && a.position.abs_diff(b.position) <= skip {
                continue;
            }
            if a.bound.overlaps(&b.bound) && capsule_capsule_exact(&a.capsule, &b.capsule) {
                return true;
            }
        }
    }
    false
}

/// Poses `model` at `motions` into `scratch` and checks it.
pub fn model_collides(
    robot: &Robot,
    world: &World,
    model: &Model,
    motions: &JointMotions,
    scratch: &mut PosedRobot,
) -> bool {
    pose_robot(robot, model, motions, scratch);
    collides(robot, world, scratch)
}
