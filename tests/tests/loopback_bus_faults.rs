//! A faulty bus between the host and the modules: lost, duplicated,
//! reordered and late frames, a module that restarts, a controller that
//! goes bus-off. Each either ends on the truth (retries) or stops every
//! module with a message naming what failed; the frame log holds every
//! frame up to the end.
#![allow(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use bodyschema_core::kinematics::Model;
use bodyschema_core::wire::{self, Message, NodeState};
use bodyschema_host::bus::Faults;
use bodyschema_host::config::Problem;
use bodyschema_host::log::{CandumpWriter, LogEntry, parse_log};
use bodyschema_host::robot::{DriverError, IdentifyOptions, IdentifyReport, identify};
use bodyschema_sim::{SimOptions, SimReport};
use bodyschema_tests::{
    Rig, SharedBuffer, options, patient, patient_options, problem, seeded_truth, sim_options,
};
use std::collections::BTreeSet;
use std::time::Duration;

/// One run with faults on the host's and the simulator's sends, logged.
struct FaultyRun {
    result: Result<IdentifyReport, bodyschema_host::robot::IdentifyError>,
    sim: SimReport,
    log: Vec<LogEntry>,
    injected: bodyschema_host::bus::Injected,
}

/// A run with the host's default options, for the tests of timeouts. The
/// others call [`run_with`] on a [`patient`] problem with
/// [`patient_options`]: at the config's 100 ms, a thread descheduled that
/// long on a busy machine ends the run with "no reply".
fn run(
    problem: &Problem,
    truth: Model,
    sim: &SimOptions,
    host_faults: Faults,
    sim_faults: Faults,
) -> FaultyRun {
    run_with(problem, truth, sim, (host_faults, sim_faults), options())
}

/// The same with `options` for the host.
fn run_with(
    problem: &Problem,
    truth: Model,
    sim: &SimOptions,
    (host_faults, sim_faults): (Faults, Faults),
    options: IdentifyOptions,
) -> FaultyRun {
    let rig = Rig::with_faults(problem, truth, sim, Some(sim_faults));
    let buffer = SharedBuffer::default();
    let options = IdentifyOptions {
        log: Some(CandumpWriter::new(Box::new(buffer.clone()), "loopback")),
        ..options
    };
    let result = identify(problem, rig.faulty_host(host_faults), options);
    // Long enough for a watchdog to trip where no emergency stop came.
    std::thread::sleep(Duration::from_millis(300));
    let injected = rig.bus.injected();
    let sim = rig.stop().expect("simulator");
    let log = parse_log(&buffer.text()).unwrap_or_else(|(line, e)| panic!("line {line}: {e}"));
    FaultyRun {
        result,
        sim,
        log,
        injected,
    }
}

/// Every setpoint in the log has a state reply of its node and sequence
/// number in the log; returns the number of setpoints.
fn every_setpoint_answered(log: &[LogEntry]) -> usize {
    let decoded = log.iter().filter_map(|e| Message::decode(&e.frame).ok());
    let mut asked = BTreeSet::new();
    let mut answered = BTreeSet::new();
    for message in decoded {
        match message {
            Message::Setpoint(s) => {
                asked.insert((s.node, s.sequence));
            }
            Message::State(s) => {
                answered.insert((s.node, s.sequence));
            }
            _ => {}
        }
    }
    let unanswered: Vec<_> = asked.difference(&answered).collect();
    assert!(
        unanswered.is_empty(),
        "setpoints without a reply: {unanswered:?}"
    );
    asked.len()
}

fn lossy(seed: u64, loss: f64) -> Faults {
    Faults {
        seed,
        loss,
        ..Faults::default()
    }
}

fn assert_every_module_stopped(sim: &SimReport) {
    for node in &sim.nodes {
        assert_eq!(node.state, NodeState::Stopped, "{}", node.name);
        assert!(
            node.faults.contains(wire::Faults::EMERGENCY_STOP),
            "{}",
            node.name
        );
    }
}

