//! Every module of the chain on one bus: the nodes, and the core's plant
//! that tells whether the true robot touches anything.
//!
//! [`Simulator`] is sans I/O: [`Simulator::handle_frame`] takes a received
//! frame, [`Simulator::poll`] runs heartbeats and watchdogs, and both append
//! the frames to send.
//!
//! The physics advances one control period at a time, for all joints
//! together. The host sends every module one setpoint per period, all with
//! the same sequence number; the simulator collects them (a *batch*) and,
//! once every module has its setpoint, moves all joints at once along the
//! straight segment from their readings to their new per-period targets,
//! checking contact in steps no larger than the plant increment. A step
//! that would touch is not taken: the whole robot stops at the last free
//! point, as a contact stops a real arm, and every module that was moving
//! latches its collision flag; the true robot never rests in contact. Then
//! it answers every setpoint of the batch, in node order. Moving the joints
//! together (rather than one module after the other) makes the path the
//! true straight line, so the back-off retraces the way in exactly.
//!
//! The collision sensor may err ([`SensorNoise`]), once per test: a test
//! is a run of control periods that move the joints, starting from rest
//! with no flag raised (a back-off after a contact is not one). A false
//! contact raises the flag of every moving module in the test's first
//! period, before it moves. A missed contact leaves the flag down when the
//! arm touches: the arm still stops there, and every moving module latches
//! `FOLLOWING_ERROR` (it cannot follow, and detected no contact), which
//! the host answers with the emergency stop.
//!
//! A setpoint whose sequence number is not newer than that of the one a
//! module answered last (within half the 16-bit range) is a repeat (a host
//! retrying after a lost frame, a duplicated frame) or a late copy: the
//! module answers it with its current state and does not move (a repeat
//! feeds the watchdog). A copy of a setpoint still waiting in the batch is
//! answered with the batch.
//!
//! A batch also ends, incomplete, when a module gets a second setpoint or
//! one with another sequence number, or [`BATCH_TIMEOUT`] after its first
//! setpoint: a host that addresses one module alone (or `cansend`) still
//! gets its replies.

use crate::node::{Contact, Encoder, Node, NodeConfig};
use bodyschema_core::kinematics::{JointVector, Model, Robot};
use bodyschema_core::plant::{Plant, SensorNoise};
use bodyschema_core::sensor::SensorPdf;
use bodyschema_core::wire::{
    self, FirmwareVersion, Heartbeat, Info, Message, ModuleKind, NodeId, NodeState, Setpoint,
    Target,
};
use bodyschema_core::world::World;
use embedded_can::Frame;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The modules as built, from the caller's description: the robot (its
/// modules' joints and links), the world its plant checks for contact, the
/// start configuration, each module's node id and name, and the clocks.
#[derive(Debug, Clone)]
pub struct SimSetup {
    pub robot: Robot,
    pub world: World,
    /// Where every joint stands at power-on, module order.
    pub start: JointVector,
    /// Node id of every module, module order.
    pub nodes: Vec<NodeId>,
    /// Name of every module, module order (for reports).
    pub names: Vec<String>,
    /// Step of the plant's contact checks along a motion, rad or m.
    pub plant_increment: f32,
    /// Where a joint may really be when its encoder reads a command (the
    /// plant's draws).
    pub sensor: SensorPdf,
    /// Robot time of one setpoint (one control period), s.
    pub period: f64,
    /// Wall-clock time between heartbeats.
    pub heartbeat: Duration,
    /// Wall-clock time after a setpoint at which a tracking module holds.
    pub watchdog: Duration,
}

/// Seeds and injected faults, besides the modules and the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Seed of the encoder errors.
    pub seed: u64,
    /// Fault injection: this node falls silent after answering this many
    /// setpoints (it still receives and obeys).
    pub mute_after: Option<(u8, u64)>,
    /// Fault injection: this node restarts, in its power-on state, after
    /// answering this many setpoints.
    pub reboot_after: Option<(u8, u64)>,
    /// How often the collision sensor errs, per test.
    pub noise: SensorNoise,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            seed: 1,
            mute_after: None,
            reboot_after: None,
            noise: SensorNoise::NONE,
        }
    }
}

/// Frame counters of the whole simulator.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SimStats {
    pub frames_received: u64,
    pub frames_sent: u64,
    /// Frames that are not messages of the protocol, by error kind.
    pub invalid: BTreeMap<&'static str, u64>,
    /// Valid frames not for any of the nodes (other nodes' setpoints,
    /// module frames).
    pub ignored: u64,
    /// Setpoints answered without motion: repeats of the last one, or late
    /// copies of earlier ones.
    pub repeats: u64,
    /// Tests, and those whose contact sensor erred.
    pub tests: u64,
    pub false_contacts: u64,
    pub missed_contacts: u64,
}

