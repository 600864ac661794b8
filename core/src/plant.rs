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
mod tests;
