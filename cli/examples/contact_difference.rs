//! How often two candidate orders of a problem's robot differ in contact:
//! over uniform random configurations within the joint limits, how many
//! touch something (the world or the robot itself) for each, and for one
//! but not the other. Without margins: the capsules as described. A pair
//! that almost never differs is a pair no contact test can tell apart.
//! Where only one touches, it also prints how far the two are from
//! agreeing: the least of the toucher's depth and the other's clearance
//! (every capsule grown or shrunk alike until the verdict flips), the
//! margin a test there could afford.
//!
//! `cargo run --release -p bodyschema --example contact_difference -- CONFIG MODEL_A MODEL_B [DRAWS]`
//!
//! A MODEL is in the syntax `simulate`, `identify` and `--truth` use, one
//! module index per chain position with its axis: `"2z 0z 5y 6z 4z 1y 3y"`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use bodyschema::modules::parse_truth;
use bodyschema_core::collision::{collides, model_collides};
use bodyschema_core::kinematics::{
    JointMotions, JointVector, Model, PosedRobot, Robot, pose_robot,
};
use bodyschema_core::random::within_limits;
use bodyschema_core::world::World;
use bodyschema_host::config::Problem;
use rand_core::SeedableRng;

/// The least change of every capsule's radius (metres) that flips whether
/// `model` at `motions` touches something, to 0.1 mm.
fn distance_to_flip(robot: &Robot, world: &World, model: &Model, motions: &JointMotions) -> f32 {
    let mut posed = PosedRobot::default();
    pose_robot(robot, model, motions, &mut posed);
    let touching = collides(robot, world, &posed);
    let changed = |delta: f32| {
        let mut grown = posed.clone();
        for link in grown.capsules.iter_mut() {
            link.capsule.radius += delta;
            link.bound.radius += delta;
        }
        collides(robot, world, &grown)
    };
    let (mut agree, mut flip) = (0.0f32, 0.2f32);
    while flip - agree > 1e-4 {
        let mid = 0.5 * (agree + flip);
        let delta = if touching { -mid } else { mid };
        if changed(delta) == touching {
            agree = mid;
        } else {
            flip = mid;
        }
    }
    flip
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let problem = Problem::load(&args[1]).unwrap();
    let (robot, world) = (&problem.setup.robot, &problem.setup.world);
    let (a, b) = (
        parse_truth(&problem, &args[2]).unwrap(),
        parse_truth(&problem, &args[3]).unwrap(),
    );
    let draws: usize = args.get(4).map_or(20_000, |s| s.parse().unwrap());
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let mut posed = PosedRobot::default();
    let (mut touch_a, mut touch_b, mut only_a, mut only_b) = (0, 0, 0, 0);
    let mut affordable = Vec::new();
    for _ in 0..draws {
        let mut q = JointVector::zeros(robot.module_count()).unwrap();
        within_limits(&mut rng, robot, 0..robot.module_count(), &mut q);
        let motions = JointMotions::new(robot, &q);
        let hit_a = model_collides(robot, world, &a, &motions, &mut posed);
        let hit_b = model_collides(robot, world, &b, &motions, &mut posed);
        touch_a += usize::from(hit_a);
        touch_b += usize::from(hit_b);
        only_a += usize::from(hit_a && !hit_b);
        only_b += usize::from(hit_b && !hit_a);
        if hit_a != hit_b {
            let a_flip = distance_to_flip(robot, world, &a, &motions);
            let b_flip = distance_to_flip(robot, world, &b, &motions);
            affordable.push(a_flip.min(b_flip));
        }
    }
    affordable.sort_by(f32::total_cmp);
    println!(
        "{draws} uniform configurations: A touches in {touch_a}, B in {touch_b}; \
         only A in {only_a}, only B in {only_b}"
    );
    if let (Some(largest), Some(median)) = (affordable.last(), affordable.get(affordable.len() / 2))
    {
        println!(
            "where they differ, the margin a test could afford: median {:.1} mm, largest {:.1} mm",
            1000.0 * median,
            1000.0 * largest
        );
    }
}
