//! The firmware's problems (`mcu/generated/problems.rs`): the shipped Baxter
//! problems (`configs/baxter-order.toml`, `configs/baxter-axes.toml` and
//! their robot `configs/baxter.toml`) as Rust, one module per problem with
//! the robot, the world, the start, the space, the parameters and the
//! capacities the identifier needs for them.
//!
//! The configs are read by the host's own loader, so the firmware runs
//! exactly what `bodyschema simulate` runs; the values are written with
//! `{:?}`, which prints the shortest decimal that reads back as the same
//! `f32`. The file is generated here rather than by the firmware's build
//! script so that the firmware's build does not compile the host library
//! and its dependencies again: the integration test `mcu_problems` checks
//! that the committed file is what [`generate`] writes, and
//! `BODYSCHEMA_BLESS=1` makes it rewrite the file.

use bodyschema_core::geometry::{Point, Pose, Vector};
use bodyschema_core::identify::{Params, StopRule};
use bodyschema_core::kinematics::{Axis, JointKind, JointReading};
use bodyschema_core::space::ModelSpace;
use bodyschema_core::world::Shape;
use bodyschema_host::config::Problem;
use bodyschema_host::space::AnySpace;
use std::fmt::Write as _;
use std::path::Path;

/// The firmware's problems: its module name and the problem file.
const PROBLEMS: [(&str, &str); 2] = [("order", "baxter-order.toml"), ("axes", "baxter-axes.toml")];

/// The text of `mcu/generated/problems.rs` from the problem files in `configs`.
pub fn generate(configs: &Path) -> Result<String, String> {
    let mut code = String::from(
        "// Generated from configs/ by bodyschema_tests::mcu_problems (checked by the\n\
         // integration test mcu_problems; BODYSCHEMA_BLESS=1 rewrites it): do not edit.\n",
    );
    for (name, file) in PROBLEMS {
        let path = configs.join(file);
        let problem = Problem::load(&path.to_string_lossy()).map_err(|e| e.to_string())?;
        code += &problem_module(name, file, &problem)?;
    }
    Ok(code)
}

fn f(x: f32) -> String {
    format!("{x:?}f32")
}

fn floats(values: &[f32]) -> String {
    values.iter().map(|&v| f(v)).collect::<Vec<_>>().join(", ")
}

fn pose(p: &Pose) -> String {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    format!(
        "pose([{}], [{}])",
        floats(&[t.x, t.y, t.z]),
        floats(&[q.x, q.y, q.z, q.w])
    )
}

fn point(p: &Point) -> String {
    format!("Point::new({})", floats(&[p.x, p.y, p.z]))
}

fn vector(v: &Vector) -> String {
    format!("Vector::new({})", floats(&[v.x, v.y, v.z]))
}

fn axis(a: Axis) -> &'static str {
    match a {
        Axis::X => "Axis::X",
        Axis::Y => "Axis::Y",
        Axis::Z => "Axis::Z",
    }
}

