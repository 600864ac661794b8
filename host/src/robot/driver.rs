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
//! times;
//! the info request at discovery is repeated the same way. Duplicated and
//! late replies are counted as stale and ignored.
//!
//! Any failure (a module silent, lost, faulted, restarted, a target not
//! reached, an abort from outside) queues the emergency stop, three times
//! over so that a lost frame does not leave a module running, and ends the
//! driver.

use super::config::DriverConfig;
use bodyschema_core::kinematics::JointVector;
use bodyschema_core::wire::{self, Faults, Heartbeat, Info, Message, Setpoint, State, Target};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fmt;
use std::time::{Duration, Instant};

use crate::bus::Frame;

/// Repeats of a tick's setpoints (and of the info request) before the
/// reply timeout ends the run.
pub const RETRIES: u32 = 3;

/// Copies of the emergency stop sent on a failure.
const EMERGENCY_STOP_COPIES: usize = 3;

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

/// A short stable name of a decode error's kind.
pub fn error_kind(error: &wire::Error) -> &'static str {
    match error {
        wire::Error::ExtendedId => "extended_id",
        wire::Error::RemoteFrame => "remote_frame",
        wire::Error::InvalidNode { .. } => "invalid_node",
        wire::Error::UnknownCommand { .. } => "unknown_command",
        wire::Error::BroadcastNotAllowed { .. } => "broadcast_not_allowed",
        wire::Error::BroadcastOnly { .. } => "broadcast_only",
        wire::Error::BadLength { .. } => "bad_length",
        wire::Error::InvalidValue { .. } => "invalid_value",
        wire::Error::Unencodable | wire::Error::NotFinite | wire::Error::OutOfRange => "other",
    }
}

/// The names of the bits set in `faults`, e.g. `watchdog, emergency stop`.
pub fn fault_names(faults: Faults) -> String {
    let names = [
        (Faults::WATCHDOG, "watchdog"),
        (Faults::EMERGENCY_STOP, "emergency stop"),
        (Faults::POSITION_LIMIT, "position limit"),
        (Faults::FOLLOWING_ERROR, "following error"),
        (Faults::ENCODER, "encoder"),
        (Faults::OVER_TEMPERATURE, "over temperature"),
        (Faults::SUPPLY, "supply"),
        (Faults::INTERNAL, "internal"),
    ];
    let set: Vec<&str> = names
        .iter()
        .filter(|(bit, _)| faults.contains(*bit))
        .map(|(_, name)| *name)
        .collect();
    if set.is_empty() {
        "none".into()
    } else {
        set.join(", ")
    }
}

/// Why the driver stopped. Module names are in the messages.
#[derive(Debug, Clone, PartialEq)]
pub enum DriverError {
    /// Discovery timed out or found modules that are not configured.
    Discovery {
        /// `node N (name)` of each expected module that sent no heartbeat.
        missing: Vec<String>,
        /// Node ids that sent heartbeats but are not configured.
        unexpected: Vec<u8>,
        waited: Duration,
    },
    /// Modules that did not answer the info request.
    NoInfo { missing: Vec<String> },
    /// A module's info frame does not match the configuration.
    InfoMismatch { module: String, message: String },
    /// A module's heartbeat position is outside its joint limits.
    OutsideLimits { module: String, position: f64 },
    /// Modules that did not answer a setpoint in time.
    NoReply {
        modules: Vec<String>,
        sequence: u16,
        timeout: Duration,
    },
    /// A module's heartbeat stopped.
    Lost { module: String, silent: Duration },
    /// A module's heartbeat says it is in its power-on state again.
    Restarted { module: String },
    /// A module reported a fault.
    ModuleFault { module: String, faults: Faults },
    /// A module did not reach its goal in time.
    NotReached {
        module: String,
        reading: f64,
        goal: f64,
    },
    /// A module still reports a collision after backing off.
    StillInContact { modules: Vec<String> },
    /// The target is not one finite value per module.
    BadTarget,
    /// Ctrl-C, or the caller's interrupt flag.
    Interrupted,
    /// The bus failed.
    Bus(String),
    /// The driver's user went away, or gave up for a reason of its own.
    Aborted(String),
}

