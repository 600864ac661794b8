//! Runs chosen trials of a problem and prints one line per trial: how it
//! ended, its tests and whether the confident rule fired on the truth.
//!
//! `cargo run --release -p bodyschema-host --example trials -- CONFIG SEED FIRST LAST`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use bodyschema_core::identify::StopRule;
use bodyschema_host::config::Problem;
use bodyschema_host::simulate::run_trial;
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let problem = Problem::load(&args[1]).unwrap();
    let seed: u64 = args[2].parse().unwrap();
    let first: usize = args[3].parse().unwrap();
    let last: usize = args[4].parse().unwrap();
    let params = problem.params(StopRule::Confident).unwrap();
    let results: Vec<_> = (first..=last)
        .into_par_iter()
        .map(|trial| {
            let r = run_trial(&problem, &params, seed, trial).unwrap();
            println!(
                "trial {:3} {:?} tests {:4} confident {:?} success {}",
                trial,
                r.outcome.reason,
                r.outcome.tests,
                r.confident_verdict(),
                r.success()
            );
            r
        })
        .collect();
    let n = results.len();
    let ok = results
        .iter()
        .filter(|r| r.confident_verdict() == Some(true))
        .count();
    let wrong = results
        .iter()
        .filter(|r| r.confident_verdict() == Some(false))
        .count();
    let mut tests: Vec<u32> = results.iter().map(|r| r.outcome.tests).collect();
    tests.sort_unstable();
    let mean = tests.iter().map(|&t| f64::from(t)).sum::<f64>() / n as f64;
    println!(
        "{n} trials: confident on truth {ok}, wrong {wrong}, tests mean {mean:.1} median {} max {}",
        tests[n / 2],
        tests[n - 1]
    );
}
