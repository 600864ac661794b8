use super::{Intersects, segment_segment_distance_squared};
use crate::geometry::Capsule;

/// Exact capsule–capsule overlap: the segments come within the summed radii.
#[inline]
pub fn capsule_capsule_exact(a: &Capsule, b: &Capsule) -> bool {
    let reach = a.radius + b.radius;
    segment_segment_distance_squared(&a.a, &a.b, &b.a, &b.b) <= reach * reach
}

impl Intersects<Capsule> for Capsule {
    fn intersects(&self, other: &Capsule) -> bool {
        self.bounding_sphere().overlaps(&other.bounding_sphere())
            && capsule_capsule_exact(self, other)
    }
}
