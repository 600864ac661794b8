//! Seeded statistical tests of the whole method, in process: the identifier
//! against the simulated robot, as `bodyschema simulate` runs it.
#![allow(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use bodyschema::config::Problem;
use bodyschema::simulate::{Summary, run_trials};
use bodyschema_core::identify::StopRule;

fn problem(name: &str) -> Problem {
    let path = format!("{}/../configs/{name}", env!("CARGO_MANIFEST_DIR"));
    Problem::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn arm4_order_is_identified_in_at_least_95_percent_of_50_trials() {
    let problem = problem("arm4-order.toml");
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
