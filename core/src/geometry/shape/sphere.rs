use crate::geometry::{Point, Real};

/// All points within `radius` of `center`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Point,
    pub radius: Real,
}

impl Sphere {
    pub fn new(center: Point, radius: Real) -> Self {
        Sphere { center, radius }
    }

    /// Whether two spheres overlap (touching counts).
    #[inline]
    pub fn overlaps(&self, other: &Sphere) -> bool {
        let reach = self.radius + other.radius;
        nalgebra::distance_squared(&self.center, &other.center) <= reach * reach
    }
}
