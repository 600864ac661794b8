use crate::geometry::{Point, Real, Vector};

/// The solid `{x : normal · x <= offset}`: everything behind a plane, such as
/// a wall or the floor. `normal` points out of the solid, into free space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    normal: Vector,
    offset: Real,
}

impl HalfSpace {
    /// `None` for a zero or non-finite normal.
    pub fn new(normal: Vector, offset: Real) -> Option<Self> {
        let length = normal.norm();
        if !(length.is_finite() && length > 0.0 && offset.is_finite()) {
            return None;
        }
        Some(HalfSpace {
            normal: normal / length,
            offset: offset / length,
        })
    }

    /// The unit normal, pointing into free space.
    pub fn normal(&self) -> &Vector {
        &self.normal
    }

    pub fn offset(&self) -> Real {
        self.offset
    }

    /// Signed distance of a point to the boundary plane: negative inside.
    #[inline]
    pub fn signed_distance(&self, p: &Point) -> Real {
        self.normal.dot(&p.coords) - self.offset
    }
}
