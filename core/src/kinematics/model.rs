use super::{Axis, Robot};
use crate::capacity::MAX_MODULES;

/// One chain position of a model: which module sits there, turning about
/// which axis of its joint frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Slot {
    pub module: u8,
    pub axis: Axis,
}

/// A candidate assembly of the whole robot. Positions are grouped by arm in
/// the robot's arm order: the positions of arm `a` are
/// `arm.first..arm.first + arm.len`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Model {
    slots: [Slot; MAX_MODULES],
    len: u8,
}

impl Model {
    /// The robot as described: module `i` at position `i` with its own axis.
    pub fn nominal(robot: &Robot) -> Model {
        let mut model = Model {
            slots: [Slot {
                module: 0,
                axis: Axis::Z,
            }; MAX_MODULES],
            len: robot.module_count() as u8,
        };
        for (position, slot) in model.slots_mut().iter_mut().enumerate() {
            slot.module = position as u8;
            slot.axis = robot.module(position).map_or(Axis::Z, |m| m.joint.axis);
        }
        model
    }

    #[inline]
    pub fn slots(&self) -> &[Slot] {
        self.slots.get(..usize::from(self.len)).unwrap_or_default()
    }

    #[inline]
    pub fn slots_mut(&mut self) -> &mut [Slot] {
        let len = usize::from(self.len);
        self.slots.get_mut(..len).unwrap_or_default()
    }

    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Positions where `same` says the slots of `self` and `other` differ,
    /// plus the difference in length.
    pub fn count_differing(&self, other: &Model, same: impl Fn(&Slot, &Slot) -> bool) -> usize {
        let differing = self
            .slots()
            .iter()
            .zip(other.slots())
            .filter(|(a, b)| !same(a, b))
            .count();
        differing + self.len().abs_diff(other.len())
    }

    /// The slot at chain position `position`.
    pub fn slot(&self, position: usize) -> Option<Slot> {
        self.slots().get(position).copied()
    }
}

impl core::fmt::Display for Model {
    /// Module indices in chain order, each with its axis: `[0z 1z 2x 3y ...]`.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("[")?;
        for (i, slot) in self.slots().iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            let axis = ["x", "y", "z"]
                .get(slot.axis.index())
                .copied()
                .unwrap_or("?");
            write!(f, "{}{}", slot.module, axis)?;
        }
        f.write_str("]")
    }
}

impl Model {
    /// A model from its slots; `None` past [`MAX_MODULES`].
    pub fn from_slots(slots: &[Slot]) -> Option<Model> {
        let mut model = Model {
            slots: [Slot {
                module: 0,
                axis: Axis::Z,
            }; MAX_MODULES],
            len: u8::try_from(slots.len()).ok()?,
        };
        model.slots.get_mut(..slots.len())?.copy_from_slice(slots);
        Some(model)
    }
}
