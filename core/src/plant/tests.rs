use super::*;
use crate::capacity::Rank;
use crate::geometry::{Point, Pose, Sphere};
use crate::kinematics::Axis;
use crate::space::OrderSpace;
use crate::testing::{self, q};
use crate::world::Shape;

const INCREMENT: f32 = 0.001;

/// One straight 0.3 m link about X (it swings in the y-z plane,
/// direction (0, -sin q, cos q)), and a ball of radius 0.03 at 0.2 m in
/// the direction q = 0.6: the link (radius 0.03) touches it while
/// 0.2 sin|q - 0.6| <= 0.06, from q = 0.6 - asin(0.3) ≈ 0.2953.
fn swing(accuracy: f32) -> (Robot, World) {
    let robot = testing::straight_robot(&[(Pose::identity(), &[0.3])], 0.03, Axis::X, accuracy, 1);
    let center = Point::new(0.0, -0.2 * libm::sinf(0.6), 0.2 * libm::cosf(0.6));
    let world = World::new(&[Shape::Sphere(Sphere::new(center, 0.03))]).unwrap();
    (robot, world)
}

fn plant(accuracy: f32, start: f32, seed: u64) -> Plant {
    let (robot, world) = swing(accuracy);
    let truth = Model::nominal(&robot);
    Plant::new(
        robot,
        world,
        truth,
        q(&[start]),
        INCREMENT,
        SensorPdf::Uniform,
        seed,
    )
    .unwrap()
}

/// The first contact angle going up from `from`, by bisection on the
/// geometry alone.
fn contact_angle(plant: &mut Plant, from: f32) -> f32 {
    let (mut free, mut touching) = (from, 0.6);
    assert!(!plant.in_contact(&q(&[free])) && plant.in_contact(&q(&[touching])));
    for _ in 0..40 {
        let mid = 0.5 * (free + touching);
        if plant.in_contact(&q(&[mid])) {
            touching = mid;
        } else {
            free = mid;
        }
    }
    touching
}

#[test]
fn a_move_into_an_obstacle_stops_reports_and_goes_back() {
    let mut plant = plant(0.0, 0.0, 1);
    let contact = contact_angle(&mut plant, 0.0);
    assert!(
        (contact - (0.6 - libm::asinf(0.3))).abs() < 1e-3,
        "geometry: {contact}"
    );

    let result = plant.execute(&q(&[1.5]));
    assert!(result.collided);
    assert_eq!(result.reading, q(&[0.0]), "the start reading");
    assert_eq!(plant.position(), &q(&[0.0]), "back where it started");
    assert_eq!(plant.reading(), &q(&[0.0]));
    // There and back to the first increment past the contact.
    let to_contact = result.travelled / 2.0;
    assert!(
        to_contact >= contact - 1e-4 && to_contact <= contact + INCREMENT + 1e-4,
        "{to_contact} vs contact at {contact}"
    );

    // A free move, then the contact from there.
    let result = plant.execute(&q(&[-1.0]));
    assert!(!result.collided);
    assert_eq!(result.reading, q(&[-1.0]));
    assert_eq!(plant.position(), &q(&[-1.0]), "exact encoders");
    assert!((result.travelled - 1.0).abs() < 1e-6);
    let result = plant.execute(&q(&[1.5]));
    assert!(result.collided);
    assert_eq!(result.reading, q(&[-1.0]));
    let to_contact = result.travelled / 2.0;
    assert!(
        to_contact >= contact + 1.0 - 1e-4 && to_contact <= contact + 1.0 + INCREMENT + 1e-4,
        "{to_contact} vs contact at {}",
        contact + 1.0
    );
}

#[test]
fn a_free_move_reads_the_command_and_is_off_by_at_most_the_accuracy() {
    let accuracy = 0.05;
    for seed in 0..50 {
        let mut plant = plant(accuracy, 0.0, seed);
        for command in [-0.5, -2.0, 0.1, -10.0] {
            let result = plant.execute(&q(&[command]));
            let expected = command.max(-3.0);
            assert!(!result.collided, "command {command}");
            assert_eq!(result.reading, q(&[expected]), "the command, clamped");
            assert_eq!(plant.reading(), &q(&[expected]));
            let position = plant.position().get(0);
            assert!((position - expected).abs() <= accuracy * (1.0 + 1e-5));
            assert!(plant.robot().within_limits(plant.position()));
        }
    }
}

