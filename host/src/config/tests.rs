#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
use super::*;
use bodyschema_core::identify::StopRule;
use bodyschema_core::kinematics::JointReading;
use std::path::PathBuf;

/// Writes `problem` (and `robot`, as robot.toml) into a fresh folder.
fn write(name: &str, problem: &str, robot: Option<&str>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bodyschema-config-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let robot = robot.map_or_else(|| embedded("arm4.toml").to_string(), str::to_string);
    std::fs::write(dir.join("robot.toml"), robot).unwrap();
    let path = dir.join("problem.toml");
    std::fs::write(&path, problem).unwrap();
    path
}

fn embedded(name: &str) -> &'static str {
    EMBEDDED.iter().find(|(n, _)| *n == name).unwrap().1
}

fn shipped_problem() -> String {
    embedded("arm4-order.toml").replace("robot = \"arm4.toml\"", "robot = \"robot.toml\"")
}

fn load_error(name: &str, problem: &str, robot: Option<&str>) -> ConfigError {
    let path = write(name, problem, robot);
    Problem::load(path.to_str().unwrap()).expect_err("the config should be refused")
}

#[test]
fn every_shipped_config_loads() {
    for name in [
        "baxter-order.toml",
        "baxter-axes.toml",
        "arm4-order.toml",
        "paper-order.toml",
        "paper-axes.toml",
    ] {
        let problem = Problem::load(&format!("{EMBEDDED_PREFIX}{name}")).unwrap();
        assert!(problem.params(StopRule::Truth).is_ok(), "{name}");
    }
    let baxter = Problem::load("embedded:baxter-order.toml").unwrap();
    assert_eq!(baxter.setup.robot.module_count(), 14);
    assert_eq!(baxter.setup.module_names[7], "right_s0");
    assert_eq!(baxter.setup.obstacle_names.len(), 7);
}

#[test]
fn a_wrong_type_names_file_line_and_key() {
    let problem = shipped_problem().replace("alpha = 5", "alpha = \"five\"");
    let line = problem
        .lines()
        .position(|l| l.starts_with("alpha"))
        .unwrap()
        + 1;
    let error = load_error("type", &problem, None);
    assert!(error.file.ends_with("problem.toml"), "{error}");
    assert_eq!(error.key, "algorithm.alpha");
    assert_eq!(error.line, Some(line));
    assert!(error.to_string().contains("expected usize"), "{error}");
}

#[test]
fn an_unknown_key_is_an_error() {
    let problem = shipped_problem().replace("alpha = 5", "alpha = 5\nalfa = 5");
    let error = load_error("unknown", &problem, None);
    assert!(error.key.starts_with("algorithm"), "{error}");
    assert!(error.message.contains("alfa"), "{error}");
}

#[test]
fn semantic_errors_name_the_key_and_what_was_expected() {
    let error = load_error(
        "population",
        &shipped_problem().replace("population = 6", "population = 7"),
        None,
    );
    assert_eq!(error.key, "algorithm.population");
    assert!(error.message.contains("multiple of 6"), "{error}");

    let error = load_error(
        "beta",
        &shipped_problem().replace("beta = 5", "beta = 99"),
        None,
    );
    assert_eq!(error.key, "algorithm.beta");

    let robot = EMBEDDED[3]
        .1
        .replace("start = [0.0, -0.55, 0.0, 0.75]", "start = [0.0, -0.55]");
    let error = load_error("start", &shipped_problem(), Some(&robot));
    assert!(error.file.ends_with("robot.toml"), "{error}");
    assert_eq!(error.key, "start");
    assert!(error.message.contains("expected 4 values"), "{error}");

    let robot = embedded("arm4.toml").replace(
        "sphere = { center = [0.04, 0.0, 0.75], radius = 0.22 }",
        "sphere = { center = [0.04, 0.0, 0.75], radius = 0.22 }\nhalf_space = { normal = [0.0, 0.0, 1.0], offset = 0.0 }",
    );
    let error = load_error("shapes", &shipped_problem(), Some(&robot));
    assert_eq!(error.key, "obstacle[1]");
    assert!(error.message.contains("exactly one of"), "{error}");
}

#[test]
fn joints_and_mutation_rate_default_to_the_module_reading_and_the_papers_rate() {
    let load = |name: &str| Problem::load(&format!("{EMBEDDED_PREFIX}{name}")).unwrap();
    let order = load("baxter-order.toml");
    assert_eq!(order.joints, JointsName::Module);
    assert_eq!(order.setup.robot.joint_reading(), JointReading::Module);
    assert_eq!(order.space.mutation_rate(), 1.0 / 14.0, "1/N, N = 14");
    assert_eq!(load("baxter-axes.toml").space.mutation_rate(), 1.0 / 13.0);
    assert_eq!(load("arm4-order.toml").space.mutation_rate(), 1.0 / 4.0);
    for name in ["paper-order.toml", "paper-axes.toml"] {
        let paper = load(name);
        assert_eq!(paper.joints, JointsName::Position, "{name}");
        assert_eq!(paper.setup.robot.joint_reading(), JointReading::Position);
    }
    assert_eq!(load("paper-order.toml").space.mutation_rate(), 1.0 / 14.0);
    assert_eq!(load("paper-axes.toml").space.mutation_rate(), 1.0 / 13.0);

    let with = |problem: &str, algorithm: &str| {
        shipped_problem()
            .replace(
                "space = \"order\"",
                &format!("space = \"order\"\n{problem}"),
            )
            .replace(
                "max_redraws = 100",
                &format!("max_redraws = 100\n{algorithm}"),
            )
    };
    let path = write(
        "joints-position",
        &with("joints = \"position\"", "mutation_rate = 0.5"),
        None,
    );
    let problem = Problem::load(path.to_str().unwrap()).unwrap();
    assert_eq!(problem.setup.robot.joint_reading(), JointReading::Position);
    assert_eq!(problem.space.mutation_rate(), 0.5);

    let error = load_error("joints-bad", &with("joints = \"node\"", ""), None);
    assert_eq!(error.key, "problem.joints");
    assert!(error.message.contains("position"), "{error}");
    for rate in ["0.0", "-0.25", "1.5", "nan"] {
        let error = load_error(
            "rate-bad",
            &with("", &format!("mutation_rate = {rate}")),
            None,
        );
        assert_eq!(error.key, "algorithm.mutation_rate", "{rate}: {error}");
        assert!(error.message.contains("(0, 1]"), "{error}");
    }
}

#[test]
fn a_missing_file_says_so() {
    let error = Problem::load("/nonexistent/bodyschema.toml").unwrap_err();
    assert_eq!(error.file, "/nonexistent/bodyschema.toml");
    assert!(error.message.contains("cannot read the file"), "{error}");
    let error = load_error(
        "robot-missing",
        &shipped_problem().replace("robot.toml", "nothere.toml"),
        None,
    );
    assert!(error.file.ends_with("nothere.toml"), "{error}");
}
