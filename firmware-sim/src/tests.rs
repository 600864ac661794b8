//! Tests of the simulator: the start check and the encoder, then the modules sans I/O: frames and synthetic instants in,
//! frames out (boot and info, a control period, the batch timeout, a
//! joint-limit fault, the watchdog, the emergency stop, a contact and the
//! way back out of it), and the collision sensor's errors and repeated
//! setpoints.

use super::*;
use crate::node::Node;
use crate::sim::BATCH_TIMEOUT;
use bodyschema_core::kinematics::Model;
use bodyschema_core::plant::SensorNoise;
use bodyschema_core::wire::{
    self, Faults, Message, NodeId, NodeState, PROTOCOL_VERSION, Setpoint, State, Target,
};
use bodyschema_host::bus::Frame;
use bodyschema_host::config::Problem;
use bodyschema_host::seeds::TrialSeeds;
use bodyschema_host::simulate::trial_truth;
use std::time::{Duration, Instant};

fn load(name: &str) -> Problem {
    Problem::load(&format!("embedded:{name}")).unwrap()
}

/// The modules of `problem` in real time: its robot, start, module names
/// and `[bus]` node ids and rates, 10 Hz heartbeats.
fn sim_setup(problem: &Problem) -> SimSetup {
    let setup = &problem.setup;
    let modules = setup.robot.module_count();
    SimSetup {
        robot: setup.robot.clone(),
        world: setup.world.clone(),
        start: setup.start,
        nodes: (problem.bus.node_ids(modules).into_iter())
            .map(|raw| NodeId::new(raw).unwrap())
            .collect(),
        names: setup.module_names.clone(),
        plant_increment: problem.simulation.plant_increment,
        sensor: problem.sensor_pdf(),
        period: 1.0 / problem.bus.control_rate,
        heartbeat: Duration::from_millis(u64::from(wire::HEARTBEAT_PERIOD_MS)),
        watchdog: Duration::from_secs_f64(problem.bus.watchdog),
    }
}

fn simulator(problem: &Problem, truth: Model, options: &SimOptions, now: Instant) -> Simulator {
    Simulator::new(sim_setup(problem), truth, options, now).unwrap()
}

#[test]
fn a_truth_in_collision_at_the_start_is_refused() {
    use bodyschema_core::kinematics::JointMotions;
    use bodyschema_core::space::ModelSpace;
    let problem = load("arm4-order.toml");
    let setup = &problem.setup;
    let motions = JointMotions::new(&setup.robot, &setup.start);
    let mut scratch = bodyschema_core::kinematics::PosedRobot::default();
    let colliding = (0..problem.space.size())
        .filter_map(|rank| problem.space.unrank(rank))
        .find(|m| {
            bodyschema_core::collision::model_collides(
                &setup.robot,
                &setup.world,
                m,
                &motions,
                &mut scratch,
            )
        });
    let colliding = colliding.expect("some order of arm4 touches something at the start");
    let error = Simulator::new(
        sim_setup(&problem),
        colliding,
        &SimOptions::default(),
        Instant::now(),
    )
    .unwrap_err();
    assert!(error.contains("in collision at the start"), "{error}");
}

#[test]
fn the_encoder_error_is_within_the_accuracy_and_zero_at_the_start() {
    let problem = load("baxter-axes.toml");
    let truth = Model::nominal(&problem.setup.robot);
    let sim = simulator(&problem, truth, &SimOptions::default(), Instant::now());
    for (node, module) in sim.nodes().iter().zip(problem.setup.robot.modules()) {
        let accuracy = f64::from(module.joint.accuracy);
        let start = node.reading;
        assert_eq!(node.encoder.true_position(start), start);
        for k in 0..=1000 {
            let r = f64::from(module.joint.lower)
                + f64::from(module.joint.upper - module.joint.lower) * f64::from(k) / 1000.0;
            let error = r - node.encoder.true_position(r);
            assert!(
                error.abs() <= accuracy + 1e-12,
                "{} at {r}: {error}",
                node.config.name
            );
        }
    }
}

