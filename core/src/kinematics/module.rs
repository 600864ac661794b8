use crate::capacity::MAX_LINK_CAPSULES;
use crate::geometry::{Capsule, Pose, Vector};

/// A principal axis of a module's joint frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Axis {
    X = 0,
    Y = 1,
    Z = 2,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    pub fn unit(self) -> Vector {
        match self {
            Axis::X => Vector::x(),
            Axis::Y => Vector::y(),
            Axis::Z => Vector::z(),
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// `None` for an index above 2.
    pub fn from_index(index: usize) -> Option<Axis> {
        Axis::ALL.get(index).copied()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// A module's actuated joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    /// The axis the module turns (or slides) about as built; the axes model
    /// space replaces it with a candidate.
    pub axis: Axis,
    pub lower: f32,
    pub upper: f32,
    /// Largest speed, rad/s or m/s.
    pub max_velocity: f32,
    /// Encoder accuracy: a reading is within `±accuracy` of the true value.
    pub accuracy: f32,
}

impl Joint {
    /// `q` clamped into `[lower, upper]`; `lower` for NaN.
    #[inline]
    pub fn clamp(&self, q: f32) -> f32 {
        if q.is_nan() {
            self.lower
        } else {
            q.clamp(self.lower, self.upper)
        }
    }
}

/// The rigid body carried by a joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// From this link's frame (the joint frame after the joint motion) to the
    /// joint frame of whatever module is attached next, or to the tool.
    pub to_next: Pose,
    /// Collision capsules in the link frame.
    pub capsules: heapless::Vec<Capsule, MAX_LINK_CAPSULES>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    pub joint: Joint,
    pub link: Link,
}
