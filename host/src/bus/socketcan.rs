//! SocketCAN: a raw CAN socket on a kernel interface (`vcan0`, `can0`).
//!
//! Opening maps the two errors a user meets first to a message that says
//! what to do: os error 19 (ENODEV, no such interface) and os error 97
//! (EAFNOSUPPORT, a kernel without CAN). The `io::ErrorKind` of both is
//! `Uncategorized`, so the mapping is by `raw_os_error()`. The interface is
//! looked up before the socket is made, so a kernel without CAN first
//! reports a missing interface: opening then asks the kernel for a CAN
//! socket bound to no interface, and gives the `ip link` advice only if
//! that works.

use super::{Bus, BusError, Frame};
use socketcan::{CanSocket, EmbeddedFrame, Socket};
use std::io;
use std::time::Duration;

/// ENODEV: the interface does not exist.
pub const ENODEV: i32 = 19;
/// EAFNOSUPPORT: the kernel has no `AF_CAN` sockets.
pub const EAFNOSUPPORT: i32 = 97;
/// ENOBUFS: the interface's transmit queue is full; try again.
const ENOBUFS: i32 = 105;

/// Where the VM test lives, for the error messages.
pub const VM_SCRIPT: &str = "tests/vcan-identify.sh";

/// A raw CAN socket bound to one interface.
#[derive(Debug)]
pub struct SocketCan {
    socket: CanSocket,
    iface: String,
}

/// The message for a failed open of `iface`: what is wrong and what to do.
pub fn describe_open_error(iface: &str, error: &io::Error) -> String {
    match error.raw_os_error() {
        Some(ENODEV) => format!(
            "CAN interface {iface} not found (os error 19): create it with \
             `ip link add dev {iface} type vcan && ip link set up {iface}` (as root; \
             `modprobe vcan` first if needed), or run the VM test {VM_SCRIPT}, which boots a \
             kernel with vcan in qemu"
        ),
        Some(EAFNOSUPPORT) => format!(
            "cannot open {iface}: this kernel has no CAN support (socket(AF_CAN) fails with \
             EAFNOSUPPORT, os error 97), so no CAN interface can be created here: on a Linux \
             machine whose kernel ships CAN, load it as root (`modprobe can_raw vcan`); in a \
             container or on a kernel built without CAN, run the VM test {VM_SCRIPT}, which \
             boots a kernel with vcan in qemu, or use the in-process loopback bus (the \
             integration tests do)"
        ),
        _ => format!("cannot open CAN interface {iface}: {error}"),
    }
}

/// Whether the kernel makes CAN sockets: `false` only when it refuses
/// with EAFNOSUPPORT (a socket bound to no interface needs none to exist).
pub fn kernel_has_can() -> bool {
    match CanSocket::open_iface(0) {
        Ok(_) => true,
        Err(e) => e.raw_os_error() != Some(EAFNOSUPPORT),
    }
}

impl SocketCan {
    /// Opens `iface`; errors carry [`describe_open_error`]'s message, for
    /// a kernel without CAN even when the interface lookup fails first.
    pub fn open(iface: &str) -> Result<SocketCan, BusError> {
        let open_error = |source: io::Error| {
            let source = if source.raw_os_error() == Some(ENODEV) && !kernel_has_can() {
                io::Error::from_raw_os_error(EAFNOSUPPORT)
            } else {
                source
            };
            BusError::Open {
                iface: iface.to_string(),
                message: describe_open_error(iface, &source),
                source,
            }
        };
        let socket = CanSocket::open(iface).map_err(open_error)?;
        Ok(SocketCan {
            socket,
            iface: iface.to_string(),
        })
    }

    fn io_error(&self, operation: &'static str, source: io::Error) -> BusError {
        BusError::Io {
            iface: self.iface.clone(),
            operation,
            source,
        }
    }
}

impl Bus for SocketCan {
    fn send(&mut self, frame: &Frame) -> Result<(), BusError> {
        let out = if frame.is_remote() {
            socketcan::CanFrame::new_remote(frame.id(), frame.dlc())
        } else {
            socketcan::CanFrame::new(frame.id(), frame.data())
        };
        let Some(out) = out else {
            return Err(self.io_error("send", io::Error::other("frame not representable")));
        };
        // A full transmit queue (ENOBUFS) is transient: retry briefly.
        let mut attempts = 0;
        loop {
            match self.socket.write_frame(&out) {
                Ok(()) => return Ok(()),
                Err(e) if e.raw_os_error() == Some(ENOBUFS) && attempts < 1000 => {
                    attempts += 1;
                    std::thread::sleep(Duration::from_micros(50));
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.io_error("send", e)),
            }
        }
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<Frame>, BusError> {
        match self.socket.read_frame_timeout(timeout) {
            Ok(socketcan::CanFrame::Error(_)) => Ok(None),
            Ok(frame) => {
                let ours = if frame.is_remote_frame() {
                    <Frame as embedded_can::Frame>::new_remote(frame.id(), frame.dlc())
                } else {
                    <Frame as embedded_can::Frame>::new(frame.id(), frame.data())
                };
                Ok(ours)
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(self.io_error("receive", e)),
        }
    }

    fn name(&self) -> &str {
        &self.iface
    }
}