/// A node's state at the end, for reports and tests.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSummary {
    pub node: NodeId,
    pub name: String,
    pub state: NodeState,
    pub faults: wire::Faults,
    pub collision: bool,
    pub reading: f64,
    pub true_position: f64,
    pub record: crate::node::NodeRecord,
}

/// The simulator at the end.
#[derive(Debug, Clone, PartialEq)]
pub struct SimReport {
    pub truth: Model,
    pub nodes: Vec<NodeSummary>,
    pub stats: SimStats,
}

/// The emulated modules. See the module documentation.
#[derive(Debug)]
pub struct Simulator {
    nodes: Vec<Node>,
    plant: Plant,
    truth: Model,
    /// True joint positions of all modules, module order.
    q_true: JointVector,
    period: f64,
    increment: f64,
    heartbeat_wall: Duration,
    watchdog_wall: Duration,
    mute_after: Option<(u8, u64)>,
    reboot_after: Option<(u8, u64)>,
    noise: SensorNoise,
    noise_rng: Xoshiro256PlusPlus,
    /// Whether the latest control period moved a joint.
    moving: bool,
    /// The current test's contact goes unreported.
    sensor_silent: bool,
    stats: SimStats,
    /// The setpoints of the current control period, per node.
    batch: Vec<Option<Setpoint>>,
    /// When the current batch got its first setpoint.
    batch_since: Option<Instant>,
}

/// Mixed into the seed of the sensor-error stream.
const NOISE_STREAM: u64 = 0x6e01_5e5e_75a1_f11d;

/// Longest a control period waits for the setpoints of all modules.
pub const BATCH_TIMEOUT: Duration = Duration::from_millis(50);

impl Simulator {
    /// The modules of `setup` at its start configuration, with `truth` as
    /// the true model. Errors: the truth touches something at the start or
    /// does not fit the robot, a joint's limits do not fit the wire, or
    /// `setup` names fewer or more nodes than modules.
    pub fn new(
        setup: SimSetup,
        truth: Model,
        options: &SimOptions,
        now: Instant,
    ) -> Result<Simulator, String> {
        let modules = setup.robot.module_count();
        if setup.nodes.len() != modules || setup.names.len() != modules {
            return Err(format!(
                "{modules} modules, but {} node ids and {} names",
                setup.nodes.len(),
                setup.names.len()
            ));
        }
        if !(setup.period.is_finite() && setup.period > 0.0) {
            return Err(format!(
                "control period {} s: expected a positive time",
                setup.period
            ));
        }
        let plant = Plant::new(
            setup.robot.clone(),
            setup.world,
            truth,
            setup.start,
            setup.plant_increment,
            setup.sensor,
            options.seed,
        )
        .map_err(|e| format!("the truth {truth}: {e}"))?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(options.seed ^ 0x5eed_e4c0_de00_0000);
        let mut nodes = Vec::with_capacity(modules);
        for (index, ((module, node), name)) in setup
            .robot
            .modules()
            .iter()
            .zip(setup.nodes)
            .zip(setup.names)
            .enumerate()
        {
            let joint = &module.joint;
            let (Ok(lower), Ok(upper)) = (
                wire::lower_limit_to_micro(joint.lower),
                wire::upper_limit_to_micro(joint.upper),
            ) else {
                return Err(format!("{name}: joint limits do not fit the wire"));
            };
            let config = NodeConfig {
                node,
                name,
                kind: ModuleKind::from(joint.kind),
                lower,
                upper,
                max_velocity: f64::from(joint.max_velocity),
                serial: 0x5100_0000 | index as u32,
            };
            let unit =
                |rng: &mut Xoshiro256PlusPlus| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let start = f64::from(setup.start.get(index));
            let encoder = Encoder {
                amplitude: f64::from(joint.accuracy),
                wavelength: 0.5 + 1.5 * unit(&mut rng),
                origin: start,
            };
            let mut node = Node::new(config, encoder, start, now);
            node.muted = options.mute_after == Some((node.config.node.get(), 0));
            nodes.push(node);
        }
        Ok(Simulator {
            batch: vec![None; nodes.len()],
            batch_since: None,
            nodes,
            plant,
            truth,
            q_true: setup.start,
            period: setup.period,
            increment: f64::from(setup.plant_increment),
            heartbeat_wall: setup.heartbeat,
            watchdog_wall: setup.watchdog,
            mute_after: options.mute_after,
            reboot_after: options.reboot_after,
            noise: options.noise,
            noise_rng: Xoshiro256PlusPlus::seed_from_u64(options.seed ^ NOISE_STREAM),
            moving: false,
            sensor_silent: false,
            stats: SimStats::default(),
        })
    }

