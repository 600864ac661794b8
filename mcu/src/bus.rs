//! An in-memory CAN bus to simulated joint modules, behind the
//! `embedded_can::nb::Can` trait a HAL's CAN driver implements.
//!
//! Every frame the controller transmits reaches [`Modules`], one node per
//! joint speaking the core's `wire` protocol (`docs/protocol.md`): a boot
//! heartbeat each, a `State` reply to every `Setpoint`, and the emergency
//! stop. The true robot behind the nodes is the core's [`Plant`]: once every
//! node holds a setpoint of the same sequence number, the arm makes that
//! move, and each node answers with its encoder reading and the collision
//! flag.
//!
//! Not here: bit timing, arbitration, the watchdog and heartbeat periods
//! (nothing runs on a clock), the streamed setpoints of the host's driver:
//! one setpoint per module is one whole move.

use bodyschema_core::capacity::MAX_MODULES;
use bodyschema_core::kinematics::{JointKind, JointVector, Robot};
use bodyschema_core::plant::Plant;
use bodyschema_core::wire::{
    Faults, Heartbeat, Message, ModuleKind, NodeId, NodeState, State, position_from_micro,
    position_to_micro_saturating,
};
use embedded_can::{ErrorKind, Id, StandardId};

/// A classic CAN data frame with an 11-bit identifier: all this bus carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame {
    id: StandardId,
    len: u8,
    data: [u8; 8],
}

impl embedded_can::Frame for Frame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        let Id::Standard(id) = id.into() else {
            return None;
        };
        let mut bytes = [0u8; 8];
        bytes.get_mut(..data.len())?.copy_from_slice(data);
        Some(Frame {
            id,
            len: data.len() as u8,
            data: bytes,
        })
    }

    fn new_remote(_id: impl Into<Id>, _dlc: usize) -> Option<Self> {
        None
    }

    fn is_extended(&self) -> bool {
        false
    }

    fn is_remote_frame(&self) -> bool {
        false
    }

    fn id(&self) -> Id {
        Id::Standard(self.id)
    }

    fn dlc(&self) -> usize {
        usize::from(self.len)
    }

    fn data(&self) -> &[u8] {
        self.data.get(..self.dlc()).unwrap_or_default()
    }
}

/// A bus fault, as a CAN controller reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BusError(ErrorKind);

impl embedded_can::Error for BusError {
    fn kind(&self) -> ErrorKind {
        self.0
    }
}

/// Frames the controller has not read yet: every node's reply to one move.
const RECEIVE_QUEUE: usize = 2 * MAX_MODULES;

/// The controller's end of the bus.
#[derive(Debug)]
pub struct SimulatedBus {
    modules: Modules,
    received: heapless::Deque<Frame, RECEIVE_QUEUE>,
}

impl SimulatedBus {
    /// The modules power up: each queues its boot heartbeat.
    pub fn new(modules: Modules) -> Self {
        let mut bus = SimulatedBus {
            modules,
            received: heapless::Deque::new(),
        };
        for index in 0..bus.modules.count() {
            if let Some(frame) = bus.modules.heartbeat(index) {
                let _ = bus.received.push_back(frame);
            }
        }
        bus
    }
}

impl embedded_can::nb::Can for SimulatedBus {
    type Frame = Frame;
    type Error = BusError;

    fn transmit(&mut self, frame: &Frame) -> nb::Result<Option<Frame>, BusError> {
        let mut replies = heapless::Vec::<Frame, MAX_MODULES>::new();
        self.modules.receive(frame, &mut replies);
        for reply in replies {
            self.received
                .push_back(reply)
                .map_err(|_| nb::Error::Other(BusError(ErrorKind::Overrun)))?;
        }
        Ok(None)
    }

    fn receive(&mut self) -> nb::Result<Frame, BusError> {
        self.received.pop_front().ok_or(nb::Error::WouldBlock)
    }
}