impl fmt::Display for DriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriverError::Discovery {
                missing,
                unexpected,
                waited,
            } => {
                write!(f, "discovery failed after {:.1} s:", waited.as_secs_f64())?;
                if !missing.is_empty() {
                    write!(f, " no heartbeat from {}", missing.join(", "))?;
                }
                if !unexpected.is_empty() {
                    if !missing.is_empty() {
                        f.write_str(";")?;
                    }
                    let nodes: Vec<String> = unexpected.iter().map(u8::to_string).collect();
                    write!(
                        f,
                        " heartbeats from node(s) {} that the configuration does not have",
                        nodes.join(", ")
                    )?;
                }
                Ok(())
            }
            DriverError::NoInfo { missing } => {
                write!(f, "no info frame from {}", missing.join(", "))
            }
            DriverError::InfoMismatch { module, message } => write!(f, "{module}: {message}"),
            DriverError::OutsideLimits { module, position } => write!(
                f,
                "{module} is at {position:.6}, outside its joint limits: move it inside by hand first"
            ),
            DriverError::NoReply {
                modules,
                sequence,
                timeout,
            } => write!(
                f,
                "{} sent no state reply to setpoint {sequence} within {} ms ({RETRIES} repeats)",
                modules.join(", "),
                timeout.as_millis()
            ),
            DriverError::Restarted { module } => write!(
                f,
                "{module} restarted during the run (its heartbeat reports the power-on state): \
                 what it did since is unknown"
            ),
            DriverError::Lost { module, silent } => write!(
                f,
                "{module} was lost: no heartbeat for {} ms",
                silent.as_millis()
            ),
            DriverError::ModuleFault { module, faults } => {
                write!(f, "{module} reports a fault: {}", fault_names(*faults))
            }
            DriverError::NotReached {
                module,
                reading,
                goal,
            } => write!(
                f,
                "{module} did not reach its goal {goal:.6} (it reads {reading:.6})"
            ),
            DriverError::StillInContact { modules } => write!(
                f,
                "{} still report a collision after backing off to the move's start",
                modules.join(", ")
            ),
            DriverError::BadTarget => f.write_str("the target is not one finite value per module"),
            DriverError::Interrupted => f.write_str("interrupted"),
            DriverError::Bus(message) => f.write_str(message),
            DriverError::Aborted(reason) => f.write_str(reason),
        }
    }
}

impl std::error::Error for DriverError {}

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
enum Stage {
    Forward {
        from: Vec<i32>,
        to: Vec<i32>,
        periods: u32,
        k: u32,
    },
    Stop,
    Back {
        from: Vec<i32>,
        periods: u32,
        k: u32,
    },
    Settle {
        goal: Vec<i32>,
        after_contact: bool,
        count: u32,
    },
}

#[derive(Debug, Clone)]
struct Motion {
    stage: Stage,
    start: Vec<i32>,
    /// The readings of the latest tick.
    last: Vec<i32>,
    started: Instant,
    travelled: f64,
    periods: u32,
    collided: bool,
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

    pub fn is_failed(&self) -> bool {
        matches!(self.phase, Phase::Failed)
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
                *self.stats.invalid.entry(error_kind(&error)).or_insert(0) += 1;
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

    fn missing(&self, seen: impl Fn(&NodeStatus) -> bool) -> Vec<String> {
        self.nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| !seen(n))
            .map(|(i, _)| self.cfg.label(i))
            .collect()
    }

