//! Traces the exact strategy through one trial: per test, which arm moved,
//! the expected gain, the contact, each arm's live candidates, posterior of
//! its best and where the truth stands (mismatches of the truth / of the
//! best), and at the end how often the truth itself mispredicted.
//!
//! `cargo run --release -p bodyschema-host --example exact_trace -- configs/baxter-order.toml TRIAL [SEED]`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use bodyschema_core::identify::{Action, StopRule};
use bodyschema_core::space::ModelSpace;
use bodyschema_host::config::Problem;
use bodyschema_host::simulate::Trial;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let problem = Problem::load(args.get(1).map_or("embedded:baxter-order.toml", |s| s)).unwrap();
    let trial: usize = args.get(2).map_or(0, |s| s.parse().unwrap());
    let seed: u64 = args.get(3).map_or(1, |s| s.parse().unwrap());
    let params = problem.params(StopRule::Confident).unwrap();
    let Trial {
        truth,
        mut plant,
        identifier: mut id,
    } = Trial::new(&problem, &params, seed, trial).unwrap();
    let sizes = problem.space.arm_sizes();
    let rank = problem.space.rank(&truth).unwrap();
    let digits: Vec<usize> = (0..sizes.len())
        .map(|a| {
            let weight: u128 = sizes.iter().skip(a + 1).product();
            ((rank / weight) % sizes[a]) as usize
        })
        .collect();
    println!("truth {truth} digits {digits:?}");
    let mut truth_misses = 0;
    let mut q = problem.setup.start;
    loop {
        match id.next_action() {
            Action::Finished(outcome) => {
                println!(
                    "{:?} after {} tests: {} (truth {}), confident {:?}",
                    outcome.reason,
                    outcome.tests,
                    outcome.fittest,
                    outcome.fittest == truth,
                    outcome.confident_tests
                );
                break;
            }
            Action::MoveTo(target) => {
                let before: Vec<Option<(u8, u8)>> = {
                    let e = id.exact().unwrap();
                    (0..sizes.len())
                        .map(|a| e.mismatches(a, digits[a]))
                        .collect()
                };
                let arms = problem.setup.robot.arms();
                let moving: Vec<usize> = (0..arms.len())
                    .filter(|&a| {
                        arms[a]
                            .positions()
                            .any(|i| target.as_slice()[i] != q.as_slice()[i])
                    })
                    .collect();
                let moved = plant.execute(&target);
                q = moved.reading;
                id.observe(moved.collided, &moved.reading).unwrap();
                let e = id.exact().unwrap();
                let mut line = format!(
                    "{:4} c={} moves {moving:?} ",
                    id.outcome().tests,
                    u8::from(moved.collided)
                );
                for a in 0..sizes.len() {
                    let now = e.mismatches(a, digits[a]);
                    if now.map(|n| n.0) != before[a].map(|b| b.0) {
                        truth_misses += 1;
                        line += "TRUTH-MISS ";
                    }
                    line += &format!("| arm{a} post {:.4} truth {:?} ", e.arm_posterior(a), now);
                }
                line += &format!("live {} stuck {}", e.live(), e.stuck());
                println!("{line}");
            }
        }
    }
    println!("truth mispredicted {truth_misses} tests");
    let e = id.exact().unwrap();
    for a in 0..sizes.len() {
        let weight: u128 = sizes.iter().skip(a + 1).product();
        let mut rivals: Vec<(u8, usize)> = (0..sizes[a] as usize)
            .filter_map(|i| e.mismatches(a, i).map(|(m, best)| (m - best, i)))
            .filter(|(d, _)| *d <= 2)
            .collect();
        rivals.sort();
        for (d, i) in rivals.iter().take(12) {
            let model = problem.space.unrank(*i as u128 * weight).unwrap();
            let arm = problem.setup.robot.arms()[a].positions();
            let names: Vec<String> = model.slots()[arm]
                .iter()
                .map(|s| {
                    let name = &problem.setup.module_names[usize::from(s.module)];
                    format!("{name}:{:?}", s.axis)
                })
                .collect();
            println!("arm{a} level {d}: {names:?}");
        }
    }
}
