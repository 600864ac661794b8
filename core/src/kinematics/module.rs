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

impl Link {
    /// Whether the link hands its own z axis on to the next module
    /// unturned and unshifted: `to_next` only moves along z and turns about
    /// it.
    pub fn passes_on_z(&self) -> bool {
        const TOLERANCE: f32 = 1e-5;
        let shift = self.to_next.translation.vector;
        let z = self.to_next.rotation * Vector::z();
        libm::fabsf(shift.x) < TOLERANCE
            && libm::fabsf(shift.y) < TOLERANCE
            && libm::fabsf(z.x) < TOLERANCE
            && libm::fabsf(z.y) < TOLERANCE
            && z.z > 0.0
    }

    /// How far the link's capsule segments reach from its frame's origin
    /// (the joint), radii left out.
    pub fn extent(&self) -> f32 {
        self.capsules
            .iter()
            .map(|c| c.a.coords.norm().max(c.b.coords.norm()))
            .fold(0.0, f32::max)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    pub joint: Joint,
    pub link: Link,
}

impl Module {
    /// Whether the module, its joint about (or along) `axis`, turns or
    /// slides about its link's own z axis and passes that axis on: two such
    /// modules next to each other commute, whatever their joint values.
    pub fn is_axial_about(&self, axis: Axis) -> bool {
        axis == Axis::Z && self.link.passes_on_z()
    }

    /// [`Module::is_axial_about`] its own axis.
    pub fn is_axial(&self) -> bool {
        self.is_axial_about(self.joint.axis)
    }
}