    fn poll_discovery(&mut self, now: Instant, complete_at: Option<Instant>) -> Option<Instant> {
        let all_seen = self.nodes.iter().all(|n| n.heartbeat.is_some());
        let timeout_at = self.started + self.cfg.discovery_timeout;
        if all_seen {
            let complete_at = complete_at.unwrap_or(now + self.cfg.discovery_grace);
            self.phase = Phase::Discovering {
                complete_at: Some(complete_at),
            };
            if now < complete_at {
                return Some(complete_at);
            }
            if !self.unexpected.is_empty() {
                self.abort(DriverError::Discovery {
                    missing: Vec::new(),
                    unexpected: self.unexpected.iter().copied().collect(),
                    waited: now - self.started,
                });
                return None;
            }
            for (index, status) in self.nodes.iter().enumerate() {
                let (Some(hb), Some(spec)) = (&status.heartbeat, self.cfg.modules.get(index))
                else {
                    continue;
                };
                if !(spec.lower..=spec.upper).contains(&hb.position) {
                    let error = DriverError::OutsideLimits {
                        module: self.cfg.label(index),
                        position: f64::from(wire::position_from_micro(hb.position)),
                    };
                    self.abort(error);
                    return None;
                }
            }
            // Resume: clear latched faults (a previous run ends with the
            // watchdog's), then ask every module who it is.
            self.send(Message::ClearFault {
                target: Target::All,
            });
            self.send(Message::InfoRequest {
                target: Target::All,
            });
            let deadline = now + self.cfg.reply_timeout;
            let retry_at = now + self.retry_interval();
            self.phase = Phase::Querying {
                deadline,
                retry_at,
                retries: 0,
            };
            return Some(retry_at);
        }
        if now >= timeout_at {
            self.abort(DriverError::Discovery {
                missing: self.missing(|n| n.heartbeat.is_some()),
                unexpected: self.unexpected.iter().copied().collect(),
                waited: now - self.started,
            });
            return None;
        }
        Some(timeout_at)
    }

    /// How long a tick or the info request waits before it is repeated.
    fn retry_interval(&self) -> Duration {
        self.cfg.reply_timeout / (RETRIES + 1)
    }

    fn poll_query(
        &mut self,
        now: Instant,
        deadline: Instant,
        retry_at: Instant,
        retries: u32,
    ) -> Option<Instant> {
        if self.nodes.iter().all(|n| n.info.is_some()) {
            for (index, status) in self.nodes.iter().enumerate() {
                let (Some(info), Some(spec)) = (&status.info, self.cfg.modules.get(index)) else {
                    continue;
                };
                let message = if info.protocol != wire::PROTOCOL_VERSION {
                    Some(format!(
                        "speaks protocol revision {}, this host revision {}",
                        info.protocol,
                        wire::PROTOCOL_VERSION
                    ))
                } else if info.kind != spec.kind {
                    Some(format!(
                        "is a {:?} module, the configuration says {:?}",
                        info.kind, spec.kind
                    ))
                } else {
                    None
                };
                if let Some(message) = message {
                    let module = self.cfg.label(index);
                    self.abort(DriverError::InfoMismatch { module, message });
                    return None;
                }
            }
            let discovery = Discovery {
                heartbeats: self.nodes.iter().filter_map(|n| n.heartbeat).collect(),
                infos: self.nodes.iter().filter_map(|n| n.info).collect(),
                waited: now - self.started,
            };
            self.events.push_back(Event::Discovered(discovery));
            let hold: Vec<i32> = self
                .nodes
                .iter()
                .map(|n| n.heartbeat.map_or(0, |h| h.position))
                .collect();
            self.phase = Phase::Priming;
            self.queued = Some((hold, now));
            return self.poll_ticks(now);
        }
        if now >= deadline {
            let missing = self.missing(|n| n.info.is_some());
            self.abort(DriverError::NoInfo { missing });
            return None;
        }
        if now >= retry_at && retries < RETRIES {
            // The clear fault may have been lost too: both again, to the
            // modules that have not answered.
            let silent: Vec<_> = self
                .cfg
                .modules
                .iter()
                .zip(&self.nodes)
                .filter(|(_, n)| n.info.is_none())
                .map(|(m, _)| m.node)
                .collect();
            for node in silent {
                self.send(Message::ClearFault {
                    target: Target::Node(node),
                });
                self.send(Message::InfoRequest {
                    target: Target::Node(node),
                });
                self.stats.retransmitted += 1;
            }
            let retry_at = now + self.retry_interval();
            self.phase = Phase::Querying {
                deadline,
                retry_at,
                retries: retries + 1,
            };
            return Some(retry_at.min(deadline));
        }
        Some(if retries < RETRIES {
            retry_at.min(deadline)
        } else {
            deadline
        })
    }

