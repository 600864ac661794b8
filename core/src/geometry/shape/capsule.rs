use super::Sphere;
use crate::geometry::{Point, Pose, Real};

/// All points within `radius` of the segment `a`–`b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    pub a: Point,
    pub b: Point,
    pub radius: Real,
}

impl Capsule {
    pub fn new(a: Point, b: Point, radius: Real) -> Self {
        Capsule { a, b, radius }
    }

    /// The capsule moved by `pose`.
    #[inline]
    pub fn transformed(&self, pose: &Pose) -> Capsule {
        Capsule {
            a: pose * self.a,
            b: pose * self.b,
            radius: self.radius,
        }
    }

    /// The smallest sphere around the capsule: centred on the segment.
    #[inline]
    pub fn bounding_sphere(&self) -> Sphere {
        let center = nalgebra::center(&self.a, &self.b);
        Sphere::new(
            center,
            nalgebra::distance(&self.a, &self.b) * 0.5 + self.radius,
        )
    }
}
