//! Tests of the modules' runner: the `--truth` syntax, and the simulator
//! built from a problem file.

use super::*;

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
        None,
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
    let error = simulator(
        &problem,
        truth,
        fast,
        Some(0.0),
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
        None,
        &SimOptions::default(),
        Instant::now(),
    )
    .unwrap_err();
    assert!(
        error.contains("is not a model of baxter-order's order space"),
        "{error}"
    );
}
