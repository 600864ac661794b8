//! The joint sensor: where a joint may really be when its encoder reads a
//! commanded position. Algorithm 1 samples it to predict a motion's
//! outcome, and the simulated robot ([`crate::plant`]) draws its true
//! positions from it; neither depends on the other.

use crate::random::{uniform, unit};
use rand_core::Rng;

/// The joint-sensor PDF about a commanded position: where the joint may
/// really be when its encoder reads the command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorPdf {
    /// Uniform in `±Δq`.
    Uniform,
    /// Normal with σ = Δq/2, truncated at `±Δq`.
    Gaussian,
}

impl SensorPdf {
    /// One error for a joint of accuracy `accuracy`.
    pub fn sample(self, accuracy: f32, rng: &mut dyn Rng) -> f32 {
        match self {
            SensorPdf::Uniform => uniform(rng, -accuracy, accuracy),
            SensorPdf::Gaussian => {
                // Box–Muller, redrawn beyond 2σ (bounded: 2σ holds 95 %).
                for _ in 0..32 {
                    let (u, v) = (unit(rng).max(f32::MIN_POSITIVE), unit(rng));
                    let z =
                        libm::sqrtf(-2.0 * libm::logf(u)) * libm::cosf(core::f32::consts::TAU * v);
                    if libm::fabsf(z) <= 2.0 {
                        return z * accuracy * 0.5;
                    }
                }
                0.0
            }
        }
    }
}
