//! Whole test selections (Algorithm 1, `select::select_test`) per second on
//! the Baxter order problem with α = 5, β = 5, μ + λ = 90 (γ = 30), as in
//! the paper's best order row.
//!
//! The population is a realistic one: the identifier of a simulated trial
//! (`simulate`'s seeds, trial 0) after 165 tests, five and a half
//! iterations in, so its fitness h is spread and its fittest models are
//! partly right. Each selection draws new proposals (the RNG runs on); the
//! population and q0 stay fixed. α = 1 (one proposal, every model predicted
//! once) is measured beside it as the floor, and α = 5 again with
//! `path_checks = 1` (the end point only, as the paper predicts) in case the
//! shipped config checks more points per path. One selection predicts
//! α·γ·β + (μ+λ−γ)·β sampled paths (1050 for α = 5, 450 for α = 1), each
//! at up to `path_checks` points (a path stops at its first contact).

use bodyschema_core::evolve::Population;
use bodyschema_core::identify::{Action, Params, StopRule};
use bodyschema_core::kinematics::{JointVector, PosedRobot};
use bodyschema_core::select::select_test;
use bodyschema_host::config::Problem;
use bodyschema_host::simulate::Trial;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::Duration;

/// Tests run before the population is taken.
const WARM_TESTS: usize = 165;

type Error = Box<dyn std::error::Error>;

/// The problem, its parameters and a mid-run population with its q0.
fn mid_run(
    alpha: usize,
    path_checks: Option<usize>,
) -> Result<(Problem, Params, Population<256>, JointVector), Error> {
    let mut problem = Problem::load("embedded:baxter-order.toml")?;
    problem.algorithm.population = 90;
    problem.algorithm.alpha = 5;
    problem.algorithm.beta = 5;
    let mut params = problem
        .params(StopRule::Truth)
        .map_err(|(key, message)| format!("{key}: {message}"))?;
    let Trial {
        mut plant,
        mut identifier,
        ..
    } = Trial::new(&problem, &params, problem.simulation.seed, 0)?;
    for _ in 0..WARM_TESTS {
        let Action::MoveTo(target) = identifier.next_action() else {
            return Err("the trial finished before the population was taken".into());
        };
        let moved = plant.execute(&target);
        identifier
            .observe(moved.collided, &moved.reading)
            .map_err(|e| format!("{e}"))?;
    }
    params.selection.proposals = alpha;
    if let Some(k) = path_checks {
        params.selection.path_checks = k;
    }
    Ok((
        problem.clone(),
        params,
        identifier.population().clone(),
        *identifier.q0(),
    ))
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("selection");
    group.throughput(Throughput::Elements(1));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sample_size(30);
    for (alpha, path_checks) in [(5, None), (1, None), (5, Some(1))] {
        let (problem, params, population, q0) = match mid_run(alpha, path_checks) {
            Ok(state) => state,
            Err(e) => {
                eprintln!("cannot set up the selection bench: {e}");
                return;
            }
        };
        let (robot, world) = (&problem.setup.robot, &problem.setup.world);
        let s = &params.selection;
        println!(
            "selection α = {}, β = {}, γ = {}, μ+λ = {}, step {} rad, path checks {}: {} sampled paths per \
             selection; h of the population after {WARM_TESTS} tests: {:.1} .. {:.1}",
            s.proposals,
            s.samples,
            s.judges,
            population.len(),
            s.step_size,
            s.path_checks,
            s.proposals * s.judges * s.samples + (population.len() - s.judges) * s.samples,
            population
                .error()
                .iter()
                .copied()
                .fold(f32::INFINITY, f32::min),
            population
                .error()
                .iter()
                .copied()
                .fold(f32::NEG_INFINITY, f32::max),
        );
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let mut scratch = PosedRobot::default();
        let name = format!(
            "select_test_alpha{alpha}_beta5_pop90_paths{}",
            s.path_checks
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                black_box(select_test(
                    robot,
                    world,
                    &population,
                    &q0,
                    s,
                    &mut rng,
                    &mut scratch,
                ))
            })
        });
    }
    group.finish();
}

criterion_group!(selection, benches);
criterion_main!(selection);
