//! Tests of the modules' runner: the `--truth` syntax, and the simulator
//! built from a problem file, with the `--watchdog` override.

use super::*;
use bodyschema_core::wire::{Faults, Message, NodeState, Setpoint};

fn load(name: &str) -> Problem {
    Problem::load(&format!("embedded:{name}")).unwrap()
}

#[test]
fn truth_specs_in_the_display_syntax() {
    let problem = load("arm4-order.toml");
    let model = parse_truth(&problem, "[0z 2z 1z 3z]").unwrap();
    assert_eq!(model.to_string(), "[0z 2z 1z 3z]");
    assert_eq!(parse_truth(&problem, "0 2 1 3").unwrap(), model);
    assert_eq!(parse_truth(&problem, " 0z,2z,1z,3z ").unwrap(), model);
    for (spec, says) in [
        ("0z 2z 1z", "expected 4 chain positions"),
        ("0z 2z 1z 9z", "no module 9"),
        ("0z 2z 1z 3w", "unknown axis"),
        ("0z 2z 1z zz", "expected a module index"),
        ("0z 0z 1z 3z", "not a model of arm4-order's space"),
        ("0x 2z 1z 3z", "each with its own axis"),
    ] {
        let error = parse_truth(&problem, spec).unwrap_err();
        assert!(error.contains(says), "{spec}: {error}");
    }
    let axes = load("baxter-axes.toml");
    let nominal = "0z 1z 2z 3z 4z 5z 6z 7z 8z 9z 10z 11z 12z 13z";
    assert!(parse_truth(&axes, nominal).is_ok());
    let known_axis_changed = "0x 1z 2z 3z 4z 5z 6z 7z 8z 9z 10z 11z 12z 13z";
    assert!(parse_truth(&axes, known_axis_changed).is_err());
}

#[test]
fn the_simulator_takes_the_nodes_names_and_clocks_of_the_problem() {
    let problem = load("baxter-order.toml");
    let truth = Model::nominal(&problem.setup.robot);
    let fast = SpeedFactor::new(1000.0).unwrap();
    let sim = simulator(
        &problem,
        truth,
        fast,
        ModuleOverrides::default(),
        &SimOptions::default(),
        Instant::now(),
    )
    .unwrap();
    let nodes: Vec<u8> = sim.nodes().iter().map(|n| n.config.node.get()).collect();
    assert_eq!(
        nodes,
        problem.bus.node_ids(problem.setup.robot.module_count())
    );
    let names: Vec<&str> = sim.nodes().iter().map(|n| n.config.name.as_str()).collect();
    assert_eq!(names, problem.setup.module_names);
    let rate = ModuleOverrides {
        control_rate: Some(0.0),
        ..ModuleOverrides::default()
    };
    let error = simulator(
        &problem,
        truth,
        fast,
        rate,
        &SimOptions::default(),
        Instant::now(),
    )
    .unwrap_err();
    assert!(error.starts_with("--rate 0: "), "{error}");
    let mut order = truth;
    order.slots_mut().swap(0, 7);
    let error = simulator(
        &problem,
        order,
        fast,
        ModuleOverrides::default(),
        &SimOptions::default(),
        Instant::now(),
    )
    .unwrap_err();
    assert!(
        error.contains("is not a model of baxter-order's order space"),
        "{error}"
    );
}

/// The modules' states after one setpoint each at `t0` (which arms their
/// watchdogs) and a poll at `at`.
fn states_after_one_setpoint(sim: &mut Simulator, t0: Instant, at: Instant) -> Vec<NodeState> {
    let mut out: Vec<Frame> = Vec::new();
    sim.poll(t0, &mut out);
    let setpoints: Vec<Frame> = sim
        .nodes()
        .iter()
        .map(|node| {
            Message::Setpoint(Setpoint {
                node: node.config.node,
                position: node.reading_micro(),
                speed_limit: 100,
                sequence: 1,
            })
            .encode::<Frame>()
            .unwrap()
        })
        .collect();
    for frame in &setpoints {
        sim.handle_frame(t0, frame, &mut out);
    }
    sim.poll(at, &mut out);
    sim.nodes().iter().map(|node| node.state).collect()
}

#[test]
fn the_watchdog_flag_sets_the_modules_watchdog_in_robot_seconds() {
    let problem = load("arm4-order.toml");
    let truth = Model::nominal(&problem.setup.robot);
    let fast = SpeedFactor::new(1000.0).unwrap();
    let build = |watchdog: Option<f64>, t0: Instant| {
        let overrides = ModuleOverrides {
            watchdog,
            ..ModuleOverrides::default()
        };
        simulator(&problem, truth, fast, overrides, &SimOptions::default(), t0).unwrap()
    };
    let t0 = Instant::now();
    let ms = |n: u64| t0 + Duration::from_millis(n);
    let tripped = |sim: &Simulator| {
        sim.nodes()
            .iter()
            .all(|n| n.state == NodeState::Holding && n.faults.contains(Faults::WATCHDOG))
    };
    // The config's 0.1 s of robot time lasts 100 ms (its real-time length).
    let mut sim = build(None, t0);
    let tracking = vec![NodeState::Tracking; 4];
    assert_eq!(states_after_one_setpoint(&mut sim, t0, ms(99)), tracking);
    sim.poll(ms(100), &mut Vec::<Frame>::new());
    assert!(tripped(&sim));
    // 3000 s of robot time at speed 1000 last 3 s.
    let mut sim = build(Some(3000.0), t0);
    assert_eq!(states_after_one_setpoint(&mut sim, t0, ms(2999)), tracking);
    sim.poll(ms(3000), &mut Vec::<Frame>::new());
    assert!(tripped(&sim));
}
