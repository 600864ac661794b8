//! Identifiers: node ids, targets, commands and the 11-bit CAN id that joins
//! them as `node << 5 | command`.
//!
//! This file only builds and splits identifiers. Which command may go to
//! which kind of target, and what its payload holds, is checked in
//! [`super::message`].

use embedded_can::StandardId;

/// Bits of the identifier that hold the command (the low five).
pub const COMMAND_BITS: u32 = 5;
/// Mask of the command part of an identifier.
pub const COMMAND_MASK: u16 = (1 << COMMAND_BITS) - 1;
/// The node field value that addresses every module.
pub const BROADCAST_NODE: u8 = 0;
/// The node field value that no frame of this protocol may carry.
pub const RESERVED_NODE: u8 = 63;

/// The address of one module on the bus: `1..=62`.
///
/// Node 0 is the broadcast address ([`Target::All`]) and node 63 is
/// reserved, so neither is a `NodeId`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeId(u8);

impl NodeId {
    /// The lowest module address.
    pub const MIN: NodeId = NodeId(1);
    /// The highest module address.
    pub const MAX: NodeId = NodeId(62);

    /// A node id, or `None` unless `raw` is in `1..=62`.
    pub const fn new(raw: u8) -> Option<NodeId> {
        if raw >= Self::MIN.0 && raw <= Self::MAX.0 {
            Some(NodeId(raw))
        } else {
            None
        }
    }

    /// The raw address, in `1..=62`.
    pub const fn get(self) -> u8 {
        self.0
    }
}

// Every module of the largest robot the core handles gets its own address.
const _: () = assert!(NodeId::MAX.0 as usize >= crate::capacity::MAX_MODULES);

impl core::fmt::Display for NodeId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "node {}", self.0)
    }
}

/// Who a host command is for: every module (node field 0) or one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    /// Broadcast: node field 0.
    All,
    /// One module.
    Node(NodeId),
}

impl Target {
    /// The value of the identifier's node field: 0 for [`Target::All`].
    pub const fn raw(self) -> u8 {
        match self {
            Target::All => BROADCAST_NODE,
            Target::Node(node) => node.get(),
        }
    }

    /// Whether a module with address `node` must act on a frame sent to
    /// this target.
    pub fn includes(self, node: NodeId) -> bool {
        match self {
            Target::All => true,
            Target::Node(n) => n == node,
        }
    }
}

impl From<NodeId> for Target {
    fn from(node: NodeId) -> Target {
        Target::Node(node)
    }
}

/// The low five bits of the identifier. Lower values win arbitration among
/// the frames of one node field, so the order is the priority order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Command {
    /// Host → all, only as id 0x000.
    EmergencyStop = 0,
    /// Host → one module.
    Setpoint = 1,
    /// Module → host, one per setpoint.
    State = 2,
    /// Host → one module or all.
    ClearFault = 3,
    /// Module → host, 10 Hz.
    Heartbeat = 4,
    /// Host → one module or all.
    InfoRequest = 5,
    /// Module → host, in reply to an info request.
    Info = 6,
}

impl Command {
    /// Every command, in id order.
    pub const ALL: [Command; 7] = [
        Command::EmergencyStop,
        Command::Setpoint,
        Command::State,
        Command::ClearFault,
        Command::Heartbeat,
        Command::InfoRequest,
        Command::Info,
    ];

    /// The command with this raw number, or `None` for an unassigned one
    /// (7..=31, or anything wider than five bits).
    pub const fn from_raw(raw: u8) -> Option<Command> {
        match raw {
            0 => Some(Command::EmergencyStop),
            1 => Some(Command::Setpoint),
            2 => Some(Command::State),
            3 => Some(Command::ClearFault),
            4 => Some(Command::Heartbeat),
            5 => Some(Command::InfoRequest),
            6 => Some(Command::Info),
            _ => None,
        }
    }

    /// The raw command number, the low five bits of the identifier.
    pub const fn raw(self) -> u8 {
        self as u8
    }

    /// The exact number of payload bytes (the DLC) of this command's frame.
    pub const fn payload_len(self) -> usize {
        match self {
            Command::EmergencyStop | Command::ClearFault | Command::InfoRequest => 0,
            Command::Setpoint | Command::State | Command::Heartbeat | Command::Info => 8,
        }
    }

    /// Which node field values this command may carry.
    pub const fn addressing(self) -> Addressing {
        match self {
            Command::EmergencyStop => Addressing::BroadcastOnly,
            Command::Setpoint | Command::State | Command::Heartbeat | Command::Info => {
                Addressing::NodeOnly
            }
            Command::ClearFault | Command::InfoRequest => Addressing::Either,
        }
    }
}

impl core::fmt::Display for Command {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let name = match self {
            Command::EmergencyStop => "emergency stop",
            Command::Setpoint => "setpoint",
            Command::State => "state",
            Command::ClearFault => "clear fault",
            Command::Heartbeat => "heartbeat",
            Command::InfoRequest => "info request",
            Command::Info => "info",
        };
        f.write_str(name)
    }
}

/// Which node field values a command may carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Addressing {
    /// Node field 0 only.
    BroadcastOnly,
    /// A module address 1..=62 only: the recipient of a host command, the
    /// sender of a module's frame.
    NodeOnly,
    /// 0 (all modules) or a module address.
    Either,
}

/// The identifier `node << 5 | command`.
///
/// `node` is the raw node field; every value of [`Target::raw`] gives a valid
/// identifier.
pub const fn can_id(node: u8, command: Command) -> StandardId {
    let raw = ((node as u16 & 0x3f) << COMMAND_BITS) | command.raw() as u16;
    match StandardId::new(raw) {
        Some(id) => id,
        // Unreachable: six node bits and five command bits fit in eleven.
        // Fall back to the lowest priority id (node 63, which every
        // receiver rejects), never to 0x000, the emergency stop.
        None => StandardId::MAX,
    }
}

/// The raw `(node, command)` fields of an identifier, neither validated.
pub fn split_id(id: StandardId) -> (u8, u8) {
    let raw = id.as_raw();
    (
        (raw >> COMMAND_BITS) as u8 & 0x3f,
        (raw & COMMAND_MASK) as u8,
    )
}

#[cfg(test)]
mod tests;
