//! Host ↔ simulator over a real SocketCAN vcan0, in this process. Ignored
//! by default, because most kernels (and containers) have no vcan0; the
//! test command runs it with `--ignored` where vcan0 exists, and the VM
//! script tests/vcan-identify.sh covers the other machines.

use bodyschema_host::bus::SocketCan;
use bodyschema_host::robot::identify;
use bodyschema_tests::{options, problem, seeded_truth, sim_options, simulator};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[test]
#[ignore = "needs a vcan0 interface (or BODYSCHEMA_VCAN); run with --ignored where it exists"]
fn arm4_order_is_identified_over_vcan0() {
    let iface = std::env::var("BODYSCHEMA_VCAN").unwrap_or_else(|_| "vcan0".into());
    let open = || SocketCan::open(&iface).unwrap_or_else(|e| panic!("{e}"));
    let (mut sim_bus, host_bus) = (open(), open());
    let problem = problem("arm4-order.toml");
    let truth = seeded_truth(&problem, 1);
    let mut sim = simulator(&problem, truth, &sim_options(1));
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let thread = std::thread::spawn(move || {
        bodyschema::modules::run(&mut sim_bus, &mut sim, &flag).unwrap();
        sim.report()
    });
    let result = identify(&problem, Box::new(host_bus), options());
    stop.store(true, Ordering::Relaxed);
    let sim = thread.join().unwrap();
    let report = result.unwrap_or_else(|e| panic!("identify on {iface}: {e}"));
    println!(
        "{iface}: model {}, {} tests, {:.2} s, {:.0} frames/s, {:.2} ms per test",
        report.model,
        report.outcome.tests,
        report.wall.as_secs_f64(),
        report.frame_rate(),
        report.mean_test_time().as_secs_f64() * 1e3
    );
    assert_eq!(report.model, truth);
    assert!(sim.nodes.iter().all(|n| n.record.emergency_stops == 0));
}
