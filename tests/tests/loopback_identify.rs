//! Host ↔ simulator over the in-process loopback bus: `identify` finds the
//! simulator's true model, deterministically. The timeouts are
//! `patient`: these runs are about the result, not about timing, and a
//! busy machine deschedules a thread for longer than the configs' 100 ms.

use bodyschema_core::identify::Strategy;
use bodyschema_core::kinematics::Model;
use bodyschema_core::space::ModelSpace;
use bodyschema_host::config::Problem;
use bodyschema_host::robot::{DriverConfig, IdentifyReport};
use bodyschema_tests::{
    PATIENCE, PATIENT_RETRY, patient, patient_options, problem, run_loopback, seeded_truth,
    sim_options,
};

#[allow(clippy::panic, reason = "a test helper: a panic fails its test")]
fn identify_seeded(problem: &Problem, seed: u64) -> (Model, IdentifyReport) {
    let truth = seeded_truth(problem, seed);
    let problem = &patient(problem.clone());
    let run = run_loopback(problem, truth, &sim_options(seed), patient_options());
    let report = run.result.unwrap_or_else(|e| panic!("identify: {e}"));
    println!(
        "{}: truth {truth}, model {}, {} tests, {} collisions, confident {}, {:.2} s, \
         {:.0} frames/s, {:.2} ms per test, {} control periods",
        problem.name(),
        report.model,
        report.outcome.tests,
        report.outcome.collisions,
        report.confident,
        report.wall.as_secs_f64(),
        report.frame_rate(),
        report.mean_test_time().as_secs_f64() * 1e3,
        report.control_periods,
    );
    assert_eq!(report.session.stats.invalid_total(), 0);
    assert_eq!(report.session.stats.clamped, 0);
    assert!(!report.session.emergency_stop);
    assert!(run.sim.nodes.iter().all(|n| n.record.emergency_stops == 0));
    assert!(run.sim.nodes.iter().all(|n| n.record.out_of_limits == 0));
    (truth, report)
}

/// What `patient` sets is what the driver and the simulator run with.
#[test]
fn patient_runs_wait_patience_and_repeat_every_patient_retry() {
    let problem = patient(problem("baxter-order.toml"));
    let options = patient_options();
    let config = DriverConfig::new(&problem, options.speed, &options.overrides).unwrap();
    assert_eq!(config.reply_timeout, PATIENCE);
    assert_eq!(config.heartbeat_timeout, PATIENCE);
    assert_eq!(config.retry_interval, PATIENT_RETRY);
}

#[test]
fn arm4_order_is_identified_over_the_loopback_bus() {
    let problem = problem("arm4-order.toml");
    let (truth, report) = identify_seeded(&problem, 1);
    assert_eq!(
        report.model,
        truth,
        "wrong by {} elements",
        problem.space.wrong_elements(&report.model, &truth)
    );
    assert!(report.outcome.collisions > 0, "no test touched anything");
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let problem = problem("arm4-order.toml");
    let (_, a) = identify_seeded(&problem, 2);
    let (_, b) = identify_seeded(&problem, 2);
    assert_eq!(a.model, b.model);
    assert_eq!(a.outcome.tests, b.outcome.tests);
    assert_eq!(a.outcome.collisions, b.outcome.collisions);
    assert_eq!(a.control_periods, b.control_periods);
    assert_eq!(a.test_length, b.test_length);
}

/// Baxter (14 modules, 2 arms) with the default strategy and the confident
/// stop rule, as a real robot runs: seed 1 for both problems (the first
/// seed, not one chosen because it passes).
fn baxter_is_identified_over_the_loopback_bus(name: &str) {
    let problem = problem(name);
    let (truth, report) = identify_seeded(&problem, 1);
    assert_eq!(report.discovery.heartbeats.len(), 14);
    assert_eq!(report.outcome.strategy, Strategy::Exact);
    assert!(report.confident, "{name}: the confident rule did not fire");
    assert_eq!(
        report.model,
        truth,
        "{name}: wrong by {} elements",
        problem.space.wrong_elements(&report.model, &truth)
    );
}

#[test]
fn baxter_order_is_identified_over_the_loopback_bus() {
    baxter_is_identified_over_the_loopback_bus("baxter-order.toml");
}

#[test]
fn baxter_axes_is_identified_over_the_loopback_bus() {
    baxter_is_identified_over_the_loopback_bus("baxter-axes.toml");
}
