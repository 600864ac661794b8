//! Faults on the loopback bus: a module that falls silent, garbage frames,
//! Ctrl-C, modules missing or unexpected at discovery, the joint limits and
//! the modules' watchdog.

use bodyschema_core::kinematics::JointVector;
use bodyschema_core::wire::{self, Faults, Message, NodeId, NodeState, Setpoint, Target};
use bodyschema_host::bus::Frame;
use bodyschema_host::config::Problem;
use bodyschema_host::log::{CandumpWriter, parse_log};
use bodyschema_host::robot::{
    BusOverrides, DriverConfig, DriverError, FrameLog, IdentifyOptions, Session, identify,
};
use bodyschema_sim::SimReport;
use bodyschema_tests::{
    PATIENCE, Rig, SharedBuffer, options, patient, patient_options, problem, run_loopback,
    seeded_truth, sim_options, speed,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// arm4 with [`patient`] timeouts, for the tests whose subject is not a
/// timeout: at the config's 100 ms, a thread descheduled that long on a
/// busy machine ended such a run with "no reply".
fn patient_arm4() -> Problem {
    patient(problem("arm4-order.toml"))
}

fn assert_every_module_stopped(sim: &SimReport) {
    for node in &sim.nodes {
        assert!(
            node.record.emergency_stops >= 1,
            "{} got no emergency stop",
            node.name
        );
        assert_eq!(node.state, NodeState::Stopped, "{}", node.name);
        assert!(
            node.faults.contains(Faults::EMERGENCY_STOP),
            "{}",
            node.name
        );
    }
}

#[test]
fn a_module_that_falls_silent_halts_every_module() {
    let problem = patient_arm4();
    let truth = seeded_truth(&problem, 1);
    let mut sim = sim_options(1);
    // Node 3 (left_e0) answers 300 setpoints, then sends nothing at all.
    sim.mute_after = Some((3, 300));
    let run = run_loopback(&problem, truth, &sim, patient_options());
    let error = run.result.expect_err("identify succeeded without node 3");
    let message = error.to_string();
    println!("{message}");
    assert!(message.contains("node 3 (left_e0)"), "{message}");
    assert!(
        message.contains("emergency stop was sent to every module"),
        "{message}"
    );
    assert!(matches!(
        error.driver_error(),
        Some(DriverError::NoReply { .. } | DriverError::Lost { .. })
    ));
    let others_named = ["node 1 ", "node 2 ", "node 4 "]
        .iter()
        .any(|n| message.contains(n));
    assert!(!others_named, "{message}");
    assert_every_module_stopped(&run.sim);
}

#[test]
fn garbage_frames_are_counted_and_ignored() {
    let problem = patient_arm4();
    let seed = 1;
    let truth = seeded_truth(&problem, seed);
    let clean = run_loopback(&problem, truth, &sim_options(seed), patient_options())
        .result
        .expect("clean run");

    let rig = Rig::new(&problem, truth, &sim_options(seed));
    let known: Vec<NodeId> = (1..=4).filter_map(NodeId::new).collect();
    let garbage = rig.garbage(2000, known, 7);
    let noisy = identify(&problem, rig.host(), patient_options());
    let sim = rig.stop().expect("simulator");
    let sent = garbage.join();
    let noisy = noisy.unwrap_or_else(|e| panic!("identify with garbage: {e}"));

    assert_eq!(sent.len(), 2000, "the injector ran out of setpoints");
    let stats = &noisy.session.stats;
    println!(
        "garbage: invalid {:?}, unknown node {}, foreign {}; simulator: invalid {:?}, ignored {}",
        stats.invalid,
        stats.unknown_node,
        stats.foreign_commands,
        sim.stats.invalid,
        sim.stats.ignored
    );
    let host_counted = stats.invalid_total() + stats.unknown_node + stats.foreign_commands;
    assert_eq!(host_counted, 2000);
    let sim_counted: u64 = sim.stats.invalid.values().sum::<u64>() + sim.stats.ignored;
    assert_eq!(sim_counted, 2000);
    assert!(stats.invalid_total() > 1000, "mostly undecodable frames");
    assert!(stats.unknown_node > 100, "and some from unknown nodes");
    // Ignored means ignored: the very same run as without the garbage.
    assert_eq!(noisy.model, truth);
    assert_eq!(noisy.outcome.tests, clean.outcome.tests);
    assert_eq!(noisy.outcome.collisions, clean.outcome.collisions);
    assert_eq!(noisy.control_periods, clean.control_periods);
}

#[test]
fn ctrl_c_sends_the_emergency_stop_to_every_module() {
    let problem = patient_arm4();
    let truth = seeded_truth(&problem, 1);
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&interrupt);
    let options = IdentifyOptions {
        interrupt,
        progress: Some(Box::new(move |p| {
            if p.tests == 5 {
                flag.store(true, Ordering::Relaxed);
            }
        })),
        ..patient_options()
    };
    let run = run_loopback(&problem, truth, &sim_options(1), options);
    let error = run.result.expect_err("identify ignored the interrupt");
    assert_eq!(error.driver_error(), Some(&DriverError::Interrupted));
    assert!(
        error
            .to_string()
            .starts_with("interrupted; the emergency stop")
    );
    assert_every_module_stopped(&run.sim);
}

