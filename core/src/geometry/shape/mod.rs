//! The primitive solids, one file each.

mod capsule;
mod cuboid;
mod half_space;
mod sphere;

pub use capsule::Capsule;
pub use cuboid::Cuboid;
pub use half_space::HalfSpace;
pub use sphere::Sphere;
