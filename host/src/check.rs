//! What a robot and problem allow before anything moves: whether the start
//! pose is free (and what touches if not), how far each arm reaches, how
//! often random motions make contact, and which candidate models no motion
//! tells apart.
//!
//! Everything here poses models with the core's forward kinematics and
//! checks them with the core's collision test ([`first_contact`]); it
//! samples motions, so "never told apart" means "by none of the motions
//! tried". It moves no robot and runs no identifier.

use crate::config::{Problem, RobotSetup, SpaceName, StrategyName};
use crate::identifier::EXACT_CAPACITY;
use bodyschema_core::capacity::Rank;
use bodyschema_core::collision::{Contact, first_contact};
use bodyschema_core::kinematics::{
    Axis, JointMotions, JointVector, Model, Module, PosedRobot, Robot, pose_robot,
};
use bodyschema_core::random::within_limits;
use bodyschema_core::space::ModelSpace;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Largest joint change between two checked points of a surveyed motion.
const SPACING: f32 = 0.05;

/// What `first_contact` found, in the config's names: `module `left_e1`
/// (arm left) touches obstacle `table``.
pub fn describe_contact(setup: &RobotSetup, model: &Model, contact: &Contact) -> String {
    let link = |(arm, position): (u8, u8)| {
        let arm = usize::from(arm);
        let module = setup
            .robot
            .arms()
            .get(arm)
            .and_then(|a| model.slot(a.positions().start + usize::from(position)))
            .and_then(|slot| setup.module_names.get(usize::from(slot.module)));
        format!(
            "module `{}` (arm {})",
            module.map_or("?", String::as_str),
            setup.arm_names.get(arm).map_or("?", String::as_str)
        )
    };
    match *contact {
        Contact::World {
            arm,
            position,
            obstacle,
        } => format!(
            "{} touches obstacle `{}`",
            link((arm, position)),
            setup
                .obstacle_names
                .get(obstacle)
                .map_or("?", String::as_str)
        ),
        Contact::Links { a, b } => format!("{} touches {}", link(a), link(b)),
    }
}

/// The first contact of `model` at `q`, if it touches anything.
pub fn contact_at(setup: &RobotSetup, model: &Model, q: &JointVector) -> Option<Contact> {
    let robot = &setup.robot;
    let mut posed = PosedRobot::default();
    pose_robot(robot, model, &JointMotions::new(robot, q), &mut posed);
    first_contact(robot, &setup.world, &posed)
}

/// What the robot's description alone shows some candidates can never be
/// told apart by: modules without collision capsules, axes that move
/// nothing with capsules (axes), identical modules of one arm, modules
/// that commute when next to each other (order); a space too large for
/// the exact strategy, which then hands over to the paper's, and an arm it
/// samples. One
/// sentence per finding; empty when there is none.
pub fn structural_warnings(problem: &Problem) -> Vec<String> {
    let setup = &problem.setup;
    let robot = &setup.robot;
    let name = |m: usize| setup.module_names.get(m).map_or("?", String::as_str);
    let mut out = Vec::new();
    let candidates =
        (problem.space.arm_sizes().iter()).fold(0 as Rank, |sum, &size| sum.saturating_add(size));
    let exact = problem.algorithm.strategy == StrategyName::Exact;
    if exact && candidates > EXACT_CAPACITY as Rank {
        out.push(format!(
            "the exact strategy keeps a score of at most {EXACT_CAPACITY} candidates over all \
             arms and this space has {candidates}: the paper's strategy runs instead"
        ));
    } else if exact {
        let (above, start) = (problem.exact.sampled_above, problem.exact.sample_start);
        for (a, &size) in problem.space.arm_sizes().iter().enumerate() {
            if size > above as Rank {
                out.push(format!(
                    "arm `{}` has {size} candidates, more than exact.sampled_above = {above}: \
                     the exact strategy samples it ({start} scored from the first test, then \
                     the neighbours of the likely ones), and its confident rule holds among \
                     those scored",
                    setup.arm_names.get(a).map_or("?", String::as_str)
                ));
            }
        }
    }
    for (m, module) in robot.modules().iter().enumerate() {
        if module.link.capsules.is_empty() {
            out.push(format!(
                "module `{}` has no collision capsules: it never touches anything",
                name(m)
            ));
        }
    }
    for arm in robot.arms() {
        let positions = arm.positions();
        match problem.space_name {
            SpaceName::Axes => {
                // Nominal order: module i at position i, as the axes space keeps it.
                for m in positions.clone() {
                    let moves_nothing = robot
                        .modules()
                        .get(m..positions.end)
                        .unwrap_or_default()
                        .iter()
                        .all(|module| module.link.capsules.is_empty());
                    if moves_nothing && axis_unknown(problem, m) {
                        out.push(format!(
                            "the axis of module `{}` moves no capsule: candidates that differ \
                             only in it can never be told apart",
                            name(m)
                        ));
                    }
                }
            }
            SpaceName::Order => {
                for a in positions.clone() {
                    for b in a + 1..positions.end {
                        if robot.module(a) == robot.module(b) {
                            out.push(format!(
                                "modules `{}` and `{}` are identical: candidates that swap them \
                                 can never be told apart",
                                name(a),
                                name(b)
                            ));
                        }
                    }
                }
                let axial: Vec<&str> = positions
                    .clone()
                    .filter(|&m| robot.module(m).is_some_and(Module::is_axial))
                    .map(name)
                    .collect();
                if axial.len() >= 2 {
                    out.push(format!(
                        "modules `{}` each turn or slide about their own link axis and pass it on: \
                         orders that put two of them next to each other move the rest of the arm \
                         alike and differ only in where those two links sit, which few motions \
                         can tell apart",
                        axial.join("`, `")
                    ));
                }
            }
        }
    }
    out
}