#[test]
fn setpoints_never_exceed_the_joint_limits() {
    let problem = patient_arm4();
    let robot = &problem.setup.robot;
    let truth = seeded_truth(&problem, 1);
    let rig = Rig::new(&problem, truth, &sim_options(1));
    let sniffer = rig.sniffer();
    let config = DriverConfig::new(&problem, speed(), &BusOverrides::default()).unwrap();
    let mut session = Session::start(rig.host(), config, None, Arc::new(AtomicBool::new(false)));
    let (_, start) = session.discover().unwrap();
    assert_eq!(start.len(), 4);
    // Far beyond every upper limit, every lower one, then one joint at a
    // time beyond each: clamped (the moves that touch something come back).
    let start = problem.setup.start;
    let mut targets = vec![[10.0f32; 4], [-10.0; 4], [f32::MAX; 4]];
    for joint in 0..4 {
        for beyond in [10.0, -10.0] {
            let mut target = [0.0f32; 4];
            target.copy_from_slice(start.as_slice());
            target[joint] = beyond;
            targets.push(target);
        }
    }
    for (i, target) in targets.iter().enumerate() {
        let report = session
            .move_to(&JointVector::from_slice(target).unwrap())
            .unwrap();
        println!(
            "move {i}: collided {}, reading {:?}",
            report.collided, report.reading
        );
        if !report.collided {
            // Back to the start for the next one.
            session.move_to(&start).unwrap();
        }
    }
    let summary = session.finish();
    let sim = rig.stop().unwrap();
    let frames = sniffer.join();
    let mut setpoints = 0;
    let mut at_limit = 0;
    for frame in &frames {
        if let Ok(Message::Setpoint(s)) = Message::decode(frame) {
            let index = usize::from(s.node.get() - 1);
            let joint = &robot.module(index).unwrap().joint;
            let (lower, upper) = (
                wire::lower_limit_to_micro(joint.lower).unwrap(),
                wire::upper_limit_to_micro(joint.upper).unwrap(),
            );
            assert!(
                (lower..=upper).contains(&s.position),
                "setpoint {s:?} outside [{lower}, {upper}]"
            );
            assert!(wire::position_from_micro(s.position) >= joint.lower);
            assert!(wire::position_from_micro(s.position) <= joint.upper);
            assert!(wire::speed_from_milli(s.speed_limit) <= joint.max_velocity);
            setpoints += 1;
            at_limit += usize::from(s.position == lower || s.position == upper);
        }
    }
    println!("{setpoints} setpoints, {at_limit} at a limit");
    assert_eq!(u64::try_from(setpoints).unwrap(), summary.stats.setpoints);
    assert!(at_limit > 0, "no move got to a limit");
    assert!(sim.nodes.iter().all(|n| n.record.out_of_limits == 0));
    assert!(!summary.emergency_stop);
}

#[test]
fn missing_modules_are_named() {
    let problem = patient_arm4();
    let truth = seeded_truth(&problem, 1);
    let mut sim = sim_options(1);
    sim.mute_after = Some((2, 0));
    let options = IdentifyOptions {
        overrides: BusOverrides {
            discovery_timeout: Some(PATIENCE.as_secs_f64()),
            ..patient_options().overrides
        },
        ..patient_options()
    };
    let run = run_loopback(&problem, truth, &sim, options);
    let message = run
        .result
        .expect_err("discovered a muted module")
        .to_string();
    println!("{message}");
    assert!(
        message.contains("no heartbeat from node 2 (left_s1)"),
        "{message}"
    );
    assert!(!message.contains("node 1 "), "{message}");
}

#[test]
fn unexpected_modules_are_named() {
    let problem = patient_arm4();
    let truth = seeded_truth(&problem, 1);
    let rig = Rig::new(&problem, truth, &sim_options(1));
    let stranger = rig.stranger(50);
    let result = identify(&problem, rig.host(), patient_options());
    rig.stop();
    assert!(stranger.join() > 0);
    let message = result.expect_err("accepted an unknown node").to_string();
    println!("{message}");
    assert!(
        message.contains("heartbeats from node(s) 50 that the configuration does not have"),
        "{message}"
    );
}

#[test]
fn no_modules_at_all() {
    let problem = problem("arm4-order.toml");
    let rig = Rig::empty();
    let options = IdentifyOptions {
        overrides: BusOverrides {
            discovery_timeout: Some(0.2),
            ..BusOverrides::default()
        },
        ..options()
    };
    let started = Instant::now();
    let message = identify(&problem, rig.host(), options)
        .expect_err("identified nothing")
        .to_string();
    assert!(started.elapsed() < Duration::from_secs(5));
    assert!(
        message.contains(
            "no heartbeat from node 1 (left_s0), node 2 (left_s1), node 3 (left_e0), node 4 (left_e1)"
        ),
        "{message}"
    );
}