fn problem_module(name: &str, file: &str, problem: &Problem) -> Result<String, String> {
    let setup = &problem.setup;
    let robot = &setup.robot;
    let mut s = String::new();
    writeln!(s, "/// `configs/{file}` and its robot.").ok();
    writeln!(s, "pub mod {name} {{").ok();
    writeln!(s, "    use super::prelude::*;").ok();
    writeln!(s, "    pub const NAME: &str = {name:?};").ok();

    // Capacities: exactly what this problem needs.
    let params = problem
        .params(StopRule::Confident)
        .map_err(|(key, message)| format!("{file}: {key}: {message}"))?;
    let per_family = params.evolution.children_per_parent + 1;
    let children = params.population - params.population / per_family;
    let bank = params.population + children * (params.max_iterations.max(1) as usize - 1);
    let exact: bodyschema_core::capacity::Rank = problem.space.arm_sizes().iter().sum();
    let key = if problem.space.size() <= 1 << 32 {
        "u32"
    } else {
        "u64"
    };
    writeln!(s, "    /// μ + λ of the config.").ok();
    writeln!(
        s,
        "    pub const POPULATION: usize = {};",
        params.population
    )
    .ok();
    writeln!(
        s,
        "    /// Models a paper-strategy run may examine: μ + λ + λ·(max_iterations − 1)."
    )
    .ok();
    writeln!(s, "    pub const BANK: usize = {bank};").ok();
    writeln!(
        s,
        "    /// Candidates of the exact strategy, over all arms."
    )
    .ok();
    writeln!(s, "    pub const EXACT: usize = {exact};").ok();
    writeln!(
        s,
        "    /// The bank's key: ranks of the {} models.",
        problem.space.size()
    )
    .ok();
    writeln!(s, "    pub type Key = {key};").ok();

    // The robot.
    writeln!(s, "    pub fn robot() -> Option<Robot> {{").ok();
    writeln!(s, "        let modules = [").ok();
    for module in robot.modules() {
        let j = &module.joint;
        let kind = match j.kind {
            JointKind::Revolute => "JointKind::Revolute",
            JointKind::Prismatic => "JointKind::Prismatic",
        };
        let capsules: Vec<String> = module
            .link
            .capsules
            .iter()
            .map(|c| {
                format!(
                    "Capsule::new({}, {}, {})",
                    point(&c.a),
                    point(&c.b),
                    f(c.radius)
                )
            })
            .collect();
        writeln!(
            s,
            "            module(Joint {{ kind: {kind}, axis: {}, lower: {}, upper: {}, max_velocity: {}, accuracy: {} }}, {}, &[{}])?,",
            axis(j.axis),
            f(j.lower),
            f(j.upper),
            f(j.max_velocity),
            f(j.accuracy),
            pose(&module.link.to_next),
            capsules.join(", ")
        )
        .ok();
    }
    writeln!(s, "        ];").ok();
    let arms: Vec<String> = robot
        .arms()
        .iter()
        .map(|a| {
            format!(
                "Arm {{ mount: {}, first: {}, len: {} }}",
                pose(&a.mount),
                a.first,
                a.len
            )
        })
        .collect();
    writeln!(s, "        let arms = [{}];", arms.join(", ")).ok();
    let reading = match robot.joint_reading() {
        JointReading::Module => "JointReading::Module",
        JointReading::Position => "JointReading::Position",
    };
    writeln!(
        s,
        "        Some(Robot::new(&modules, &arms, {}).ok()?.with_joint_reading({reading}))",
        robot.neighbour_skip()
    )
    .ok();
    writeln!(s, "    }}").ok();

    // The world.
    let shapes: Vec<String> = setup
        .world
        .obstacles()
        .iter()
        .map(|o| match o.shape() {
            Shape::Sphere(sp) => format!(
                "Shape::Sphere(Sphere::new({}, {}))",
                point(&sp.center),
                f(sp.radius)
            ),
            Shape::Cuboid(c) => format!(
                "Shape::Cuboid(Cuboid::new({}, {}))",
                pose(c.pose()),
                vector(c.half_extents())
            ),
            Shape::HalfSpace(h) => format!(
                "Shape::HalfSpace(HalfSpace::new({}, {})?)",
                vector(h.normal()),
                f(h.offset())
            ),
        })
        .collect();
    writeln!(s, "    pub fn world() -> Option<World> {{").ok();
    writeln!(s, "        World::new(&[{}])", shapes.join(", ")).ok();
    writeln!(s, "    }}").ok();

    // The start, the space, the plant and the parameters.
    writeln!(s, "    pub fn start() -> Option<JointVector> {{").ok();
    writeln!(
        s,
        "        JointVector::from_slice(&[{}])",
        floats(setup.start.as_slice())
    )
    .ok();
    writeln!(s, "    }}").ok();
    let space = match &problem.space {
        AnySpace::Order(order) => format!(
            "OrderSpace::new(robot).ok()?.with_mutation_rate({}).ok()",
            f(order.mutation_rate())
        ),
        AnySpace::Axes(axes) => {
            let known: Vec<String> = (0..robot.module_count())
                .filter(|&p| axes.is_known(p))
                .map(|p| p.to_string())
                .collect();
            format!(
                "AxesSpace::new(robot, &[{}]).ok()?.with_mutation_rate({}).ok()",
                known.join(", "),
                f(axes.mutation_rate())
            )
        }
    };
    let space_type = match &problem.space {
        AnySpace::Order(_) => "OrderSpace",
        AnySpace::Axes(_) => "AxesSpace",
    };
    writeln!(s, "    pub type Space = {space_type};").ok();
    writeln!(s, "    pub fn space(robot: &Robot) -> Option<Space> {{").ok();
    writeln!(s, "        {space}").ok();
    writeln!(s, "    }}").ok();
    writeln!(s, "    /// rad between contact checks of the true robot.").ok();
    writeln!(
        s,
        "    pub const PLANT_INCREMENT: f32 = {};",
        f(problem.simulation.plant_increment)
    )
    .ok();
    writeln!(
        s,
        "    pub const SENSOR: SensorPdf = SensorPdf::{:?};",
        problem.sensor_pdf()
    )
    .ok();
    writeln!(
        s,
        "    /// The config's parameters (its strategy, the confident rule)."
    )
    .ok();
    writeln!(s, "    pub fn params() -> Params {{").ok();
    writeln!(s, "        {}", params_literal(&params)).ok();
    writeln!(s, "    }}").ok();
    writeln!(s, "}}").ok();
    Ok(s)
}

fn params_literal(p: &Params) -> String {
    let e = &p.evolution;
    let sel = &p.selection;
    let x = &p.exact;
    format!(
        "Params {{ population: {}, evolution: EvolutionParams {{ children_per_parent: {}, tournament: {}, seed_probability: {}, max_redraws: {} }}, \
         selection: SelectParams {{ proposals: {}, samples: {}, judges: {}, step_size: {}, sensor: SensorPdf::{:?}, path_checks: {} }}, \
         tests_per_iteration: {}, max_iterations: {}, confirm_tests: {}, stop_rule: StopRule::{:?}, strategy: Strategy::{:?}, \
         exact: ExactParams {{ proposals: {}, sample: {}, flip_probability: {}, confidence: {}, check_spacing: {}, aimed_check_spacing: {}, patience: {}, barren_patience: {}, sampled_above: {}, sample_start: {} }} }}",
        p.population,
        e.children_per_parent,
        e.tournament,
        f(e.seed_probability),
        e.max_redraws,
        sel.proposals,
        sel.samples,
        sel.judges,
        f(sel.step_size),
        sel.sensor,
        sel.path_checks,
        p.tests_per_iteration,
        p.max_iterations,
        p.confirm_tests,
        p.stop_rule,
        p.strategy,
        x.proposals,
        x.sample,
        f(x.flip_probability),
        f(x.confidence),
        f(x.check_spacing),
        f(x.aimed_check_spacing),
        x.patience,
        x.barren_patience,
        x.sampled_above,
        x.sample_start
    )
}
