use super::Intersects;
use crate::geometry::{Capsule, HalfSpace};

/// Exact capsule–half-space overlap: the deeper end of the segment is within
/// `radius` of the solid (`-radius` deep into it, for a capsule shrunk below
/// a radius of zero). A segment's distance to a plane is extreme at an end.
#[inline]
pub fn capsule_half_space_exact(capsule: &Capsule, half_space: &HalfSpace) -> bool {
    let deepest = half_space
        .signed_distance(&capsule.a)
        .min(half_space.signed_distance(&capsule.b));
    deepest <= capsule.radius
}

impl Intersects<HalfSpace> for Capsule {
    fn intersects(&self, other: &HalfSpace) -> bool {
        capsule_half_space_exact(self, other)
    }
}
