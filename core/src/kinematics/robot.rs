use super::{JointVector, Module, Slot};
use crate::capacity::{MAX_ARMS, MAX_MODULES};
use crate::geometry::Pose;

/// A serial chain on the base: chain positions `first..first + len`, whose
/// first joint frame sits at `mount` in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    pub mount: Pose,
    pub first: u8,
    pub len: u8,
}

impl Arm {
    pub fn positions(&self) -> core::ops::Range<usize> {
        usize::from(self.first)..usize::from(self.first) + usize::from(self.len)
    }
}

/// Why a robot description was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotError {
    TooManyModules,
    TooManyArms,
    /// The arms must split the modules into consecutive, non-empty runs in
    /// order, covering every module.
    ArmsDoNotCoverModules,
    /// A joint's limits are not finite with `lower < upper`, or its accuracy
    /// or velocity is negative or not finite.
    BadJoint {
        module: usize,
    },
}

impl core::fmt::Display for RobotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RobotError::TooManyModules => write!(f, "more than {MAX_MODULES} modules"),
            RobotError::TooManyArms => write!(f, "more than {MAX_ARMS} arms"),
            RobotError::ArmsDoNotCoverModules => f.write_str(
                "the arms must take the modules in order, each at least one, all of them",
            ),
            RobotError::BadJoint { module } => write!(
                f,
                "module {module}: joint limits must be finite with lower < upper, accuracy and velocity finite and >= 0"
            ),
        }
    }
}

/// Which joint value drives a module once a model has moved it.
///
/// The joint vector `q` has one value per joint, joint `i` being the joint
/// of module `i` as described (its limits, kind, accuracy and velocity).
/// When a model puts module `m` at chain position `p`:
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum JointReading {
    /// `q_m`: the value travels with the module. A real modular robot is
    /// commanded per module (per node id), so this is its kinematics.
    #[default]
    Module,
    /// `q_p`: the value stays with the chain position, as eq. 2 of the paper
    /// reads (`X_φ1(q) X_φ2(q) …` with joint `i` limited by `q_min,i`,
    /// `q_max,i`): moving a module moves its link geometry and its axis,
    /// while joint `p` keeps its value, limits, kind and accuracy.
    Position,
}

/// The modules, the arms they form, and which self-collisions are checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    modules: heapless::Vec<Module, MAX_MODULES>,
    arms: heapless::Vec<Arm, MAX_ARMS>,
    neighbour_skip: u8,
    joints: JointReading,
}

impl Robot {
    /// `neighbour_skip`: links of modules at most this many positions apart
    /// on one arm are never checked against each other (1 skips adjacent
    /// links only). Links on different arms are always checked.
    pub fn new(modules: &[Module], arms: &[Arm], neighbour_skip: u8) -> Result<Robot, RobotError> {
        let modules = heapless::Vec::from_slice(modules).map_err(|_| RobotError::TooManyModules)?;
        let arms = heapless::Vec::from_slice(arms).map_err(|_| RobotError::TooManyArms)?;
        let mut next = 0;
        for arm in &arms {
            if usize::from(arm.first) != next || arm.len == 0 {
                return Err(RobotError::ArmsDoNotCoverModules);
            }
            next += usize::from(arm.len);
        }
        if next != modules.len() {
            return Err(RobotError::ArmsDoNotCoverModules);
        }
        for (index, module) in modules.iter().enumerate() {
            let j = &module.joint;
            let ok = j.lower.is_finite()
                && j.upper.is_finite()
                && j.lower < j.upper
                && j.accuracy.is_finite()
                && j.accuracy >= 0.0
                && j.max_velocity.is_finite()
                && j.max_velocity >= 0.0;
            if !ok {
                return Err(RobotError::BadJoint { module: index });
            }
        }
        Ok(Robot {
            modules,
            arms,
            neighbour_skip,
            joints: JointReading::Module,
        })
    }

    /// The same robot with joint values read as `joints` says
    /// ([`JointReading::Module`] unless set).
    pub fn with_joint_reading(mut self, joints: JointReading) -> Robot {
        self.joints = joints;
        self
    }

    pub fn joint_reading(&self) -> JointReading {
        self.joints
    }

    /// The index into the joint vector (and [`super::JointMotions`]) of the
    /// joint that drives `slot` at global chain position `position`.
    #[inline]
    pub fn joint_index(&self, position: usize, slot: &Slot) -> usize {
        match self.joints {
            JointReading::Module => usize::from(slot.module),
            JointReading::Position => position,
        }
    }

    pub fn modules(&self) -> &[Module] {
        &self.modules
    }

    pub fn module(&self, index: usize) -> Option<&Module> {
        self.modules.get(index)
    }

    pub fn module_count(&self) -> usize {
        self.modules.len()
    }

    pub fn arms(&self) -> &[Arm] {
        &self.arms
    }

    pub fn neighbour_skip(&self) -> u8 {
        self.neighbour_skip
    }

    /// `q` with every joint clamped into its limits (extra values dropped,
    /// missing ones taken from the lower limit).
    pub fn clamp(&self, q: &JointVector) -> JointVector {
        let mut out = JointVector::zeros(self.modules.len()).unwrap_or(*q);
        for (index, (value, module)) in out.as_mut_slice().iter_mut().zip(&self.modules).enumerate()
        {
            *value = module.joint.clamp(if index < q.len() {
                q.get(index)
            } else {
                f32::NAN
            });
        }
        out
    }

    /// Whether `q` has one finite value per module, each within its limits.
    pub fn within_limits(&self, q: &JointVector) -> bool {
        q.len() == self.modules.len()
            && q.as_slice()
                .iter()
                .zip(&self.modules)
                .all(|(v, m)| v.is_finite() && *v >= m.joint.lower && *v <= m.joint.upper)
    }

    /// An upper bound on how far any link point of arm `arm` lies from its
    /// mount, over all orders of its modules: the sum of the link
    /// offsets plus the farthest capsule point of any link.
    pub fn arm_reach(&self, arm: usize) -> f32 {
        let Some(arm) = self.arms.get(arm) else {
            return 0.0;
        };
        let modules = self.modules.get(arm.positions()).unwrap_or_default();
        let offsets: f32 = modules
            .iter()
            .map(|m| m.link.to_next.translation.vector.norm())
            .sum();
        let farthest = modules
            .iter()
            .flat_map(|m| &m.link.capsules)
            .map(|c| c.a.coords.norm().max(c.b.coords.norm()) + c.radius)
            .fold(0.0f32, f32::max);
        offsets + farthest
    }
}
