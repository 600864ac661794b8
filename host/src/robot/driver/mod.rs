//! The robot driver's state machine, sans I/O: frames and the time go in,
//! frames and events come out. [`super::Session`] runs it on a bus.
//!
//! The driver discovers the modules by their heartbeats, clears their
//! latched faults, checks their info frames, and then runs a control loop
//! of *ticks*: one setpoint to every module with one shared sequence
//! number, then the state replies of all of them. A tick is complete when
//! every module has answered; the next one goes out one control period
//! (scaled by the speed factor) after the previous one was sent, or at once
//! if that time has passed, so with a large speed factor the loop runs in
//! lock-step with the replies.
//!
//! A move ([`Driver::move_to`]) streams the points of the straight
//! joint-space line from the current reading to the target, each joint at
//! most at its speed (a fraction of its velocity limit) per control period,
//! every setpoint clamped to the joint limits. A collision flag in any reply
//! stops the line: one hold tick at the readings, then the line back to the
//! move's start, then hold there until every flag has cleared. Between
//! moves the driver keeps streaming hold setpoints (at most one tick per
//! millisecond), so that the modules' watchdogs stay fed while the
//! identifier computes the next test.
//!
//! A lost frame costs a retry, not the run: a tick whose replies are not
//! all in after a quarter of the reply timeout sends its setpoints again,
//! with the same sequence number, to every module (a module answers a
//! repeat without moving, and its watchdog stays fed), up to [`RETRIES`]
//! times; the info request at discovery is repeated the same way.
//! Duplicated and late replies are counted as stale and ignored.
//!
//! Any failure (a module silent, lost, faulted, restarted, a target not
//! reached, an abort from outside) queues the emergency stop, three times
//! over so that a lost frame does not leave a module running, and ends the
//! driver.
//!
//! - [`event`]: what comes out besides frames: events, reports, counters;
//! - [`error`]: why the driver stopped;
//! - `discovery`: heartbeats, fault clearing, info checks;
//! - `ticks`: the control loop of setpoint ticks and their replies;
//! - `motion`: a move's line, the stop and back-off at a contact, settling.

mod discovery;
pub mod error;
pub mod event;
mod motion;
mod ticks;

#[cfg(test)]
mod tests;

pub use error::DriverError;
pub use event::{Discovery, Event, MoveReport, Stats};

use super::config::DriverConfig;
use crate::bus::Frame;
use bodyschema_core::kinematics::JointVector;
use bodyschema_core::wire::{self, Heartbeat, Info, Message, State};
use motion::Motion;
use std::collections::{BTreeSet, VecDeque};
use std::time::Instant;

/// Repeats of a tick's setpoints (and of the info request) before the
/// reply timeout ends the run.
pub const RETRIES: u32 = 3;

/// Copies of the emergency stop sent on a failure.
const EMERGENCY_STOP_COPIES: usize = 3;

#[derive(Debug, Clone, Default)]
struct NodeStatus {
    last_heartbeat: Option<Instant>,
    heartbeat: Option<Heartbeat>,
    info: Option<Info>,
    /// The latest state reply of the current tick.
    reply: Option<State>,
    /// The latest reading, wire units.
    reading: i32,
}

#[derive(Debug, Clone)]
struct Tick {
    sequence: u16,
    sent_at: Instant,
    /// When the setpoints go again to the modules that have not answered.
    retry_at: Instant,
    retries: u32,
}

#[derive(Debug, Clone)]
enum Phase {
    Discovering {
        complete_at: Option<Instant>,
    },
    Querying {
        deadline: Instant,
        retry_at: Instant,
        retries: u32,
    },
    Priming,
    Holding,
    Moving(Box<Motion>),
    Failed,
    Done,
}

/// The driver. See the module documentation.
#[derive(Debug)]
pub struct Driver {
    cfg: DriverConfig,
    phase: Phase,
    nodes: Vec<NodeStatus>,
    unexpected: BTreeSet<u8>,
    started: Instant,
    tick: Option<Tick>,
    sequence: u16,
    /// Targets of the next tick, and when it may go out.
    queued: Option<(Vec<i32>, Instant)>,
    /// The targets of the latest tick.
    commanded: Vec<i32>,
    pending_move: Option<Vec<i32>>,
    /// Finishing: no new ticks, done once the outstanding one is answered.
    finishing: bool,
    /// Ticks every module has answered.
    completed_ticks: u64,
    transmit: VecDeque<Frame>,
    events: VecDeque<Event>,
    stats: Stats,
}

impl Driver {
    /// A driver that starts discovering at `now`.
    pub fn new(cfg: DriverConfig, now: Instant) -> Driver {
        let n = cfg.modules.len();
        Driver {
            cfg,
            phase: Phase::Discovering { complete_at: None },
            nodes: vec![NodeStatus::default(); n],
            unexpected: BTreeSet::new(),
            started: now,
            tick: None,
            sequence: 0,
            queued: None,
            commanded: vec![0; n],
            pending_move: None,
            finishing: false,
            completed_ticks: 0,
            transmit: VecDeque::new(),
            events: VecDeque::new(),
            stats: Stats::default(),
        }
    }

