//! The driver alone, sans I/O: frames and synthetic instants in, frames
//! and events out. A test plays the modules: it answers every setpoint the
//! driver sends (a servo that reaches each setpoint within the period,
//! unless a test says otherwise) and sends heartbeats every 100 ms of the
//! synthetic clock.

use super::*;
use crate::bus::timing::SpeedFactor;
use crate::robot::config::ModuleSpec;
use bodyschema_core::wire::{
    Faults, FirmwareVersion, ModuleKind, NodeId, NodeState, PROTOCOL_VERSION, Setpoint, Target,
};
use std::time::Duration;

const LIMIT: i32 = 1_000_000;
/// 0.5 rad/s at 100 Hz: 5 mrad per period.
const PER_PERIOD: i32 = 5_000;

fn node(raw: u8) -> NodeId {
    NodeId::new(raw).unwrap()
}

/// Two revolute modules, nodes 1 and 2, limits ±1 rad, 0.5 rad/s, 100 Hz,
/// real time.
fn config() -> DriverConfig {
    let module = |raw: u8, name: &str| ModuleSpec {
        node: node(raw),
        name: name.into(),
        kind: ModuleKind::Revolute,
        lower: -LIMIT,
        upper: LIMIT,
        speed: 0.5,
        speed_limit: 500,
    };
    DriverConfig {
        modules: vec![module(1, "a"), module(2, "b")],
        period: 0.01,
        speed: SpeedFactor::REAL_TIME,
        tick_wall: Duration::from_millis(10),
        keepalive_wall: Duration::from_millis(10),
        reply_timeout: Duration::from_millis(50),
        retry_interval: Duration::from_millis(50) / (RETRIES + 1),
        heartbeat_timeout: Duration::from_millis(300),
        discovery_timeout: Duration::from_secs(1),
        discovery_grace: Duration::from_millis(150),
        settle_periods: 20,
        tolerance: 2,
    }
}

fn frame(message: impl Into<Message>) -> Frame {
    message.into().encode::<Frame>().unwrap()
}

fn heartbeat(raw: u8, position: i32) -> Frame {
    heartbeat_in(raw, position, NodeState::Idle)
}

fn heartbeat_in(raw: u8, position: i32, state: NodeState) -> Frame {
    frame(Heartbeat {
        node: node(raw),
        position,
        state,
        kind: ModuleKind::Revolute,
        faults: Faults::NONE,
        collision: false,
    })
}

fn info(raw: u8, kind: ModuleKind, protocol: u8) -> Frame {
    frame(Info {
        node: node(raw),
        serial: u32::from(raw),
        kind,
        protocol,
        firmware: FirmwareVersion { major: 1, minor: 0 },
    })
}

fn state(raw: u8, position: i32, sequence: u16, faults: Faults, collision: bool) -> Frame {
    frame(State {
        node: node(raw),
        position,
        sequence,
        faults,
        collision,
    })
}

/// A driver and the modules' side of the bus, on a synthetic clock.
struct Bench {
    driver: Driver,
    t0: Instant,
    now: Instant,
    /// The modules' readings.
    readings: Vec<i32>,
    /// What their heartbeats report: idle until they answer a setpoint.
    states: Vec<NodeState>,
    next_heartbeat: Instant,
    /// The faults each module reports in its replies.
    faults: Vec<Faults>,
    /// Every message the driver sent, in order.
    sent: Vec<Message>,
    events: Vec<Event>,
}

impl Bench {
    fn new(readings: &[i32]) -> Bench {
        let t0 = Instant::now();
        Bench {
            driver: Driver::new(config(), t0),
            t0,
            now: t0,
            readings: readings.to_vec(),
            states: vec![NodeState::Idle; readings.len()],
            next_heartbeat: t0,
            faults: vec![Faults::NONE; readings.len()],
            sent: Vec::new(),
            events: Vec::new(),
        }
    }

    fn ms(&self) -> u128 {
        (self.now - self.t0).as_millis()
    }

    /// Takes what the driver queued; returns the new messages.
    fn drain(&mut self) -> Vec<Message> {
        let mut new = Vec::new();
        while let Some(frame) = self.driver.poll_transmit() {
            new.push(Message::decode(&frame).unwrap());
        }
        while let Some(event) = self.driver.poll_event() {
            self.events.push(event);
        }
        self.sent.extend(new.iter().copied());
        new
    }

    fn heartbeats(&mut self) {
        if self.now >= self.next_heartbeat {
            for (index, &reading) in self.readings.clone().iter().enumerate() {
                let raw = u8::try_from(index + 1).unwrap();
                let frame = heartbeat_in(raw, reading, self.states[index]);
                self.driver.handle_frame(self.now, &frame);
            }
            self.next_heartbeat = self.now + Duration::from_millis(100);
        }
    }

