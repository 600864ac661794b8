// Generated from configs/ by bodyschema_tests::mcu_problems (checked by the
// integration test mcu_problems; BODYSCHEMA_BLESS=1 rewrites it): do not edit.
/// `configs/baxter-order.toml` and its robot.
pub mod order {
    use super::prelude::*;
    pub const NAME: &str = "order";
    /// μ + λ of the config.
    pub const POPULATION: usize = 90;
    /// Models a paper-strategy run may examine: μ + λ + λ·(max_iterations − 1).
    pub const BANK: usize = 3765;
    /// Candidates of the exact strategy, over all arms.
    pub const EXACT: usize = 10080;
    /// The bank's key: ranks of the 25401600 models.
    pub type Key = u32;
    pub fn robot() -> Option<Robot> {
        let modules = [
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.70168f32, upper: 1.70168f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.27035f32], [-0.70710665f32, 0.0f32, 0.0f32, 0.7071069f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.096f32), Point::new(0.0f32, 0.0f32, 0.262f32), 0.098f32), Capsule::new(Point::new(0.05f32, -0.126f32, 0.127f32), Point::new(0.05f32, 0.126f32, 0.127f32), 0.02f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -2.147f32, upper: 1.047f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.102f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.094f32), Point::new(0.0f32, 0.0f32, 0.094f32), 0.114f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.05418f32, upper: 3.05418f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.26242f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.053f32), Point::new(0.0f32, 0.0f32, 0.259f32), 0.096f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -0.05f32, upper: 2.618f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.10359f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.066f32), Point::new(0.0f32, 0.0f32, 0.066f32), 0.072f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.01f32, 0.0f32, 0.2707f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.003f32), Point::new(0.0f32, 0.0f32, 0.147f32), 0.086f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.570796f32, upper: 2.094f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.115975f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.054f32), Point::new(0.0f32, 0.0f32, 0.051f32), 0.063f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.0f32, 0.0f32, 0.27125f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.037f32), Point::new(0.0f32, 0.0f32, 0.086f32), 0.076f32), Capsule::new(Point::new(0.0f32, 0.0f32, 0.13355f32), Point::new(0.0f32, 0.0f32, 0.23555f32), 0.055f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.70168f32, upper: 1.70168f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.27035f32], [-0.70710665f32, 0.0f32, 0.0f32, 0.7071069f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.096f32), Point::new(0.0f32, 0.0f32, 0.262f32), 0.098f32), Capsule::new(Point::new(0.05f32, -0.126f32, 0.127f32), Point::new(0.05f32, 0.126f32, 0.127f32), 0.02f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -2.147f32, upper: 1.047f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.102f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.094f32), Point::new(0.0f32, 0.0f32, 0.094f32), 0.114f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.05418f32, upper: 3.05418f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.26242f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.053f32), Point::new(0.0f32, 0.0f32, 0.259f32), 0.096f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -0.05f32, upper: 2.618f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.10359f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.066f32), Point::new(0.0f32, 0.0f32, 0.066f32), 0.072f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.01f32, 0.0f32, 0.2707f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.003f32), Point::new(0.0f32, 0.0f32, 0.147f32), 0.086f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.570796f32, upper: 2.094f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.115975f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.054f32), Point::new(0.0f32, 0.0f32, 0.051f32), 0.063f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.0f32, 0.0f32, 0.27125f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.037f32), Point::new(0.0f32, 0.0f32, 0.086f32), 0.076f32), Capsule::new(Point::new(0.0f32, 0.0f32, 0.13355f32), Point::new(0.0f32, 0.0f32, 0.23555f32), 0.055f32)])?,
        ];
        let arms = [Arm { mount: pose([0.064027f32, 0.259027f32, 0.129626f32], [0.0f32, 0.0f32, 0.38268337f32, 0.92387956f32]), first: 0, len: 7 }, Arm { mount: pose([0.064027f32, -0.259027f32, 0.129626f32], [0.0f32, 0.0f32, -0.38268337f32, 0.92387956f32]), first: 7, len: 7 }];
        Some(Robot::new(&modules, &arms, 2).ok()?.with_joint_reading(JointReading::Module))
    }
    pub fn world() -> Option<World> {
        World::new(&[Shape::Cuboid(Cuboid::new(pose([-0.047499996f32, 0.0f32, 0.26925f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.1705f32, 0.1f32, 0.33075002f32))), Shape::Sphere(Sphere::new(Point::new(0.04f32, 0.0f32, 0.75f32), 0.22f32)), Shape::Cuboid(Cuboid::new(pose([0.0f32, 0.0f32, -0.35575f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.162f32, 0.162f32, 0.29424998f32))), Shape::Cuboid(Cuboid::new(pose([-0.04249999f32, 0.0f32, -0.787f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.45949998f32, 0.416f32, 0.13700002f32))), Shape::HalfSpace(HalfSpace::new(Vector::new(0.0f32, 0.0f32, 1.0f32), -0.924f32)?), Shape::Cuboid(Cuboid::new(pose([1.0f32, 0.0f32, -0.5395f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.45000002f32, 0.8f32, 0.38450003f32))), Shape::HalfSpace(HalfSpace::new(Vector::new(0.0f32, 1.0f32, 0.0f32), -1.1f32)?)])
    }
    pub fn start() -> Option<JointVector> {
        JointVector::from_slice(&[0.0f32, -0.55f32, 0.0f32, 0.75f32, 0.0f32, 1.26f32, 0.0f32, 0.0f32, -0.55f32, 0.0f32, 0.75f32, 0.0f32, 1.26f32, 0.0f32])
    }
    pub type Space = OrderSpace;
    pub fn space(robot: &Robot) -> Option<Space> {
        OrderSpace::new(robot).ok()?.with_mutation_rate(0.071428575f32).ok()
    }
    /// rad between contact checks of the true robot.
    pub const PLANT_INCREMENT: f32 = 0.01f32;
    pub const SENSOR: SensorPdf = SensorPdf::Uniform;
    /// The config's parameters (its strategy, the confident rule).
    pub fn params() -> Params {
        Params { population: 90, evolution: EvolutionParams { children_per_parent: 5, tournament: 90, seed_probability: 0.01f32, max_redraws: 1000 }, selection: SelectParams { proposals: 5, samples: 5, judges: 30, step_size: 2.0f32, sensor: SensorPdf::Uniform, path_checks: 4 }, tests_per_iteration: 30, max_iterations: 50, confirm_tests: 90, stop_rule: StopRule::Confident, strategy: Strategy::Exact, exact: ExactParams { proposals: 16, sample: 128, flip_probability: 0.02f32, confidence: 0.999f32, check_spacing: 0.05f32, aimed_check_spacing: 0.00625f32, patience: 250, barren_patience: 25, sampled_above: 362880, sample_start: 32768 } }
    }
}
/// `configs/baxter-axes.toml` and its robot.
pub mod axes {
    use super::prelude::*;
    pub const NAME: &str = "axes";
    /// μ + λ of the config.
    pub const POPULATION: usize = 60;
    /// Models a paper-strategy run may examine: μ + λ + λ·(max_iterations − 1).
    pub const BANK: usize = 2510;
    /// Candidates of the exact strategy, over all arms.
    pub const EXACT: usize = 2916;
    /// The bank's key: ranks of the 1594323 models.
    pub type Key = u32;
    pub fn robot() -> Option<Robot> {
        let modules = [
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.70168f32, upper: 1.70168f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.27035f32], [-0.70710665f32, 0.0f32, 0.0f32, 0.7071069f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.096f32), Point::new(0.0f32, 0.0f32, 0.262f32), 0.098f32), Capsule::new(Point::new(0.05f32, -0.126f32, 0.127f32), Point::new(0.05f32, 0.126f32, 0.127f32), 0.02f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -2.147f32, upper: 1.047f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.102f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.094f32), Point::new(0.0f32, 0.0f32, 0.094f32), 0.114f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.05418f32, upper: 3.05418f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.26242f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.053f32), Point::new(0.0f32, 0.0f32, 0.259f32), 0.096f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -0.05f32, upper: 2.618f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.10359f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.066f32), Point::new(0.0f32, 0.0f32, 0.066f32), 0.072f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.01f32, 0.0f32, 0.2707f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.003f32), Point::new(0.0f32, 0.0f32, 0.147f32), 0.086f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.570796f32, upper: 2.094f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.115975f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.054f32), Point::new(0.0f32, 0.0f32, 0.051f32), 0.063f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.0f32, 0.0f32, 0.27125f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.037f32), Point::new(0.0f32, 0.0f32, 0.086f32), 0.076f32), Capsule::new(Point::new(0.0f32, 0.0f32, 0.13355f32), Point::new(0.0f32, 0.0f32, 0.23555f32), 0.055f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.70168f32, upper: 1.70168f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.27035f32], [-0.70710665f32, 0.0f32, 0.0f32, 0.7071069f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.096f32), Point::new(0.0f32, 0.0f32, 0.262f32), 0.098f32), Capsule::new(Point::new(0.05f32, -0.126f32, 0.127f32), Point::new(0.05f32, 0.126f32, 0.127f32), 0.02f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -2.147f32, upper: 1.047f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.102f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.094f32), Point::new(0.0f32, 0.0f32, 0.094f32), 0.114f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.05418f32, upper: 3.05418f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.069f32, 0.0f32, 0.26242f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, 0.053f32), Point::new(0.0f32, 0.0f32, 0.259f32), 0.096f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -0.05f32, upper: 2.618f32, max_velocity: 1.5f32, accuracy: 0.0087f32 }, pose([0.10359f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.066f32), Point::new(0.0f32, 0.0f32, 0.066f32), 0.072f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.01f32, 0.0f32, 0.2707f32], [-0.49999997f32, -0.49999997f32, -0.49999982f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.003f32), Point::new(0.0f32, 0.0f32, 0.147f32), 0.086f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -1.570796f32, upper: 2.094f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.115975f32, 0.0f32, 0.0f32], [0.49999997f32, 0.49999982f32, 0.49999997f32, 0.5000002f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.054f32), Point::new(0.0f32, 0.0f32, 0.051f32), 0.063f32)])?,
            module(Joint { kind: JointKind::Revolute, axis: Axis::Z, lower: -3.059f32, upper: 3.059f32, max_velocity: 4.0f32, accuracy: 0.0087f32 }, pose([0.0f32, 0.0f32, 0.27125f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), &[Capsule::new(Point::new(0.0f32, 0.0f32, -0.037f32), Point::new(0.0f32, 0.0f32, 0.086f32), 0.076f32), Capsule::new(Point::new(0.0f32, 0.0f32, 0.13355f32), Point::new(0.0f32, 0.0f32, 0.23555f32), 0.055f32)])?,
        ];
        let arms = [Arm { mount: pose([0.064027f32, 0.259027f32, 0.129626f32], [0.0f32, 0.0f32, 0.38268337f32, 0.92387956f32]), first: 0, len: 7 }, Arm { mount: pose([0.064027f32, -0.259027f32, 0.129626f32], [0.0f32, 0.0f32, -0.38268337f32, 0.92387956f32]), first: 7, len: 7 }];
        Some(Robot::new(&modules, &arms, 2).ok()?.with_joint_reading(JointReading::Module))
    }
    pub fn world() -> Option<World> {
        World::new(&[Shape::Cuboid(Cuboid::new(pose([-0.047499996f32, 0.0f32, 0.26925f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.1705f32, 0.1f32, 0.33075002f32))), Shape::Sphere(Sphere::new(Point::new(0.04f32, 0.0f32, 0.75f32), 0.22f32)), Shape::Cuboid(Cuboid::new(pose([0.0f32, 0.0f32, -0.35575f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.162f32, 0.162f32, 0.29424998f32))), Shape::Cuboid(Cuboid::new(pose([-0.04249999f32, 0.0f32, -0.787f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.45949998f32, 0.416f32, 0.13700002f32))), Shape::HalfSpace(HalfSpace::new(Vector::new(0.0f32, 0.0f32, 1.0f32), -0.924f32)?), Shape::Cuboid(Cuboid::new(pose([1.0f32, 0.0f32, -0.5395f32], [0.0f32, 0.0f32, 0.0f32, 1.0f32]), Vector::new(0.45000002f32, 0.8f32, 0.38450003f32))), Shape::HalfSpace(HalfSpace::new(Vector::new(0.0f32, 1.0f32, 0.0f32), -1.1f32)?)])
    }
    pub fn start() -> Option<JointVector> {
        JointVector::from_slice(&[0.0f32, -0.55f32, 0.0f32, 0.75f32, 0.0f32, 1.26f32, 0.0f32, 0.0f32, -0.55f32, 0.0f32, 0.75f32, 0.0f32, 1.26f32, 0.0f32])
    }
    pub type Space = AxesSpace;
    pub fn space(robot: &Robot) -> Option<Space> {
        AxesSpace::new(robot, &[0]).ok()?.with_mutation_rate(0.07692308f32).ok()
    }
    /// rad between contact checks of the true robot.
    pub const PLANT_INCREMENT: f32 = 0.01f32;
    pub const SENSOR: SensorPdf = SensorPdf::Uniform;
    /// The config's parameters (its strategy, the confident rule).
    pub fn params() -> Params {
        Params { population: 60, evolution: EvolutionParams { children_per_parent: 5, tournament: 60, seed_probability: 0.01f32, max_redraws: 1000 }, selection: SelectParams { proposals: 5, samples: 5, judges: 20, step_size: 2.0f32, sensor: SensorPdf::Uniform, path_checks: 4 }, tests_per_iteration: 10, max_iterations: 50, confirm_tests: 30, stop_rule: StopRule::Confident, strategy: Strategy::Exact, exact: ExactParams { proposals: 16, sample: 128, flip_probability: 0.02f32, confidence: 0.999f32, check_spacing: 0.05f32, aimed_check_spacing: 0.00625f32, patience: 250, barren_patience: 25, sampled_above: 362880, sample_start: 32768 } }
    }
}