/// The modules of arm4-order with the truth of `bodyschema-sim --seed 1`,
/// in real time, booted at `t0` by their first heartbeats.
fn booted() -> (Simulator, Instant) {
    let problem = load("arm4-order.toml");
    let seeds = TrialSeeds::new(1, 0);
    let truth = trial_truth(&problem, seeds.truth).unwrap();
    let options = SimOptions {
        seed: seeds.plant,
        ..SimOptions::default()
    };
    let t0 = Instant::now();
    let mut sim = simulator(&problem, truth, &options, t0);
    let mut out: Vec<Frame> = Vec::new();
    sim.poll(t0, &mut out);
    assert_eq!(out.len(), 4, "one heartbeat per module");
    (sim, t0)
}

fn messages(out: &mut Vec<Frame>) -> Vec<Message> {
    out.drain(..)
        .map(|f| Message::decode(&f).unwrap())
        .collect()
}

fn states(out: &mut Vec<Frame>) -> Vec<State> {
    messages(out)
        .into_iter()
        .filter_map(|m| match m {
            Message::State(s) => Some(s),
            _ => None,
        })
        .collect()
}

fn node(raw: u8) -> NodeId {
    NodeId::new(raw).unwrap()
}

/// 1.5 rad/s, every arm4 joint's velocity limit.
fn speed_limit() -> u16 {
    wire::speed_to_milli(1.5).unwrap()
}

fn setpoint(raw: u8, position: i32, sequence: u16) -> Frame {
    Message::Setpoint(Setpoint {
        node: node(raw),
        position,
        speed_limit: speed_limit(),
        sequence,
    })
    .encode::<Frame>()
    .unwrap()
}

/// One control period: a setpoint to every module (`targets`, node
/// order); the replies.
fn period(sim: &mut Simulator, now: Instant, targets: &[i32], sequence: u16) -> Vec<State> {
    let mut out: Vec<Frame> = Vec::new();
    for (raw, &target) in (1..).zip(targets) {
        sim.handle_frame(now, &setpoint(raw, target, sequence), &mut out);
    }
    states(&mut out)
}

fn readings(sim: &Simulator) -> Vec<i32> {
    sim.nodes().iter().map(Node::reading_micro).collect()
}

#[test]
fn modules_boot_with_a_heartbeat_then_answer_info_requests() {
    let problem = load("arm4-order.toml");
    let truth = trial_truth(&problem, TrialSeeds::new(1, 0).truth).unwrap();
    let t0 = Instant::now();
    let mut sim = simulator(&problem, truth, &SimOptions::default(), t0);
    let mut out: Vec<Frame> = Vec::new();
    // Booting modules ignore the info request.
    let request = Message::InfoRequest {
        target: Target::All,
    };
    sim.handle_frame(t0, &request.encode::<Frame>().unwrap(), &mut out);
    assert!(out.is_empty());
    let next = sim.poll(t0, &mut out);
    assert_eq!(next, t0 + Duration::from_millis(100), "10 Hz heartbeats");
    let heartbeats: Vec<(u8, NodeState)> = messages(&mut out)
        .into_iter()
        .filter_map(|m| match m {
            Message::Heartbeat(h) => Some((h.node.get(), h.state)),
            _ => None,
        })
        .collect();
    assert_eq!(
        heartbeats,
        (1..=4).map(|n| (n, NodeState::Booting)).collect::<Vec<_>>()
    );
    sim.handle_frame(t0, &request.encode::<Frame>().unwrap(), &mut out);
    let infos = messages(&mut out);
    assert_eq!(infos.len(), 4);
    for (raw, message) in (1..).zip(&infos) {
        let Message::Info(info) = message else {
            panic!("{message:?}");
        };
        assert_eq!((info.node, info.protocol), (node(raw), PROTOCOL_VERSION));
        assert_eq!(info.kind, wire::ModuleKind::Revolute);
    }
    // Nothing before the next heartbeat; then every module, now idle.
    sim.poll(t0 + Duration::from_millis(99), &mut out);
    assert!(out.is_empty());
    sim.poll(t0 + Duration::from_millis(100), &mut out);
    let idle = messages(&mut out)
        .iter()
        .filter(|m| matches!(m, Message::Heartbeat(h) if h.state == NodeState::Idle))
        .count();
    assert_eq!(idle, 4);
}