/// One node per joint, node ids 1, 2, … in bus order, over the true robot.
#[derive(Debug)]
pub struct Modules {
    plant: Plant,
    kinds: heapless::Vec<ModuleKind, MAX_MODULES>,
    /// Per node: the target and sequence number of its last setpoint.
    setpoints: heapless::Vec<Option<(i32, u16)>, MAX_MODULES>,
    reading: JointVector,
    faults: Faults,
}

impl Modules {
    /// Nodes for `robot`'s joints over `plant`, whose encoders read `start`.
    pub fn new(robot: &Robot, plant: Plant, start: JointVector) -> Self {
        let kinds = robot
            .modules()
            .iter()
            .map(|m| match m.joint.kind {
                JointKind::Revolute => ModuleKind::Revolute,
                JointKind::Prismatic => ModuleKind::Prismatic,
            })
            .collect();
        Modules {
            plant,
            kinds,
            setpoints: (0..robot.module_count()).map(|_| None).collect(),
            reading: start,
            faults: Faults::NONE,
        }
    }

    fn count(&self) -> usize {
        self.kinds.len()
    }

    fn node(index: usize) -> Option<NodeId> {
        NodeId::new(u8::try_from(index + 1).ok()?)
    }

    fn position(&self, index: usize) -> i32 {
        position_to_micro_saturating(self.reading.as_slice().get(index).copied().unwrap_or(0.0))
            .unwrap_or(0)
    }

    fn heartbeat(&self, index: usize) -> Option<Frame> {
        Message::Heartbeat(Heartbeat {
            node: Self::node(index)?,
            position: self.position(index),
            state: if self.faults.is_empty() {
                NodeState::Idle
            } else {
                NodeState::Stopped
            },
            kind: *self.kinds.get(index)?,
            faults: self.faults,
            collision: false,
        })
        .encode()
        .ok()
    }

    /// What every node does with `frame`; replies go to `replies`.
    fn receive(&mut self, frame: &Frame, replies: &mut heapless::Vec<Frame, MAX_MODULES>) {
        match Message::decode(frame) {
            Ok(Message::EmergencyStop) => {
                self.faults = self.faults.union(Faults::EMERGENCY_STOP);
                self.setpoints.iter_mut().for_each(|s| *s = None);
            }
            Ok(Message::Setpoint(setpoint)) => {
                let index = usize::from(setpoint.node.get()) - 1;
                if let Some(slot) = self.setpoints.get_mut(index) {
                    *slot = Some((setpoint.position, setpoint.sequence));
                }
                self.maybe_move(setpoint.sequence, replies);
            }
            // Other frames (and undecodable ones) are not for the modules
            // or change nothing here.
            _ => {}
        }
    }

    /// Once every node holds a setpoint of `sequence`, the arm moves there
    /// (unless stopped) and every node replies.
    fn maybe_move(&mut self, sequence: u16, replies: &mut heapless::Vec<Frame, MAX_MODULES>) {
        if !self
            .setpoints
            .iter()
            .all(|s| s.is_some_and(|(_, seq)| seq == sequence))
        {
            return;
        }
        let mut collided = false;
        if self.faults.is_empty() {
            let mut target = self.reading;
            for (value, setpoint) in target.as_mut_slice().iter_mut().zip(&self.setpoints) {
                if let Some((position, _)) = setpoint {
                    *value = position_from_micro(*position);
                }
            }
            let moved = self.plant.execute(&target);
            collided = moved.collided;
            self.reading = moved.reading;
        }
        for index in 0..self.count() {
            let Some(node) = Self::node(index) else {
                continue;
            };
            let state = State {
                node,
                position: self.position(index),
                sequence,
                faults: self.faults,
                collision: collided,
            };
            if let Ok(frame) = Message::State(state).encode::<Frame>() {
                let _ = replies.push(frame);
            }
        }
        self.setpoints.iter_mut().for_each(|s| *s = None);
    }
}