/// With `patient` timeouts: the repeats of the configs' timeout, but a
/// descheduled thread does not end the run.
fn one_percent_loss_both_ways(name: &str) {
    let problem = patient(problem(name));
    let truth = seeded_truth(&problem, 1);
    let run = run_with(
        &problem,
        truth,
        &sim_options(1),
        (lossy(11, 0.01), lossy(12, 0.01)),
        patient_options(),
    );
    let report = run.result.unwrap_or_else(|e| panic!("{name}: {e}"));
    let stats = &report.session.stats;
    println!(
        "{name}: {} tests, {} frames lost, {} setpoints and info requests sent again, {} stale replies",
        report.outcome.tests, run.injected.lost, stats.retransmitted, stats.stale_replies
    );
    assert!(
        run.injected.lost > 20,
        "premise: frames were lost ({})",
        run.injected.lost
    );
    assert!(stats.retransmitted > 0);
    assert_eq!(report.model, truth, "{name}");
    let setpoints = every_setpoint_answered(&run.log);
    assert!(setpoints > 1000);
    assert_eq!(
        run.log.len() as u64,
        stats.frames_sent + stats.frames_received,
        "every frame in the log"
    );
}

#[test]
fn arm4_with_one_percent_loss_both_ways_ends_on_the_truth() {
    one_percent_loss_both_ways("arm4-order.toml");
}

#[test]
fn baxter_axes_with_one_percent_loss_both_ways_ends_on_the_truth() {
    one_percent_loss_both_ways("baxter-axes.toml");
}

/// Duplicates and swapped frames change nothing: the very run of a clean
/// bus.
#[test]
fn duplicated_and_reordered_frames_change_nothing() {
    let problem = patient(problem("arm4-order.toml"));
    let truth = seeded_truth(&problem, 1);
    let clean = run_with(
        &problem,
        truth,
        &sim_options(1),
        (Faults::default(), Faults::default()),
        patient_options(),
    )
    .result
    .unwrap();
    for (host, sim) in [
        (
            Faults {
                seed: 1,
                duplicate: 0.05,
                ..Faults::default()
            },
            Faults {
                seed: 2,
                duplicate: 0.05,
                ..Faults::default()
            },
        ),
        (
            Faults {
                seed: 3,
                reorder: 0.05,
                ..Faults::default()
            },
            Faults {
                seed: 4,
                reorder: 0.05,
                ..Faults::default()
            },
        ),
    ] {
        let noisy = run_with(
            &problem,
            truth,
            &sim_options(1),
            (host.clone(), sim.clone()),
            patient_options(),
        );
        let report = noisy.result.unwrap_or_else(|e| panic!("{host:?}: {e}"));
        println!(
            "{:?}: injected {:?}, stale replies {}, simulator repeats {}",
            (host.duplicate, host.reorder),
            noisy.injected,
            report.session.stats.stale_replies,
            noisy.sim.stats.repeats
        );
        assert!(
            noisy.injected.duplicated + noisy.injected.reordered > 50,
            "premise"
        );
        assert_eq!(report.model, truth);
        assert_eq!(report.outcome.tests, clean.outcome.tests);
        assert_eq!(report.outcome.collisions, clean.outcome.collisions);
        assert_eq!(report.test_length, clean.test_length);
        every_setpoint_answered(&noisy.log);
    }
}

/// From well into the run on (a heartbeat from before the first setpoint
/// that came late would read as a restart), a few frames each way arrive
/// after the reply timeout: the host asks again, the modules answer late
/// setpoints without moving, and the late replies are ignored.
#[test]
fn frames_later_than_the_reply_timeout_are_retried() {
    let problem = problem("arm4-order.toml");
    let truth = seeded_truth(&problem, 1);
    let late = |seed| Faults {
        seed,
        from_frame: 2000,
        delay_probability: 0.003,
        // Twice the reply timeout at the test speed (its 250 ms floor).
        delay: Duration::from_millis(500),
        ..Faults::default()
    };
    let run = run(&problem, truth, &sim_options(1), late(5), late(6));
    let report = run.result.unwrap_or_else(|e| panic!("{e}"));
    println!(
        "delayed {}, retransmitted {}, stale replies {}, simulator repeats {}",
        run.injected.delayed,
        report.session.stats.retransmitted,
        report.session.stats.stale_replies,
        run.sim.stats.repeats
    );
    assert!(run.injected.delayed > 10, "premise");
    assert!(report.session.stats.stale_replies > 0);
    assert!(
        run.sim.stats.repeats > 0,
        "late setpoints were answered without moving"
    );
    assert_eq!(report.model, truth);
    every_setpoint_answered(&run.log);
}