#[test]
fn a_control_period_moves_every_joint_at_most_its_speed_and_answers_in_node_order() {
    let (mut sim, t0) = booted();
    let start = readings(&sim);
    let mut out: Vec<Frame> = Vec::new();
    // The setpoints of one period, in reverse node order: no reply until
    // the last module has its setpoint.
    let mut targets = start.clone();
    targets[1] -= 100_000;
    for raw in [4u8, 3, 2] {
        sim.handle_frame(
            t0,
            &setpoint(raw, targets[usize::from(raw) - 1], 7),
            &mut out,
        );
        assert!(out.is_empty());
    }
    sim.handle_frame(t0, &setpoint(1, targets[0], 7), &mut out);
    let replies = states(&mut out);
    let order: Vec<u8> = replies.iter().map(|s| s.node.get()).collect();
    assert_eq!(order, [1, 2, 3, 4]);
    assert!(
        replies
            .iter()
            .all(|s| s.sequence == 7 && s.faults.is_empty())
    );
    // 1.5 rad/s for 10 ms: 15 mrad towards the target, the others still.
    let moved: Vec<i32> = replies.iter().map(|s| s.position).collect();
    let mut expected = start.clone();
    expected[1] -= 15_000;
    assert_eq!(moved, expected);
    assert!(sim.nodes().iter().all(|n| n.state == NodeState::Tracking));
}

#[test]
fn an_incomplete_period_is_answered_after_the_batch_timeout() {
    let (mut sim, t0) = booted();
    let start = readings(&sim);
    let mut out: Vec<Frame> = Vec::new();
    sim.handle_frame(t0, &setpoint(2, start[1], 1), &mut out);
    assert!(out.is_empty());
    let before = t0 + BATCH_TIMEOUT - Duration::from_millis(1);
    assert_eq!(sim.poll(before, &mut out), t0 + BATCH_TIMEOUT);
    assert!(states(&mut out).is_empty());
    sim.poll(t0 + BATCH_TIMEOUT, &mut out);
    let replies = states(&mut out);
    assert_eq!(replies.len(), 1);
    assert_eq!((replies[0].node, replies[0].sequence), (node(2), 1));
}

#[test]
fn a_setpoint_outside_the_travel_is_a_latched_fault_until_cleared() {
    let (mut sim, t0) = booted();
    let start = readings(&sim);
    let mut targets = start.clone();
    targets[0] = sim.nodes()[0].config.upper + 1;
    let replies = period(&mut sim, t0, &targets, 1);
    assert_eq!(replies[0].faults, Faults::POSITION_LIMIT);
    assert_eq!(replies[0].position, start[0], "it does not move");
    assert_eq!(sim.nodes()[0].state, NodeState::Fault);
    assert!(replies[1..].iter().all(|s| s.faults.is_empty()));
    // A faulted module ignores setpoints until the fault is cleared.
    let mut inside = start.clone();
    inside[0] -= 100_000;
    let replies = period(&mut sim, t0 + Duration::from_millis(10), &inside, 2);
    assert_eq!(
        (replies[0].position, replies[0].faults),
        (start[0], Faults::POSITION_LIMIT)
    );
    let mut out: Vec<Frame> = Vec::new();
    let clear = Message::ClearFault {
        target: Target::Node(node(1)),
    };
    sim.handle_frame(t0, &clear.encode::<Frame>().unwrap(), &mut out);
    assert_eq!(sim.nodes()[0].state, NodeState::Idle);
    let replies = period(&mut sim, t0 + Duration::from_millis(20), &inside, 3);
    assert_eq!(
        (replies[0].position, replies[0].faults),
        (start[0] - 15_000, Faults::NONE)
    );
}