    /// Heartbeats of every module, and the grace period after them.
    fn heard_all(&mut self) {
        self.heartbeats();
        self.driver.poll(self.now);
        self.now += Duration::from_millis(150);
        self.driver.poll(self.now);
    }

    /// Heartbeats until the grace period is over, then the info frames:
    /// the driver is primed (one hold tick sent, unanswered).
    fn discover(&mut self) {
        while !self.drain().contains(&Message::InfoRequest {
            target: Target::All,
        }) {
            self.heartbeats();
            self.driver.poll(self.now);
            self.now += Duration::from_millis(1);
            assert!(self.ms() < 1000, "no info request");
        }
        for raw in [1, 2] {
            let frame = info(raw, ModuleKind::Revolute, PROTOCOL_VERSION);
            self.driver.handle_frame(self.now, &frame);
        }
        self.driver.poll(self.now);
    }

    /// Runs 1 ms steps for `steps` ms or until `done` holds for an event;
    /// `servo(index, setpoint, reading)` gives a module's reply (reading,
    /// collision); `None` sends no reply.
    fn run(
        &mut self,
        steps: u32,
        mut servo: impl FnMut(usize, &Setpoint, i32) -> Option<(i32, bool)>,
        done: impl Fn(&Event) -> bool,
    ) {
        for _ in 0..steps {
            for message in self.drain() {
                let Message::Setpoint(s) = message else {
                    continue;
                };
                let index = usize::from(s.node.get() - 1);
                if let Some((reading, collision)) = servo(index, &s, self.readings[index]) {
                    self.readings[index] = reading;
                    self.states[index] = NodeState::Tracking;
                    let faults = self.faults[index];
                    let reply = state(s.node.get(), reading, s.sequence, faults, collision);
                    self.driver.handle_frame(self.now, &reply);
                }
            }
            self.drain();
            if self.events.iter().any(&done) || self.driver.is_finished() {
                return;
            }
            self.now += Duration::from_millis(1);
            self.heartbeats();
            self.driver.poll(self.now);
        }
    }

    /// The setpoints sent to module `index`, in order.
    fn setpoints(&self, index: usize) -> Vec<i32> {
        self.sent
            .iter()
            .filter_map(|m| match m {
                Message::Setpoint(s) if usize::from(s.node.get() - 1) == index => Some(s.position),
                _ => None,
            })
            .collect()
    }

    fn failure(&self) -> Option<&DriverError> {
        self.events.iter().find_map(|e| match e {
            Event::Failed(error) => Some(error),
            _ => None,
        })
    }

    fn emergency_stops(&self) -> usize {
        self.sent
            .iter()
            .filter(|m| **m == Message::EmergencyStop)
            .count()
    }
}

/// A servo that reaches every setpoint.
fn perfect(_: usize, s: &Setpoint, _: i32) -> Option<(i32, bool)> {
    Some((s.position, false))
}

fn is_ready(event: &Event) -> bool {
    matches!(event, Event::Ready { .. })
}

fn is_move_done(event: &Event) -> bool {
    matches!(event, Event::MoveDone(_))
}

fn ready_bench() -> Bench {
    let mut bench = Bench::new(&[0, 100_000]);
    bench.discover();
    bench.run(100, perfect, is_ready);
    bench
}

#[test]
fn discovery_waits_for_every_module_then_clears_faults_asks_infos_and_primes() {
    let mut bench = Bench::new(&[0, 100_000]);
    // One module alone is not enough, however long it speaks.
    bench.driver.handle_frame(bench.now, &heartbeat(1, 0));
    bench.now += Duration::from_millis(500);
    bench.driver.handle_frame(bench.now, &heartbeat(1, 0));
    bench.driver.poll(bench.now);
    assert!(bench.drain().is_empty());
    // The second module: the driver waits out the grace period first.
    bench.driver.handle_frame(bench.now, &heartbeat(2, 100_000));
    bench.driver.poll(bench.now);
    assert!(bench.drain().is_empty());
    bench.now += Duration::from_millis(150);
    bench.driver.poll(bench.now);
    assert_eq!(
        bench.drain(),
        [
            Message::ClearFault {
                target: Target::All
            },
            Message::InfoRequest {
                target: Target::All
            },
        ]
    );
    for raw in [1, 2] {
        let frame = info(raw, ModuleKind::Revolute, PROTOCOL_VERSION);
        bench.driver.handle_frame(bench.now, &frame);
    }
    bench.driver.poll(bench.now);
    bench.run(10, perfect, is_ready);
    let Some(Event::Discovered(discovery)) = bench.events.first() else {
        panic!("no discovery event: {:?}", bench.events);
    };
    assert_eq!(discovery.heartbeats.len(), 2);
    assert_eq!(discovery.infos.len(), 2);
    assert_eq!(discovery.waited, Duration::from_millis(650));
    // The priming tick holds every module where its heartbeat says it is.
    let primed: Vec<(u8, i32, u16)> = bench
        .sent
        .iter()
        .filter_map(|m| match m {
            Message::Setpoint(s) => Some((s.node.get(), s.position, s.sequence)),
            _ => None,
        })
        .collect();
    assert_eq!(primed, [(1, 0, 1), (2, 100_000, 1)]);
    assert_eq!(
        bench.events.get(1),
        Some(&Event::Ready {
            reading: vec![0, 100_000]
        })
    );
    assert_eq!(bench.emergency_stops(), 0);
}

