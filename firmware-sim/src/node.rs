//! One emulated joint module: the state machine of `docs/protocol.md`
//! ("Module behaviour"), sans I/O.
//!
//! A node keeps its *reading* (the encoder value its servo drives to the
//! target) and maps it to the true joint position through its encoder error
//! ([`Encoder`]). Motion advances per setpoint, never per clock tick: each
//! setpoint is one control period, in which the reading moves towards the
//! target by at most speed limit × period. The clock only drives the
//! heartbeat and the watchdog.

use bodyschema_core::wire::{Faults, ModuleKind, NodeId, NodeState, State};
use std::time::Instant;

/// The encoder's error: a smooth function of the position, bounded by the
/// joint's accuracy Δq and zero at the start position (where the plant
/// takes the reading as exact):
/// `true = reading − Δq · sin(2π (reading − start) / wavelength)`.
///
/// A position-dependent error (eccentricity, nonlinearity) is what real
/// encoders have, and it makes the true position a function of the reading
/// alone, so a run does not depend on how many hold setpoints the host sent
/// between moves. With wavelengths of 0.5 rad and more and Δq below
/// 0.08 rad, the map from reading to true position is monotonic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoder {
    pub amplitude: f64,
    pub wavelength: f64,
    pub origin: f64,
}

impl Encoder {
    /// The true position at reading `reading`.
    pub fn true_position(&self, reading: f64) -> f64 {
        let phase = std::f64::consts::TAU * (reading - self.origin) / self.wavelength;
        reading - self.amplitude * phase.sin()
    }
}

/// What a node is, from the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeConfig {
    pub node: NodeId,
    pub name: String,
    pub kind: ModuleKind,
    /// Joint travel in wire units: setpoints outside it are a fault.
    pub lower: i32,
    pub upper: i32,
    /// rad/s or m/s.
    pub max_velocity: f64,
    pub serial: u32,
}

/// The latched collision: the direction the joint moved in when it touched,
/// and the reading where it stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub direction: f64,
    pub at: f64,
}

/// Counters of one node, for tests and the exit summary.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NodeRecord {
    pub setpoints: u64,
    pub replies: u64,
    pub heartbeats: u64,
    pub emergency_stops: u64,
    pub clear_faults: u64,
    pub contacts: u64,
    /// Setpoints whose target lay outside the joint's travel.
    pub out_of_limits: u64,
    pub watchdog_trips: u64,
    pub reboots: u64,
}

/// One module's state.
#[derive(Debug, Clone)]
pub struct Node {
    pub config: NodeConfig,
    pub encoder: Encoder,
    pub state: NodeState,
    pub faults: Faults,
    /// The encoder reading, rad or m.
    pub reading: f64,
    pub contact: Option<Contact>,
    pub watchdog_at: Option<Instant>,
    pub next_heartbeat: Instant,
    /// A muted node receives and moves but sends nothing.
    pub muted: bool,
    /// The sequence number of the setpoint answered last.
    pub last_sequence: Option<u16>,
    pub record: NodeRecord,
}

impl Node {
    pub fn new(config: NodeConfig, encoder: Encoder, reading: f64, now: Instant) -> Node {
        Node {
            config,
            encoder,
            state: NodeState::Booting,
            faults: Faults::NONE,
            reading,
            contact: None,
            watchdog_at: None,
            next_heartbeat: now,
            muted: false,
            last_sequence: None,
            record: NodeRecord::default(),
        }
    }

    /// The reading in wire units.
    pub fn reading_micro(&self) -> i32 {
        (self.reading * bodyschema_core::wire::POSITION_SCALE).round() as i32
    }

    pub fn true_position(&self) -> f64 {
        self.encoder.true_position(self.reading)
    }

    pub fn collision(&self) -> bool {
        self.contact.is_some()
    }

    /// The state reply to the setpoint numbered `sequence`.
    pub fn state_reply(&self, sequence: u16) -> State {
        State {
            node: self.config.node,
            position: self.reading_micro(),
            sequence,
            faults: self.faults,
            collision: self.collision(),
        }
    }

    /// Power lost and back: the power-on state, where it stands (the
    /// encoder is absolute), nothing latched, nothing remembered.
    pub fn reboot(&mut self) {
        self.record.reboots += 1;
        self.state = NodeState::Booting;
        self.faults = Faults::NONE;
        self.contact = None;
        self.watchdog_at = None;
        self.last_sequence = None;
    }

    /// Whether this node moves on setpoints in its current state.
    pub fn follows_setpoints(&self) -> bool {
        matches!(self.state, NodeState::Idle | NodeState::Tracking)
    }

    pub fn emergency_stop(&mut self) {
        self.record.emergency_stops += 1;
        self.state = NodeState::Stopped;
        self.faults |= Faults::EMERGENCY_STOP;
        self.watchdog_at = None;
    }

    pub fn clear_fault(&mut self) {
        self.record.clear_faults += 1;
        if self.state == NodeState::Booting {
            return;
        }
        // Every simulated fault's cause is gone once latched.
        self.faults = Faults::NONE;
        self.state = NodeState::Idle;
        self.watchdog_at = None;
    }

    /// The watchdog: holding with a latched fault once it expires.
    pub fn check_watchdog(&mut self, now: Instant) {
        if self.state == NodeState::Tracking && self.watchdog_at.is_some_and(|at| now >= at) {
            self.state = NodeState::Holding;
            self.faults |= Faults::WATCHDOG;
            self.watchdog_at = None;
            self.record.watchdog_trips += 1;
        }
    }
}
