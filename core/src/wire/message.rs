//! The messages: one validated representation per frame kind, and their
//! byte layouts.
//!
//! [`Message::parse`] checks a frame in a fixed order (extended id, remote
//! frame, node 63, command, addressing, length, field values) and returns
//! the first failure; [`Message::emit`] writes the exact inverse. Every
//! field of every message is a typed, already valid value, so emitting
//! cannot fail; only the caller's [`embedded_can::Frame`] constructor can.
//! The byte layouts are tabled in `docs/protocol.md`.

use embedded_can::{Frame, Id, StandardId};

use super::id::{Addressing, BROADCAST_NODE, Command, NodeId, RESERVED_NODE, Target};
use super::id::{can_id, split_id};
use super::status::{Faults, ModuleKind, NodeState};
use super::{Error, Field};

/// Bit 0 of a flags byte: the collision flag. The other seven bits are
/// reserved and must be zero.
const FLAG_COLLISION: u8 = 1 << 0;

/// Module → host, 10 Hz: what the module is, how it is, and where.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Heartbeat {
    /// The sender.
    pub node: NodeId,
    /// Measured joint position, µrad or µm.
    pub position: i32,
    /// What the module is doing.
    pub state: NodeState,
    /// Revolute or prismatic.
    pub kind: ModuleKind,
    /// Latched faults.
    pub faults: Faults,
    /// The collision flag.
    pub collision: bool,
}

/// Host → one module: move towards `position` no faster than `speed_limit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Setpoint {
    /// The recipient.
    pub node: NodeId,
    /// Target joint position, µrad or µm.
    pub position: i32,
    /// Speed limit, mrad/s or mm/s; 0 means hold still.
    pub speed_limit: u16,
    /// Sequence number, echoed in the [`State`] reply; wraps.
    pub sequence: u16,
}

/// Module → host, one in reply to each setpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct State {
    /// The sender.
    pub node: NodeId,
    /// Measured joint position (the encoder), µrad or µm.
    pub position: i32,
    /// The sequence number of the setpoint this answers.
    pub sequence: u16,
    /// Latched faults.
    pub faults: Faults,
    /// The collision flag.
    pub collision: bool,
}

/// A firmware version, `major.minor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FirmwareVersion {
    /// Incompatible changes.
    pub major: u8,
    /// Compatible changes.
    pub minor: u8,
}

/// Module → host, in reply to an info request: which module this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Info {
    /// The sender.
    pub node: NodeId,
    /// Factory serial number.
    pub serial: u32,
    /// Revolute or prismatic.
    pub kind: ModuleKind,
    /// The protocol revision the module speaks; compare with
    /// [`super::PROTOCOL_VERSION`]. Any value decodes: the info layout is
    /// kept across revisions so that a host can report a mismatch.
    pub protocol: u8,
    /// Firmware version.
    pub firmware: FirmwareVersion,
}

/// Any frame of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Message {
    /// Host → all, id 0x000, no payload: stop now and stay stopped.
    EmergencyStop,
    /// Module → host, periodic.
    Heartbeat(Heartbeat),
    /// Host → one module.
    Setpoint(Setpoint),
    /// Module → host, in reply to a setpoint.
    State(State),
    /// Host → one module or all, no payload: clear latched faults, leave the
    /// stopped state.
    ClearFault {
        /// Who must act.
        target: Target,
    },
    /// Host → one module or all, no payload: reply with [`Message::Info`].
    InfoRequest {
        /// Who must reply.
        target: Target,
    },
    /// Module → host.
    Info(Info),
}

impl From<Heartbeat> for Message {
    fn from(m: Heartbeat) -> Message {
        Message::Heartbeat(m)
    }
}

impl From<Setpoint> for Message {
    fn from(m: Setpoint) -> Message {
        Message::Setpoint(m)
    }
}

impl From<State> for Message {
    fn from(m: State) -> Message {
        Message::State(m)
    }
}

impl From<Info> for Message {
    fn from(m: Info) -> Message {
        Message::Info(m)
    }
}

impl Message {
    /// Decode any frame. Never panics; every frame that is not exactly a
    /// message of this protocol is an error.
    pub fn decode<F: Frame>(frame: &F) -> Result<Message, Error> {
        Message::parse(frame.id(), frame.is_remote_frame(), frame.data())
    }