#[test]
fn modules_whose_every_frame_is_late_stop_the_run() {
    let problem = problem("arm4-order.toml");
    let truth = seeded_truth(&problem, 1);
    let late = Faults {
        delay_probability: 1.0,
        delay: Duration::from_millis(600),
        ..Faults::default()
    };
    let run = run(&problem, truth, &sim_options(1), Faults::default(), late);
    let message = run
        .result
        .expect_err("identified over a bus that is always late")
        .to_string();
    println!("{message}");
    for node in [
        "node 1 (left_s0)",
        "node 2 (left_s1)",
        "node 3 (left_e0)",
        "node 4 (left_e1)",
    ] {
        assert!(message.contains(node), "{message}");
    }
    assert!(
        message.ends_with("the emergency stop was sent to every module"),
        "{message}"
    );
    assert_every_module_stopped(&run.sim);
}

/// Node 3 loses power instead of answering its 301st setpoint and comes
/// back in its power-on state: the run stops, naming it, and the log ends
/// with the emergency stop.
#[test]
fn a_module_that_restarts_stops_the_run() {
    let problem = patient(problem("arm4-order.toml"));
    let truth = seeded_truth(&problem, 1);
    let sim = SimOptions {
        reboot_after: Some((3, 300)),
        ..sim_options(1)
    };
    let run = run_with(
        &problem,
        truth,
        &sim,
        (Faults::default(), Faults::default()),
        patient_options(),
    );
    let error = run.result.expect_err("identified across a module restart");
    let message = error.to_string();
    println!("{message}");
    assert!(
        matches!(error.driver_error(), Some(DriverError::Restarted { module }) if module == "node 3 (left_e0)"),
        "{message}"
    );
    assert!(message.contains("restarted during the run"), "{message}");
    assert_eq!(run.sim.nodes[2].record.reboots, 1);
    assert_every_module_stopped(&run.sim);
    let session = error.session.as_ref().unwrap();
    assert_eq!(
        run.log.len() as u64,
        session.stats.frames_sent + session.stats.frames_received
    );
    let last = run.log.iter().rev().find(|e| {
        Message::decode(&e.frame)
            .is_ok_and(|m| m.source().is_none() || matches!(m, Message::EmergencyStop))
    });
    assert_eq!(
        last.map(|e| Message::decode(&e.frame)),
        Some(Ok(Message::EmergencyStop)),
        "the host's last frame in the log"
    );
}

/// The host's controller goes bus-off: nothing it sends arrives any more,
/// the emergency stop included, so the error says so and the modules'
/// watchdogs hold them.
#[test]
fn a_bus_off_host_controller_is_reported_and_the_watchdogs_hold() {
    let problem = problem("arm4-order.toml");
    let truth = seeded_truth(&problem, 1);
    let off = Faults {
        bus_off_after: Some(3000),
        ..Faults::default()
    };
    let run = run(&problem, truth, &sim_options(1), off, Faults::default());
    let error = run
        .result
        .expect_err("identified with a bus-off controller");
    let message = error.to_string();
    println!("{message}");
    assert!(message.contains("bus-off"), "{message}");
    assert!(
        !message.contains("the emergency stop was sent"),
        "{message}"
    );
    assert!(run.injected.refused > 0);
    for node in &run.sim.nodes {
        assert_eq!(node.state, NodeState::Holding, "{}", node.name);
        assert!(
            node.faults.contains(wire::Faults::WATCHDOG),
            "{}",
            node.name
        );
    }
}

/// The modules' side goes bus-off: they fall silent, the host names them
/// all and stops them.
#[test]
fn bus_off_modules_stop_the_run() {
    let problem = patient(problem("arm4-order.toml"));
    let truth = seeded_truth(&problem, 1);
    let off = Faults {
        bus_off_after: Some(3000),
        ..Faults::default()
    };
    let run = run_with(
        &problem,
        truth,
        &sim_options(1),
        (Faults::default(), off),
        patient_options(),
    );
    let message = run
        .result
        .expect_err("identified with silent modules")
        .to_string();
    println!("{message}");
    assert!(message.contains("node 1 (left_s0)"), "{message}");
    assert!(
        message.ends_with("the emergency stop was sent to every module"),
        "{message}"
    );
    assert_every_module_stopped(&run.sim);
}
