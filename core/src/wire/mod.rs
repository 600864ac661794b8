//! The CAN protocol between the host and the joint modules.
//!
//! Classic CAN 2.0A: 11-bit identifiers `node << 5 | command`, little-endian
//! payloads of an exact length, positions as `i32` micro-radians (or
//! micro-metres), speed limits as `u16` milli-units per second. The frames
//! and the module behaviour they imply are documented in `docs/protocol.md`.
//!
//! In the manner of smoltcp's `wire`, [`Message`] is a validated high-level
//! representation of every frame kind: [`Message::decode`] turns any
//! [`embedded_can::Frame`] into a message or an [`Error`] (it never panics,
//! whatever the frame), and [`Message::encode`] builds a frame of the
//! caller's type. Every valid frame round-trips exactly: decoding and
//! re-encoding gives the same identifier and the same bytes, because
//! reserved bits must be zero and lengths must be exact.
//!
//! This layer does no I/O, keeps no state and implements no behaviour: it
//! does not time heartbeats, run the watchdog, match state replies to
//! setpoints, count bad frames or decide what a module does with a message.
//! Drivers (the host, the module simulator, a module's firmware) do that.
//! It knows nothing of joint limits either; those come from configuration.

mod id;
mod message;
mod status;
mod units;

#[cfg(test)]
mod tests;

pub use id::{
    Addressing, BROADCAST_NODE, COMMAND_BITS, COMMAND_MASK, Command, NodeId, RESERVED_NODE, Target,
    can_id, split_id,
};
pub use message::{FirmwareVersion, Heartbeat, Info, Message, Setpoint, State};
pub use status::{Faults, ModuleKind, NodeState};
pub use units::{
    MAX_SPEED, POSITION_SCALE, SPEED_SCALE, lower_limit_to_micro, position_from_micro,
    position_to_micro, position_to_micro_saturating, speed_from_milli, speed_to_milli,
    upper_limit_to_micro,
};

/// The revision of this protocol, reported in [`Info::protocol`].
pub const PROTOCOL_VERSION: u8 = 1;

/// The nominal heartbeat period of a module, in milliseconds (10 Hz).
pub const HEARTBEAT_PERIOD_MS: u32 = 100;

/// A byte field whose value was not one the protocol assigns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// A heartbeat's node state byte.
    NodeState,
    /// A module kind byte (heartbeat, info).
    ModuleKind,
    /// A flags byte (heartbeat, state): only bit 0, the collision flag, is
    /// assigned.
    Flags,
}

/// Why a frame is not a message, or a value could not be put on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// The frame has a 29-bit identifier; the protocol uses 11-bit ones.
    ExtendedId,
    /// The frame is a remote (RTR) frame; the protocol uses none.
    RemoteFrame,
    /// The node field is 63, which is reserved.
    InvalidNode {
        /// The node field.
        node: u8,
    },
    /// The command number is not assigned.
    UnknownCommand {
        /// The command field, `0..=31`.
        command: u8,
    },
    /// A command that needs one module's address was sent to node 0.
    BroadcastNotAllowed {
        /// The command.
        command: Command,
    },
    /// A broadcast-only command (the emergency stop) carried a module address.
    BroadcastOnly {
        /// The command.
        command: Command,
        /// The node field.
        node: u8,
    },
    /// The payload length is not the command's exact length.
    BadLength {
        /// The command.
        command: Command,
        /// Its payload length.
        expected: usize,
        /// The frame's.
        actual: usize,
    },
    /// A byte holds a value the protocol does not assign.
    InvalidValue {
        /// Which field.
        field: Field,
        /// The byte.
        value: u8,
    },
    /// The frame type's constructor refused the frame.
    Unencodable,
    /// A conversion got NaN or an infinity.
    NotFinite,
    /// A conversion got a finite value the wire type cannot hold.
    OutOfRange,
}

impl Error {
    /// A short stable name of the error's kind, for counters and logs:
    /// `extended_id`, `remote_frame`, `invalid_node`, `unknown_command`,
    /// `broadcast_not_allowed`, `broadcast_only`, `bad_length`,
    /// `invalid_value`, or `other` for the conversion errors.
    pub const fn kind(&self) -> &'static str {
        match self {
            Error::ExtendedId => "extended_id",
            Error::RemoteFrame => "remote_frame",
            Error::InvalidNode { .. } => "invalid_node",
            Error::UnknownCommand { .. } => "unknown_command",
            Error::BroadcastNotAllowed { .. } => "broadcast_not_allowed",
            Error::BroadcastOnly { .. } => "broadcast_only",
            Error::BadLength { .. } => "bad_length",
            Error::InvalidValue { .. } => "invalid_value",
            Error::Unencodable | Error::NotFinite | Error::OutOfRange => "other",
        }
    }
}

impl core::fmt::Display for Field {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Field::NodeState => "node state",
            Field::ModuleKind => "module kind",
            Field::Flags => "flags",
        })
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::ExtendedId => f.write_str("extended (29-bit) identifier"),
            Error::RemoteFrame => f.write_str("remote frame"),
            Error::InvalidNode { node } => write!(f, "invalid node {node}"),
            Error::UnknownCommand { command } => write!(f, "unknown command {command}"),
            Error::BroadcastNotAllowed { command } => {
                write!(
                    f,
                    "{command} must be addressed to one module, not broadcast"
                )
            }
            Error::BroadcastOnly { command, node } => {
                write!(f, "{command} must be broadcast, got node {node}")
            }
            Error::BadLength {
                command,
                expected,
                actual,
            } => {
                write!(f, "{command} needs {expected} data bytes, got {actual}")
            }
            Error::InvalidValue { field, value } => write!(f, "invalid {field} value {value:#04x}"),
            Error::Unencodable => f.write_str("frame type refused the frame"),
            Error::NotFinite => f.write_str("value is not finite"),
            Error::OutOfRange => f.write_str("value out of the wire range"),
        }
    }
}

impl core::error::Error for Error {}
