//! Probes behind the README's "why" figures, on a problem file:
//! 1. how often the TRUE model's prediction of a test (end point only, or
//!    1/4/8 points along the path) disagrees with the simulated robot,
//!    over the tests of real identification runs;
//! 2. how often models k elements away from the truth disagree with the
//!    robot on random 2 rad motions, by k.
//!
//! `cargo run --release -p bodyschema-host --example probe -- configs/baxter-order.toml 3`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use bodyschema_core::collision::model_collides;
use bodyschema_core::identify::{Action, StopRule};
use bodyschema_core::kinematics::{JointMotions, JointVector, Model, PosedRobot};
use bodyschema_core::plant::Plant;
use bodyschema_core::random::within_limits;
use bodyschema_core::space::ModelSpace;
use bodyschema_host::config::Problem;
use bodyschema_host::seeds::TrialSeeds;
use bodyschema_host::simulate::{Trial, trial_truth};
use rand_core::SeedableRng;
use std::collections::BTreeMap;

fn path_collides(
    p: &Problem,
    model: &Model,
    q0: &JointVector,
    target: &JointVector,
    checks: usize,
    s: &mut PosedRobot,
) -> bool {
    let (robot, world) = (&p.setup.robot, &p.setup.world);
    (1..=checks).any(|k| {
        model_collides(
            robot,
            world,
            model,
            &JointMotions::new(robot, &q0.lerp(target, k as f32 / checks as f32)),
            s,
        )
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let problem = Problem::load(args.get(1).map_or("embedded:baxter-order.toml", |s| s)).unwrap();
    let trials: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let params = problem.params(StopRule::Truth).unwrap();
    let s = &problem.setup;
    let mut scratch = PosedRobot::default();

    let (mut tests, mut misses) = (0usize, [0usize; 3]);
    for trial in 0..trials {
        let Trial {
            truth,
            mut plant,
            identifier: mut id,
        } = Trial::new(&problem, &params, 1, trial).unwrap();
        while let Action::MoveTo(target) = id.next_action() {
            let q0 = *id.q0();
            let predicted =
                [1, 4, 8].map(|k| path_collides(&problem, &truth, &q0, &target, k, &mut scratch));
            let moved = plant.execute(&target);
            tests += 1;
            for (m, p) in misses.iter_mut().zip(predicted) {
                *m += usize::from(p != moved.collided);
            }
            id.observe(moved.collided, &moved.reading).unwrap();
        }
    }
    let rate = |m: usize| 100.0 * m as f64 / tests as f64;
    println!(
        "true model vs robot over {tests} tests: end point {:.1} %, 4 path points {:.1} %, 8 path points {:.1} %",
        rate(misses[0]),
        rate(misses[1]),
        rate(misses[2])
    );

    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
    let mut by_distance: BTreeMap<usize, (f64, usize)> = BTreeMap::new();
    for trial in 0..trials {
        let truth = trial_truth(&problem, TrialSeeds::new(1, trial).truth).unwrap();
        let mut plant = Plant::new(
            s.robot.clone(),
            s.world.clone(),
            truth,
            s.start,
            problem.simulation.plant_increment,
            problem.sensor_pdf(),
            5,
        )
        .unwrap();
        let mut models: Vec<Model> = Vec::new();
        while models.len() < 300 {
            let mut m = truth;
            for _ in 0..1 + models.len() % 4 {
                m = problem.space.mutate(&m, &mut rng);
            }
            if m != truth {
                models.push(m);
            }
        }
        let mut disagree = vec![0usize; models.len()];
        let (mut q0, motions) = (s.start, 300);
        for _ in 0..motions {
            let mut random = q0;
            within_limits(&mut rng, &s.robot, 0..s.robot.module_count(), &mut random);
            let target = q0.lerp(
                &random,
                (params.selection.step_size / q0.distance(&random)).min(1.0),
            );
            let moved = plant.execute(&target);
            for (d, m) in disagree.iter_mut().zip(&models) {
                *d += usize::from(
                    path_collides(
                        &problem,
                        m,
                        &q0,
                        &target,
                        params.selection.path_checks,
                        &mut scratch,
                    ) != moved.collided,
                );
            }
            q0 = moved.reading;
        }
        for (m, d) in models.iter().zip(disagree) {
            let entry = by_distance
                .entry(problem.space.wrong_elements(m, &truth))
                .or_default();
            entry.0 += d as f64 / motions as f64;
            entry.1 += 1;
        }
    }
    println!("models k elements from the truth vs robot on random motions:");
    for (k, (sum, n)) in by_distance {
        println!(
            "  k = {k:2}: {:5.1} % disagree ({n} models)",
            100.0 * sum / n as f64
        );
    }
}
