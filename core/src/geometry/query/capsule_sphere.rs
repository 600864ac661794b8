use super::{Intersects, point_segment_distance_squared};
use crate::geometry::{Capsule, Sphere};

/// Exact capsule–sphere overlap. A capsule shrunk below a radius of zero
/// overlaps where its segment reaches `-radius` deep into the sphere.
#[inline]
pub fn capsule_sphere_exact(capsule: &Capsule, sphere: &Sphere) -> bool {
    let reach = capsule.radius + sphere.radius;
    reach >= 0.0
        && point_segment_distance_squared(&sphere.center, &capsule.a, &capsule.b) <= reach * reach
}

impl Intersects<Sphere> for Capsule {
    fn intersects(&self, other: &Sphere) -> bool {
        self.bounding_sphere().overlaps(other) && capsule_sphere_exact(self, other)
    }
}
