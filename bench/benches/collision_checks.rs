//! Candidate-pose collision checks per second on the Baxter order problem
//! (`configs/baxter-order.toml`): random candidate models of the order space
//! posed at joint vectors, checked with `bodyschema_core::collision`.
//!
//! Two joint-vector workloads: uniform within the joint limits, and one
//! step (the config's `step_size`) from the start configuration in a random
//! direction, as Algorithm 1 proposes. Each is measured three ways: forward
//! kinematics alone (`pose_robot`), the check of an already posed robot
//! (`collides`), and both (`model_collides`, what a prediction costs). The
//! throughput criterion prints is checks per second.

use bodyschema_core::collision::{collides, model_collides};
use bodyschema_core::kinematics::{JointMotions, Model, PosedRobot, pose_robot};
use bodyschema_core::random::within_limits;
use bodyschema_core::space::ModelSpace;
use bodyschema_host::config::Problem;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::Duration;

/// Model–joint-vector pairs per workload.
const PAIRS: usize = 512;

struct Workload {
    name: &'static str,
    models: Vec<Model>,
    motions: Vec<JointMotions>,
    posed: Vec<PosedRobot>,
}

fn workloads(problem: &Problem) -> Vec<Workload> {
    let (robot, space) = (&problem.setup.robot, &problem.space);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let start = problem.setup.start;
    let step = problem.algorithm.step_size;
    let mut out = Vec::new();
    for name in ["uniform_q", "step_from_start"] {
        let models: Vec<Model> = (0..PAIRS).map(|_| space.random(&mut rng)).collect();
        let motions: Vec<JointMotions> = (0..PAIRS)
            .map(|_| {
                let mut q = start;
                within_limits(&mut rng, robot, 0..robot.module_count(), &mut q);
                if name == "step_from_start" {
                    let distance = start.distance(&q);
                    q = robot.clamp(&start.lerp(
                        &q,
                        if distance > step {
                            step / distance
                        } else {
                            1.0
                        },
                    ));
                }
                JointMotions::new(robot, &q)
            })
            .collect();
        let posed = models
            .iter()
            .zip(&motions)
            .map(|(model, motions)| {
                let mut posed = PosedRobot::default();
                pose_robot(robot, model, motions, &mut posed);
                posed
            })
            .collect();
        out.push(Workload {
            name,
            models,
            motions,
            posed,
        });
    }
    out
}

fn benches(c: &mut Criterion) {
    let problem = match Problem::load("embedded:baxter-order.toml") {
        Ok(problem) => problem,
        Err(e) => {
            eprintln!("cannot load the Baxter order problem: {e}");
            return;
        }
    };
    let (robot, world) = (&problem.setup.robot, &problem.setup.world);
    for workload in workloads(&problem) {
        let hits = workload
            .posed
            .iter()
            .filter(|p| collides(robot, world, p))
            .count();
        println!(
            "{} (step {} rad): {PAIRS} random order models of {} modules at {PAIRS} joint vectors: {hits} in \
             collision ({:.0} %), {} capsules per posed robot",
            workload.name,
            problem.algorithm.step_size,
            robot.module_count(),
            hits as f64 * 100.0 / PAIRS as f64,
            workload.posed.first().map_or(0, |p| p.capsules.len()),
        );
        let mut group = c.benchmark_group(format!("collision_checks/{}", workload.name));
        group.throughput(Throughput::Elements(PAIRS as u64));
        group
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(3))
            .sample_size(50);
        let mut scratch = PosedRobot::default();
        group.bench_function("pose_robot", |b| {
            b.iter(|| {
                for (model, motions) in workload.models.iter().zip(&workload.motions) {
                    pose_robot(robot, model, motions, &mut scratch);
                    black_box(&scratch);
                }
            })
        });
        group.bench_function("collides", |b| {
            b.iter(|| {
                workload
                    .posed
                    .iter()
                    .filter(|p| collides(robot, world, black_box(p)))
                    .count()
            })
        });
        group.bench_function("model_collides", |b| {
            b.iter(|| {
                workload
                    .models
                    .iter()
                    .zip(&workload.motions)
                    .filter(|(model, motions)| {
                        model_collides(robot, world, model, motions, &mut scratch)
                    })
                    .count()
            })
        });
        group.finish();
    }
}

criterion_group!(collision, benches);
criterion_main!(collision);
