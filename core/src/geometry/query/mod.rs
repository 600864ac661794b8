//! Exact boolean intersection tests, one file per pair of shapes.
//!
//! Each file has an `*_exact` function (no bounding-volume reject, for
//! callers that cache bounding spheres) and the [`Intersects`] impl, which
//! rejects on bounding spheres first. Touching counts as intersecting. A
//! capsule of negative radius (a link shrunk by a margin wider than itself)
//! meets an obstacle where its segment reaches that deep inside; between two
//! capsules, only the sum of the radii counts.

mod capsule_capsule;
mod capsule_cuboid;
mod capsule_half_space;
mod capsule_sphere;
mod segment;

pub use capsule_capsule::capsule_capsule_exact;
pub use capsule_cuboid::capsule_cuboid_exact;
pub use capsule_half_space::capsule_half_space_exact;
pub use capsule_sphere::capsule_sphere_exact;
pub use segment::{point_segment_distance_squared, segment_segment_distance_squared};

/// Whether two solids overlap.
pub trait Intersects<Other: ?Sized> {
    fn intersects(&self, other: &Other) -> bool;
}

#[cfg(test)]
pub(crate) mod reference;

#[cfg(test)]
mod tests;
