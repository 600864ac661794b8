//! The driver of real (or emulated) modules on a CAN bus, and `identify`
//! on top of it.
//!
//! - [`driver`]: the sans-IO state machine: discovery by heartbeat, the
//!   control loop of setpoint ticks, moves along the joint-space line with
//!   joint-limit clamps and speed bounds, the back-off after a collision,
//!   the emergency stop on every error.
//! - [`session`]: a thread that runs the driver on a [`crate::bus::Bus`],
//!   logs every frame, and honours Ctrl-C; [`Session`] is its blocking
//!   handle.
//! - [`identify`](mod@identify): the identifier loop of `simulate` with the session in place
//!   of the plant.
//!
//! The protocol and the module behaviour it relies on are in
//! `docs/protocol.md`; the command and its configuration in
//! `docs/identify.md`.

pub mod config;
pub mod driver;
pub mod identify;
pub mod session;

pub use config::{BusOverrides, DriverConfig, ModuleSpec};
pub use driver::{Discovery, Driver, DriverError, Event, MoveReport, Stats};
pub use identify::{
    IdentifyError, IdentifyFailure, IdentifyOptions, IdentifyReport, Progress, identify,
};
pub use session::{FrameLog, Session, SessionSummary};