#[test]
fn travelled_to_a_contact_is_measured_from_where_the_robot_is() {
    // After a free move the true position is off the reading by up to
    // Δq; the distance to the contact must still come out right.
    let accuracy = 0.05;
    let mut offsets = 0;
    for seed in 0..40 {
        let mut plant = plant(accuracy, 0.0, seed);
        assert!(!plant.execute(&q(&[0.05])).collided);
        let position = *plant.position();
        let start = position.get(0);
        offsets += usize::from((start - 0.05).abs() > 0.02);
        let contact = contact_angle(&mut plant, start);
        let result = plant.execute(&q(&[2.9]));
        assert!(result.collided);
        assert_eq!(result.reading, q(&[0.05]));
        assert_eq!(plant.position(), &position, "the true position is kept");
        // The commanded and the true path differ in length by at most
        // 2Δq out of 2.85: 4 %.
        let expected = contact - start;
        let to_contact = result.travelled / 2.0;
        assert!(
            (to_contact - expected).abs() <= 0.04 * expected + 2.0 * INCREMENT,
            "seed {seed}: travelled {to_contact} to a contact {expected} away"
        );
    }
    assert!(offsets > 5, "premise: readings off the true position");
}

/// Alternating free moves (between -1.0 and -0.5, far from the ball)
/// and moves into the ball, on a plant with these rates: how many of
/// each kind the sensor got wrong, out of `moves` each.
fn sensor_errors(noise: SensorNoise, seed: u64, moves: usize) -> (usize, usize) {
    let mut plant = plant(0.01, -1.0, seed).with_noise(noise);
    let (mut false_contacts, mut missed) = (0, 0);
    for _ in 0..moves {
        let start = *plant.reading();
        let position = *plant.position();
        let free = plant.execute(&q(&[-1.5 - start.get(0)]));
        assert_eq!(free.sensor_error, free.collided, "a free move");
        if free.collided {
            false_contacts += 1;
            assert_eq!(free.reading, start, "back at the start");
            assert_eq!(plant.position(), &position);
            assert!(free.travelled > 0.0 && free.travelled <= 2.0 * 0.5 + 1e-4);
        }
        let start = *plant.reading();
        let position = *plant.position();
        let touching = plant.execute(&q(&[1.5]));
        assert_eq!(touching.sensor_error, !touching.collided, "a touching move");
        missed += usize::from(touching.sensor_error);
        // Touching or not as far as the sensor tells, the obstacle
        // stopped the arm and it went back.
        assert_eq!(touching.reading, start);
        assert_eq!(plant.position(), &position);
    }
    (false_contacts, missed)
}

#[test]
fn a_perfect_sensor_is_never_wrong() {
    assert_eq!(SensorNoise::default(), SensorNoise::NONE);
    for seed in 0..5 {
        assert_eq!(sensor_errors(SensorNoise::NONE, seed, 200), (0, 0));
    }
    let always = SensorNoise::new(1.0, 1.0).unwrap();
    assert_eq!(sensor_errors(always, 3, 200), (200, 200));
}

#[test]
fn sensor_errors_come_at_their_rates() {
    // 2,000 moves of each kind: the standard deviation of a count at
    // rate p is sqrt(2000 p (1 - p)); the margin is 5 of them.
    let moves = 2000;
    for (false_rate, missed_rate) in [(0.1f32, 0.0f32), (0.0, 0.05), (0.02, 0.3)] {
        let noise = SensorNoise::new(false_rate, missed_rate).unwrap();
        let (false_contacts, missed) = sensor_errors(noise, 11, moves);
        for (count, rate) in [(false_contacts, false_rate), (missed, missed_rate)] {
            let expected = moves as f64 * f64::from(rate);
            let margin = 5.0 * (expected * (1.0 - f64::from(rate))).sqrt();
            assert!(
                (count as f64 - expected).abs() <= margin,
                "{count} errors at rate {rate} in {moves} moves"
            );
        }
    }
}