#[test]
fn the_frame_log_holds_every_frame_and_parses_back() {
    let problem = patient_arm4();
    let truth = seeded_truth(&problem, 1);
    let buffer = SharedBuffer::default();
    let log: FrameLog = CandumpWriter::new(Box::new(buffer.clone()), "loopback");
    let options = IdentifyOptions {
        log: Some(log),
        ..patient_options()
    };
    let run = run_loopback(&problem, truth, &sim_options(1), options);
    let report = run.result.unwrap();
    let entries = parse_log(&buffer.text()).unwrap_or_else(|(line, e)| panic!("line {line}: {e}"));
    let stats = &report.session.stats;
    assert_eq!(
        entries.len() as u64,
        stats.frames_sent + stats.frames_received
    );
    assert_eq!(entries.len() as u64, report.session.log_lines);
    assert!(entries.iter().all(|e| e.iface == "loopback"));
    let setpoints = entries
        .iter()
        .filter(|e| matches!(Message::decode(&e.frame), Ok(Message::Setpoint(_))))
        .count() as u64;
    assert_eq!(setpoints, stats.setpoints);
    let states = entries
        .iter()
        .filter(|e| matches!(Message::decode(&e.frame), Ok(Message::State(_))))
        .count() as u64;
    assert_eq!(states, stats.setpoints, "one state reply per setpoint");
}

/// The simulator alone, driven frame by frame from a test endpoint.
#[test]
fn the_watchdog_holds_and_latches_until_clear_fault() {
    use bodyschema_host::bus::Bus;
    let problem = problem("arm4-order.toml");
    let truth = seeded_truth(&problem, 1);
    let rig = Rig::new(&problem, truth, &sim_options(1));
    let mut host = rig.host();
    let node = NodeId::new(1).unwrap();
    let send =
        |host: &mut Box<dyn Bus>, m: Message| host.send(&m.encode::<Frame>().unwrap()).unwrap();
    let await_message = |host: &mut Box<dyn Bus>, what: &dyn Fn(&Message) -> bool| -> Message {
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Some(frame) = host.receive(Duration::from_millis(10)).unwrap()
                && let Ok(message) = Message::decode(&frame)
                && what(&message)
            {
                return message;
            }
        }
        panic!("no such message within 5 s");
    };
    let heartbeat_of_node_1 = |state: NodeState| move |m: &Message| matches!(m, Message::Heartbeat(h) if h.node == node && h.state == state);
    await_message(&mut host, &heartbeat_of_node_1(NodeState::Idle));
    let setpoint = |sequence| {
        Message::Setpoint(Setpoint {
            node,
            position: 10_000,
            speed_limit: 500,
            sequence,
        })
    };
    send(&mut host, setpoint(1));
    let Message::State(reply) = await_message(&mut host, &|m| matches!(m, Message::State(_)))
    else {
        unreachable!()
    };
    assert_eq!((reply.sequence, reply.faults), (1, Faults::NONE));
    // 0.5 rad/s at 100 Hz: 5 mrad per control period.
    assert_eq!(reply.position, 5_000);
    // No more setpoints: after the watchdog (100 ms, its real-time value,
    // which is the floor at this speed factor)
    // the module holds with the watchdog fault.
    let held = await_message(&mut host, &heartbeat_of_node_1(NodeState::Holding));
    let Message::Heartbeat(held) = held else {
        unreachable!()
    };
    assert!(held.faults.contains(Faults::WATCHDOG));
    // Latched: a new setpoint is answered but does not move the joint.
    send(&mut host, setpoint(2));
    let Message::State(reply) = await_message(&mut host, &|m| matches!(m, Message::State(_)))
    else {
        unreachable!()
    };
    assert_eq!(reply.sequence, 2);
    assert_eq!(reply.position, 5_000);
    assert!(reply.faults.contains(Faults::WATCHDOG));
    // Clear fault resumes.
    send(
        &mut host,
        Message::ClearFault {
            target: Target::All,
        },
    );
    await_message(&mut host, &heartbeat_of_node_1(NodeState::Idle));
    send(&mut host, setpoint(3));
    let Message::State(reply) = await_message(&mut host, &|m| matches!(m, Message::State(_)))
    else {
        unreachable!()
    };
    assert_eq!((reply.position, reply.faults), (10_000, Faults::NONE));
    // Out of the joint's travel: a fault, no motion.
    send(
        &mut host,
        Message::Setpoint(Setpoint {
            node,
            position: 2_000_000,
            speed_limit: 500,
            sequence: 4,
        }),
    );
    let Message::State(reply) = await_message(&mut host, &|m| matches!(m, Message::State(_)))
    else {
        unreachable!()
    };
    assert!(reply.faults.contains(Faults::POSITION_LIMIT));
    assert_eq!(reply.position, 10_000);
    let sim = rig.stop().unwrap();
    assert_eq!(sim.nodes[0].record.watchdog_trips, 1);
    assert_eq!(sim.nodes[0].record.out_of_limits, 1);
}
