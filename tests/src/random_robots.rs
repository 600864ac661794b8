//! Seeded random modular robots, to check the identifier on robots that
//! nobody tuned it to. Two families:
//!
//! - [`Family::Straight`]: one to three arms of 3 to 8 modules (at most 6 per
//!   arm with two arms, 5 with three). Every link lies along its joint
//!   frame's z axis and its only twist is a quarter turn about it, so at
//!   q = 0 every arm stands straight up, whatever the order or the axes.
//!   The world is a floor and one to three boxes or balls.
//! - [`Family::Bent`]: one arm of 3 to 10 modules, two of 3 to 7 or three
//!   of 3 to 5. Links are offset sideways (at most 12 cm over a whole arm),
//!   twisted by any angle about their axis, the joint limits are not
//!   symmetric and a prismatic stroke is up to 15 cm. Half the worlds have
//!   a wall beside the arms, and one to three boxes or balls.
//!
//! Every joint is revolute about x, y or z, but for at most one prismatic
//! module per arm. The obstacles are placed out of every mount's way by
//! more than any arm's sideways drift at q = 0, so the start pose is free
//! for the truth (and, in the straight family, for every candidate). This
//! module writes the robot file and its order and axes problems. It does
//! not run them.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Which kind of random robot to draw (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    Straight,
    Bent,
}

impl Family {
    /// The name's prefix: `random` or `bent`.
    fn prefix(self) -> &'static str {
        match self {
            Family::Straight => "random",
            Family::Bent => "bent",
        }
    }

    /// The most modules per arm, with `arms` arms.
    fn most_modules(self, arms: usize) -> usize {
        match (self, arms) {
            (Family::Straight, 1) => 8,
            (Family::Straight, 2) => 6,
            (Family::Bent, 1) => 10,
            (Family::Bent, 2) => 7,
            _ => 5,
        }
    }
}

/// A random robot and its two problems, as config files' text.
#[derive(Debug, Clone)]
pub struct RandomRobot {
    /// `random-SEED` or `bent-SEED`.
    pub name: String,
    pub modules_per_arm: Vec<usize>,
    pub robot: String,
    pub order: String,
    pub axes: String,
}

/// Metres between neighbouring mounts, along x.
const MOUNT_SPACING: f64 = 0.9;
/// The mounts' height above the floor.
const MOUNT_HEIGHT: f64 = 0.25;
/// The least horizontal clearance between an obstacle and a mount, beyond
/// the obstacle's half width (more than any link's radius).
const CLEARANCE: f64 = 0.15;
/// The most a bent arm's links are offset sideways, summed over the arm.
const DRIFT: f64 = 0.12;

struct Draw(Xoshiro256PlusPlus);

impl Draw {
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    /// Uniform in `lo..=hi`.
    fn between(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.0.next_u64() % (hi - lo + 1) as u64) as usize
    }

    fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }

    /// One of `items`, uniformly.
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        let index = self.between(0, items.len() - 1);
        *items.get(index).expect("an index below the length")
    }
}

