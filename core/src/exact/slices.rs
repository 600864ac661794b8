//! The arm slices that one selection turn or one observation judges, a byte
//! per slot: [`MAX_SAMPLE`] of them in 4 KB, where as slot vectors they
//! take 9 KB (on a 32-bit target).

use super::{MAX_SAMPLE, Slice};
use crate::capacity::MAX_MODULES;
use crate::kinematics::{Axis, Robot, Slot};

/// Ends a slice shorter than [`MAX_MODULES`].
const END: u8 = u8::MAX;

/// Up to [`MAX_SAMPLE`] slices of one arm.
#[derive(Clone, Debug, Default)]
pub(super) struct ArmSlices {
    packed: heapless::Vec<[u8; MAX_MODULES], MAX_SAMPLE>,
}

impl ArmSlices {
    pub(super) fn new() -> Self {
        ArmSlices::default()
    }

    pub(super) fn clear(&mut self) {
        self.packed.clear();
    }

    pub(super) fn len(&self) -> usize {
        self.packed.len()
    }

    /// Appends `slots`; `Err` when [`MAX_SAMPLE`] slices are held, or a
    /// module index is too large to pack (never, for a robot of at most
    /// [`MAX_MODULES`] modules).
    pub(super) fn push(&mut self, slots: &[Slot]) -> Result<(), ()> {
        let mut packed = [END; MAX_MODULES];
        if slots.len() > MAX_MODULES {
            return Err(());
        }
        for (byte, slot) in packed.iter_mut().zip(slots) {
            if slot.module >= 1 << 6 {
                return Err(());
            }
            *byte = slot.module << 2 | slot.axis as u8;
        }
        self.packed.push(packed).map_err(|_| ())
    }

    /// The joints that drive the slices of arm `arm` of `robot`, a bit
    /// each (see [`Robot::joint_index`]).
    pub(super) fn joints(&self, robot: &Robot, arm: usize) -> u32 {
        let first = robot.arms().get(arm).map_or(0, |a| a.positions().start);
        let mut joints = 0u32;
        for index in 0..self.len() {
            for (position, slot) in self.get(index).unwrap_or_default().iter().enumerate() {
                let joint = robot.joint_index(first + position, slot);
                joints |= 1u32.checked_shl(joint as u32).unwrap_or(0);
            }
        }
        joints
    }

    /// Slice `index`, unpacked.
    pub(super) fn get(&self, index: usize) -> Option<Slice> {
        let packed = self.packed.get(index)?;
        Some(
            packed
                .iter()
                .take_while(|&&byte| byte != END)
                .map(|&byte| Slot {
                    module: byte >> 2,
                    axis: Axis::ALL
                        .get(usize::from(byte & 3))
                        .copied()
                        .unwrap_or(Axis::Z),
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_come_back_as_pushed() {
        let slots = |modules: &[u8]| -> Slice {
            modules
                .iter()
                .zip(Axis::ALL.iter().cycle())
                .map(|(&module, &axis)| Slot { module, axis })
                .collect()
        };
        let mut slices = ArmSlices::new();
        let full: heapless::Vec<u8, MAX_MODULES> = (0..MAX_MODULES as u8).rev().collect();
        for modules in [&[3, 0, 2][..], &[], &full] {
            slices.push(&slots(modules)).unwrap();
        }
        assert_eq!(slices.len(), 3);
        assert_eq!(slices.get(0), Some(slots(&[3, 0, 2])));
        assert_eq!(slices.get(1), Some(Slice::new()));
        assert_eq!(slices.get(2), Some(slots(&full)));
        assert_eq!(slices.get(3), None);
        slices.clear();
        assert_eq!(slices.len(), 0);
    }
}