    pub fn config(&self) -> &DriverConfig {
        &self.cfg
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Failed or done: nothing more will be sent, except what is queued.
    pub fn is_finished(&self) -> bool {
        matches!(self.phase, Phase::Failed | Phase::Done)
    }

    /// The next frame to put on the bus.
    pub fn poll_transmit(&mut self) -> Option<Frame> {
        let frame = self.transmit.pop_front()?;
        self.stats.frames_sent += 1;
        Some(frame)
    }

    pub fn poll_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// Stops streaming without an emergency stop: the modules hold on their
    /// watchdogs. For the end of a successful run. An outstanding tick is
    /// answered first (so that every setpoint sent has its reply in the
    /// log); a module that does not answer it is still an error.
    pub fn finish(&mut self) {
        if self.is_finished() {
            return;
        }
        self.queued = None;
        self.pending_move = None;
        if self.tick.is_some() {
            self.finishing = true;
        } else {
            self.phase = Phase::Done;
        }
    }

    /// Queues the emergency stop and ends the driver with `error`.
    pub fn abort(&mut self, error: DriverError) {
        if self.is_finished() {
            return;
        }
        for _ in 0..EMERGENCY_STOP_COPIES {
            self.send(Message::EmergencyStop);
        }
        self.phase = Phase::Failed;
        self.queued = None;
        self.events.push_back(Event::Failed(error));
    }

    /// Starts a move to `target` (clamped to the joint limits) as soon as
    /// the current tick is complete. Only between moves.
    pub fn move_to(&mut self, target: &JointVector) -> Result<(), DriverError> {
        if target.len() != self.cfg.modules.len() || !target.is_finite() {
            return Err(DriverError::BadTarget);
        }
        let goal = target
            .as_slice()
            .iter()
            .zip(&self.cfg.modules)
            .map(|(&q, m)| {
                wire::position_to_micro_saturating(q)
                    .unwrap_or(m.lower)
                    .clamp(m.lower, m.upper)
            })
            .collect();
        match self.phase {
            Phase::Holding if self.pending_move.is_none() => {
                self.pending_move = Some(goal);
                Ok(())
            }
            _ => Err(DriverError::Aborted(
                "move_to while the driver is not holding between moves".into(),
            )),
        }
    }

    fn send(&mut self, message: Message) {
        if let Ok(frame) = message.encode::<Frame>() {
            self.transmit.push_back(frame);
        }
    }

    /// Feeds one received frame.
    pub fn handle_frame(&mut self, now: Instant, frame: &Frame) {
        self.stats.frames_received += 1;
        let message = match Message::decode(frame) {
            Ok(message) => message,
            Err(error) => {
                *self.stats.invalid.entry(error.kind()).or_insert(0) += 1;
                return;
            }
        };
        let Some(source) = message.source() else {
            self.stats.foreign_commands += 1;
            return;
        };
        let Some(index) = self.cfg.index_of(source) else {
            self.stats.unknown_node += 1;
            if let (Message::Heartbeat(_), Phase::Discovering { .. }) = (message, &self.phase) {
                self.unexpected.insert(source.get());
            }
            return;
        };
        let Some(status) = self.nodes.get_mut(index) else {
            return;
        };
        match message {
            Message::Heartbeat(hb) => {
                status.last_heartbeat = Some(now);
                status.heartbeat = Some(hb);
                // Running, a module is never booting, nor idle once it has
                // answered a setpoint (two complete ticks: a heartbeat sent
                // before the first may arrive after it).
                let running = matches!(
                    self.phase,
                    Phase::Priming | Phase::Holding | Phase::Moving(_)
                );
                let restarted = hb.state == wire::NodeState::Booting
                    || (hb.state == wire::NodeState::Idle && self.completed_ticks >= 2);
                if running && restarted {
                    let module = self.cfg.label(index);
                    self.abort(DriverError::Restarted { module });
                }
            }
            Message::Info(info) => status.info = Some(info),
            Message::State(state) => {
                let current = self
                    .tick
                    .as_ref()
                    .is_some_and(|t| t.sequence == state.sequence);
                if current && status.reply.is_none() {
                    status.reply = Some(state);
                    status.reading = state.position;
                    if self.nodes.iter().all(|n| n.reply.is_some()) {
                        self.complete_tick(now);
                    }
                } else {
                    self.stats.stale_replies += 1;
                }
            }
            _ => {}
        }
    }

    /// Advances timers and phases. Returns when to call again at the
    /// latest; `None` once finished.
    pub fn poll(&mut self, now: Instant) -> Option<Instant> {
        match &self.phase {
            Phase::Failed | Phase::Done => None,
            Phase::Discovering { complete_at } => self.poll_discovery(now, *complete_at),
            Phase::Querying {
                deadline,
                retry_at,
                retries,
            } => self.poll_query(now, *deadline, *retry_at, *retries),
            Phase::Priming | Phase::Holding | Phase::Moving(_) => self.poll_ticks(now),
        }
    }
}

fn earliest(a: Option<Instant>, b: Instant) -> Option<Instant> {
    Some(a.map_or(b, |a| a.min(b)))
}
