use super::Sphere;
use crate::geometry::{Point, Pose, Real, Vector};

/// An oriented box: the box `[-h, h]` (component-wise, `h = half_extents`)
/// placed in the world by `pose`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    pose: Pose,
    world_to_local: Pose,
    half_extents: Vector,
}

impl Cuboid {
    /// Negative half extents are taken by their magnitude.
    pub fn new(pose: Pose, half_extents: Vector) -> Self {
        Cuboid {
            pose,
            world_to_local: pose.inverse(),
            half_extents: half_extents.abs(),
        }
    }

    /// An axis-aligned box between two corners (in any order).
    pub fn from_corners(p: Point, q: Point) -> Self {
        let center = nalgebra::center(&p, &q);
        Cuboid::new(
            Pose::translation(center.x, center.y, center.z),
            (q - p) * 0.5,
        )
    }

    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    pub fn half_extents(&self) -> &Vector {
        &self.half_extents
    }

    /// Maps world coordinates into the box's own frame.
    #[inline]
    pub fn world_to_local(&self) -> &Pose {
        &self.world_to_local
    }

    pub fn bounding_sphere(&self) -> Sphere {
        let c = self.pose.translation.vector;
        Sphere::new(Point::from(c), self.half_extents.norm())
    }

    /// Distance from a point given in the box frame to the solid box.
    #[inline]
    pub fn local_point_distance_squared(&self, p: &Point) -> Real {
        Self::local_distance_squared_within(&self.half_extents, p)
    }

    /// The same for the box `[-h, h]` of the same frame, `h =
    /// half_extents`: this one with its faces moved in or out.
    #[inline]
    pub fn local_distance_squared_within(h: &Vector, p: &Point) -> Real {
        let dx = (p.x.abs() - h.x).max(0.0);
        let dy = (p.y.abs() - h.y).max(0.0);
        let dz = (p.z.abs() - h.z).max(0.0);
        dx * dx + dy * dy + dz * dz
    }
}
