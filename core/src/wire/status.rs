//! The small enumerations and bit sets that frames carry: a module's kind,
//! its node state and its fault bits.
//!
//! Each type converts from its wire byte with a check (an unknown value is an
//! error, never a silent default) and back without one.

use crate::kinematics::JointKind;

/// The joint of a module, and so the unit of its positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ModuleKind {
    /// Rotates: positions in micro-radians, speeds in milli-radians per second.
    Revolute = 0,
    /// Slides: positions in micro-metres, speeds in milli-metres per second.
    Prismatic = 1,
}

/// A module's kind is its joint's kind.
impl From<JointKind> for ModuleKind {
    fn from(kind: JointKind) -> ModuleKind {
        match kind {
            JointKind::Revolute => ModuleKind::Revolute,
            JointKind::Prismatic => ModuleKind::Prismatic,
        }
    }
}

impl From<ModuleKind> for JointKind {
    fn from(kind: ModuleKind) -> JointKind {
        match kind {
            ModuleKind::Revolute => JointKind::Revolute,
            ModuleKind::Prismatic => JointKind::Prismatic,
        }
    }
}

impl ModuleKind {
    /// The kind with this wire byte, or `None`.
    pub const fn from_raw(raw: u8) -> Option<ModuleKind> {
        match raw {
            0 => Some(ModuleKind::Revolute),
            1 => Some(ModuleKind::Prismatic),
            _ => None,
        }
    }

    /// The wire byte.
    pub const fn raw(self) -> u8 {
        self as u8
    }
}

/// What a module is doing, as its heartbeat reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum NodeState {
    /// Starting up; ignores setpoints.
    Booting = 0,
    /// Ready, holding its position, no setpoint since boot or the last clear
    /// fault; the watchdog is not armed.
    Idle = 1,
    /// Following setpoints; the watchdog is armed.
    Tracking = 2,
    /// Holding its position after the watchdog expired (latched until
    /// clear fault).
    Holding = 3,
    /// Halted by a fault other than the emergency stop.
    Fault = 4,
    /// Halted by the emergency stop; stays so until clear fault.
    Stopped = 5,
}

impl NodeState {
    /// The state with this wire byte, or `None`.
    pub const fn from_raw(raw: u8) -> Option<NodeState> {
        match raw {
            0 => Some(NodeState::Booting),
            1 => Some(NodeState::Idle),
            2 => Some(NodeState::Tracking),
            3 => Some(NodeState::Holding),
            4 => Some(NodeState::Fault),
            5 => Some(NodeState::Stopped),
            _ => None,
        }
    }

    /// The wire byte.
    pub const fn raw(self) -> u8 {
        self as u8
    }
}

/// A module's latched fault bits. All eight bits are assigned, so every
/// byte is a valid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Faults(u8);

impl Faults {
    /// No fault.
    pub const NONE: Faults = Faults(0);
    /// No setpoint arrived within the watchdog timeout while tracking.
    pub const WATCHDOG: Faults = Faults(1 << 0);
    /// An emergency stop was received.
    pub const EMERGENCY_STOP: Faults = Faults(1 << 1);
    /// A setpoint's target lay outside the module's own travel.
    pub const POSITION_LIMIT: Faults = Faults(1 << 2);
    /// The joint could not follow its setpoints (stall, following error)
    /// without a detected contact.
    pub const FOLLOWING_ERROR: Faults = Faults(1 << 3);
    /// The position encoder failed or disagrees with itself.
    pub const ENCODER: Faults = Faults(1 << 4);
    /// Motor or driver over temperature.
    pub const OVER_TEMPERATURE: Faults = Faults(1 << 5);
    /// Supply voltage out of range.
    pub const SUPPLY: Faults = Faults(1 << 6);
    /// Any other firmware fault.
    pub const INTERNAL: Faults = Faults(1 << 7);

    /// The set with these bits.
    pub const fn from_bits(bits: u8) -> Faults {
        Faults(bits)
    }

    /// The wire byte.
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// Whether no bit is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether every bit of `other` is set in `self`.
    pub const fn contains(self, other: Faults) -> bool {
        self.0 & other.0 == other.0
    }

    /// The bits of both.
    #[must_use]
    pub const fn union(self, other: Faults) -> Faults {
        Faults(self.0 | other.0)
    }

    /// The bits of `self` that are not in `other`.
    #[must_use]
    pub const fn difference(self, other: Faults) -> Faults {
        Faults(self.0 & !other.0)
    }
}

impl Faults {
    /// Every assigned bit with its name, lowest bit first.
    pub const NAMED: [(Faults, &'static str); 8] = [
        (Faults::WATCHDOG, "watchdog"),
        (Faults::EMERGENCY_STOP, "emergency stop"),
        (Faults::POSITION_LIMIT, "position limit"),
        (Faults::FOLLOWING_ERROR, "following error"),
        (Faults::ENCODER, "encoder"),
        (Faults::OVER_TEMPERATURE, "over temperature"),
        (Faults::SUPPLY, "supply"),
        (Faults::INTERNAL, "internal"),
    ];
}

/// The names of the set bits, e.g. `watchdog, emergency stop`, or `none`.
impl core::fmt::Display for Faults {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        let mut first = true;
        for (bit, name) in Faults::NAMED {
            if self.contains(bit) {
                if !first {
                    f.write_str(", ")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        Ok(())
    }
}

impl core::ops::BitOr for Faults {
    type Output = Faults;
    fn bitor(self, rhs: Faults) -> Faults {
        self.union(rhs)
    }
}

impl core::ops::BitOrAssign for Faults {
    fn bitor_assign(&mut self, rhs: Faults) {
        *self = self.union(rhs);
    }
}

#[cfg(test)]
mod tests;
