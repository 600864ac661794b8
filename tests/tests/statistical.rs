//! Seeded statistical tests of the whole method, in process: the identifier
//! against the simulated robot, as `bodyschema simulate` runs it.

use bodyschema_core::identify::{Action, StopReason, StopRule, Strategy};
use bodyschema_core::space::ModelSpace;
use bodyschema_host::check::structural_warnings;
use bodyschema_host::config::{Problem, StrategyName};
use bodyschema_host::simulate::{Summary, Trial, run_trials};
use bodyschema_tests::problem;

#[test]
fn arm4_order_is_identified_in_at_least_95_percent_of_50_trials() {
    let mut problem = problem("arm4-order.toml");
    problem.algorithm.strategy = StrategyName::Paper;
    let params = problem
        .params(StopRule::Truth)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let results = run_trials(&problem, &params, 1, 50, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let summary = Summary::new(&problem, &params, 1, &results, 0.0);
    println!("arm4-order, 50 trials, seed 1: {}", summary.table_row());
    let identified = results.iter().filter(|r| r.success()).count();
    assert!(identified >= 48, "identified in {identified} of 50 trials");
    // Success means the fittest model equals the truth.
    for result in results.iter().filter(|r| r.success()) {
        assert_eq!(result.outcome.fittest, result.truth);
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let problem = problem("arm4-order.toml");
    let params = problem
        .params(StopRule::Truth)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        pool.install(|| run_trials(&problem, &params, 7, 12, &|_| {}))
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one.len(), 12);
    assert_eq!(one, two);
    // Different trials draw different truths.
    assert!(one.iter().any(|r| r.truth != one[0].truth));
}

/// The default strategy with the rule a real robot uses: `trials` seeded
/// trials (seed 1), of which at least `least` must end confident on the
/// truth and none confident on a wrong model.
#[allow(clippy::panic, reason = "a test helper: a panic fails its test")]
fn confident_on_the_truth(name: &str, trials: usize, least: usize) {
    let problem = problem(name);
    let params = problem
        .params(StopRule::Confident)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let results =
        run_trials(&problem, &params, 1, trials, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    let summary = Summary::new(&problem, &params, 1, &results, 0.0);
    println!("{name}, {trials} trials, seed 1: {}", summary.table_row());
    assert!(
        results
            .iter()
            .all(|r| r.outcome.strategy == Strategy::Exact)
    );
    let on_truth = results
        .iter()
        .filter(|r| r.outcome.reason == StopReason::Confident && r.success())
        .count();
    assert_eq!(
        summary.confident_fired, summary.confident_agreed,
        "fired on a wrong model"
    );
    assert!(
        on_truth >= least,
        "confident on the truth in {on_truth} of {trials}"
    );
}

#[test]
fn arm4_order_exact_is_confident_on_the_truth_in_49_of_50_trials() {
    confident_on_the_truth("arm4-order.toml", 50, 49);
}

/// Six modules on one arm, one of them prismatic (a telescoping boom).
#[test]
fn gantry6_axes_exact_is_confident_on_the_truth_in_9_of_10_trials() {
    confident_on_the_truth("gantry6-axes.toml", 10, 9);
}

/// Every test of the default strategy is one plant move and `simulate`
/// counts each: with a collision sensor that is always wrong, every test's
/// flag is wrong and the share it reports is exactly 1. (A move the
/// strategy made without counting it as a test would count as a wrong
/// flag over no test.)
#[test]
fn every_test_of_the_exact_strategy_is_one_counted_plant_move() {
    let mut problem = problem("arm4-order.toml");
    problem.simulation.false_contact_rate = 1.0;
    problem.simulation.missed_contact_rate = 1.0;
    let params = problem
        .params(StopRule::Confident)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let results = run_trials(&problem, &params, 1, 4, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    for result in &results {
        assert_eq!(result.outcome.strategy, Strategy::Exact);
        assert!(result.outcome.tests > 0);
        assert_eq!(result.sensor_errors, result.outcome.tests);
    }
    let summary = Summary::new(&problem, &params, 1, &results, 0.0);
    assert_eq!(summary.sensor_error_rate, 1.0);
}

/// `simulate --json`'s per-trial record says how each trial ended, after
/// how many tests, and on which model.
#[test]
fn each_trial_record_says_how_it_ended_after_how_many_tests_and_on_what() {
    let problem = problem("arm4-order.toml");
    let params = problem
        .params(StopRule::Confident)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let results = run_trials(&problem, &params, 1, 3, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    for result in &results {
        let record = result.to_json();
        assert_eq!(record["trial"], result.trial);
        assert_eq!(record["tests"], result.outcome.tests);
        assert_eq!(record["truth"], result.truth.to_string());
        assert_eq!(record["reported"], result.outcome.fittest.to_string());
        assert_eq!(record["wrong_elements"], result.wrong_elements);
        let (end, on_truth) = (record["end"].as_str(), &record["confident_on_truth"]);
        match result.outcome.reason {
            StopReason::Confident => {
                assert_eq!(end, Some("confident"));
                assert_eq!(on_truth, result.outcome.fittest == result.truth);
            }
            StopReason::Indistinguishable => {
                assert_eq!(end, Some("indistinguishable"));
                assert!(on_truth.is_null());
            }
            other => panic!("trial {} ended {other:?}", result.trial),
        }
    }
    assert_ne!(results[0].truth, results[1].truth, "premise: two truths");
}

/// The shipped configs/snake10.toml.
#[allow(clippy::unwrap_used, reason = "a test helper: a panic fails its test")]
fn snake10() -> String {
    let configs = format!("{}/../configs", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(format!("{configs}/snake10.toml")).unwrap()
}

/// snake10-order.toml's problem on the robot `robot` (a TOML text),
/// written as NAME.toml to a scratch directory and loaded from there.
#[allow(clippy::unwrap_used, reason = "a test helper: a panic fails its test")]
fn snake10_order_variant(name: &str, robot: &str) -> Result<Problem, String> {
    let dir = std::env::temp_dir().join(format!("bodyschema-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let configs = format!("{}/../configs", env!("CARGO_MANIFEST_DIR"));
    std::fs::write(dir.join(format!("{name}.toml")), robot).unwrap();
    let order = std::fs::read_to_string(format!("{configs}/snake10-order.toml")).unwrap();
    let problem_file = dir.join(format!("{name}-order.toml"));
    std::fs::write(
        &problem_file,
        order.replace(
            "robot = \"snake10.toml\"",
            &format!("robot = \"{name}.toml\""),
        ),
    )
    .unwrap();
    let loaded = Problem::load(&problem_file.to_string_lossy()).map_err(|e| e.to_string());
    std::fs::remove_dir_all(&dir).unwrap();
    loaded
}

/// Three arms of 10 modules (configs/tri10.toml): (10!)³ ≈ 4.8 · 10¹⁹
/// orders, more than a `u64` ranks. The exact strategy still scores each arm apart, each
/// sampled (every 111th of its 10! orders from the first test).
#[test]
fn three_arms_of_10_modules_are_identified_by_the_exact_strategy_each_arm_sampled() {
    let problem = problem("tri10-order.toml");
    assert_eq!(problem.space.size(), 3_628_800u128.pow(3));
    let warnings = structural_warnings(&problem);
    assert!(
        !warnings
            .iter()
            .any(|w| w.contains("the paper's strategy runs instead"))
    );
    assert_eq!(
        warnings
            .iter()
            .filter(|w| w.contains("the exact strategy samples it"))
            .count(),
        3
    );
    let params = problem
        .params(StopRule::Confident)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let mut trial = Trial::new(&problem, &params, 1, 0).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(trial.identifier.next_action(), Action::MoveTo(_)));
    let outcome = trial.identifier.outcome();
    assert_eq!(outcome.strategy, Strategy::Exact);
    assert_eq!(outcome.models_examined, 3 * 32_692);
}

/// Where the default strategy samples, and where it hands over to the
/// paper's: one arm of 9 modules (snake9, 9! = 362,880 orders) is scored
/// exactly, every candidate; snake10's arm of 10 (10! orders) is sampled,
/// every 111th of its orders (32,692) scored from the first test; with an
/// eleventh module (11! = 39.9 million, more than the host keeps a score
/// of) the paper's strategy runs.
#[test]
fn one_arm_of_9_modules_is_scored_exactly_of_10_sampled_and_of_11_by_the_paper() {
    let ten = snake10();
    let zeros = |n: usize| vec!["0.0"; n].join(", ");
    // An eleventh module, a pitch: TOML appends it to the arm's modules.
    let eleven = ten.replace(
        &format!("start = [{}]", zeros(10)),
        &format!("start = [{}]", zeros(11)),
    ) + "\n[[arm.module]]\nname = \"tip_pitch\"\n\
           joint = { kind = \"revolute\", axis = \"y\", lower = -1.9, upper = 1.9, velocity = 2.0 }\n\
           next = { xyz = [0.0, 0.0, 0.08], rpy = [0.0, 0.0, 1.570796] }\n\
           capsules = [{ a = [0.0, 0.0, 0.0], b = [0.0, 0.0, 0.08], radius = 0.02 }]\n";
    assert_ne!(eleven, ten);
    let eleven = snake10_order_variant("snake11", &eleven);
    let cases = [
        (
            problem("snake9-order.toml"),
            Strategy::Exact,
            Some(362_880),
            false,
        ),
        (
            problem("snake10-order.toml"),
            Strategy::Exact,
            Some(32_692),
            true,
        ),
        (
            eleven.unwrap_or_else(|e| panic!("{e}")),
            Strategy::Paper,
            None,
            false,
        ),
    ];
    for (problem, strategy, scored, sampled) in cases {
        assert_eq!(problem.algorithm.strategy, StrategyName::Exact);
        // `simulate`, `identify` and `check` print these before they start.
        let warnings = structural_warnings(&problem);
        let warned = |text: &str| warnings.iter().any(|w| w.contains(text));
        assert_eq!(
            warned("the paper's strategy runs instead"),
            strategy == Strategy::Paper
        );
        assert_eq!(warned("the exact strategy samples it"), sampled);
        let params = problem
            .params(StopRule::Confident)
            .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
        let mut trial = Trial::new(&problem, &params, 1, 0).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(trial.identifier.next_action(), Action::MoveTo(_)));
        let outcome = trial.identifier.outcome();
        assert_eq!(outcome.strategy, strategy);
        if let Some(scored) = scored {
            // Before the first test: every candidate, or every 111th.
            assert_eq!(outcome.models_examined, scored);
        }
    }
}
