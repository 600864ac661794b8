//! The fixed obstacles around the robot: its own torso and pedestal, tables,
//! walls, the floor.

use crate::capacity::MAX_OBSTACLES;
use crate::geometry::query::{
    capsule_cuboid_exact, capsule_half_space_exact, capsule_sphere_exact,
};
use crate::geometry::{Cuboid, HalfSpace, Sphere};
use crate::kinematics::PosedCapsule;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Sphere(Sphere),
    Cuboid(Cuboid),
    HalfSpace(HalfSpace),
}

/// A fixed solid, with its bounding sphere cached (none for a half-space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    shape: Shape,
    bound: Option<Sphere>,
}

impl Obstacle {
    pub fn new(shape: Shape) -> Self {
        let bound = match &shape {
            Shape::Sphere(sphere) => Some(*sphere),
            Shape::Cuboid(cuboid) => Some(cuboid.bounding_sphere()),
            Shape::HalfSpace(_) => None,
        };
        Obstacle { shape, bound }
    }

    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Whether a link capsule touches this obstacle.
    #[inline]
    pub fn touches(&self, link: &PosedCapsule) -> bool {
        if let Some(bound) = &self.bound
            && !bound.overlaps(&link.bound)
        {
            return false;
        }
        match &self.shape {
            Shape::Sphere(sphere) => capsule_sphere_exact(&link.capsule, sphere),
            Shape::Cuboid(cuboid) => capsule_cuboid_exact(&link.capsule, cuboid),
            Shape::HalfSpace(half_space) => capsule_half_space_exact(&link.capsule, half_space),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct World {
    obstacles: heapless::Vec<Obstacle, MAX_OBSTACLES>,
}

impl World {
    /// `None` past [`MAX_OBSTACLES`].
    pub fn new(shapes: &[Shape]) -> Option<World> {
        let mut obstacles = heapless::Vec::new();
        for shape in shapes {
            obstacles.push(Obstacle::new(*shape)).ok()?;
        }
        Some(World { obstacles })
    }

    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }
}
