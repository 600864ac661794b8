//! CAN buses: the kernel's SocketCAN and an in-process loopback bus, behind
//! one small trait.
//!
//! [`Bus`] is all a driver needs: send a frame, receive one with a timeout.
//! [`Frame`] is a classic CAN 2.0 frame that implements
//! [`embedded_can::Frame`], so `bodyschema_core::wire` encodes into it and
//! decodes from it directly.
//!
//! - [`SocketCan`] opens a kernel interface (`vcan0`, `can0`). Its open
//!   errors say what is wrong and what to do ([`describe_open_error`]).
//! - [`LoopbackBus`] is a real multi-endpoint broadcast bus in the process:
//!   every frame one endpoint sends reaches every other endpoint, in one
//!   global order, and never the sender (as on SocketCAN, whose sockets do
//!   not receive their own frames by default). Tests and machines without
//!   kernel CAN use it.
//!
//! Not here: what the frames mean (`bodyschema_core::wire`), timing
//! ([`timing`]), logging (`crate::log`).

mod loopback;
mod socketcan;
pub mod timing;

pub use self::socketcan::{SocketCan, describe_open_error, kernel_has_can};
pub use loopback::{Faults, Injected, LoopbackBus, LoopbackEndpoint, REORDER_HOLD};

use embedded_can::{ExtendedId, Id, StandardId};
use std::fmt;
use std::time::Duration;

/// A classic CAN 2.0 frame: an 11- or 29-bit identifier, a data or remote
/// frame, 0 to 8 data bytes.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Frame {
    id: Id,
    remote: bool,
    len: u8,
    data: [u8; 8],
}

impl Frame {
    /// A data frame with a standard identifier; `None` if `id > 0x7ff` or
    /// `data` is longer than 8 bytes.
    pub fn standard(id: u16, data: &[u8]) -> Option<Frame> {
        <Frame as embedded_can::Frame>::new(StandardId::new(id)?, data)
    }

    /// The identifier as a number (11 or 29 bits).
    pub fn raw_id(&self) -> u32 {
        match self.id {
            Id::Standard(id) => u32::from(id.as_raw()),
            Id::Extended(id) => id.as_raw(),
        }
    }

    pub fn id(&self) -> Id {
        self.id
    }

    pub fn data(&self) -> &[u8] {
        self.data.get(..usize::from(self.len)).unwrap_or_default()
    }

    pub fn is_remote(&self) -> bool {
        self.remote
    }

    pub fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    /// The data length code (for a remote frame, the requested length).
    pub fn dlc(&self) -> usize {
        usize::from(self.len)
    }
}

impl embedded_can::Frame for Frame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        let len = u8::try_from(data.len()).ok().filter(|&n| n <= 8)?;
        let mut bytes = [0u8; 8];
        bytes.get_mut(..data.len())?.copy_from_slice(data);
        Some(Frame {
            id: id.into(),
            remote: false,
            len,
            data: bytes,
        })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        let len = u8::try_from(dlc).ok().filter(|&n| n <= 8)?;
        Some(Frame {
            id: id.into(),
            remote: true,
            len,
            data: [0; 8],
        })
    }

    fn is_extended(&self) -> bool {
        Frame::is_extended(self)
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        usize::from(self.len)
    }

    fn data(&self) -> &[u8] {
        Frame::data(self)
    }
}

impl fmt::Debug for Frame {
    /// The candump notation: `123#DEADBEEF`, `12345678#01`, `123#R`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl fmt::Display for Frame {
    /// The candump notation: `123#DEADBEEF`, `12345678#01`, `123#R`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.id {
            Id::Standard(id) => write!(f, "{:03X}#", id.as_raw())?,
            Id::Extended(id) => write!(f, "{:08X}#", id.as_raw())?,
        }
        if self.remote {
            f.write_str("R")?;
            if self.len > 0 {
                write!(f, "{}", self.len)?;
            }
            return Ok(());
        }
        for byte in self.data() {
            write!(f, "{byte:02X}")?;
        }
        Ok(())
    }
}

/// An extended-id data frame (for tests and garbage generators).
pub fn extended_frame(id: u32, data: &[u8]) -> Option<Frame> {
    <Frame as embedded_can::Frame>::new(ExtendedId::new(id)?, data)
}

/// Why a bus operation failed.
#[derive(Debug)]
pub enum BusError {
    /// The interface could not be opened; the text says why and what to do.
    Open {
        iface: String,
        message: String,
        source: std::io::Error,
    },
    /// Sending or receiving failed on an open bus.
    Io {
        iface: String,
        operation: &'static str,
        source: std::io::Error,
    },
    /// Every other endpoint of a loopback bus is gone.
    Closed { iface: String },
    /// The CAN controller went bus-off: it sent so many frames in error
    /// that it took itself off the bus.
    BusOff { iface: String },
}

impl fmt::Display for BusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BusError::Open { message, .. } => f.write_str(message),
            BusError::Io {
                iface,
                operation,
                source,
            } => write!(f, "{iface}: {operation} failed: {source}"),
            BusError::Closed { iface } => write!(f, "{iface}: the bus has no other endpoint left"),
            BusError::BusOff { iface } => write!(
                f,
                "{iface}: the CAN controller is bus-off (too many transmit errors): check the \
                 wiring, the termination and that every node uses the same bit rate"
            ),
        }
    }
}

impl std::error::Error for BusError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            BusError::Open { source, .. } | BusError::Io { source, .. } => Some(source),
            BusError::Closed { .. } | BusError::BusOff { .. } => None,
        }
    }
}

/// A CAN bus endpoint: what the drivers need and nothing more.
pub trait Bus: Send {
    /// Puts one frame on the bus.
    fn send(&mut self, frame: &Frame) -> Result<(), BusError>;

    /// The next frame from another endpoint, or `None` after `timeout`.
    fn receive(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError>;

    /// The interface name, for logs and messages (`vcan0`, `loopback`).
    fn name(&self) -> &str;
}

impl<B: Bus + ?Sized> Bus for Box<B> {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        (**self).send(frame)
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        (**self).receive(timeout)
    }

    fn name(&self) -> &str {
        (**self).name()
    }
}