    /// Encode into a frame of the caller's type. Fails only with
    /// [`Error::Unencodable`], when `F::new` refuses the frame.
    pub fn encode<F: Frame>(&self) -> Result<F, Error> {
        let mut buf = [0u8; 8];
        let (id, len) = self.emit(&mut buf);
        let data = buf.get(..len).ok_or(Error::Unencodable)?;
        F::new(Id::Standard(id), data).ok_or(Error::Unencodable)
    }

    /// The command of this message.
    pub const fn command(&self) -> Command {
        match self {
            Message::EmergencyStop => Command::EmergencyStop,
            Message::Heartbeat(_) => Command::Heartbeat,
            Message::Setpoint(_) => Command::Setpoint,
            Message::State(_) => Command::State,
            Message::ClearFault { .. } => Command::ClearFault,
            Message::InfoRequest { .. } => Command::InfoRequest,
            Message::Info(_) => Command::Info,
        }
    }

    /// The raw node field of the identifier (0 for broadcast).
    pub const fn node_field(&self) -> u8 {
        match self {
            Message::EmergencyStop => BROADCAST_NODE,
            Message::Heartbeat(m) => m.node.get(),
            Message::Setpoint(m) => m.node.get(),
            Message::State(m) => m.node.get(),
            Message::ClearFault { target } | Message::InfoRequest { target } => target.raw(),
            Message::Info(m) => m.node.get(),
        }
    }

    /// The identifier of this message's frame.
    pub const fn id(&self) -> StandardId {
        can_id(self.node_field(), self.command())
    }

    /// For a host → module command, who must act on it; `None` for a
    /// module's frame.
    pub const fn target(&self) -> Option<Target> {
        match self {
            Message::EmergencyStop => Some(Target::All),
            Message::Setpoint(m) => Some(Target::Node(m.node)),
            Message::ClearFault { target } | Message::InfoRequest { target } => Some(*target),
            Message::Heartbeat(_) | Message::State(_) | Message::Info(_) => None,
        }
    }

    /// For a module's frame, the module that sent it; `None` for a host
    /// command.
    pub const fn source(&self) -> Option<NodeId> {
        match self {
            Message::Heartbeat(m) => Some(m.node),
            Message::State(m) => Some(m.node),
            Message::Info(m) => Some(m.node),
            Message::EmergencyStop
            | Message::Setpoint(_)
            | Message::ClearFault { .. }
            | Message::InfoRequest { .. } => None,
        }
    }

    /// Decode the parts of a frame: its identifier, whether it is a remote
    /// frame, and its data. Checks, in order: standard id, data frame,
    /// node not 63, known command, node allowed for the command, exact
    /// length, field values.
    pub fn parse(id: Id, remote: bool, data: &[u8]) -> Result<Message, Error> {
        let Id::Standard(id) = id else {
            return Err(Error::ExtendedId);
        };
        if remote {
            return Err(Error::RemoteFrame);
        }
        let (node, raw_command) = split_id(id);
        if node == RESERVED_NODE {
            return Err(Error::InvalidNode { node });
        }
        let command = Command::from_raw(raw_command).ok_or(Error::UnknownCommand {
            command: raw_command,
        })?;
        let target = match (command.addressing(), NodeId::new(node)) {
            (Addressing::BroadcastOnly, None) | (Addressing::Either, None) => Target::All,
            (Addressing::BroadcastOnly, Some(_)) => {
                return Err(Error::BroadcastOnly { command, node });
            }
            (Addressing::NodeOnly, None) => return Err(Error::BroadcastNotAllowed { command }),
            (Addressing::NodeOnly, Some(n)) | (Addressing::Either, Some(n)) => Target::Node(n),
        };
        let expected = command.payload_len();
        if data.len() != expected {
            return Err(Error::BadLength {
                command,
                expected,
                actual: data.len(),
            });
        }
        let node = match target {
            Target::Node(n) => Some(n),
            Target::All => None,
        };
        match (command, node) {
            (Command::EmergencyStop, _) => Ok(Message::EmergencyStop),
            (Command::ClearFault, _) => Ok(Message::ClearFault { target }),
            (Command::InfoRequest, _) => Ok(Message::InfoRequest { target }),
            (Command::Heartbeat, Some(node)) => {
                let [p0, p1, p2, p3, state, kind, faults, flags] = payload8(command, data)?;
                Ok(Message::Heartbeat(Heartbeat {
                    node,
                    position: i32::from_le_bytes([p0, p1, p2, p3]),
                    state: NodeState::from_raw(state).ok_or(Error::InvalidValue {
                        field: Field::NodeState,
                        value: state,
                    })?,
                    kind: parse_kind(kind)?,
                    faults: Faults::from_bits(faults),
                    collision: parse_flags(flags)?,
                }))
            }
            (Command::Setpoint, Some(node)) => {
                let [p0, p1, p2, p3, v0, v1, s0, s1] = payload8(command, data)?;
                Ok(Message::Setpoint(Setpoint {
                    node,
                    position: i32::from_le_bytes([p0, p1, p2, p3]),
                    speed_limit: u16::from_le_bytes([v0, v1]),
                    sequence: u16::from_le_bytes([s0, s1]),
                }))
            }
            (Command::State, Some(node)) => {
                let [p0, p1, p2, p3, s0, s1, faults, flags] = payload8(command, data)?;
                Ok(Message::State(State {
                    node,
                    position: i32::from_le_bytes([p0, p1, p2, p3]),
                    sequence: u16::from_le_bytes([s0, s1]),
                    faults: Faults::from_bits(faults),
                    collision: parse_flags(flags)?,
                }))
            }
            (Command::Info, Some(node)) => {
                let [s0, s1, s2, s3, kind, protocol, major, minor] = payload8(command, data)?;
                Ok(Message::Info(Info {
                    node,
                    serial: u32::from_le_bytes([s0, s1, s2, s3]),
                    kind: parse_kind(kind)?,
                    protocol,
                    firmware: FirmwareVersion { major, minor },
                }))
            }
            // Excluded by the addressing check above.
            (Command::Heartbeat | Command::Setpoint | Command::State | Command::Info, None) => {
                Err(Error::BroadcastNotAllowed { command })
            }
        }
    }