/// The robot of `family` and `seed`; the same pair gives the same robot.
pub fn random_robot(family: Family, seed: u64) -> RandomRobot {
    let mut draw = Draw(Xoshiro256PlusPlus::seed_from_u64(seed));
    let name = format!("{}-{seed}", family.prefix());
    let arms = draw.pick(&[1, 1, 2, 2, 3]);
    let most = family.most_modules(arms);
    let modules_per_arm: Vec<usize> = (0..arms).map(|_| draw.between(3, most)).collect();
    let total: usize = modules_per_arm.iter().sum();
    let mut robot = format!(
        "# {name}: a random robot (bodyschema-tests, random_robots.rs)\n\
         neighbour_skip = 2\nstart = [{}]\n\n[defaults]\naccuracy = 0.0017\n\n",
        vec!["0.0"; total].join(", ")
    );
    let mounts: Vec<f64> = (0..arms)
        .map(|a| (a as f64 - (arms - 1) as f64 / 2.0) * MOUNT_SPACING)
        .collect();
    for (a, (&modules, &x)) in modules_per_arm.iter().zip(&mounts).enumerate() {
        let yaw = draw.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let _ = writeln!(
            robot,
            "[[arm]]\nname = \"arm{a}\"\n\
             mount = {{ xyz = [{x:.3}, 0.0, {MOUNT_HEIGHT}], rpy = [0.0, 0.0, {yaw:.4}] }}\n"
        );
        let mut prismatic_left = draw.chance(0.5);
        let mut drift_left = DRIFT;
        for m in 0..modules {
            let module = match family {
                Family::Straight => straight_module(&mut draw, m, &mut prismatic_left),
                Family::Bent => bent_module(&mut draw, m, &mut prismatic_left, &mut drift_left),
            };
            let _ = writeln!(robot, "[[arm.module]]\nname = \"a{a}m{m}\"\n{module}");
        }
    }
    robot += "[[obstacle]]\nname = \"floor\"\n\
              half_space = { normal = [0.0, 0.0, 1.0], offset = 0.0 }\n\n";
    let clearance = match family {
        Family::Straight => CLEARANCE,
        Family::Bent => {
            if draw.chance(0.5) {
                // A wall along the row of mounts, on one side of it.
                let distance = draw.uniform(0.35, 0.7);
                let side = if draw.chance(0.5) { 1.0 } else { -1.0 };
                let _ = writeln!(
                    robot,
                    "[[obstacle]]\nname = \"wall\"\n\
                     half_space = {{ normal = [0.0, {:.1}, 0.0], offset = {:.3} }}\n",
                    -side, -distance
                );
            }
            CLEARANCE + DRIFT
        }
    };
    let wanted = draw.between(1, 3);
    let mut placed = 0;
    while placed < wanted {
        let ball = draw.chance(0.5);
        let angle = draw.uniform(0.0, 2.0 * std::f64::consts::PI);
        let distance = draw.uniform(0.45, 0.8);
        let spread = draw.uniform(-0.4, 0.4) * (arms - 1) as f64;
        let (cx, cy) = (distance * angle.cos() + spread, distance * angle.sin());
        let half = if ball {
            draw.uniform(0.08, 0.2)
        } else {
            draw.uniform(0.1, 0.3)
        };
        let height = draw.uniform(0.3, 0.9);
        let in_the_way = mounts
            .iter()
            .any(|&x| (cx - x).abs().max(cy.abs()) < half + clearance);
        if in_the_way {
            continue;
        }
        let shape = if ball {
            format!("sphere = {{ center = [{cx:.3}, {cy:.3}, {height:.3}], radius = {half:.3} }}")
        } else {
            format!(
                "box = {{ min = [{:.3}, {:.3}, 0.0], max = [{:.3}, {:.3}, {height:.3}] }}",
                cx - half,
                cy - half,
                cx + half,
                cy + half
            )
        };
        let _ = writeln!(
            robot,
            "[[obstacle]]\nname = \"obstacle{placed}\"\n{shape}\n"
        );
        placed += 1;
    }
    let known: Vec<String> = modules_per_arm
        .iter()
        .scan(0, |first, &n| {
            let this = *first;
            *first += n;
            Some(this.to_string())
        })
        .collect();
    let problem = |space: &str, models: u64, extra: &str| {
        // As large as the configs' 90, a multiple of 1 + children per
        // parent, and no more than the models of the space.
        let population = (models.min(90) / 6 * 6).max(6);
        format!(
            "robot = \"{name}.toml\"\n\n[problem]\nspace = \"{space}\"\n{extra}\n\
             [algorithm]\npopulation = {population}\nchildren_per_parent = 5\n\
             tests_per_iteration = 30\nmax_iterations = 50\nalpha = 5\nbeta = 5\n\
             step_size = 1.5\nsensor_pdf = \"uniform\"\npath_checks = 4\n\
             seed_probability = 0.01\nmax_redraws = 1000\n\n\
             [simulation]\ntrials = 10\nseed = 1\nplant_increment = 0.01\n"
        )
    };
    RandomRobot {
        order: problem("order", orders(&modules_per_arm), ""),
        axes: problem(
            "axes",
            axes(&modules_per_arm),
            &format!("known_axes = [{}]\n", known.join(", ")),
        ),
        name,
        modules_per_arm,
        robot,
    }
}

/// One module of a straight arm: its joint, its link along z and, a third
/// of the time, a quarter twist about it.
fn straight_module(draw: &mut Draw, m: usize, prismatic_left: &mut bool) -> String {
    // Long enough that links two apart, straight up, do not touch.
    let length = draw.uniform(0.12, 0.30);
    let radius = draw.uniform(0.03, 0.055);
    let twist = if draw.chance(1.0 / 3.0) {
        std::f64::consts::FRAC_PI_2
    } else {
        0.0
    };
    let axis = draw.pick(&["x", "y", "z"]);
    let joint = if *prismatic_left && m > 0 && draw.chance(0.3) {
        *prismatic_left = false;
        prismatic_joint(axis, 0.12)
    } else {
        let limit = draw.uniform(1.8, 2.9);
        let velocity = draw.uniform(1.5, 3.0);
        revolute_joint(axis, -limit, limit, velocity)
    };
    module_text(&joint, [0.0, 0.0, length], twist, radius)
}