    fn poll_ticks(&mut self, now: Instant) -> Option<Instant> {
        // A module whose heartbeat stopped.
        let mut next = None::<Instant>;
        let lost = self.nodes.iter().enumerate().find_map(|(i, n)| {
            let last = n.last_heartbeat?;
            (now.saturating_duration_since(last) > self.cfg.heartbeat_timeout)
                .then(|| (i, now.saturating_duration_since(last)))
        });
        if let Some((index, silent)) = lost {
            let module = self.cfg.label(index);
            self.abort(DriverError::Lost { module, silent });
            return None;
        }
        for n in &self.nodes {
            if let Some(last) = n.last_heartbeat {
                next = earliest(next, last + self.cfg.heartbeat_timeout);
            }
        }
        if let Some(tick) = &self.tick {
            let deadline = tick.sent_at + self.cfg.reply_timeout;
            if now >= deadline {
                let sequence = tick.sequence;
                let modules = self.missing(|n| n.reply.is_some());
                self.abort(DriverError::NoReply {
                    modules,
                    sequence,
                    timeout: self.cfg.reply_timeout,
                });
                return None;
            }
            if now >= tick.retry_at && tick.retries < RETRIES {
                self.repeat_tick(now);
            }
            let retry_at = self
                .tick
                .as_ref()
                .filter(|t| t.retries < RETRIES)
                .map_or(deadline, |t| t.retry_at.min(deadline));
            return earliest(next, retry_at);
        }
        // A move replaces the next hold tick.
        if matches!(self.phase, Phase::Holding)
            && let Some(goal) = self.pending_move.take()
        {
            self.start_motion(now, goal);
        }
        match self.queued.take() {
            Some((targets, at)) if now >= at => {
                self.send_tick(now, targets);
                earliest(next, now + self.cfg.reply_timeout)
            }
            Some((targets, at)) => {
                self.queued = Some((targets, at));
                earliest(next, at)
            }
            None => next,
        }
    }

    /// The outstanding tick's setpoints again, same sequence number.
    fn repeat_tick(&mut self, now: Instant) {
        let retry_at = now + self.retry_interval();
        let Some(tick) = &mut self.tick else {
            return;
        };
        tick.retries += 1;
        tick.retry_at = retry_at;
        let sequence = tick.sequence;
        // To every module: the ones that have answered answer again and
        // their watchdogs stay fed.
        for (spec, &target) in self.cfg.modules.iter().zip(&self.commanded) {
            let setpoint = Setpoint {
                node: spec.node,
                position: target.clamp(spec.lower, spec.upper),
                speed_limit: spec.speed_limit,
                sequence,
            };
            if let Ok(frame) = Message::Setpoint(setpoint).encode::<Frame>() {
                self.transmit.push_back(frame);
                self.stats.setpoints += 1;
                self.stats.retransmitted += 1;
            }
        }
    }

    fn send_tick(&mut self, now: Instant, targets: Vec<i32>) {
        self.sequence = self.sequence.wrapping_add(1);
        self.stats.ticks += 1;
        for (spec, &target) in self.cfg.modules.iter().zip(&targets) {
            let position = target.clamp(spec.lower, spec.upper);
            if position != target {
                self.stats.clamped += 1;
            }
            let setpoint = Setpoint {
                node: spec.node,
                position,
                speed_limit: spec.speed_limit,
                sequence: self.sequence,
            };
            if let Ok(frame) = Message::Setpoint(setpoint).encode::<Frame>() {
                self.transmit.push_back(frame);
                self.stats.setpoints += 1;
            }
        }
        for n in &mut self.nodes {
            n.reply = None;
        }
        self.commanded = targets;
        self.tick = Some(Tick {
            sequence: self.sequence,
            sent_at: now,
            retry_at: now + self.retry_interval(),
            retries: 0,
        });
    }

