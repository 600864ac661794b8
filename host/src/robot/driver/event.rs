//! What the driver hands its user besides frames: events, the reports
//! they carry, and counters over the driver's life.

use bodyschema_core::wire::{Heartbeat, Info};
use std::collections::BTreeMap;
use std::time::Duration;

use super::DriverError;

/// What the driver tells its user.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Every expected module answered; faults cleared, infos checked.
    Discovered(Discovery),
    /// The first tick is complete: the exact start readings (wire units).
    Ready { reading: Vec<i32> },
    /// A move is over: at the target, or back at its start after a contact.
    MoveDone(MoveReport),
    /// The driver stopped; the emergency stop is queued.
    Failed(DriverError),
}

/// What discovery found.
#[derive(Debug, Clone, PartialEq)]
pub struct Discovery {
    /// The latest heartbeat of each module, in module order.
    pub heartbeats: Vec<Heartbeat>,
    /// The info frame of each module, in module order.
    pub infos: Vec<Info>,
    /// From the start of discovery to the last info frame.
    pub waited: Duration,
}

/// One finished move.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveReport {
    pub collided: bool,
    /// The readings at the end (wire units), in module order.
    pub reading: Vec<i32>,
    /// Joint-space distance of the readings over the move, there and back.
    pub travelled: f64,
    /// Control periods (ticks) the move took.
    pub periods: u32,
    pub wall: Duration,
}

/// Counters over the driver's life.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stats {
    pub frames_sent: u64,
    pub frames_received: u64,
    pub setpoints: u64,
    pub ticks: u64,
    /// Setpoints whose target had to be clamped to the joint limits.
    pub clamped: u64,
    /// Frames that are not messages of the protocol, by error kind.
    pub invalid: BTreeMap<&'static str, u64>,
    /// Valid module frames from nodes that are not in the configuration.
    pub unknown_node: u64,
    /// State replies that do not answer the outstanding tick.
    pub stale_replies: u64,
    /// Setpoints and info requests sent again for want of a reply.
    pub retransmitted: u64,
    /// Valid host commands from another sender on the bus.
    pub foreign_commands: u64,
}

impl Stats {
    pub fn invalid_total(&self) -> u64 {
        self.invalid.values().sum()
    }
}