#[test]
fn sensor_errors_are_seeded_and_leave_the_encoder_errors_alone() {
    let noise = SensorNoise::new(0.2, 0.2).unwrap();
    let run = |noise: SensorNoise, seed: u64| {
        let mut plant = plant(0.05, 0.0, seed).with_noise(noise);
        (0..100)
            .map(|k| plant.execute(&q(&[if k % 3 == 0 { 1.5 } else { -0.1 * k as f32 }])))
            .collect::<std::vec::Vec<_>>()
    };
    assert_eq!(run(noise, 4), run(noise, 4), "reproducible");
    assert_ne!(run(noise, 4), run(noise, 5));
    // Every move the sensor got right is the very move of a perfect
    // sensor until the first error; the free moves' end positions
    // come from the same encoder stream.
    let (noisy, clean) = (run(noise, 4), run(SensorNoise::NONE, 4));
    let first_error = noisy.iter().position(|m| m.sensor_error).unwrap();
    assert!(first_error > 0, "premise: a correct move before an error");
    assert_eq!(noisy[..first_error], clean[..first_error]);
}

#[test]
fn noise_rates_must_be_probabilities() {
    for bad in [-0.1, 1.01, f32::NAN, f32::INFINITY] {
        assert_eq!(SensorNoise::new(bad, 0.0), Err(PlantError::BadNoiseRate));
        assert_eq!(SensorNoise::new(0.0, bad), Err(PlantError::BadNoiseRate));
    }
    let noise = SensorNoise::new(0.0, 1.0).unwrap();
    assert_eq!((noise.false_contact(), noise.missed_contact()), (0.0, 1.0));
}

#[test]
fn new_refuses_bad_starts_and_increments() {
    let (robot, world) = swing(0.01);
    let truth = Model::nominal(&robot);
    let new = |start: JointVector, increment: f32| {
        Plant::new(
            robot.clone(),
            world.clone(),
            truth,
            start,
            increment,
            SensorPdf::Uniform,
            0,
        )
        .err()
    };
    assert_eq!(
        new(q(&[0.6]), INCREMENT),
        Some(PlantError::StartInCollision)
    );
    assert_eq!(
        new(q(&[3.5]), INCREMENT),
        Some(PlantError::StartOutsideLimits)
    );
    assert_eq!(
        new(q(&[0.0, 0.0]), INCREMENT),
        Some(PlantError::StartOutsideLimits)
    );
    assert_eq!(
        new(q(&[f32::NAN]), INCREMENT),
        Some(PlantError::StartOutsideLimits)
    );
    for increment in [
        0.0,
        -0.1,
        1e-30,
        MIN_INCREMENT * 0.5,
        f32::NAN,
        f32::INFINITY,
    ] {
        assert_eq!(new(q(&[0.0]), increment), Some(PlantError::BadIncrement));
    }
    assert_eq!(new(q(&[0.0]), MIN_INCREMENT), None);
    assert_eq!(new(q(&[0.0]), INCREMENT), None);
}

