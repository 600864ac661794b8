//! The simulated true robot: the hidden true model moving among the
//! obstacles, with the same kinematics and collision check as the
//! predictions.
//!
//! A move follows the straight joint-space line in small increments (no
//! joint moves more than `increment` per step) and stops at the first
//! contact; the robot then goes back to where it started. Joints are servoed
//! on their encoders, so after a free move the encoder reads the command and
//! the true position is off by an error drawn from the sensor PDF.
//!
//! Not here: timing, velocities, the bus. The module simulator adds those.

use crate::collision::model_collides;
use crate::kinematics::{JointMotions, JointVector, Model, PosedRobot, Robot};
use crate::sensor::SensorPdf;
use crate::space::ModelSpace;
use crate::world::World;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The smallest increment between contact checks: finer ones would make a
/// move of a few radians take millions of checks.
pub const MIN_INCREMENT: f32 = 1e-4;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantError {
    /// The true model touches something at the start configuration.
    StartInCollision,
    StartOutsideLimits,
    /// The increment is not a finite number of at least [`MIN_INCREMENT`].
    BadIncrement,
}

impl core::fmt::Display for PlantError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PlantError::StartInCollision => {
                "the true robot is in collision at the start configuration"
            }
            PlantError::StartOutsideLimits => "the start configuration is outside the joint limits",
            PlantError::BadIncrement => "the plant increment must be at least 0.0001",
        })
    }
}

/// What one move did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveResult {
    pub collided: bool,
    /// The encoder reading once the robot has stopped.
    pub reading: JointVector,
    /// Joint-space distance travelled, there and back after a contact.
    pub travelled: f32,
}

#[derive(Clone, Debug)]
pub struct Plant {
    robot: Robot,
    world: World,
    truth: Model,
    position: JointVector,
    reading: JointVector,
    increment: f32,
    sensor: SensorPdf,
    rng: Xoshiro256PlusPlus,
    scratch: PosedRobot,
}

impl Plant {
    /// A robot at rest whose encoders read `start` (taken as exact there).
    pub fn new(
        robot: Robot,
        world: World,
        truth: Model,
        start: JointVector,
        increment: f32,
        sensor: SensorPdf,
        seed: u64,
    ) -> Result<Plant, PlantError> {
        if !(increment.is_finite() && increment >= MIN_INCREMENT) {
            return Err(PlantError::BadIncrement);
        }
        if !robot.within_limits(&start) {
            return Err(PlantError::StartOutsideLimits);
        }
        let mut plant = Plant {
            robot,
            world,
            truth,
            position: start,
            reading: start,
            increment,
            sensor,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            scratch: PosedRobot::default(),
        };
        if plant.in_contact(&start) {
            return Err(PlantError::StartInCollision);
        }
        Ok(plant)
    }

    /// Whether the true robot at true joint positions `q` touches anything.
    pub fn in_contact(&mut self, q: &JointVector) -> bool {
        let motions = JointMotions::new(&self.robot, q);
        model_collides(
            &self.robot,
            &self.world,
            &self.truth,
            &motions,
            &mut self.scratch,
        )
    }

    /// Moves toward `target` (clamped to the joint limits).
    pub fn execute(&mut self, target: &JointVector) -> MoveResult {
        let command = self.robot.clamp(target);
        let mut true_target = command;
        for (value, module) in true_target
            .as_mut_slice()
            .iter_mut()
            .zip(self.robot.modules())
        {
            *value = module
                .joint
                .clamp(*value - self.sensor.sample(module.joint.accuracy, &mut self.rng));
        }
        let start = self.position;
        let largest_step = start
            .as_slice()
            .iter()
            .zip(true_target.as_slice())
            .map(|(a, b)| libm::fabsf(a - b))
            .fold(0.0f32, f32::max);
        let steps = libm::ceilf(largest_step / self.increment).max(1.0) as u32;
        for k in 1..=steps {
            let fraction = k as f32 / steps as f32;
            if self.in_contact(&start.lerp(&true_target, fraction)) {
                // Stop, then servo back to the start reading: there and back
                // over `fraction` of the commanded move, measured like a free
                // move (reading to command).
                return MoveResult {
                    collided: true,
                    reading: self.reading,
                    travelled: 2.0 * fraction * self.reading.distance(&command),
                };
            }
        }
        let travelled = self.reading.distance(&command);
        self.position = true_target;
        self.reading = command;
        MoveResult {
            collided: false,
            reading: command,
            travelled,
        }
    }

    pub fn truth(&self) -> &Model {
        &self.truth
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The true joint positions.
    pub fn position(&self) -> &JointVector {
        &self.position
    }

    pub fn reading(&self) -> &JointVector {
        &self.reading
    }
}

/// A true model for a simulated trial: uniform over the space, redrawn until
/// the robot is free at `start` (an assembled robot rests in free space).
/// `None` if `attempts` draws all collide.
pub fn draw_truth<S: ModelSpace + ?Sized>(
    space: &S,
    robot: &Robot,
    world: &World,
    start: &JointVector,
    rng: &mut dyn Rng,
    attempts: u32,
) -> Option<Model> {
    let motions = JointMotions::new(robot, start);
    let mut scratch = PosedRobot::default();
    (0..attempts)
        .map(|_| space.random(rng))
        .find(|model| !model_collides(robot, world, model, &motions, &mut scratch))
}

#[cfg(test)]
mod tests {
    #![allow(
        clippy::unwrap_used,
        clippy::indexing_slicing,
        clippy::panic,
        clippy::expect_used
    )]

    use super::*;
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
        let robot =
            testing::straight_robot(&[(Pose::identity(), &[0.3])], 0.03, Axis::X, accuracy, 1);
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
            let mut plant = Plant::new(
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
                for (value, module) in target.as_mut_slice().iter_mut().zip(robot.modules()) {
                    *value =
                        crate::random::uniform(&mut rng, module.joint.lower, module.joint.upper);
                }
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
                    let elsewhere =
                        model_collides(other, &world, model, &other_motions, &mut scratch);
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
                n > 0 && n < space.size()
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
        let ball =
            World::new(&[Shape::Sphere(Sphere::new(Point::new(0.0, 0.0, 0.5), 2.0))]).unwrap();
        assert_eq!(
            draw_truth(&space, &robot, &ball, &start, &mut rng, 50),
            None
        );
        assert_eq!(
            draw_truth(&space, &robot, &world, &start, &mut rng, 0),
            None
        );
    }
}
