//! The default strategy and stop rule on seeded random robots
//! (`bodyschema_tests::random_robots`), which nobody tuned it to.

use bodyschema_core::identify::{StopReason, StopRule};
use bodyschema_host::config::Problem;
use bodyschema_host::simulate::{TrialResult, run_trials};
use bodyschema_tests::random_robots::{Family, random_robot};
use std::ops::RangeInclusive;

/// Tests in a row without an informative motion after which a run here
/// ends indistinguishable: 50, not the default 250. Those are the slowest
/// tests (with few candidates left, up to 1,024 proposals are judged): at
/// the default, the random-1 axes run took 340 tests and 92 s of wall time
/// (release build, a busy machine); at 50, 140 tests and 34 s in the test
/// profile. What the test asserts holds at any point of a run: the truth
/// is never dropped, and the confident rule never fires on a wrong model.
const PATIENCE: u32 = 50;

/// One seeded trial (seed 1) of the problem at `path`.
#[allow(clippy::panic, reason = "a test helper: a panic fails its test")]
fn one_trial(path: &std::path::Path) -> TrialResult {
    let mut problem = Problem::load(&path.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
    problem.exact.patience = PATIENCE;
    let params = problem
        .params(StopRule::Confident)
        .unwrap_or_else(|(k, m)| panic!("{k}: {m}"));
    let mut results =
        run_trials(&problem, &params, 1, 1, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    results
        .pop()
        .unwrap_or_else(|| panic!("{}: no trial", path.display()))
}

/// Runs the axes problem of each robot and the order problem of those with
/// at most 6! orders, one trial each, and asserts that every run ends
/// confident on the truth or indistinguishable with the truth among the
/// models left: it never fires on a wrong model, never drops the truth and
/// never runs out of tests. Which of the two it ends with depends on the
/// robot. A random robot has twins often, for example two rolls about
/// their link axis next to each other. So no rate of confident runs is
/// asserted. It prints each run's end.
#[allow(
    clippy::panic,
    clippy::unwrap_used,
    reason = "a test helper: a panic fails its test"
)]
fn assert_confident_on_the_truth_or_tied_with_it(family: Family, seeds: RangeInclusive<u64>) {
    let dir = std::env::temp_dir().join(format!(
        "bodyschema-random-{family:?}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let (mut runs, mut confident, mut robots_run) = (0, 0, 0);
    for seed in seeds {
        let robot = random_robot(family, seed);
        robots_run += 1;
        let (order, axes) = robot.write(&dir).unwrap();
        let problems = std::iter::once(axes).chain((robot.order_models() <= 720).then_some(order));
        for path in problems {
            let result = one_trial(&path);
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            println!(
                "{name} {:?}: {:?} after {} tests, truth among the models left {}",
                robot.modules_per_arm,
                result.outcome.reason,
                result.outcome.tests,
                result.truth_tied
            );
            runs += 1;
            match result.outcome.reason {
                StopReason::Confident => {
                    assert_eq!(result.confident_verdict(), Some(true), "{name}");
                    confident += 1;
                }
                StopReason::Indistinguishable => assert!(result.truth_tied, "{name}"),
                other => panic!("{name}: ended {other:?}"),
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    println!("{confident} of {runs} runs confident on the truth");
    assert!(runs > robots_run, "some order problems among them");
}

/// The straight robots of seeds 1 to 12.
#[test]
fn random_robots_end_confident_on_the_truth_or_with_the_truth_among_the_models_left() {
    assert_confident_on_the_truth_or_tied_with_it(Family::Straight, 1..=12);
}

/// The bent robots of seeds 1 to 6: links offset sideways and twisted by
/// any angle, arms of up to 10 modules, walls.
#[test]
fn bent_random_robots_end_confident_on_the_truth_or_with_the_truth_among_the_models_left() {
    assert_confident_on_the_truth_or_tied_with_it(Family::Bent, 1..=6);
}
