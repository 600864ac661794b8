//! The bound of eq. 5: `|ΔX| <= |Δq| · σ_max`, with σ_max the largest
//! singular value of the tool-position Jacobian.

use super::{JointKind, JointMotions, JointVector, Model, PosedRobot, Robot, pose_robot};
use nalgebra::{Matrix3, Vector3};

/// The largest singular value of the position Jacobian of each arm's tool,
/// the maximum over arms, for `model` at `q`.
pub fn tip_sigma_max(robot: &Robot, model: &Model, q: &JointVector) -> f32 {
    let mut posed = PosedRobot::default();
    pose_robot(robot, model, &JointMotions::new(robot, q), &mut posed);
    let mut frames = posed.joint_frames.iter().zip(model.slots()).enumerate();
    let mut sigma: f32 = 0.0;
    for (arm, tip) in robot.arms().iter().zip(&posed.tips) {
        // J Jᵀ = Σ_columns c cᵀ (3×3), so no n-column matrix is needed.
        let mut jjt = Matrix3::<f32>::zeros();
        for (position, ((frame, axis), slot)) in frames.by_ref().take(usize::from(arm.len)) {
            let kind = robot
                .module(robot.joint_index(position, slot))
                .map(|m| m.joint.kind);
            let column: Vector3<f32> = match kind {
                Some(JointKind::Prismatic) => *axis,
                _ => axis.cross(&(tip.translation.vector - frame.translation.vector)),
            };
            jjt += column * column.transpose();
        }
        let largest = jjt
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(0.0f32, f32::max);
        sigma = sigma.max(libm::sqrtf(largest.max(0.0)));
    }
    sigma
}

/// Eq. 5: the largest tool displacement the encoder accuracies allow at `q`,
/// to first order.
pub fn pose_error_bound(robot: &Robot, model: &Model, q: &JointVector) -> f32 {
    let accuracy: f32 = robot
        .modules()
        .iter()
        .map(|m| m.joint.accuracy * m.joint.accuracy)
        .sum();
    libm::sqrtf(accuracy) * tip_sigma_max(robot, model, q)
}
