//! Primitive shapes and exact boolean intersection tests between them.
//!
//! The robot's links are capsules; obstacles are spheres, oriented boxes and
//! half-spaces. Every query answers "do these two solids overlap?" exactly (up
//! to f32 rounding) after a cheap bounding-sphere reject. Queries never
//! allocate and never panic; degenerate inputs (zero-length capsules,
//! zero-size boxes) are valid shapes.
//!
//! Not here: distances as a result, contact points, continuous (swept)
//! collision. Motion is sampled by the callers.

pub mod query;
pub mod shape;

pub use query::Intersects;
pub use shape::{Capsule, Cuboid, HalfSpace, Sphere};

/// Scalar type of all geometry.
pub type Real = f32;
/// A point in 3-D space.
pub type Point = nalgebra::Point3<Real>;
/// A vector in 3-D space.
pub type Vector = nalgebra::Vector3<Real>;
/// A rigid transform (rotation then translation).
pub type Pose = nalgebra::Isometry3<Real>;
/// A pure translation.
pub type Translation = nalgebra::Translation3<Real>;
