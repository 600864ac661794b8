use crate::capacity::MAX_MODULES;

/// Joint positions of the whole robot, indexed by module (bus order, not
/// chain order): radians for revolute joints, metres for prismatic ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointVector {
    values: [f32; MAX_MODULES],
    len: u8,
}

impl JointVector {
    /// `len` zeros; `None` past [`MAX_MODULES`].
    pub fn zeros(len: usize) -> Option<Self> {
        (len <= MAX_MODULES).then_some(JointVector {
            values: [0.0; MAX_MODULES],
            len: len as u8,
        })
    }

    /// `None` past [`MAX_MODULES`] values.
    pub fn from_slice(values: &[f32]) -> Option<Self> {
        let mut vector = JointVector::zeros(values.len())?;
        vector.as_mut_slice().copy_from_slice(values);
        Some(vector)
    }

    #[inline]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    pub fn as_slice(&self) -> &[f32] {
        self.values.get(..self.len()).unwrap_or_default()
    }

    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        let len = self.len();
        self.values.get_mut(..len).unwrap_or_default()
    }

    /// The value of joint `module`, `0.0` past the end.
    #[inline]
    pub fn get(&self, module: usize) -> f32 {
        self.as_slice().get(module).copied().unwrap_or(0.0)
    }

    /// Euclidean distance in joint space (over the common length).
    pub fn distance(&self, other: &JointVector) -> f32 {
        let sum: f32 = self
            .as_slice()
            .iter()
            .zip(other.as_slice())
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        libm::sqrtf(sum)
    }

    /// The point a fraction `t` of the way from `self` to `to`.
    pub fn lerp(&self, to: &JointVector, t: f32) -> JointVector {
        let mut out = *self;
        for (value, target) in out.as_mut_slice().iter_mut().zip(to.as_slice()) {
            *value += (target - *value) * t;
        }
        out
    }

    pub fn is_finite(&self) -> bool {
        self.as_slice().iter().all(|v| v.is_finite())
    }
}