#[test]
fn a_silent_module_fails_discovery_by_name_with_the_emergency_stop() {
    let mut bench = Bench::new(&[0, 0]);
    bench.driver.handle_frame(bench.now, &heartbeat(1, 0));
    bench.now += Duration::from_millis(999);
    bench.driver.poll(bench.now);
    assert!(bench.drain().is_empty(), "gave up before the timeout");
    bench.now += Duration::from_millis(1);
    assert_eq!(bench.driver.poll(bench.now), None);
    bench.drain();
    assert_eq!(bench.sent, [Message::EmergencyStop; EMERGENCY_STOP_COPIES]);
    assert_eq!(
        bench.failure(),
        Some(&DriverError::Discovery {
            missing: vec!["node 2 (b)".into()],
            unexpected: vec![],
            waited: Duration::from_secs(1),
        })
    );
    assert!(bench.driver.is_finished());
}

#[test]
fn an_unconfigured_node_fails_discovery() {
    let mut bench = Bench::new(&[0, 0]);
    bench.driver.handle_frame(bench.now, &heartbeat(5, 0));
    bench.heard_all();
    bench.drain();
    let Some(DriverError::Discovery {
        unexpected,
        missing,
        ..
    }) = bench.failure()
    else {
        panic!("{:?}", bench.events);
    };
    assert_eq!((unexpected.as_slice(), missing.len()), ([5].as_slice(), 0));
    assert_eq!(bench.sent, [Message::EmergencyStop; EMERGENCY_STOP_COPIES]);
}

#[test]
fn a_wrong_info_frame_is_refused_by_name() {
    let mut bench = Bench::new(&[0, 0]);
    bench.heard_all();
    bench.drain();
    bench
        .driver
        .handle_frame(bench.now, &info(1, ModuleKind::Revolute, PROTOCOL_VERSION));
    bench
        .driver
        .handle_frame(bench.now, &info(2, ModuleKind::Prismatic, PROTOCOL_VERSION));
    bench.driver.poll(bench.now);
    bench.drain();
    let Some(DriverError::InfoMismatch { module, message }) = bench.failure() else {
        panic!("{:?}", bench.events);
    };
    assert_eq!(module, "node 2 (b)");
    assert!(message.contains("Prismatic"), "{message}");
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
}

#[test]
fn a_module_outside_its_limits_is_never_commanded() {
    let mut bench = Bench::new(&[0, LIMIT + 10]);
    bench.heard_all();
    bench.drain();
    assert!(
        matches!(bench.failure(), Some(DriverError::OutsideLimits { module, .. }) if module == "node 2 (b)"),
        "{:?}",
        bench.events
    );
    assert_eq!(bench.sent, [Message::EmergencyStop; EMERGENCY_STOP_COPIES]);
}

