//! bodyschema-sim: every module of a robot as a CAN node, the "robot" that
//! `bodyschema identify` drives when there is no hardware.
//!
//! Each node sends heartbeats at 10 Hz and one state reply per setpoint,
//! tracks its setpoint within its velocity limit, reports its encoder
//! reading (within ±Δq of the true position), raises the collision flag
//! from the core's [`Plant`](bodyschema_core::plant::Plant) (motion blocks
//! at contact; the flag stays raised until the joint is commanded back into
//! free space), runs a watchdog and obeys the emergency stop: the module
//! behaviour of `docs/protocol.md`.
//!
//! Like a module's firmware, the simulator depends on the core alone: it
//! speaks [`bodyschema_core::wire`] in any [`embedded_can::Frame`], and is
//! given its robot as the core's [`Robot`](bodyschema_core::kinematics::Robot)
//! ([`SimSetup`]). It does no I/O: reading a configuration, the clock and
//! a bus is the caller's (the `bodyschema-sim` command and `bodyschema
//! identify --loopback`, in the `bodyschema` crate).
//!
//! - [`node`]: one module's state and encoder;
//! - [`sim`]: all modules and the plant.
//!
//! Motion advances per setpoint received (one control period each), never
//! per clock tick, so a run's result does not depend on scheduling; only
//! heartbeats and the watchdog read the instants the caller passes.

pub mod node;
pub mod sim;

pub use sim::{NodeSummary, SimOptions, SimReport, SimSetup, SimStats, Simulator};

#[cfg(test)]
mod tests;
