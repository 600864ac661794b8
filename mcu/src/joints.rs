//! The robot as the identifier's driver sees it: make a move, report the
//! collision flag and the encoder reading. Two robots implement it: the
//! core's [`Plant`] called directly, and joint modules reached over an
//! `embedded_can::nb::Can` bus with the core's `wire` protocol, as a real
//! onboard controller would with its HAL's CAN driver. The identifier is
//! driven the same way through either.

use bodyschema_core::capacity::MAX_MODULES;
use bodyschema_core::kinematics::{JointVector, Robot};
use bodyschema_core::plant::Plant;
use bodyschema_core::wire::{
    self, Message, NodeId, Setpoint, position_from_micro, position_to_micro, speed_to_milli,
};
use embedded_can::nb::Can;

/// What one move did.
#[derive(Clone, Copy, Debug)]
pub struct Moved {
    pub collided: bool,
    /// The encoder reading once the robot has stopped.
    pub reading: JointVector,
}

/// Why a move failed; the modules have been sent the emergency stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveError {
    /// A value could not be put on the wire.
    Wire(wire::Error),
    /// The bus refused a frame.
    Bus,
    /// A module did not answer (at discovery or after a setpoint).
    NoReply { node: u8 },
    /// A module reported a fault.
    Fault { node: u8 },
}

pub trait Joints {
    /// Moves along the straight joint-space line toward `target`, stops at
    /// contact and goes back.
    fn execute(&mut self, target: &JointVector) -> Result<Moved, MoveError>;
}

impl Joints for Plant {
    fn execute(&mut self, target: &JointVector) -> Result<Moved, MoveError> {
        let moved = Plant::execute(self, target);
        Ok(Moved {
            collided: moved.collided,
            reading: moved.reading,
        })
    }
}

/// Frames read while waiting for one reply before giving up: the replies
/// of every module, with room for stray frames.
const POLLS: usize = 8 * MAX_MODULES;

/// A controller of joint modules 1..=N over a CAN bus.
#[derive(Debug)]
pub struct CanJoints<C> {
    can: C,
    /// Speed limit of each module's setpoints, milli-units per second.
    speeds: heapless::Vec<u16, MAX_MODULES>,
    sequence: u16,
    reading: JointVector,
}

impl<C: Can> CanJoints<C> {
    /// Waits for every module's boot heartbeat; the robot's encoders read
    /// `start`.
    pub fn connect(mut can: C, robot: &Robot, start: JointVector) -> Result<Self, MoveError> {
        let count = robot.module_count();
        let mut seen = 0u32;
        for _ in 0..POLLS {
            if seen.count_ones() as usize == count {
                break;
            }
            if let Ok(frame) = can.receive()
                && let Ok(Message::Heartbeat(beat)) = Message::decode(&frame)
                && usize::from(beat.node.get()) <= count
            {
                seen |= 1 << (beat.node.get() - 1);
            }
        }
        if let Some(missing) = (0..count).find(|&i| seen & (1 << i) == 0) {
            return Err(stop(
                &mut can,
                MoveError::NoReply {
                    node: missing as u8 + 1,
                },
            ));
        }
        let mut speeds = heapless::Vec::new();
        for module in robot.modules() {
            let speed = speed_to_milli(module.joint.max_velocity).map_err(MoveError::Wire)?;
            let _ = speeds.push(speed);
        }
        Ok(CanJoints {
            can,
            speeds,
            sequence: 0,
            reading: start,
        })
    }

    fn try_execute(&mut self, target: &JointVector) -> Result<Moved, MoveError> {
        self.sequence = self.sequence.wrapping_add(1);
        for (index, (&value, &speed)) in target.as_slice().iter().zip(&self.speeds).enumerate() {
            let setpoint = Setpoint {
                node: node(index)?,
                position: position_to_micro(value).map_err(MoveError::Wire)?,
                speed_limit: speed,
                sequence: self.sequence,
            };
            let frame = Message::Setpoint(setpoint)
                .encode::<C::Frame>()
                .map_err(MoveError::Wire)?;
            nb::block!(self.can.transmit(&frame)).map_err(|_| MoveError::Bus)?;
        }
        let mut answered = 0u32;
        let mut collided = false;
        let mut reading = self.reading;
        let count = self.speeds.len();
        for _ in 0..POLLS {
            if answered.count_ones() as usize == count {
                break;
            }
            let Ok(frame) = self.can.receive() else {
                continue;
            };
            let Ok(Message::State(state)) = Message::decode(&frame) else {
                continue;
            };
            let index = usize::from(state.node.get()) - 1;
            if state.sequence != self.sequence || index >= count {
                continue;
            }
            if !state.faults.is_empty() {
                return Err(MoveError::Fault {
                    node: state.node.get(),
                });
            }
            if let Some(value) = reading.as_mut_slice().get_mut(index) {
                *value = position_from_micro(state.position);
            }
            collided |= state.collision;
            answered |= 1 << index;
        }
        if let Some(missing) = (0..count).find(|&i| answered & (1 << i) == 0) {
            return Err(MoveError::NoReply {
                node: missing as u8 + 1,
            });
        }
        self.reading = reading;
        Ok(Moved { collided, reading })
    }
}

impl<C: Can> Joints for CanJoints<C> {
    fn execute(&mut self, target: &JointVector) -> Result<Moved, MoveError> {
        self.try_execute(target)
            .map_err(|error| stop(&mut self.can, error))
    }
}

fn node(index: usize) -> Result<NodeId, MoveError> {
    u8::try_from(index + 1)
        .ok()
        .and_then(NodeId::new)
        .ok_or(MoveError::Wire(wire::Error::OutOfRange))
}

/// Sends the emergency stop (best effort) and passes `error` on.
fn stop<C: Can>(can: &mut C, error: MoveError) -> MoveError {
    if let Ok(frame) = Message::EmergencyStop.encode::<C::Frame>() {
        let _ = nb::block!(can.transmit(&frame));
    }
    error
}