#[test]
fn the_watchdog_holds_a_module_whose_setpoints_stop() {
    let (mut sim, t0) = booted();
    let start = readings(&sim);
    period(&mut sim, t0, &start, 1);
    let mut out: Vec<Frame> = Vec::new();
    // The watchdog is 100 ms: armed by the setpoint at t0.
    sim.poll(t0 + Duration::from_millis(99), &mut out);
    assert!(sim.nodes().iter().all(|n| n.state == NodeState::Tracking));
    sim.poll(t0 + Duration::from_millis(100), &mut out);
    let heartbeats: Vec<(NodeState, Faults)> = messages(&mut out)
        .into_iter()
        .filter_map(|m| match m {
            Message::Heartbeat(h) => Some((h.state, h.faults)),
            _ => None,
        })
        .collect();
    assert_eq!(heartbeats, vec![(NodeState::Holding, Faults::WATCHDOG); 4]);
}

#[test]
fn the_emergency_stop_halts_every_module_until_cleared() {
    let (mut sim, t0) = booted();
    let start = readings(&sim);
    let mut out: Vec<Frame> = Vec::new();
    sim.handle_frame(
        t0,
        &Message::EmergencyStop.encode::<Frame>().unwrap(),
        &mut out,
    );
    assert!(out.is_empty());
    assert!(sim.nodes().iter().all(|n| n.state == NodeState::Stopped));
    let mut targets = start.clone();
    targets[2] += 100_000;
    let replies = period(&mut sim, t0, &targets, 1);
    assert!(replies.iter().all(|s| s.faults == Faults::EMERGENCY_STOP));
    assert_eq!(readings(&sim), start, "nothing moves");
    let clear = Message::ClearFault {
        target: Target::All,
    };
    sim.handle_frame(t0, &clear.encode::<Frame>().unwrap(), &mut out);
    let replies = period(&mut sim, t0 + Duration::from_millis(10), &targets, 2);
    assert!(replies.iter().all(|s| s.faults.is_empty()));
    assert_eq!(replies[2].position, start[2] + 15_000);
}

#[test]
fn a_contact_latches_the_flag_blocks_the_joint_and_clears_on_the_way_back() {
    // Drive one joint at a time towards one of its limits until the true
    // robot touches something; some joint of arm4 touches the table, the
    // wall or the arm itself.
    let mut found = false;
    'search: for index in 0..4 {
        for towards_upper in [true, false] {
            let (mut sim, t0) = booted();
            let start = readings(&sim);
            let config = &sim.nodes()[index].config;
            let limit = if towards_upper {
                config.upper
            } else {
                config.lower
            };
            let mut targets = start.clone();
            targets[index] = limit;
            let mut now = t0;
            let mut sequence = 0u16;
            let mut contact = None;
            for _ in 0..500 {
                sequence += 1;
                now += Duration::from_millis(10);
                let replies = period(&mut sim, now, &targets, sequence);
                if replies[index].collision {
                    contact = Some(replies[index].position);
                    break;
                }
            }
            let Some(at) = contact else {
                continue;
            };
            found = true;
            // Pushing on: the joint stays where it touched, flagged.
            for _ in 0..5 {
                sequence += 1;
                now += Duration::from_millis(10);
                let replies = period(&mut sim, now, &targets, sequence);
                assert!(replies[index].collision);
                assert_eq!(
                    replies[index].position, at,
                    "joint {index} pushed into contact"
                );
            }
            assert!(sim.nodes()[index].record.contacts >= 1);
            // Back to the start: the flag clears at once, and it gets there.
            let mut cleared = false;
            for _ in 0..600 {
                sequence += 1;
                now += Duration::from_millis(10);
                let replies = period(&mut sim, now, &start, sequence);
                cleared |= !replies[index].collision;
                assert!(cleared || replies[index].position == at);
                if readings(&sim) == start {
                    break;
                }
            }
            assert!(
                cleared,
                "joint {index}: the flag stayed after leaving the contact"
            );
            assert_eq!(readings(&sim), start, "joint {index} did not get back");
            assert!(!sim.nodes().iter().any(Node::collision));
            break 'search;
        }
    }
    assert!(
        found,
        "no joint of arm4 touches anything on its way to a limit"
    );
}

/// A booted simulator of `problem` whose collision sensor errs at `noise`.
fn booted_with_noise(problem: &Problem, noise: SensorNoise, seed: u64) -> Simulator {
    let truth = trial_truth(problem, seed).unwrap();
    let options = SimOptions {
        noise,
        seed,
        ..SimOptions::default()
    };
    let mut sim = simulator(problem, truth, &options, Instant::now());
    sim.poll(Instant::now(), &mut Vec::<Frame>::new());
    sim
}