#[test]
fn a_move_streams_the_line_at_the_joint_speeds_clamped_to_the_limits() {
    let mut bench = ready_bench();
    let before = bench.setpoints(0).len();
    // Module b's target lies beyond its upper limit.
    let target = JointVector::from_slice(&[0.05, 2.0]).unwrap();
    bench.driver.move_to(&target).unwrap();
    bench.run(5_000, perfect, is_move_done);
    let Some(Event::MoveDone(report)) = bench.events.iter().find(|e| is_move_done(e)) else {
        panic!("no move done: {:?}", bench.events);
    };
    assert!(!report.collided);
    assert_eq!(report.reading, [50_000, LIMIT]);
    // b travels 0.9 rad at 5 mrad per period: 180 periods; a keeps pace.
    assert_eq!(report.periods, 180);
    let travelled = (0.05f64.powi(2) + 0.9f64.powi(2)).sqrt();
    assert!(
        (report.travelled - travelled).abs() < 1e-6,
        "{}",
        report.travelled
    );
    for index in 0..2 {
        let setpoints = bench.setpoints(index);
        let moving = setpoints.get(before - 1..).unwrap();
        for pair in moving.windows(2) {
            let step = (pair[1] - pair[0]).abs();
            assert!(step <= PER_PERIOD, "module {index}: step {step}");
        }
        assert!(setpoints.iter().all(|s| (-LIMIT..=LIMIT).contains(s)));
    }
    // The line: a's setpoints are b's progress scaled.
    let (a, b) = (bench.setpoints(0), bench.setpoints(1));
    for (&qa, &qb) in a.iter().zip(&b).skip(before) {
        let t = f64::from(qb - 100_000) / 900_000.0;
        assert!((f64::from(qa) - 50_000.0 * t).abs() <= 1.0, "{qa} {qb}");
    }
    assert_eq!(bench.emergency_stops(), 0);
    assert_eq!(
        bench.driver.stats().clamped,
        0,
        "the goal is clamped, not the setpoints"
    );
}

#[test]
fn a_contact_stops_the_line_backs_off_to_the_start_and_holds_until_clear() {
    let mut bench = ready_bench();
    let target = JointVector::from_slice(&[0.5, 0.1]).unwrap();
    bench.driver.move_to(&target).unwrap();
    let before = bench.setpoints(0).len();
    // Module a touches something at 0.2 rad: it stays short of it and
    // flags the collision until it is commanded back below 0.15 rad.
    let mut touching = false;
    let servo = |index: usize, s: &Setpoint, reading: i32| {
        if index != 0 {
            return Some((s.position, false));
        }
        if s.position >= 200_000 {
            touching = true;
            return Some((reading, true));
        }
        if s.position < 150_000 {
            touching = false;
        }
        Some((s.position, touching))
    };
    bench.run(5_000, servo, is_move_done);
    let Some(Event::MoveDone(report)) = bench.events.iter().find(|e| is_move_done(e)) else {
        panic!("no move done: {:?}", bench.events);
    };
    assert!(report.collided);
    assert_eq!(report.reading, [0, 100_000], "back at the move's start");
    let a = bench.setpoints(0);
    let moving = a.get(before..).unwrap();
    let peak = moving.iter().position(|&s| s >= 200_000).unwrap();
    // One hold tick at the reading where it stopped, then only back.
    assert_eq!(moving[peak + 1], 195_000);
    for pair in moving[peak + 1..].windows(2) {
        assert!(
            pair[1] <= pair[0],
            "moved towards the contact again: {pair:?}"
        );
    }
    assert_eq!(*moving.last().unwrap(), 0);
    assert_eq!(bench.emergency_stops(), 0);
}

#[test]
fn a_contact_that_does_not_clear_is_an_error_with_the_emergency_stop() {
    let mut bench = ready_bench();
    let target = JointVector::from_slice(&[0.5, 0.1]).unwrap();
    bench.driver.move_to(&target).unwrap();
    // Module a touches something at 0.2 rad and its flag never clears.
    let mut touched = false;
    let servo = |index: usize, s: &Setpoint, reading: i32| {
        if index != 0 {
            return Some((s.position, false));
        }
        touched |= s.position >= 200_000;
        let position = if s.position >= 200_000 {
            reading
        } else {
            s.position
        };
        Some((position, touched))
    };
    bench.run(10_000, servo, |_| false);
    assert!(
        matches!(bench.failure(), Some(DriverError::StillInContact { modules }) if modules == &["node 1 (a)"]),
        "{:?}",
        bench.events
    );
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
    assert!(bench.driver.is_finished());
}

#[test]
fn a_missing_reply_times_out_with_the_emergency_stop() {
    let mut bench = ready_bench();
    let sent_at = bench.now;
    // Module b falls silent.
    bench.run(
        200,
        |index, s, _| (index == 0).then_some((s.position, false)),
        |_| false,
    );
    let Some(DriverError::NoReply {
        modules, timeout, ..
    }) = bench.failure()
    else {
        panic!("{:?}", bench.events);
    };
    assert_eq!(modules, &["node 2 (b)"]);
    assert_eq!(*timeout, Duration::from_millis(50));
    // The unanswered tick went out RETRIES more times, same sequence.
    let last_sequence = |m: &Message| match m {
        Message::Setpoint(s) if s.node.get() == 2 => Some(s.sequence),
        _ => None,
    };
    let sequence = bench.sent.iter().rev().find_map(last_sequence).unwrap();
    let copies = bench
        .sent
        .iter()
        .filter(|m| last_sequence(m) == Some(sequence))
        .count();
    assert_eq!(copies, 1 + RETRIES as usize);
    assert!(
        bench.now - sent_at <= Duration::from_millis(70),
        "{:?}",
        bench.now - sent_at
    );
    assert_eq!(bench.sent.last(), Some(&Message::EmergencyStop));
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
}

