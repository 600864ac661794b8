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
//! The collision sensor may be wrong ([`SensorNoise`]): on a free move it
//! may fire anyway (a false contact, at a uniformly drawn point of the
//! path, where the arm stops and goes back as after a real one), and on a
//! move that touches it may stay silent (a missed contact: the obstacle
//! stops the arm, which goes back to its start, but the verdict reads
//! free). Either way only the verdict is wrong: the reading is where the
//! arm really is. The errors come from a stream of their own, drawn on
//! every move, so the encoder errors and the moves of a seeded run do not
//! depend on the rates.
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
    /// A sensor error rate is not a probability.
    BadNoiseRate,
}

impl core::fmt::Display for PlantError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PlantError::StartInCollision => {
                "the true robot is in collision at the start configuration"
            }
            PlantError::StartOutsideLimits => "the start configuration is outside the joint limits",
            PlantError::BadIncrement => "the plant increment must be at least 0.0001",
            PlantError::BadNoiseRate => "a sensor error rate must be a number from 0 to 1",
        })
    }
}

/// How often the collision sensor is wrong: the probability that a free
/// move reports a contact (`false_contact`) and that a move that touches
/// reports none (`missed_contact`), each move drawn independently.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorNoise {
    false_contact: f32,
    missed_contact: f32,
}

impl SensorNoise {
    /// A perfect sensor.
    pub const NONE: SensorNoise = SensorNoise {
        false_contact: 0.0,
        missed_contact: 0.0,
    };

    /// Errors: a rate that is not in `0..=1`.
    pub fn new(false_contact: f32, missed_contact: f32) -> Result<SensorNoise, PlantError> {
        let probability = |p: f32| (0.0..=1.0).contains(&p);
        if probability(false_contact) && probability(missed_contact) {
            Ok(SensorNoise {
                false_contact,
                missed_contact,
            })
        } else {
            Err(PlantError::BadNoiseRate)
        }
    }

    pub fn false_contact(&self) -> f32 {
        self.false_contact
    }

    pub fn missed_contact(&self) -> f32 {
        self.missed_contact
    }
}

/// What one move did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveResult {
    /// What the collision sensor reported.
    pub collided: bool,
    /// Whether that report is wrong (a false or a missed contact).
    pub sensor_error: bool,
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
    noise: SensorNoise,
    noise_rng: Xoshiro256PlusPlus,
}

/// Mixed into the seed of the sensor-error stream.
const NOISE_STREAM: u64 = 0x6e01_5e5e_75a1_f11d;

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
        let plant = Plant {
            robot,
            world,
            truth,
            position: start,
            reading: start,
            increment,
            sensor,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            noise: SensorNoise::NONE,
            noise_rng: Xoshiro256PlusPlus::seed_from_u64(seed ^ NOISE_STREAM),
        };
        if plant.in_contact(&start) {
            return Err(PlantError::StartInCollision);
        }
        Ok(plant)
    }

    /// The same robot with a collision sensor that errs at these rates.
    pub fn with_noise(mut self, noise: SensorNoise) -> Plant {
        self.noise = noise;
        self
    }

    pub fn noise(&self) -> SensorNoise {
        self.noise
    }

    /// Whether the true robot at true joint positions `q` touches anything.
    /// The posed robot is scratch on the stack, not kept in the plant, so
    /// that a plant beside an identifier does not hold it while the
    /// identifier selects a test.
    pub fn in_contact(&self, q: &JointVector) -> bool {
        let motions = JointMotions::new(&self.robot, q);
        let mut posed = PosedRobot::default();
        model_collides(&self.robot, &self.world, &self.truth, &motions, &mut posed)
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
        // Drawn on every move, whatever the rates.
        let error_draw = crate::random::unit(&mut self.noise_rng);
        let false_at = 1.0 - crate::random::unit(&mut self.noise_rng);
        let contact = (1..=steps)
            .map(|k| k as f32 / steps as f32)
            .find(|&fraction| self.in_contact(&start.lerp(&true_target, fraction)));
        // Stopped at `fraction` of the move, then servoed back to the start
        // reading: there and back over `fraction` of the commanded move,
        // measured like a free move (reading to command).
        let back = |plant: &Plant, fraction: f32, collided: bool| MoveResult {
            collided,
            sensor_error: false,
            reading: plant.reading,
            travelled: 2.0 * fraction * plant.reading.distance(&command),
        };
        match contact {
            Some(fraction) if error_draw < self.noise.missed_contact => MoveResult {
                sensor_error: true,
                ..back(self, fraction, false)
            },
            Some(fraction) => back(self, fraction, true),
            None if error_draw < self.noise.false_contact => MoveResult {
                sensor_error: true,
                ..back(self, false_at, true)
            },
            None => {
                let travelled = self.reading.distance(&command);
                self.position = true_target;
                self.reading = command;
                MoveResult {
                    collided: false,
                    sensor_error: false,
                    reading: command,
                    travelled,
                }
            }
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