/// Moves every joint by `step` per period towards `goal` for at most
/// `periods` periods, stopping at the first reply with a flag or a
/// fault; returns that reply's sequence number, if any.
fn push(sim: &mut Simulator, goal: &[i32], periods: u16, sequence: &mut u16) -> Option<u16> {
    for _ in 0..periods {
        *sequence += 1;
        let step = 10_000;
        let targets: Vec<i32> = readings(sim)
            .iter()
            .zip(goal)
            .map(|(&r, &g)| r + (g - r).clamp(-step, step))
            .collect();
        let replies = period(sim, Instant::now(), &targets, *sequence);
        assert_eq!(replies.len(), targets.len(), "one reply per setpoint");
        if replies.iter().any(|r| r.collision || !r.faults.is_empty()) {
            return Some(*sequence);
        }
    }
    None
}

#[test]
fn a_false_contact_flags_the_moving_modules_before_they_move() {
    let problem = load("arm4-order.toml");
    let always = SensorNoise::new(1.0, 0.0).unwrap();
    let mut sim = booted_with_noise(&problem, always, 1);
    let start = readings(&sim);
    let mut sequence = 0;
    for test in 1..=3 {
        let goal: Vec<i32> = start.iter().map(|r| r - 50_000).collect();
        assert_eq!(push(&mut sim, &goal, 20, &mut sequence), Some(sequence));
        assert_eq!(readings(&sim), start, "test {test}: stopped before moving");
        // A hold where it stands clears the flags: the next move is a
        // new test.
        sequence += 1;
        let replies = period(&mut sim, Instant::now(), &start, sequence);
        assert!(replies.iter().all(|r| !r.collision && r.faults.is_empty()));
    }
    assert_eq!((sim.stats().tests, sim.stats().false_contacts), (3, 3));
}

#[test]
fn a_missed_contact_stops_the_arm_with_a_following_error() {
    let problem = load("arm4-order.toml");
    // Sweeps of every joint toward either limit until one touches.
    let sweep = |noise: SensorNoise| {
        let mut sim = booted_with_noise(&problem, noise, 3);
        let mut sequence = 0;
        let start = readings(&sim);
        for round in 0..40usize {
            let goal: Vec<i32> = sim
                .nodes()
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    if (round >> i) & 1 == 0 {
                        n.config.lower
                    } else {
                        n.config.upper
                    }
                })
                .collect();
            if push(&mut sim, &goal, 400, &mut sequence).is_some() {
                let node = sim
                    .nodes()
                    .iter()
                    .find(|n| !n.faults.is_empty() || n.collision());
                return Some((round, node.map(|n| (n.collision(), n.faults))));
            }
            assert!(push(&mut sim, &start, 400, &mut sequence).is_none());
        }
        None
    };
    let (round, touched) = sweep(SensorNoise::NONE).expect("premise: a sweep touches");
    assert_eq!(touched, Some((true, Faults::NONE)));
    let never = SensorNoise::new(0.0, 1.0).unwrap();
    let (silent_round, silent) = sweep(never).unwrap();
    assert_eq!(silent_round, round, "the same sweep touches");
    assert_eq!(silent, Some((false, Faults::FOLLOWING_ERROR)));
}

#[test]
fn a_repeated_setpoint_is_answered_again_without_moving() {
    let problem = load("arm4-order.toml");
    let mut sim = booted_with_noise(&problem, SensorNoise::NONE, 1);
    let goal: Vec<i32> = readings(&sim).iter().map(|r| r + 5_000).collect();
    let first = period(&mut sim, Instant::now(), &goal, 7);
    let moved = readings(&sim);
    assert_eq!(moved, goal);
    let again = period(
        &mut sim,
        Instant::now(),
        &goal.iter().map(|g| g + 5_000).collect::<Vec<_>>(),
        7,
    );
    assert_eq!(again, first, "the same replies");
    assert_eq!(readings(&sim), moved, "no motion");
    assert_eq!(sim.stats().repeats, 4);
}
