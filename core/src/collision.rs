//! The collision check of a posed robot: links against obstacles, then links
//! against links of the same robot.
//!
//! Links of modules within the robot's neighbour skip of each other on one arm
//! are not checked (they overlap at their joints by construction). The check
//! stops at the first contact found. The simulated true robot uses this
//! function; the predictions of candidate models ([`crate::predict`]) test
//! the same pairs with the same two tests, [`touches_world`] and
//! [`capsules_touch`], sharing the work between models.

use crate::capacity::MAX_OBSTACLES;
use crate::geometry::query::{
    capsule_capsule_exact, capsule_cuboid_exact, segment_segment_distance_squared,
};
use crate::geometry::{Real, Sphere, Vector};
use crate::kinematics::{JointMotions, Model, PosedCapsule, PosedRobot, Robot, pose_robot};
use crate::world::{Shape, World};
use nalgebra::Matrix3;

/// What a posed robot touches first: a link and an obstacle, or two links.
/// Links are named by arm and chain position within the arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// The link at `(arm, position)` touches obstacle `obstacle` of the
    /// world.
    World {
        arm: u8,
        position: u8,
        obstacle: usize,
    },
    /// Two links of the robot touch.
    Links { a: (u8, u8), b: (u8, u8) },
}

/// Whether the posed robot touches an obstacle or itself.
pub fn collides(robot: &Robot, world: &World, posed: &PosedRobot) -> bool {
    first_contact(robot, world, posed).is_some()
}

/// The first contact of the posed robot found: links against obstacles,
/// then links against links.
pub fn first_contact(robot: &Robot, world: &World, posed: &PosedRobot) -> Option<Contact> {
    let links = posed.capsules.as_slice();
    for link in links {
        if let Some(obstacle) = world.obstacles().iter().position(|o| o.touches(link)) {
            return Some(Contact::World {
                arm: link.arm,
                position: link.position,
                obstacle,
            });
        }
    }
    let skip = robot.neighbour_skip();
    for (i, a) in links.iter().enumerate() {
        for b in links.get(i + 1..).unwrap_or_default() {
            if a.arm == b.arm && a.position.abs_diff(b.position) <= skip {
                continue;
            }
            if capsules_touch(a, b) {
                return Some(Contact::Links {
                    a: (a.arm, a.position),
                    b: (b.arm, b.position),
                });
            }
        }
    }
    None
}

/// Whether one link capsule touches an obstacle.
#[inline]
pub fn touches_world(world: &World, link: &PosedCapsule) -> bool {
    world
        .obstacles()
        .iter()
        .any(|obstacle| obstacle.touches(link))
}

/// The world with one more reject for its boxes, prepared once: a link
/// whose bounding sphere lies clear of a box along one of the box's own
/// axes does not touch it. The boxes' bounding spheres reject little for the
/// big boxes (a table, the torso) that arms work next to.
///
/// [`ScreenedWorld::touches`] answers exactly as [`touches_world`]: the
/// screen only rejects a link whose every point (all lie within its bounding
/// sphere) is further than its radius from the box by a margin of 1e-4 of
/// the coordinates' magnitude, hundreds of times the f32 rounding of the
/// exact test; everything else goes to the same tests as [`touches_world`].
#[derive(Clone, Debug)]
pub struct ScreenedWorld<'w> {
    world: &'w World,
    screens: heapless::Vec<Screen, MAX_OBSTACLES>,
}

#[derive(Clone, Copy, Debug)]
enum Screen {
    /// Tested as [`touches_world`] does.
    Plain,
    /// A box: its bounding sphere, `world_to_local` as a matrix and a
    /// translation, its half extents and the part of the margin it fixes.
    Box {
        bound: Sphere,
        rotation: Matrix3<Real>,
        translation: Vector,
        half: Vector,
        margin: Vector,
    },
}

/// Margin of the box screen, relative to the magnitudes involved.
const SCREEN_MARGIN: Real = 1e-4;

impl<'w> ScreenedWorld<'w> {
    pub fn new(world: &'w World) -> Self {
        let screens = world
            .obstacles()
            .iter()
            .map(|obstacle| match obstacle.shape() {
                Shape::Cuboid(cuboid) => {
                    let to_local = cuboid.world_to_local();
                    let translation = to_local.translation.vector;
                    let fixed = 1.0 + 2.0 * translation.abs().sum();
                    Screen::Box {
                        bound: cuboid.bounding_sphere(),
                        rotation: to_local.rotation.to_rotation_matrix().into_inner(),
                        translation,
                        half: *cuboid.half_extents(),
                        margin: cuboid.half_extents().map(|h| SCREEN_MARGIN * (fixed + h)),
                    }
                }
                Shape::Sphere(_) | Shape::HalfSpace(_) => Screen::Plain,
            })
            .collect();
        ScreenedWorld { world, screens }
    }

    pub fn world(&self) -> &'w World {
        self.world
    }

    /// Whether one link capsule touches an obstacle.
    #[inline]
    pub fn touches(&self, link: &PosedCapsule) -> bool {
        let margin = Screen::link_margin(&link.bound);
        let mut obstacles = self.world.obstacles().iter().zip(&self.screens);
        obstacles.any(|(obstacle, screen)| {
            !screen.clears(&link.bound, margin)
                && match (screen, obstacle.shape()) {
                    (Screen::Box { .. }, Shape::Cuboid(cuboid)) => {
                        capsule_cuboid_exact(&link.capsule, cuboid)
                    }
                    _ => obstacle.touches(link),
                }
        })
    }
}

impl Screen {
    /// The link's part of the margin.
    #[inline]
    fn link_margin(bound: &Sphere) -> Real {
        SCREEN_MARGIN * (bound.radius + 2.0 * bound.center.coords.abs().sum())
    }

    /// Whether a link within `bound` is clear of the obstacle: for a box,
    /// outside its bounding sphere or clear along one of its axes.
    #[inline]
    fn clears(&self, bound: &Sphere, link_margin: Real) -> bool {
        let Screen::Box {
            bound: box_bound,
            rotation,
            translation,
            half,
            margin,
        } = self
        else {
            return false;
        };
        if !box_bound.overlaps(bound) {
            return true;
        }
        let local = rotation * bound.center.coords + translation;
        local
            .iter()
            .zip(half.iter().zip(margin.iter()))
            .any(|(c, (h, m))| libm::fabsf(*c) - h - bound.radius > m + link_margin)
    }
}

/// Whether two link capsules touch: their bounding spheres first, then the
/// exact test. `a` is the one that comes first in a [`PosedRobot`] (the
/// exact test is not guaranteed symmetric to the last bit).
#[inline]
pub fn capsules_touch(a: &PosedCapsule, b: &PosedCapsule) -> bool {
    a.bound.overlaps(&b.bound) && capsule_capsule_exact(&a.capsule, &b.capsule)
}

/// Whether two link capsules touch with `extra` added to the sum of their
/// radii (never below zero): [`capsules_touch`] with a different margin.
#[inline]
pub fn capsules_touch_within(a: &PosedCapsule, b: &PosedCapsule, extra: Real) -> bool {
    let bound = a.bound.radius + b.bound.radius + extra;
    if bound < 0.0 || nalgebra::distance_squared(&a.bound.center, &b.bound.center) > bound * bound {
        return false;
    }
    let reach = (a.capsule.radius + b.capsule.radius + extra).max(0.0);
    segment_segment_distance_squared(&a.capsule.a, &a.capsule.b, &b.capsule.a, &b.capsule.b)
        <= reach * reach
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

#[cfg(test)]
mod tests;