/// Under either joint reading the plant, `model_collides` and the
/// batch predictor agree on every model at every joint vector, so a
/// model equal to the truth predicts exactly what the robot does; and
/// the two readings are different kinematics for a moved module.
#[test]
fn predictions_and_the_plant_share_the_joint_reading() {
    use crate::kinematics::JointReading;
    use crate::predict::Predictor;
    let world = testing::baxter_like_world();
    let start = testing::baxter_like_start();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
    let by_module = testing::baxter_like();
    let by_position = by_module.clone().with_joint_reading(JointReading::Position);
    let space = OrderSpace::new(&by_module).unwrap();
    let models = testing::families(&space, &mut rng, 6, 5);
    let members: std::vec::Vec<u16> = (0..models.len() as u16).collect();
    let mut scratch = PosedRobot::default();
    let (mut differ, mut collide, mut agree) = (0, 0, 0);
    for robot in [&by_module, &by_position] {
        let truth = draw_truth(&space, robot, &world, &start, &mut rng, 1000).unwrap();
        let plant = Plant::new(
            robot.clone(),
            world.clone(),
            truth,
            start,
            INCREMENT,
            SensorPdf::Uniform,
            0,
        )
        .unwrap();
        let mut predictor: Predictor<'_, 48, 512> = Predictor::new(robot, &world, &models);
        predictor.plan(&members);
        for _ in 0..200 {
            let mut target = start;
            crate::random::within_limits(&mut rng, robot, 0..robot.module_count(), &mut target);
            let q = start.lerp(&target, crate::random::uniform(&mut rng, 0.0, 0.6));
            let motions = JointMotions::new(robot, &q);
            let truth_collides = model_collides(robot, &world, &truth, &motions, &mut scratch);
            assert_eq!(plant.in_contact(&q), truth_collides);
            collide += usize::from(truth_collides);
            let mut undecided = std::vec![true; members.len()];
            predictor.find_contacts(&motions, &mut undecided, &mut scratch);
            for (model, free) in models.iter().zip(&undecided) {
                let collides = model_collides(robot, &world, model, &motions, &mut scratch);
                assert_eq!(*free, !collides, "{model} at {q:?}");
                let other = if robot.joint_reading() == JointReading::Module {
                    &by_position
                } else {
                    &by_module
                };
                let other_motions = JointMotions::new(other, &q);
                let elsewhere = model_collides(other, &world, model, &other_motions, &mut scratch);
                differ += usize::from(collides != elsewhere);
                agree += usize::from(collides == elsewhere);
            }
        }
    }
    assert!(
        collide > 20,
        "premise: the truth collides sometimes ({collide})"
    );
    assert!(
        differ > 100 && agree > 100,
        "premise: the readings differ ({differ} of {})",
        differ + agree
    );
}

#[test]
fn draw_truth_returns_models_free_at_the_start() {
    let robot = testing::robot(1, 4);
    let world = testing::world();
    let space = OrderSpace::new(&robot).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut scratch = PosedRobot::default();
    // A start where some orders touch the block, the floor or
    // themselves and some do not.
    let colliding_at = |start: &JointVector, scratch: &mut PosedRobot| {
        let motions = JointMotions::new(&robot, start);
        (0..space.size())
            .filter(|&r| {
                model_collides(&robot, &world, &space.unrank(r).unwrap(), &motions, scratch)
            })
            .count() as u64
    };
    let start = (0..10_000)
        .map(|_| {
            let values: std::vec::Vec<f32> = robot
                .modules()
                .iter()
                .map(|_| crate::random::uniform(&mut rng, -2.0, 2.0))
                .collect();
            q(&values)
        })
        .find(|start| {
            let n = colliding_at(start, &mut scratch);
            n > 0 && Rank::from(n) < space.size()
        })
        .expect("a start where some, not all, models collide");
    for _ in 0..100 {
        let truth = draw_truth(&space, &robot, &world, &start, &mut rng, 1000).unwrap();
        let motions = JointMotions::new(&robot, &start);
        assert!(!model_collides(
            &robot,
            &world,
            &truth,
            &motions,
            &mut scratch
        ));
        let plant = Plant::new(
            robot.clone(),
            world.clone(),
            truth,
            start,
            0.01,
            SensorPdf::Uniform,
            0,
        );
        assert!(plant.is_ok());
    }

    // Buried in a ball: no model is free.
    let ball = World::new(&[Shape::Sphere(Sphere::new(Point::new(0.0, 0.0, 0.5), 2.0))]).unwrap();
    assert_eq!(
        draw_truth(&space, &robot, &ball, &start, &mut rng, 50),
        None
    );
    assert_eq!(
        draw_truth(&space, &robot, &world, &start, &mut rng, 0),
        None
    );
}