    pub fn truth(&self) -> &Model {
        &self.truth
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn stats(&self) -> &SimStats {
        &self.stats
    }

    /// The state of every node and the counters.
    pub fn report(&self) -> SimReport {
        SimReport {
            truth: self.truth,
            nodes: self
                .nodes
                .iter()
                .map(|n| NodeSummary {
                    node: n.config.node,
                    name: n.config.name.clone(),
                    state: n.state,
                    faults: n.faults,
                    collision: n.collision(),
                    reading: n.reading,
                    true_position: n.true_position(),
                    record: n.record.clone(),
                })
                .collect(),
            stats: self.stats.clone(),
        }
    }

    fn emit<F: Frame>(&mut self, index: usize, message: Message, out: &mut Vec<F>) {
        let Some(node) = self.nodes.get_mut(index) else {
            return;
        };
        if node.muted {
            return;
        }
        match message {
            Message::State(_) => node.record.replies += 1,
            Message::Heartbeat(_) => node.record.heartbeats += 1,
            _ => {}
        }
        if let Ok(frame) = message.encode::<F>() {
            self.stats.frames_sent += 1;
            out.push(frame);
        }
    }

    fn indices(&self, target: Target) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| {
                self.nodes
                    .get(i)
                    .is_some_and(|n| target.includes(n.config.node))
            })
            .collect()
    }

    /// Takes one received frame; appends the replies to `out`.
    pub fn handle_frame<F: Frame>(&mut self, now: Instant, frame: &F, out: &mut Vec<F>) {
        self.stats.frames_received += 1;
        let message = match Message::decode(frame) {
            Ok(message) => message,
            Err(error) => {
                *self.stats.invalid.entry(error.kind()).or_insert(0) += 1;
                return;
            }
        };
        match message {
            Message::EmergencyStop => {
                for node in &mut self.nodes {
                    node.emergency_stop();
                }
            }
            Message::ClearFault { target } => {
                let indices = self.indices(target);
                if indices.is_empty() {
                    self.stats.ignored += 1;
                }
                for i in indices {
                    if let Some(node) = self.nodes.get_mut(i) {
                        node.clear_fault();
                    }
                }
            }
            Message::InfoRequest { target } => {
                let indices = self.indices(target);
                if indices.is_empty() {
                    self.stats.ignored += 1;
                }
                for i in indices {
                    let Some(node) = self.nodes.get(i) else {
                        continue;
                    };
                    if node.state == NodeState::Booting {
                        continue;
                    }
                    let info = Info {
                        node: node.config.node,
                        serial: node.config.serial,
                        kind: node.config.kind,
                        protocol: wire::PROTOCOL_VERSION,
                        firmware: firmware_version(),
                    };
                    self.emit(i, Message::Info(info), out);
                }
            }
            Message::Setpoint(setpoint) => {
                match self
                    .nodes
                    .iter()
                    .position(|n| n.config.node == setpoint.node)
                {
                    Some(i) => self.collect(now, i, setpoint, out),
                    None => self.stats.ignored += 1,
                }
            }
            Message::Heartbeat(_) | Message::State(_) | Message::Info(_) => {
                self.stats.ignored += 1;
            }
        }
    }

    /// Adds a setpoint to the current batch; runs the batch once every
    /// module has one.
    fn collect<F: Frame>(
        &mut self,
        now: Instant,
        index: usize,
        setpoint: Setpoint,
        out: &mut Vec<F>,
    ) {
        let Some(node) = self.nodes.get(index) else {
            return;
        };
        if node.state == NodeState::Booting {
            return;
        }
        if node
            .last_sequence
            .is_some_and(|last| setpoint.sequence.wrapping_sub(last) as i16 <= 0)
        {
            self.stats.repeats += 1;
            let state = node.state_reply(setpoint.sequence);
            let watchdog_wall = self.watchdog_wall;
            if let Some(node) = self.nodes.get_mut(index)
                && node.state == NodeState::Tracking
            {
                node.watchdog_at = Some(now + watchdog_wall);
            }
            self.emit(index, Message::State(state), out);
            return;
        }
        if self
            .batch
            .get(index)
            .is_some_and(|s| s.is_some_and(|s| s.sequence == setpoint.sequence))
        {
            // A copy of the setpoint waiting in this batch: answered with it.
            self.stats.repeats += 1;
            return;
        }
        let other_period = self
            .batch
            .iter()
            .flatten()
            .any(|s| s.sequence != setpoint.sequence);
        let again = self.batch.get(index).is_some_and(Option::is_some);
        if other_period || again {
            self.run_batch(now, out);
        }
        if let Some(slot) = self.batch.get_mut(index) {
            *slot = Some(setpoint);
        }
        self.batch_since.get_or_insert(now);
        // Complete once every module has its setpoint of this period, or
        // has answered it already (a batch that timed out without the one
        // whose setpoint was lost).
        let complete = self.nodes.iter().zip(&self.batch).all(|(n, s)| {
            s.is_some()
                || n.state == NodeState::Booting
                || n.last_sequence == Some(setpoint.sequence)
        });
        if complete {
            self.run_batch(now, out);
        }
    }

    /// One control period: every setpoint of the batch taken into account,
    /// the joints moved together, one state reply per setpoint.
    fn run_batch<F: Frame>(&mut self, now: Instant, out: &mut Vec<F>) {
        let batch = std::mem::replace(&mut self.batch, vec![None; self.nodes.len()]);
        self.batch_since = None;
        let period = self.period;
        let watchdog_wall = self.watchdog_wall;
        let mute_after = self.mute_after;
        let reboot_after = self.reboot_after;
        let mut reboots = Vec::new();
        // Per module: where its reading goes in this period.
        let mut from = Vec::with_capacity(self.nodes.len());
        let mut to = Vec::with_capacity(self.nodes.len());
        // The commanded targets of the modules that follow them.
        let mut targets = vec![None; self.nodes.len()];
        for ((node, setpoint), commanded) in self.nodes.iter_mut().zip(&batch).zip(&mut targets) {
            from.push(node.reading);
            let Some(setpoint) = setpoint else {
                to.push(node.reading);
                continue;
            };
            node.record.setpoints += 1;
            if let Some((mute, after)) = mute_after
                && mute == node.config.node.get()
                && node.record.setpoints > after
            {
                node.muted = true;
            }
            if let Some((reboot, after)) = reboot_after
                && reboot == node.config.node.get()
                && node.record.setpoints == after + 1
            {
                reboots.push(node.config.node);
            }
            if !node.follows_setpoints() {
                to.push(node.reading);
                continue;
            }
            node.state = NodeState::Tracking;
            node.watchdog_at = Some(now + watchdog_wall);
            if !(node.config.lower..=node.config.upper).contains(&setpoint.position) {
                node.record.out_of_limits += 1;
                node.faults |= wire::Faults::POSITION_LIMIT;
                node.state = NodeState::Fault;
                node.watchdog_at = None;
                to.push(node.reading);
                continue;
            }
            let mut target = f64::from(setpoint.position) / wire::POSITION_SCALE;
            *commanded = Some(target);
            if let Some(contact) = node.contact
                && (target - contact.at) * contact.direction > 0.0
            {
                // Not further into the obstacle than where it touched.
                target = contact.at;
            }
            let speed = f64::from(wire::speed_from_milli(setpoint.speed_limit))
                .min(node.config.max_velocity);
            let step = speed * period;
            let reading = node.reading;
            to.push(if (target - reading).abs() <= step {
                target
            } else {
                reading + step.copysign(target - reading)
            });
        }
        self.start_test(&from, &mut to);
        let touched = self.move_joints(&from, &to);
        if !touched {
            for (node, target) in self.nodes.iter_mut().zip(&targets) {
                if let (Some(contact), Some(target)) = (node.contact, target)
                    && (target - contact.at) * contact.direction <= 0.0
                {
                    // Commanded back into free space: the target no longer
                    // lies beyond the contact, and nothing touches.
                    node.contact = None;
                }
            }
        }
        for (index, setpoint) in batch.iter().enumerate() {
            let (Some(setpoint), Some(node)) = (setpoint, self.nodes.get_mut(index)) else {
                continue;
            };
            if reboots.contains(&node.config.node) {
                // Power lost before the reply went out.
                node.reboot();
                continue;
            }
            node.last_sequence = Some(setpoint.sequence);
            let state = node.state_reply(setpoint.sequence);
            self.emit(index, Message::State(state), out);
        }
    }

    /// At the start of a test, draws whether its contact sensor errs; a
    /// false contact raises the moving modules' flags before they move.
    fn start_test(&mut self, from: &[f64], to: &mut [f64]) {
        // A hold at a rounded reading is no motion.
        let moving = from
            .iter()
            .zip(&*to)
            .any(|(a, b)| (b - a).abs() > 1.0 / wire::POSITION_SCALE);
        let starts = moving && !self.moving && self.nodes.iter().all(|n| n.contact.is_none());
        self.moving = moving;
        if !moving {
            self.sensor_silent = false;
        }
        if !starts {
            return;
        }
        self.stats.tests += 1;
        let draw = (self.noise_rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        self.sensor_silent = draw < f64::from(self.noise.missed_contact());
        if draw < f64::from(self.noise.false_contact()) {
            self.stats.false_contacts += 1;
            for ((node, &a), b) in self.nodes.iter_mut().zip(from).zip(to.iter_mut()) {
                if (*b - a).abs() > 1.0 / wire::POSITION_SCALE {
                    node.record.contacts += 1;
                    node.contact = Some(Contact {
                        direction: (*b - a).signum(),
                        at: a,
                    });
                    *b = a;
                }
            }
        }
    }

    /// Moves every joint from `from` to `to` together along the straight
    /// line, stopping all of them at the last free point on contact (and
    /// latching the flag of every module that was moving). Whether it
    /// touched.
    fn move_joints(&mut self, from: &[f64], to: &[f64]) -> bool {
        let largest = from
            .iter()
            .zip(to)
            .map(|(a, b)| (b - a).abs())
            .fold(0.0f64, f64::max);
        if largest == 0.0 {
            return false;
        }
        let steps = (largest / self.increment).ceil().max(1.0);
        let mut free = 0.0;
        let mut touched = false;
        for j in 1..=(steps as u64) {
            let t = j as f64 / steps;
            self.pose_true(from, to, t);
            if self.plant.in_contact(&self.q_true) {
                touched = true;
                break;
            }
            free = t;
        }
        self.pose_true(from, to, free);
        let silent = touched && self.sensor_silent;
        if silent {
            self.stats.missed_contacts += 1;
            self.sensor_silent = false;
        }
        for ((node, &a), &b) in self.nodes.iter_mut().zip(from).zip(to) {
            let direction = (b - a).signum();
            node.reading = a + (b - a) * free;
            if b == a {
                continue;
            }
            if silent {
                node.faults |= wire::Faults::FOLLOWING_ERROR;
                node.state = NodeState::Fault;
                node.watchdog_at = None;
            } else if touched {
                node.record.contacts += 1;
                node.contact = Some(Contact {
                    direction,
                    at: node.reading,
                });
            }
        }
        touched
    }

    /// The true joint positions a fraction `t` along the readings' line.
    fn pose_true(&mut self, from: &[f64], to: &[f64], t: f64) {
        for (((q, node), &a), &b) in self
            .q_true
            .as_mut_slice()
            .iter_mut()
            .zip(&self.nodes)
            .zip(from)
            .zip(to)
        {
            *q = node.encoder.true_position(a + (b - a) * t) as f32;
        }
    }

    /// Heartbeats and watchdogs. Returns when to poll again at the latest.
    pub fn poll<F: Frame>(&mut self, now: Instant, out: &mut Vec<F>) -> Instant {
        let mut next = now + self.heartbeat_wall;
        if let Some(since) = self.batch_since {
            if now >= since + BATCH_TIMEOUT {
                self.run_batch(now, out);
            } else {
                next = next.min(since + BATCH_TIMEOUT);
            }
        }
        for i in 0..self.nodes.len() {
            let heartbeat_wall = self.heartbeat_wall;
            let Some(node) = self.nodes.get_mut(i) else {
                continue;
            };
            node.check_watchdog(now);
            if now >= node.next_heartbeat {
                let heartbeat = Heartbeat {
                    node: node.config.node,
                    position: node.reading_micro(),
                    state: node.state,
                    kind: node.config.kind,
                    faults: node.faults,
                    collision: node.collision(),
                };
                node.next_heartbeat += heartbeat_wall;
                if node.next_heartbeat <= now {
                    node.next_heartbeat = now + heartbeat_wall;
                }
                if node.state == NodeState::Booting {
                    node.state = NodeState::Idle;
                }
                self.emit(i, Message::Heartbeat(heartbeat), out);
            }
            let Some(node) = self.nodes.get(i) else {
                continue;
            };
            next = next.min(node.next_heartbeat);
            if let Some(at) = node.watchdog_at {
                next = next.min(at);
            }
        }
        next
    }
}

/// This crate's version as the info frame's firmware version.
pub fn firmware_version() -> FirmwareVersion {
    FirmwareVersion {
        major: env!("CARGO_PKG_VERSION_MAJOR").parse().unwrap_or(0),
        minor: env!("CARGO_PKG_VERSION_MINOR").parse().unwrap_or(0),
    }
}