/// Whether the space has candidates with another axis at position `m`.
fn axis_unknown(problem: &Problem, m: usize) -> bool {
    let nominal = Model::nominal(&problem.setup.robot);
    Axis::ALL.iter().any(|&axis| {
        let mut other = nominal;
        match other.slots_mut().get_mut(m) {
            Some(slot) if slot.axis != axis => slot.axis = axis,
            _ => return false,
        }
        problem.space.rank(&other).is_some()
    })
}

/// The start pose of the robot as described, and of random candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct StartCheck {
    /// What the robot as described touches at the start, if anything.
    pub described: Option<String>,
    /// Random candidates drawn, and how many of them are free at the start.
    pub drawn: usize,
    pub free: usize,
    /// What the first candidate in collision touches.
    pub example: Option<String>,
}

/// How often random motions of one arm touch something.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSurvey {
    pub arm: String,
    /// An upper bound on how far a link point lies from the mount (m).
    pub reach: f32,
    pub motions: usize,
    pub contacts: usize,
    /// What was touched, by name (`table`, `self`), most often first.
    pub touched: Vec<(String, usize)>,
}

/// Candidates that differ in one element and that no motion tried told
/// apart, for every model sampled.
#[derive(Debug, Clone, PartialEq)]
pub struct Indistinct {
    /// `axis of module `w2``, `order of modules `s0` and `s1``.
    pub change: String,
}

/// The whole report of `bodyschema check`.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    pub start: StartCheck,
    pub arms: Vec<ArmSurvey>,
    /// Modules whose links touched nothing in any motion tried.
    pub untouched: Vec<String>,
    pub indistinct: Vec<Indistinct>,
    /// Models sampled for the motions and the one-change comparisons.
    pub models: usize,
}