    fn readings(&self) -> Vec<i32> {
        self.nodes.iter().map(|n| n.reading).collect()
    }

    fn reached(&self, goal: &[i32]) -> bool {
        self.nodes.iter().zip(goal).all(|(n, &g)| {
            (i64::from(n.reading) - i64::from(g)).abs() <= i64::from(self.cfg.tolerance)
        })
    }

    fn any_collision(&self) -> bool {
        self.nodes
            .iter()
            .any(|n| n.reply.is_some_and(|r| r.collision))
    }

    /// Control periods the line from `from` to `to` takes at the joints'
    /// speeds.
    fn line_periods(&self, from: &[i32], to: &[i32]) -> u32 {
        let periods = from
            .iter()
            .zip(to)
            .zip(&self.cfg.modules)
            .map(|((&a, &b), m)| {
                let distance = (f64::from(b) - f64::from(a)).abs();
                let per_period = m.speed * self.cfg.period * wire::POSITION_SCALE;
                distance / per_period
            })
            .fold(0.0f64, f64::max);
        periods.ceil().clamp(1.0, f64::from(u32::MAX)) as u32
    }

    fn start_motion(&mut self, now: Instant, goal: Vec<i32>) {
        let from = self.readings();
        let periods = self.line_periods(&from, &goal);
        let first = line_point(&from, &goal, 1, periods);
        self.queued = Some((first, now));
        self.phase = Phase::Moving(Box::new(Motion {
            stage: Stage::Forward {
                from: from.clone(),
                to: goal,
                periods,
                k: 1,
            },
            last: from.clone(),
            start: from,
            started: now,
            travelled: 0.0,
            periods: 0,
            collided: false,
        }));
    }

    fn complete_tick(&mut self, now: Instant) {
        let Some(tick) = self.tick.take() else {
            return;
        };
        self.completed_ticks += 1;
        let fault = self.nodes.iter().enumerate().find_map(|(i, n)| {
            let faults = n.reply?.faults;
            (!faults.is_empty()).then_some((i, faults))
        });
        if let Some((index, faults)) = fault {
            let module = self.cfg.label(index);
            self.abort(DriverError::ModuleFault { module, faults });
            return;
        }
        if self.finishing {
            self.phase = Phase::Done;
            return;
        }
        let moving_at = tick.sent_at + self.cfg.tick_wall;
        let holding_at = tick.sent_at + self.cfg.keepalive_wall;
        match std::mem::replace(&mut self.phase, Phase::Holding) {
            Phase::Priming => {
                self.events.push_back(Event::Ready {
                    reading: self.readings(),
                });
                self.queued = Some((self.readings(), holding_at));
            }
            Phase::Holding => {
                self.queued = Some((self.commanded.clone(), holding_at));
            }
            Phase::Moving(mut motion) => {
                motion.periods += 1;
                // Travelled: the path of the readings, tick to tick.
                let current = self.readings();
                motion.travelled += distance(&motion.last, &current);
                motion.last = current;
                self.advance(now, motion, moving_at, holding_at);
            }
            other => self.phase = other,
        }
    }