#[test]
fn a_lost_heartbeat_stops_the_robot() {
    let mut bench = ready_bench();
    // The servo answers but the heartbeats stop.
    bench.next_heartbeat = bench.now + Duration::from_secs(3600);
    bench.run(1_000, perfect, |_| false);
    assert!(
        matches!(bench.failure(), Some(DriverError::Lost { .. })),
        "{:?}",
        bench.events
    );
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
}

#[test]
fn a_reported_fault_stops_the_robot() {
    let mut bench = ready_bench();
    bench.faults[1] = Faults::ENCODER;
    bench.run(100, perfect, |_| false);
    assert_eq!(
        bench.failure(),
        Some(&DriverError::ModuleFault {
            module: "node 2 (b)".into(),
            faults: Faults::ENCODER,
        })
    );
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
}

#[test]
fn an_abort_sends_the_emergency_stop_copies_once_and_ends_the_driver() {
    let mut bench = ready_bench();
    bench.driver.abort(DriverError::Interrupted);
    bench.driver.abort(DriverError::Interrupted);
    bench.drain();
    assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
    assert_eq!(bench.failure(), Some(&DriverError::Interrupted));
    assert!(bench.driver.is_finished());
    assert_eq!(bench.driver.poll(bench.now), None);
    let target = JointVector::from_slice(&[0.1, 0.1]).unwrap();
    assert!(bench.driver.move_to(&target).is_err());
    // Nothing more goes out.
    bench.now += Duration::from_secs(1);
    bench.driver.poll(bench.now);
    assert!(bench.drain().is_empty());
}

#[test]
fn stale_and_foreign_frames_are_counted_not_obeyed() {
    let mut bench = ready_bench();
    bench
        .driver
        .handle_frame(bench.now, &state(1, 0, 999, Faults::NONE, false));
    bench
        .driver
        .handle_frame(bench.now, &frame(Message::EmergencyStop));
    bench.driver.handle_frame(bench.now, &heartbeat(9, 0));
    let garbage = Frame::standard(0x7ff, &[1, 2, 3]).unwrap();
    bench.driver.handle_frame(bench.now, &garbage);
    let stats = bench.driver.stats();
    assert_eq!(stats.stale_replies, 1);
    assert_eq!(stats.foreign_commands, 1);
    assert_eq!(stats.unknown_node, 1);
    assert_eq!(stats.invalid_total(), 1);
    assert!(!bench.driver.is_finished());
}

#[test]
fn a_lost_reply_is_asked_again_and_the_run_goes_on() {
    let mut bench = ready_bench();
    let target = JointVector::from_slice(&[0.05, 0.05]).unwrap();
    bench.driver.move_to(&target).unwrap();
    // Every fifth setpoint of module b gets no reply (its reply lost).
    let mut count = 0;
    bench.run(
        2_000,
        |index, s, _| {
            count += usize::from(index == 1);
            (index == 0 || count % 5 != 0).then_some((s.position, false))
        },
        is_move_done,
    );
    assert!(bench.failure().is_none(), "{:?}", bench.events);
    assert!(bench.events.iter().any(is_move_done));
    assert!(bench.driver.stats().retransmitted > 0);
    // Module a answered the repeats too: stale, ignored.
    assert!(bench.driver.stats().stale_replies > 0);
    assert_eq!(bench.emergency_stops(), 0);
}

#[test]
fn a_module_that_reports_its_power_on_state_mid_run_stops_the_robot() {
    for state in [NodeState::Booting, NodeState::Idle] {
        let mut bench = ready_bench();
        bench.run(20, perfect, |_| false);
        assert!(bench.failure().is_none(), "{:?}", bench.events);
        let frame = heartbeat_in(2, bench.readings[1], state);
        bench.driver.handle_frame(bench.now, &frame);
        bench.drain();
        assert_eq!(
            bench.failure(),
            Some(&DriverError::Restarted {
                module: "node 2 (b)".into()
            }),
            "{state:?}"
        );
        assert_eq!(bench.emergency_stops(), EMERGENCY_STOP_COPIES);
    }
}