/// Checks `problem` with `motions` random motions per arm of each of
/// `models` random candidates free at the start, seeded by `seed`.
pub fn check(problem: &Problem, models: usize, motions: usize, seed: u64) -> CheckReport {
    let setup = &problem.setup;
    let robot = &setup.robot;
    let space = &problem.space;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);

    let described = contact_at(setup, &Model::nominal(robot), &setup.start)
        .map(|c| describe_contact(setup, &Model::nominal(robot), &c));
    let (drawn, mut free, mut example) = (1000usize, 0usize, None);
    let mut sampled = Vec::new();
    for _ in 0..drawn {
        let model = space.random(&mut rng);
        match contact_at(setup, &model, &setup.start) {
            None => {
                free += 1;
                if sampled.len() < models {
                    sampled.push(model);
                }
            }
            Some(contact) => {
                if example.is_none() {
                    example = Some(describe_contact(setup, &model, &contact));
                }
            }
        }
    }
    let start = StartCheck {
        described,
        drawn,
        free,
        example,
    };

    // The same motions for every model: each moves one arm from the start
    // to a uniform point within its joints' limits.
    let mut targets = Vec::new();
    for arm in robot.arms() {
        for _ in 0..motions {
            let mut target = setup.start;
            within_limits(&mut rng, robot, arm.positions(), &mut target);
            targets.push(target);
        }
    }

    let mut arms: Vec<ArmSurvey> = setup
        .arm_names
        .iter()
        .enumerate()
        .map(|(a, name)| ArmSurvey {
            arm: name.clone(),
            reach: robot.arm_reach(a),
            motions: 0,
            contacts: 0,
            touched: Vec::new(),
        })
        .collect();
    let mut touched_modules = vec![false; robot.module_count()];
    let mut distinguished: Vec<(String, bool)> = Vec::new();
    for model in &sampled {
        let verdicts: Vec<Option<Contact>> = targets
            .iter()
            .map(|t| first_contact_on_path(setup, model, &setup.start, t))
            .collect();
        for (i, verdict) in verdicts.iter().enumerate() {
            let arm = i / motions.max(1);
            let Some(survey) = arms.get_mut(arm) else {
                continue;
            };
            survey.motions += 1;
            let Some(contact) = verdict else {
                continue;
            };
            survey.contacts += 1;
            let what = match contact {
                Contact::World { obstacle, .. } => setup
                    .obstacle_names
                    .get(*obstacle)
                    .cloned()
                    .unwrap_or_default(),
                Contact::Links { .. } => "self".to_string(),
            };
            match survey.touched.iter_mut().find(|(name, _)| *name == what) {
                Some((_, count)) => *count += 1,
                None => survey.touched.push((what, 1)),
            }
            for link in links_of(contact) {
                if let Some(module) = module_at(robot, model, link)
                    && let Some(flag) = touched_modules.get_mut(module)
                {
                    *flag = true;
                }
            }
        }
        for (change, other) in one_changes(problem, model) {
            let told = targets.iter().zip(&verdicts).any(|(t, v)| {
                first_contact_on_path(setup, &other, &setup.start, t).is_some() != v.is_some()
            });
            match distinguished.iter_mut().find(|(c, _)| *c == change) {
                Some((_, any)) => *any |= told,
                None => distinguished.push((change, told)),
            }
        }
    }
    for survey in &mut arms {
        survey.touched.sort_by_key(|t| std::cmp::Reverse(t.1));
    }
    let untouched = if sampled.is_empty() {
        Vec::new()
    } else {
        touched_modules
            .iter()
            .zip(&setup.module_names)
            .filter(|(touched, _)| !**touched)
            .map(|(_, name)| name.clone())
            .collect()
    };
    CheckReport {
        start,
        arms,
        untouched,
        indistinct: distinguished
            .into_iter()
            .filter(|(_, told)| !told)
            .map(|(change, _)| Indistinct { change })
            .collect(),
        models: sampled.len(),
    }
}

/// The first contact along the straight joint-space path, checked at
/// points at most [`SPACING`] apart.
fn first_contact_on_path(
    setup: &RobotSetup,
    model: &Model,
    from: &JointVector,
    to: &JointVector,
) -> Option<Contact> {
    let largest = from
        .as_slice()
        .iter()
        .zip(to.as_slice())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    let steps = ((largest / SPACING).ceil() as usize).clamp(1, 10_000);
    (1..=steps).find_map(|k| {
        let q = from.lerp(to, k as f32 / steps as f32);
        contact_at(setup, model, &q)
    })
}

fn links_of(contact: &Contact) -> Vec<(u8, u8)> {
    match *contact {
        Contact::World { arm, position, .. } => vec![(arm, position)],
        Contact::Links { a, b } => vec![a, b],
    }
}

/// The module at a link's place in `model`.
fn module_at(robot: &Robot, model: &Model, (arm, position): (u8, u8)) -> Option<usize> {
    let arm = robot.arms().get(usize::from(arm))?;
    model
        .slot(arm.positions().start + usize::from(position))
        .map(|slot| usize::from(slot.module))
}