    fn advance(
        &mut self,
        now: Instant,
        mut motion: Box<Motion>,
        moving_at: Instant,
        holding_at: Instant,
    ) {
        let collision = self.any_collision();
        let readings = self.readings();
        let next = match &mut motion.stage {
            Stage::Forward {
                from,
                to,
                periods,
                k,
            } => {
                if collision {
                    motion.collided = true;
                    motion.stage = Stage::Stop;
                    readings.clone()
                } else if *k < *periods {
                    *k += 1;
                    line_point(from, to, *k, *periods)
                } else {
                    let goal = std::mem::take(to);
                    motion.stage = Stage::Settle {
                        goal: goal.clone(),
                        after_contact: false,
                        count: 0,
                    };
                    return self.settle(now, motion, moving_at, holding_at);
                }
            }
            Stage::Stop => {
                let periods = self.line_periods(&readings, &motion.start);
                let first = line_point(&readings, &motion.start, 1, periods);
                motion.stage = Stage::Back {
                    from: readings.clone(),
                    periods,
                    k: 1,
                };
                first
            }
            Stage::Back { from, periods, k } => {
                if *k < *periods {
                    *k += 1;
                    line_point(from, &motion.start, *k, *periods)
                } else {
                    motion.stage = Stage::Settle {
                        goal: motion.start.clone(),
                        after_contact: true,
                        count: 0,
                    };
                    return self.settle(now, motion, moving_at, holding_at);
                }
            }
            Stage::Settle { .. } => return self.settle(now, motion, moving_at, holding_at),
        };
        self.queued = Some((next, moving_at));
        self.phase = Phase::Moving(motion);
    }

    fn settle(
        &mut self,
        now: Instant,
        mut motion: Box<Motion>,
        moving_at: Instant,
        holding_at: Instant,
    ) {
        let collision = self.any_collision();
        let Stage::Settle {
            goal,
            after_contact,
            count,
        } = &mut motion.stage
        else {
            return;
        };
        if !*after_contact && collision {
            // The contact came as the joints closed in on the target.
            motion.collided = true;
            motion.stage = Stage::Stop;
            self.queued = Some((self.readings(), moving_at));
            self.phase = Phase::Moving(motion);
            return;
        }
        if self.reached(goal) && !(*after_contact && collision) {
            let goal = std::mem::take(goal);
            self.events.push_back(Event::MoveDone(MoveReport {
                collided: motion.collided,
                reading: self.readings(),
                travelled: motion.travelled,
                periods: motion.periods,
                wall: now - motion.started,
            }));
            self.queued = Some((goal, holding_at));
            self.phase = Phase::Holding;
            return;
        }
        *count += 1;
        if *count > self.cfg.settle_periods {
            let error = if self.reached(goal) {
                let modules = self
                    .nodes
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| n.reply.is_some_and(|r| r.collision))
                    .map(|(i, _)| self.cfg.label(i))
                    .collect();
                DriverError::StillInContact { modules }
            } else {
                let (index, reading, g) = self
                    .nodes
                    .iter()
                    .zip(goal.iter())
                    .enumerate()
                    .map(|(i, (n, &g))| (i, n.reading, g))
                    .max_by_key(|(_, r, g)| (i64::from(*r) - i64::from(*g)).abs())
                    .unwrap_or((0, 0, 0));
                DriverError::NotReached {
                    module: self.cfg.label(index),
                    reading: f64::from(wire::position_from_micro(reading)),
                    goal: f64::from(wire::position_from_micro(g)),
                }
            };
            self.abort(error);
            return;
        }
        let goal = goal.clone();
        self.queued = Some((goal, moving_at));
        self.phase = Phase::Moving(motion);
    }
}

fn earliest(a: Option<Instant>, b: Instant) -> Option<Instant> {
    Some(a.map_or(b, |a| a.min(b)))
}

/// Point `k` of `periods` on the line from `from` to `to`, rounded.
fn line_point(from: &[i32], to: &[i32], k: u32, periods: u32) -> Vec<i32> {
    let t = f64::from(k) / f64::from(periods.max(1));
    from.iter()
        .zip(to)
        .map(|(&a, &b)| {
            let (a, b) = (f64::from(a), f64::from(b));
            (a + (b - a) * t).round() as i32
        })
        .collect()
}

/// Joint-space distance between two readings, in radians (or metres).
fn distance(a: &[i32], b: &[i32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = (f64::from(y) - f64::from(x)) / wire::POSITION_SCALE;
            d * d
        })
        .sum::<f64>()
        .sqrt()
}