/// One module of a bent arm: like a straight one, but its link may be
/// offset sideways (out of `drift_left`), its twist is any angle, its
/// limits are not symmetric and a prismatic stroke is 6 to 15 cm.
fn bent_module(
    draw: &mut Draw,
    m: usize,
    prismatic_left: &mut bool,
    drift_left: &mut f64,
) -> String {
    let length = draw.uniform(0.12, 0.30);
    let radius = draw.uniform(0.025, 0.055);
    let (mut dx, mut dy) = (0.0, 0.0);
    if draw.chance(0.4) {
        let offset = draw.uniform(0.0, 0.05).min(*drift_left);
        let angle = draw.uniform(0.0, 2.0 * std::f64::consts::PI);
        (dx, dy) = (offset * angle.cos(), offset * angle.sin());
        *drift_left -= offset;
    }
    let twist = if draw.chance(0.5) {
        draw.uniform(-std::f64::consts::PI, std::f64::consts::PI)
    } else {
        0.0
    };
    let axis = draw.pick(&["x", "y", "z"]);
    let joint = if *prismatic_left && m > 0 && draw.chance(0.3) {
        *prismatic_left = false;
        prismatic_joint(axis, draw.uniform(0.06, 0.15))
    } else {
        let lower = -draw.uniform(1.2, 2.9);
        let upper = draw.uniform(1.2, 2.9);
        let velocity = draw.uniform(1.0, 3.0);
        revolute_joint(axis, lower, upper, velocity)
    };
    module_text(&joint, [dx, dy, length], twist, radius)
}

/// A prismatic joint along `axis`, from 0 to `stroke` metres.
fn prismatic_joint(axis: &str, stroke: f64) -> String {
    format!(
        "{{ kind = \"prismatic\", axis = \"{axis}\", lower = 0.0, upper = {stroke:.3}, \
         velocity = 0.2, accuracy = 0.0005 }}"
    )
}

/// A revolute joint about `axis`.
fn revolute_joint(axis: &str, lower: f64, upper: f64, velocity: f64) -> String {
    format!(
        "{{ kind = \"revolute\", axis = \"{axis}\", lower = {lower:.3}, upper = {upper:.3}, \
         velocity = {velocity:.2} }}"
    )
}

/// A module's `joint`, `next` and capsule lines: the link is one capsule
/// from the joint to the next module's frame.
fn module_text(joint: &str, [x, y, z]: [f64; 3], twist: f64, radius: f64) -> String {
    format!(
        "joint = {joint}\n\
         next = {{ xyz = [{x:.3}, {y:.3}, {z:.3}], rpy = [0.0, 0.0, {twist:.6}] }}\n\
         capsules = [{{ a = [0.0, 0.0, 0.0], b = [{x:.3}, {y:.3}, {z:.3}], radius = {radius:.3} }}]\n"
    )
}

/// M of the order problem: the orders of each arm's modules.
fn orders(modules_per_arm: &[usize]) -> u64 {
    modules_per_arm
        .iter()
        .map(|&n| (1..=n as u64).product::<u64>())
        .product()
}

/// M of the axes problem: three axes for each module but each arm's first.
fn axes(modules_per_arm: &[usize]) -> u64 {
    let unknown: usize = modules_per_arm.iter().map(|n| n.saturating_sub(1)).sum();
    3u64.pow(unknown as u32)
}

impl RandomRobot {
    /// M of the order problem.
    pub fn order_models(&self) -> u64 {
        orders(&self.modules_per_arm)
    }

    /// M of the axes problem.
    pub fn axes_models(&self) -> u64 {
        axes(&self.modules_per_arm)
    }

    /// Writes the robot and its problems into `dir`; the order and the
    /// axes problem's paths.
    pub fn write(&self, dir: &Path) -> std::io::Result<(PathBuf, PathBuf)> {
        std::fs::write(dir.join(format!("{}.toml", self.name)), &self.robot)?;
        let order = dir.join(format!("{}-order.toml", self.name));
        let axes = dir.join(format!("{}-axes.toml", self.name));
        std::fs::write(&order, &self.order)?;
        std::fs::write(&axes, &self.axes)?;
        Ok((order, axes))
    }
}