/// The candidates of the space one change away from `model`, each with a
/// name for the change: another axis of one module (axes), or two chain
/// neighbours of one arm swapped (order).
fn one_changes(problem: &Problem, model: &Model) -> Vec<(String, Model)> {
    let setup = &problem.setup;
    let name = |module: u8| {
        setup
            .module_names
            .get(usize::from(module))
            .cloned()
            .unwrap_or_default()
    };
    let mut out = Vec::new();
    for arm in setup.robot.arms() {
        for position in arm.positions() {
            let Some(slot) = model.slot(position) else {
                continue;
            };
            for axis in Axis::ALL {
                if axis == slot.axis {
                    continue;
                }
                let mut other = *model;
                if let Some(s) = other.slots_mut().get_mut(position) {
                    s.axis = axis;
                }
                if problem.space.rank(&other).is_some() {
                    out.push((format!("the axis of module `{}`", name(slot.module)), other));
                }
            }
            if position + 1 < arm.positions().end
                && let Some(next) = model.slot(position + 1)
            {
                let mut other = *model;
                other.slots_mut().swap(position, position + 1);
                if problem.space.rank(&other).is_some() {
                    let (a, b) = if slot.module < next.module {
                        (slot.module, next.module)
                    } else {
                        (next.module, slot.module)
                    };
                    out.push((
                        format!("the order of modules `{}` and `{}`", name(a), name(b)),
                        other,
                    ));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::EMBEDDED;

    fn embedded(name: &str) -> &'static str {
        EMBEDDED.iter().find(|(n, _)| *n == name).unwrap().1
    }

    /// Loads a problem of `space` over arm4 with `edit` applied to the robot.
    fn arm4(name: &str, space: &str, edit: &dyn Fn(String) -> String) -> Problem {
        let dir =
            std::env::temp_dir().join(format!("bodyschema-check-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("arm4.toml"),
            edit(embedded("arm4.toml").to_string()),
        )
        .unwrap();
        let problem = embedded("arm4-order.toml")
            .replace("space = \"order\"", &format!("space = \"{space}\""));
        let path = dir.join("problem.toml");
        std::fs::write(&path, problem).unwrap();
        let loaded = Problem::load(path.to_str().unwrap()).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        loaded
    }

    #[test]
    fn arm4_starts_free_and_its_motions_touch_the_world() {
        let problem = arm4("plain", "order", &|r| r);
        let report = check(&problem, 4, 50, 1);
        assert_eq!(report.start.described, None);
        assert!(report.start.free > 0, "{report:?}");
        assert_eq!(report.models, 4);
        assert_eq!(report.arms.len(), 1);
        let arm = &report.arms[0];
        assert_eq!(arm.arm, "left");
        assert_eq!(arm.motions, 4 * 50);
        assert!(arm.contacts > 0 && arm.contacts < arm.motions, "{arm:?}");
        assert!(arm.reach > 0.5 && arm.reach < 2.0, "{arm:?}");
        assert!(!arm.touched.is_empty());
        assert!(structural_warnings(&problem).is_empty());
    }

    #[test]
    fn a_start_in_collision_names_the_module_and_the_obstacle() {
        // A ball around the first module's link at the start.
        let problem = arm4("ball", "order", &|r| {
            r + "\n[[obstacle]]\nname = \"ball\"\nsphere = { center = [0.064, 0.259, 0.35], radius = 0.12 }\n"
        });
        let report = check(&problem, 1, 1, 1);
        let described = report.start.described.unwrap();
        assert_eq!(
            described, "module `left_s0` (arm left) touches obstacle `ball`",
            "{described}"
        );
        // Whatever module a model puts first touches the ball.
        let error = crate::simulate::trial_truth(&problem, 1).unwrap_err();
        let message = error.to_string();
        assert!(message.contains("is free at the start"), "{message}");
        assert!(
            message.contains("(arm left) touches obstacle `ball`"),
            "{message}"
        );
    }

    #[test]
    fn a_module_that_touches_nothing_is_reported_with_what_cannot_be_told_apart() {
        // The last module without capsules: its axis moves nothing.
        let problem = arm4("bare", "axes", &|r| {
            let at = r.rfind("capsules = [{ a = [0.0, 0.0, -0.066]").unwrap();
            let end = at + r[at..].find('\n').unwrap();
            format!("{}capsules = []{}", &r[..at], &r[end..])
        });
        let warnings = structural_warnings(&problem);
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("module `left_e1` has no collision capsules")),
            "{warnings:?}"
        );
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("the axis of module `left_e1` moves no capsule")),
            "{warnings:?}"
        );
        let report = check(&problem, 3, 40, 2);
        assert!(
            report.untouched.contains(&"left_e1".to_string()),
            "{report:?}"
        );
        let changes: Vec<&str> = report
            .indistinct
            .iter()
            .map(|i| i.change.as_str())
            .collect();
        assert_eq!(changes, ["the axis of module `left_e1`"], "{report:?}");
    }
}
