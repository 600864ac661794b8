use super::*;
use bodyschema_core::identify::StopRule;
use bodyschema_core::kinematics::JointReading;
use std::path::{Path, PathBuf};

/// A problem file written by [`write`]: its path. Its folder is removed
/// when it is dropped.
struct Written {
    dir: PathBuf,
    path: PathBuf,
}

impl std::ops::Deref for Written {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Written {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Writes `problem` (and `robot`, as robot.toml) into a fresh folder.
fn write(name: &str, problem: &str, robot: Option<&str>) -> Written {
    let dir = std::env::temp_dir().join(format!("bodyschema-config-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let robot = robot.map_or_else(|| embedded("arm4.toml").to_string(), str::to_string);
    std::fs::write(dir.join("robot.toml"), robot).unwrap();
    let path = dir.join("problem.toml");
    std::fs::write(&path, problem).unwrap();
    Written { dir, path }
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

    let error = load_error(
        "aimed",
        &(shipped_problem() + "\n[exact]\naimed_check_spacing = 0.0\n"),
        None,
    );
    assert_eq!(error.key, "exact.aimed_check_spacing");
    assert!(error.message.contains("positive number"), "{error}");

    let error = load_error(
        "barren",
        &(shipped_problem() + "\n[exact]\nbarren_patience = 0\n"),
        None,
    );
    assert_eq!(error.key, "exact.barren_patience");
    assert!(error.message.contains("at least 1"), "{error}");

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

/// The robot file's text with one replacement, which must apply.
fn robot_with(from: &str, to: &str) -> String {
    let robot = embedded("arm4.toml");
    assert!(robot.contains(from), "{from}");
    robot.replacen(from, to, 1)
}

/// The line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn non_finite_and_absurd_numbers_name_the_key_that_holds_them() {
    let cases: [(&str, &str, &str); 16] = [
        (
            "xyz = [0.069, 0.0, 0.27035]",
            "xyz = [0.069, nan, 0.27035]",
            "arm[0].module[0].next.xyz",
        ),
        (
            "rpy = [-1.570796, 0.0, 0.0]",
            "rpy = [-1.570796, inf, 0.0]",
            "arm[0].module[0].next.rpy",
        ),
        (
            "xyz = [0.064027, 0.259027, 0.129626]",
            "xyz = [1e30, 0.259027, 0.129626]",
            "arm[0].mount.xyz",
        ),
        (
            "a = [0.0, 0.0, 0.096]",
            "a = [0.0, 0.0, -inf]",
            "arm[0].module[0].capsules[0].a",
        ),
        (
            "b = [0.050, 0.126, 0.127]",
            "b = [0.050, 1e30, 0.127]",
            "arm[0].module[0].capsules[1].b",
        ),
        (
            "radius = 0.098",
            "radius = nan",
            "arm[0].module[0].capsules[0].radius",
        ),
        (
            "min = [-0.218, -0.10, -0.0615]",
            "min = [-0.218, nan, -0.0615]",
            "obstacle[0].box.min",
        ),
        (
            "max = [1.20, 0.80, 0.05]",
            "max = [1.20, 0.80, 1e30]",
            "obstacle[2].box.max",
        ),
        (
            "center = [0.04, 0.0, 0.75]",
            "center = [0.04, inf, 0.75]",
            "obstacle[1].sphere.center",
        ),
        (
            "offset = -0.85",
            "offset = nan",
            "obstacle[3].half_space.offset",
        ),
        (
            "normal = [0.0, -1.0, 0.0]",
            "normal = [0.0, -inf, 0.0]",
            "obstacle[3].half_space.normal",
        ),
        (
            "lower = -1.70168",
            "lower = -inf",
            "arm[0].module[0].joint.lower",
        ),
        (
            "upper = 2.618",
            "upper = 1e30",
            "arm[0].module[3].joint.upper",
        ),
        (
            "velocity = 1.5 }\nnext = { xyz = [0.102",
            "velocity = nan }\nnext = { xyz = [0.102",
            "arm[0].module[1].joint.velocity",
        ),
        (
            "velocity = 1.5 }\nnext = { xyz = [0.069, 0.0, 0.26242]",
            "velocity = 1.5, accuracy = inf }\nnext = { xyz = [0.069, 0.0, 0.26242]",
            "arm[0].module[2].joint.accuracy",
        ),
        ("accuracy = 0.0087", "accuracy = nan", "defaults.accuracy"),
    ];
    for (i, (from, to, key)) in cases.iter().enumerate() {
        let robot = robot_with(from, to);
        let error = load_error(&format!("number-{i}"), &shipped_problem(), Some(&robot));
        assert!(error.file.ends_with("robot.toml"), "{to}: {error}");
        assert_eq!(error.key, *key, "{to}: {error}");
        let needle = to.lines().next().unwrap();
        assert_eq!(error.line, Some(line_of(&robot, needle)), "{to}: {error}");
        assert!(error.message.starts_with("expected"), "{to}: {error}");
    }
}

#[test]
fn arrays_of_three_refuse_extra_values() {
    for (from, to, key) in [
        (
            "xyz = [0.069, 0.0, 0.27035]",
            "xyz = [0.069, 0.0, 0.27035, 1.0]",
            "arm[0].module[0].next.xyz",
        ),
        (
            "center = [0.04, 0.0, 0.75]",
            "center = [0.04, 0.0]",
            "obstacle[1].sphere.center",
        ),
    ] {
        let robot = robot_with(from, to);
        let error = load_error("triple", &shipped_problem(), Some(&robot));
        assert_eq!(error.key, key, "{error}");
        assert_eq!(error.line, Some(line_of(&robot, to)), "{error}");
        assert!(
            error.message.contains("expected 3 values, found"),
            "{error}"
        );
    }
}

#[test]
fn duplicate_names_are_refused() {
    let robot = robot_with("name = \"left_e0\"", "name = \"left_s1\"");
    let error = load_error("duplicate-module", &shipped_problem(), Some(&robot));
    assert_eq!(error.key, "arm[0].module[2].name", "{error}");
    assert!(error.message.contains("arm[0].module[1]"), "{error}");

    let robot = robot_with("name = \"head\"", "name = \"torso\"");
    let error = load_error("duplicate-obstacle", &shipped_problem(), Some(&robot));
    assert_eq!(error.key, "obstacle[1].name", "{error}");

    let twin = embedded("baxter.toml").replacen("name = \"right\"", "name = \"left\"", 1);
    let problem = shipped_problem().replace("robot.toml", "twin.toml");
    let path = write("duplicate-arm", &problem, None);
    std::fs::write(path.parent().unwrap().join("twin.toml"), &twin).unwrap();
    let error = Problem::load(path.to_str().unwrap()).unwrap_err();
    assert_eq!(error.key, "arm[1].name", "{error}");
    assert!(error.message.contains("arm[0]"), "{error}");
}

#[test]
fn parameters_that_would_run_for_ever_are_refused_with_their_bound() {
    let cases = [
        ("alpha = 5", "alpha = 1000000000", "algorithm.alpha", "1024"),
        (
            "tests_per_iteration = 10",
            "tests_per_iteration = 4000000000",
            "algorithm.tests_per_iteration",
            "100000",
        ),
        (
            "max_iterations = 10",
            "max_iterations = 100000",
            "algorithm.max_iterations",
            "100000",
        ),
        (
            "max_redraws = 100",
            "max_redraws = 4000000000",
            "algorithm.max_redraws",
            "100000",
        ),
        (
            "plant_increment = 0.01",
            "plant_increment = 1e-30",
            "simulation.plant_increment",
            "0.0001",
        ),
        (
            "children_per_parent = 5",
            "children_per_parent = 9223372036854775807",
            "algorithm.population",
            "multiple of",
        ),
        (
            "trials = 50",
            "trials = 0",
            "simulation.trials",
            "between 1 and",
        ),
        (
            "trials = 50",
            "trials = 1000000000000",
            "simulation.trials",
            "100000",
        ),
    ];
    for (i, (from, to, key, bound)) in cases.iter().enumerate() {
        let problem = shipped_problem();
        assert!(problem.contains(from), "{from}");
        let problem = problem.replacen(from, to, 1);
        let error = load_error(&format!("hang-{i}"), &problem, None);
        assert!(error.file.ends_with("problem.toml"), "{to}: {error}");
        assert_eq!(error.key, *key, "{to}: {error}");
        assert!(error.message.contains(bound), "{to}: {error}");
        let name = key.rsplit('.').next().unwrap();
        assert_eq!(
            error.line,
            Some(line_of(&problem, &format!("{name} ="))),
            "{to}: {error}"
        );
    }
}

#[test]
fn collision_sensor_error_rates_must_be_probabilities() {
    for (i, (key, value)) in [
        ("false_contact_rate", "1.5"),
        ("missed_contact_rate", "-0.01"),
        ("false_contact_rate", "nan"),
    ]
    .into_iter()
    .enumerate()
    {
        let problem = shipped_problem().replacen(
            "plant_increment = 0.01",
            &format!("plant_increment = 0.01\n{key} = {value}"),
            1,
        );
        let error = load_error(&format!("noise-{i}"), &problem, None);
        assert_eq!(error.key, format!("simulation.{key}"), "{error}");
        assert!(error.message.contains("probability"), "{error}");
        assert_eq!(error.line, Some(line_of(&problem, &format!("{key} ="))));
    }
    let problem = shipped_problem().replacen(
        "plant_increment = 0.01",
        "plant_increment = 0.01\nfalse_contact_rate = 0.02\nmissed_contact_rate = 0.05",
        1,
    );
    let path = write("noise-ok", &problem, None);
    let loaded = Problem::load(path.to_str().unwrap()).unwrap();
    let noise = loaded.sensor_noise().unwrap();
    assert_eq!(
        (noise.false_contact(), noise.missed_contact()),
        (0.02, 0.05)
    );
}

#[test]
fn capacities_are_checked_at_load_and_name_their_key() {
    // Above the host's population capacity.
    let problem = shipped_problem()
        .replace("population = 6", "population = 300")
        .replace("children_per_parent = 5", "children_per_parent = 2");
    let error = load_error("capacity", &problem, None);
    assert_eq!(error.key, "algorithm.population", "{error}");
    assert!(error.message.contains("256"), "{error}");
    // Larger than the 4! = 24 models of the space.
    let problem = shipped_problem()
        .replace("population = 6", "population = 30")
        .replace("children_per_parent = 5", "children_per_parent = 2");
    let error = load_error("space", &problem, None);
    assert_eq!(error.key, "algorithm.population", "{error}");
    assert!(error.message.contains("24 models"), "{error}");
    // A bank that could fill: 90 + 75 × 999 models.
    let problem = shipped_problem()
        .replace("population = 6", "population = 90")
        .replace("max_iterations = 10", "max_iterations = 1000");
    let path = write("bank", &problem, Some(embedded("baxter.toml")));
    let error = Problem::load(path.to_str().unwrap()).unwrap_err();
    assert_eq!(error.key, "algorithm.max_iterations", "{error}");
    assert!(error.message.contains("model bank holds 16384"), "{error}");
}

#[test]
fn an_unknown_embedded_name_lists_the_shipped_ones() {
    let error = Problem::load("embedded:baxter-ordre.toml").unwrap_err();
    assert_eq!(error.file, "embedded:baxter-ordre.toml");
    assert!(error.message.contains("no such embedded config"), "{error}");
    for (name, _) in EMBEDDED {
        assert!(error.message.contains(name), "{error}");
    }
}

#[test]
fn every_problem_file_in_configs_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if name.ends_with("-order.toml") || name.ends_with("-axes.toml") {
            let problem = Problem::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
            assert!(problem.params(StopRule::Truth).is_ok(), "{name}");
            loaded += 1;
        }
    }
    assert!(loaded >= 12, "{loaded} problem files");
}

#[test]
fn an_omitted_algorithm_section_takes_table_one_within_the_space() {
    let load = |name: &str, problem: &str, robot: Option<&str>| {
        let path = write(name, problem, robot);
        let problem = Problem::load(path.to_str().unwrap()).unwrap();
        let a = problem.algorithm;
        (
            a.strategy,
            a.population,
            a.children_per_parent,
            a.tests_per_iteration,
        )
    };
    let problem = |space: &str| format!("robot = \"robot.toml\"\n[problem]\n{space}\n");
    // Baxter: Table I's μ + λ and tests an iteration, the exact strategy.
    let baxter = Some(embedded("baxter.toml"));
    assert_eq!(
        load("table1-order", &problem("space = \"order\""), baxter),
        (StrategyName::Exact, 90, 5, 30)
    );
    assert_eq!(
        load("table1-axes", &problem("space = \"axes\""), baxter),
        (StrategyName::Exact, 60, 5, 10)
    );
    // arm4: 24 orders and 27 axes models, fewer than Table I's μ + λ.
    assert_eq!(
        load("small-order", &problem("space = \"order\""), None).1,
        24
    );
    assert_eq!(load("small-axes", &problem("space = \"axes\""), None).1, 24);
    // 3 models: all of them, one parent.
    let three = problem("space = \"axes\"\nknown_axes = [0, 1, 2]");
    assert_eq!(
        load("three-models", &three, None),
        (StrategyName::Exact, 3, 2, 10)
    );
    // Given keys are kept; a λ/μ given with too few models is refused by name.
    let given = problem("space = \"order\"") + "[algorithm]\nchildren_per_parent = 2\n";
    assert_eq!(load("given", &given, None).1, 24);
    let too_few = three + "[algorithm]\nchildren_per_parent = 5\n";
    let error = load_error("too-few", &too_few, None);
    assert_eq!(error.key, "algorithm.population", "{error}");
}