    /// Write the payload into `buf` and return the identifier and the
    /// payload length (the DLC). Bytes of `buf` past the length are left as
    /// they were.
    pub fn emit(&self, buf: &mut [u8; 8]) -> (StandardId, usize) {
        let payload: Option<[u8; 8]> = match self {
            Message::EmergencyStop | Message::ClearFault { .. } | Message::InfoRequest { .. } => {
                None
            }
            Message::Heartbeat(m) => {
                let [p0, p1, p2, p3] = m.position.to_le_bytes();
                Some([
                    p0,
                    p1,
                    p2,
                    p3,
                    m.state.raw(),
                    m.kind.raw(),
                    m.faults.bits(),
                    emit_flags(m.collision),
                ])
            }
            Message::Setpoint(m) => {
                let [p0, p1, p2, p3] = m.position.to_le_bytes();
                let [v0, v1] = m.speed_limit.to_le_bytes();
                let [s0, s1] = m.sequence.to_le_bytes();
                Some([p0, p1, p2, p3, v0, v1, s0, s1])
            }
            Message::State(m) => {
                let [p0, p1, p2, p3] = m.position.to_le_bytes();
                let [s0, s1] = m.sequence.to_le_bytes();
                Some([
                    p0,
                    p1,
                    p2,
                    p3,
                    s0,
                    s1,
                    m.faults.bits(),
                    emit_flags(m.collision),
                ])
            }
            Message::Info(m) => {
                let [s0, s1, s2, s3] = m.serial.to_le_bytes();
                Some([
                    s0,
                    s1,
                    s2,
                    s3,
                    m.kind.raw(),
                    m.protocol,
                    m.firmware.major,
                    m.firmware.minor,
                ])
            }
        };
        let len = match payload {
            Some(p) => {
                *buf = p;
                p.len()
            }
            None => 0,
        };
        (self.id(), len)
    }
}

/// The eight payload bytes of `command`'s frame (the length was checked
/// already; this is the panic-free way to get an array).
fn payload8(command: Command, data: &[u8]) -> Result<[u8; 8], Error> {
    data.try_into().map_err(|_| Error::BadLength {
        command,
        expected: 8,
        actual: data.len(),
    })
}

fn parse_kind(raw: u8) -> Result<ModuleKind, Error> {
    ModuleKind::from_raw(raw).ok_or(Error::InvalidValue {
        field: Field::ModuleKind,
        value: raw,
    })
}

fn parse_flags(raw: u8) -> Result<bool, Error> {
    match raw {
        0 => Ok(false),
        FLAG_COLLISION => Ok(true),
        _ => Err(Error::InvalidValue {
            field: Field::Flags,
            value: raw,
        }),
    }
}

const fn emit_flags(collision: bool) -> u8 {
    if collision { FLAG_COLLISION } else { 0 }
}
