use super::{Axis, JointKind, JointVector, Model, Robot};
use crate::capacity::{MAX_ARMS, MAX_CAPSULES, MAX_MODULES};
use crate::geometry::{Capsule, Pose, Sphere, Translation, Vector};
use nalgebra::{Quaternion, UnitQuaternion};

/// The motions of every joint at one joint vector (joint `i`: value `q_i`,
/// kind of module `i`'s joint). They depend on the joint value and the axis
/// only, not on the model, so one `JointMotions` serves every candidate
/// model at that joint vector.
#[derive(Clone, Copy, Debug)]
pub struct JointMotions {
    q: JointVector,
    half_sin: [f32; MAX_MODULES],
    half_cos: [f32; MAX_MODULES],
    prismatic: [bool; MAX_MODULES],
}

impl JointMotions {
    pub fn new(robot: &Robot, q: &JointVector) -> Self {
        Self::of_joints(robot, q, u32::MAX)
    }

    /// The motions of the joints in the bit set `joints` (bit `i`: joint
    /// `i`), the same as [`JointMotions::new`]'s; the others are left at
    /// rest. For a caller that poses only some joints: each revolute one
    /// costs a sine and a cosine.
    pub fn of_joints(robot: &Robot, q: &JointVector, joints: u32) -> Self {
        const { assert!(MAX_MODULES <= u32::BITS as usize) };
        let mut motions = JointMotions {
            q: *q,
            half_sin: [0.0; MAX_MODULES],
            half_cos: [1.0; MAX_MODULES],
            prismatic: [false; MAX_MODULES],
        };
        let terms = motions
            .half_sin
            .iter_mut()
            .zip(motions.half_cos.iter_mut())
            .zip(motions.prismatic.iter_mut());
        for (joint, ((module, ((sin, cos), prismatic)), value)) in robot
            .modules()
            .iter()
            .zip(terms)
            .zip(q.as_slice())
            .enumerate()
        {
            if joints.checked_shr(joint as u32).unwrap_or(0) & 1 == 0 {
                continue;
            }
            match module.joint.kind {
                JointKind::Revolute => (*sin, *cos) = libm::sincosf(value * 0.5),
                JointKind::Prismatic => *prismatic = true,
            }
        }
        motions
    }

    pub fn q(&self) -> &JointVector {
        &self.q
    }

    /// The motion of joint `joint` (see [`Robot::joint_index`]) about (or
    /// along) `axis`.
    #[inline]
    pub fn motion(&self, joint: usize, axis: Axis) -> Pose {
        let (s, c) = (
            self.half_sin.get(joint).copied().unwrap_or(0.0),
            self.half_cos.get(joint).copied().unwrap_or(1.0),
        );
        if self.prismatic.get(joint).copied().unwrap_or(false) {
            let offset = axis.unit() * self.q.get(joint);
            return Pose::from_parts(Translation::from(offset), UnitQuaternion::identity());
        }
        let q = match axis {
            Axis::X => Quaternion::new(c, s, 0.0, 0.0),
            Axis::Y => Quaternion::new(c, 0.0, s, 0.0),
            Axis::Z => Quaternion::new(c, 0.0, 0.0, s),
        };
        Pose::from_parts(Translation::identity(), UnitQuaternion::new_unchecked(q))
    }
}

/// A link capsule in world coordinates, with its bounding sphere and where it
/// sits: arm index and chain position within that arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PosedCapsule {
    pub capsule: Capsule,
    pub bound: Sphere,
    pub arm: u8,
    pub position: u8,
}

/// Everything forward kinematics computes for one model at one joint vector.
#[derive(Clone, Debug, Default)]
pub struct PosedRobot {
    pub capsules: heapless::Vec<PosedCapsule, MAX_CAPSULES>,
    /// The tool frame at the end of each arm.
    pub tips: heapless::Vec<Pose, MAX_ARMS>,
    /// The joint frame (after motion) of each chain position, and the world
    /// direction of its joint axis.
    pub joint_frames: heapless::Vec<(Pose, Vector), MAX_MODULES>,
}

/// Forward kinematics of `model` at `motions` into `out` (cleared first).
/// Slots naming a module the robot does not have are skipped.
pub fn pose_robot(robot: &Robot, model: &Model, motions: &JointMotions, out: &mut PosedRobot) {
    out.capsules.clear();
    out.tips.clear();
    out.joint_frames.clear();
    for (arm_index, arm) in robot.arms().iter().enumerate() {
        let mut frame = arm.mount;
        for (position, slot) in model
            .slots()
            .iter()
            .enumerate()
            .take(arm.positions().end)
            .skip(arm.positions().start)
        {
            let Some(module) = robot.module(usize::from(slot.module)) else {
                continue;
            };
            let joint_axis = frame.rotation * slot.axis.unit();
            frame *= motions.motion(robot.joint_index(position, slot), slot.axis);
            // A model has at most MAX_MODULES positions, a link at most
            // MAX_LINK_CAPSULES capsules (MAX_CAPSULES is their product) and
            // a robot at most MAX_ARMS arms: no push here is ever refused.
            if out.joint_frames.push((frame, joint_axis)).is_err() {
                return;
            }
            let in_arm = (position - arm.positions().start) as u8;
            for capsule in &module.link.capsules {
                let capsule = capsule.transformed(&frame);
                let posed = PosedCapsule {
                    bound: capsule.bounding_sphere(),
                    capsule,
                    arm: arm_index as u8,
                    position: in_arm,
                };
                if out.capsules.push(posed).is_err() {
                    return;
                }
            }
            frame *= module.link.to_next;
        }
        if out.tips.push(frame).is_err() {
            return;
        }
    }
}
