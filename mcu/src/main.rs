//! bodyschema on a Cortex-M4F: one complete identification of a shipped
//! Baxter problem, then a report over semihosting and the exit status.
//!
//! The run is chosen by the semihosting command line (qemu's `-append`),
//! words `key=value`: `problem=order|axes` (default order),
//! `strategy=exact|paper` (default: the config's, exact), `robot=plant|can`
//! (default plant: the core's simulated robot called directly; can: the
//! same robot behind joint modules on an in-memory `embedded-can` bus),
//! `seed=S` (default 1: the same truth and seeds as trial 0 of `bodyschema
//! simulate --seed S`), `iterations=N` (the iteration limit, default the
//! config's), `tests_per_iteration=N` (default the config's),
//! `proposals=N` and `sample=N` (the exact strategy's, default
//! [`TARGET_EXACT`]) and `progress=1` (a line per test). The paper's
//! strategy runs with the truth rule (the paper's Table II rule), the
//! exact one with the confident rule, as `simulate` does by default.
//!
//! The report is one line of `key=value` words (see `tests/mcu.sh`); a
//! failure prints `error=...`, a panic `panic=FILE:LINE` (its location
//! only: formatting its message linked 3.2 KB of flash), and both exit
//! with failure.
#![no_std]
#![no_main]

mod arena;
mod bus;
mod joints;
mod measure;

mod problems {
    // The configs' numbers as written: Baxter's -1.570796 is its joint
    // limit, not an approximate π/2.
    #![allow(clippy::approx_constant)]
    /// What the generated problem modules use.
    mod prelude {
        pub use bodyschema_core::evolve::EvolutionParams;
        pub use bodyschema_core::exact::ExactParams;
        pub use bodyschema_core::geometry::{
            Capsule, Cuboid, HalfSpace, Point, Pose, Sphere, Translation, Vector,
        };
        pub use bodyschema_core::identify::{Params, StopRule, Strategy};
        pub use bodyschema_core::kinematics::{
            Arm, Axis, Joint, JointKind, JointReading, JointVector, Link, Module, Robot,
        };
        pub use bodyschema_core::select::SelectParams;
        pub use bodyschema_core::sensor::SensorPdf;
        pub use bodyschema_core::space::{AxesSpace, OrderSpace};
        pub use bodyschema_core::world::{Shape, World};

        /// A pose from its translation and unit quaternion `[i, j, k, w]`,
        /// as stored (not renormalised).
        pub fn pose(t: [f32; 3], q: [f32; 4]) -> Pose {
            let [i, j, k, w] = q;
            Pose::from_parts(
                Translation::new(t[0], t[1], t[2]),
                nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, i, j, k)),
            )
        }

        pub fn module(joint: Joint, to_next: Pose, capsules: &[Capsule]) -> Option<Module> {
            Some(Module {
                joint,
                link: Link {
                    to_next,
                    capsules: heapless::Vec::from_slice(capsules).ok()?,
                },
            })
        }
    }
    include!("../generated/problems.rs");
}

use bodyschema_core::evolve::BankKey;
use bodyschema_core::exact::InlineScores;
use bodyschema_core::identify::{
    Action, Error as IdentifierError, Identifier, Outcome, Params, StopRule, Strategy,
};
use bodyschema_core::kinematics::{JointVector, Model, Robot};
use bodyschema_core::plant::{Plant, draw_truth};
use bodyschema_core::random::TrialSeeds;
use bodyschema_core::sensor::SensorPdf;
use bodyschema_core::space::ModelSpace;
use bodyschema_core::world::World;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprint, hprintln};
use joints::{CanJoints, Joints};
use measure::Clock;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The exact strategy's proposals and sample on the target: a test
/// selection judges about `proposals × sample` candidate paths (at least
/// one motion of each arm not yet identified), 1 × 30 here where the host
/// judges 16 × 128 (`ExactParams::DEFAULT`), to fit the time budget of one
/// selection (docs/embedded.md has the host's trials with these values).
/// Motions aimed where the few candidates left disagree are checked at the
/// common spacing, not the host's finer one: checked finely they took the
/// order run's dearest selection from 38 M to 60 M instructions. A tie is
/// not called barren (`barren_patience` is `patience`): a test draws one
/// configuration for each candidate path it judges, 15 for a tie of two
/// here, too few to tell that no configuration parts it. The rest of the
/// config's exact parameters are kept.
const TARGET_EXACT: TargetExact = TargetExact {
    proposals: 1,
    sample: 30,
};

#[derive(Clone, Copy, Debug)]
struct TargetExact {
    proposals: usize,
    sample: usize,
}

/// Draws of a true model allowed before giving up on a start in
/// collision (as `bodyschema simulate`).
const TRUTH_ATTEMPTS: u32 = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ProblemName {
    Order,
    Axes,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RobotName {
    Plant,
    Can,
}

/// The run the command line asks for.
#[derive(Clone, Copy, Debug)]
struct Request {
    problem: ProblemName,
    strategy: Option<Strategy>,
    robot: RobotName,
    seed: u64,
    iterations: Option<u32>,
    /// The exact strategy's proposals and sample (default [`TARGET_EXACT`]).
    proposals: Option<usize>,
    sample: Option<usize>,
    tests_per_iteration: Option<u32>,
    /// Print a line per test.
    progress: bool,
    /// Print the sizes of the parts instead of running.
    sizes: bool,
}

/// What the semihosting command line may hold.
const CMDLINE: usize = 256;

fn command_line(buffer: &mut [u8; CMDLINE]) -> &str {
    let length = measure::command_line(buffer).unwrap_or(0);
    core::str::from_utf8(buffer.get(..length).unwrap_or_default()).unwrap_or("")
}

fn parse(line: &str) -> Result<Request, &str> {
    let mut request = Request {
        problem: ProblemName::Order,
        strategy: None,
        robot: RobotName::Plant,
        seed: 1,
        iterations: None,
        proposals: None,
        sample: None,
        tests_per_iteration: None,
        progress: false,
        sizes: false,
    };
    for word in line.split_ascii_whitespace() {
        let Some((key, value)) = word.split_once('=') else {
            continue; // the program name
        };
        match (key, value) {
            ("problem", "order") => request.problem = ProblemName::Order,
            ("problem", "axes") => request.problem = ProblemName::Axes,
            ("strategy", "exact") => request.strategy = Some(Strategy::Exact),
            ("strategy", "paper") => request.strategy = Some(Strategy::Paper),
            ("robot", "plant") => request.robot = RobotName::Plant,
            ("robot", "can") => request.robot = RobotName::Can,
            ("tests_per_iteration", v) => {
                request.tests_per_iteration = Some(v.parse().ok().filter(|&n| n > 0).ok_or(word)?)
            }
            ("progress", "1") => request.progress = true,
            ("sizes", "1") => request.sizes = true,
            ("seed", v) => request.seed = v.parse().map_err(|_| word)?,
            ("proposals", v) => {
                request.proposals = Some(v.parse().ok().filter(|&n| n > 0).ok_or(word)?)
            }
            ("sample", v) => request.sample = Some(v.parse().ok().filter(|&n| n > 0).ok_or(word)?),
            ("iterations", v) => {
                request.iterations = Some(v.parse().ok().filter(|&n| n > 0).ok_or(word)?)
            }
            _ => return Err(word),
        }
    }
    Ok(request)
}

/// Timing of the test selections of a run.
#[derive(Clone, Copy, Debug, Default)]
struct Selections {
    count: u32,
    total: u64,
    largest: u64,
}

#[entry]
fn main() -> ! {
    measure::paint_stack();
    let status = run(Clock::start());
    if let Err(message) = status {
        hprintln!("bodyschema-mcu: error={}", message);
    }
    debug::exit(if status == Ok(true) {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// `Ok(true)` when the run identified the truth.
fn run(clock: Clock) -> Result<bool, &'static str> {
    let mut buffer = [0u8; CMDLINE];
    let request = parse(command_line(&mut buffer)).map_err(|_| "bad command line word")?;
    if request.sizes {
        print_sizes();
        return Ok(true);
    }
    // One generated problem module's parts, and its capacities as the
    // identifier's const parameters.
    macro_rules! identify_problem {
        ($name:ident) => {{
            use problems::$name as p;
            let problem = Problem {
                name: p::NAME,
                robot: p::robot,
                world: p::world,
                start: p::start,
                space: p::space,
                params: p::params,
                plant_increment: p::PLANT_INCREMENT,
                sensor: p::SENSOR,
            };
            identify::<_, { p::POPULATION }, { p::BANK }, { p::EXACT }, p::Key>(
                &problem, request, &clock,
            )
        }};
    }
    match request.problem {
        ProblemName::Order => identify_problem!(order),
        ProblemName::Axes => identify_problem!(axes),
    }
}

/// One generated problem. Its parts are built where they are used, never
/// held twice: a robot is 2.5 KB, the identifier 29 KB.
struct Problem<S> {
    name: &'static str,
    robot: fn() -> Option<Robot>,
    world: fn() -> Option<World>,
    start: fn() -> Option<JointVector>,
    space: fn(&Robot) -> Option<S>,
    params: fn() -> Params,
    plant_increment: f32,
    sensor: SensorPdf,
}

#[inline(never)]
fn identify<
    S: ModelSpace + 'static,
    const P: usize,
    const B: usize,
    const E: usize,
    K: BankKey + 'static,
>(
    problem: &Problem<S>,
    request: Request,
    clock: &Clock,
) -> Result<bool, &'static str> {
    let mut params = (problem.params)();
    if let Some(strategy) = request.strategy {
        params.strategy = strategy;
    }
    params.stop_rule = match params.strategy {
        Strategy::Paper => StopRule::Truth,
        Strategy::Exact => StopRule::Confident,
    };
    params.exact.proposals = request.proposals.unwrap_or(TARGET_EXACT.proposals);
    params.exact.sample = request.sample.unwrap_or(TARGET_EXACT.sample);
    params.exact.aimed_check_spacing = params.exact.check_spacing;
    params.exact.barren_patience = params.exact.patience;
    if let Some(iterations) = request.iterations {
        params.max_iterations = iterations;
    }
    if let Some(tests) = request.tests_per_iteration {
        params.tests_per_iteration = tests;
    }
    let seeds = TrialSeeds::new(request.seed, 0);
    let start = (problem.start)().ok_or("the generated start is invalid")?;
    let truth = draw(problem, &start, seeds.truth)?;
    let plant = PlantSetup {
        truth,
        start,
        increment: problem.plant_increment,
        sensor: problem.sensor,
        seed: seeds.plant,
    };
    let identifier = build::<S, P, B, E, K>(problem, params, start, seeds.identifier, truth)?;
    // The stack the build took, then the paint again for the run's own.
    let build_stack = measure::stack_peak();
    measure::paint_stack();
    let (outcome, selections) = match request.robot {
        RobotName::Plant => drive_plant(identifier, &plant, clock, request.progress)?,
        RobotName::Can => drive_can(identifier, &plant, clock, request.progress)?,
    };
    let found = outcome.fittest == truth;
    let stack = Stack {
        build: build_stack,
        run: measure::stack_peak(),
    };
    report(
        problem.name,
        &request,
        &outcome,
        &truth,
        &selections,
        &stack,
        clock,
    );
    Ok(found)
}

type OrderIdentifier = Identifier<
    problems::order::Space,
    { problems::order::POPULATION },
    { problems::order::BANK },
    InlineScores<{ problems::order::EXACT }>,
    problems::order::Key,
>;
type AxesIdentifier = Identifier<
    problems::axes::Space,
    { problems::axes::POPULATION },
    { problems::axes::BANK },
    InlineScores<{ problems::axes::EXACT }>,
    problems::axes::Key,
>;

/// The static slot of the identifier: room for either problem's.
const ARENA_BYTES: usize = {
    let order = size_of::<Result<OrderIdentifier, IdentifierError>>();
    let axes = size_of::<Result<AxesIdentifier, IdentifierError>>();
    if order > axes { order } else { axes }
};

/// The hidden true model, drawn as `bodyschema simulate` draws it.
#[inline(never)]
fn draw<S: ModelSpace>(
    problem: &Problem<S>,
    start: &JointVector,
    seed: u64,
) -> Result<Model, &'static str> {
    let parts = problem.parts()?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    draw_truth(
        &parts.space,
        &parts.robot,
        &parts.world,
        start,
        &mut rng,
        TRUTH_ATTEMPTS,
    )
    .ok_or("no true model is free at the start")
}

/// The identifier, built in its static slot from the problem's parts. Out
/// of line: the parts and the temporaries of making them are gone before
/// the first selection, not held in a caller's frame during the run. The
/// identifier seeds itself, in its slot, at the first `next_action`.
#[inline(never)]
fn build<S: ModelSpace, const P: usize, const B: usize, const E: usize, K: BankKey>(
    problem: &Problem<S>,
    params: Params,
    start: JointVector,
    seed: u64,
    truth: Model,
) -> Result<&'static mut Identifier<S, P, B, InlineScores<E>, K>, &'static str> {
    let parts = problem.parts()?;
    let built = arena::place(|| {
        Identifier::unseeded(
            parts.robot,
            parts.world,
            parts.space,
            params,
            start,
            seed,
            Some(truth),
        )
    })
    .ok_or("the identifier does not fit its static slot")?;
    built
        .as_mut()
        .map_err(|_| "the identifier refused the problem")
}

/// The robot, world and space of a generated problem.
struct Parts<S> {
    robot: Robot,
    world: World,
    space: S,
}

impl<S> Problem<S> {
    #[inline(never)]
    fn parts(&self) -> Result<Parts<S>, &'static str> {
        let robot = (self.robot)().ok_or("the generated robot is invalid")?;
        let world = (self.world)().ok_or("the generated world is invalid")?;
        let space = (self.space)(&robot).ok_or("the generated space is invalid")?;
        Ok(Parts {
            robot,
            world,
            space,
        })
    }
}

/// What the simulated true robot is made of, besides the robot and world.
struct PlantSetup {
    truth: Model,
    start: JointVector,
    increment: f32,
    sensor: SensorPdf,
    seed: u64,
}

impl PlantSetup {
    fn plant(&self, robot: &Robot, world: &World) -> Result<Plant, &'static str> {
        Plant::new(
            robot.clone(),
            world.clone(),
            self.truth,
            self.start,
            self.increment,
            self.sensor,
            self.seed,
        )
        .map_err(|_| "the plant refused the problem")
    }
}

/// The identifier against the core's plant, called directly.
#[inline(never)]
fn drive_plant<S: ModelSpace, const P: usize, const B: usize, const E: usize, K: BankKey>(
    identifier: &mut Identifier<S, P, B, InlineScores<E>, K>,
    plant: &PlantSetup,
    clock: &Clock,
    progress: bool,
) -> Result<(Outcome, Selections), &'static str> {
    // The plant stays inside the `Result` it was built in: no copy.
    let mut built = plant.plant(identifier.robot(), identifier.world());
    let plant = built.as_mut().map_err(|e| *e)?;
    drive(identifier, plant, clock, progress)
}

/// The identifier against the same plant behind joint modules on the
/// in-memory CAN bus.
#[inline(never)]
fn drive_can<S: ModelSpace, const P: usize, const B: usize, const E: usize, K: BankKey>(
    identifier: &mut Identifier<S, P, B, InlineScores<E>, K>,
    plant: &PlantSetup,
    clock: &Clock,
    progress: bool,
) -> Result<(Outcome, Selections), &'static str> {
    let robot = identifier.robot();
    let modules = bus::Modules::new(robot, plant.plant(robot, identifier.world())?, plant.start);
    let mut joints = CanJoints::connect(bus::SimulatedBus::new(modules), robot, plant.start)
        .map_err(|_| "the modules did not answer")?;
    drive(identifier, &mut joints, clock, progress)
}

/// Runs the identifier against `joints` to the end, timing each test
/// selection (the `next_action` that computes a new move).
fn drive<S: ModelSpace, const P: usize, const B: usize, const E: usize, K: BankKey>(
    identifier: &mut Identifier<S, P, B, InlineScores<E>, K>,
    joints: &mut impl Joints,
    clock: &Clock,
    progress: bool,
) -> Result<(Outcome, Selections), &'static str> {
    let mut selections = Selections::default();
    loop {
        let start = clock.ticks();
        let action = identifier.next_action();
        let spent = clock.instructions(start, clock.ticks());
        match action {
            Action::Finished(outcome) => return Ok((outcome, selections)),
            Action::MoveTo(target) => {
                selections.count += 1;
                selections.total += spent;
                selections.largest = selections.largest.max(spent);
                let moved = joints
                    .execute(&target)
                    .map_err(|_| "the robot failed to move")?;
                identifier
                    .observe(moved.collided, &moved.reading)
                    .map_err(|_| "the identifier refused the reading")?;
                if progress {
                    hprintln!(
                        "test {} selection_instructions={} collided={}",
                        selections.count,
                        spent,
                        moved.collided
                    );
                }
            }
        }
    }
}

/// Peak stack of the build and of the run after it (`None`: the stack
/// reached the statics).
#[derive(Clone, Copy, Debug)]
struct Stack {
    build: Option<usize>,
    run: Option<usize>,
}

#[inline(never)]
fn report(
    problem: &str,
    request: &Request,
    outcome: &Outcome,
    truth: &Model,
    selections: &Selections,
    stack: &Stack,
    clock: &Clock,
) {
    let image = measure::image();
    hprint!(
        "bodyschema-mcu: problem={} strategy={} robot={} seed={} reason={:?} iterations={} tests={} identified_truth={} ",
        problem,
        match outcome.strategy {
            Strategy::Exact => "exact",
            Strategy::Paper => "paper",
        },
        match request.robot {
            RobotName::Plant => "plant",
            RobotName::Can => "can",
        },
        request.seed,
        outcome.reason,
        outcome.iterations,
        outcome.tests,
        outcome.fittest == *truth,
    );
    hprint!("identified=");
    print_model(&outcome.fittest);
    hprint!(" truth=");
    print_model(truth);
    let mean = selections.total / u64::from(selections.count.max(1));
    let peak = |depth: Option<usize>| depth.unwrap_or(image.stack_room);
    hprintln!(
        " ram_static_bytes={} stack_peak_bytes={} stack_build_bytes={} stack_run_bytes={} stack_room_bytes={} flash_bytes={} selections={} selection_instructions={} selection_instructions_mean={} instructions_per_tick={}",
        image.ram_static,
        peak(stack.build).max(peak(stack.run)),
        peak(stack.build),
        peak(stack.run),
        image.stack_room,
        image.flash,
        selections.count,
        selections.largest,
        mean,
        clock.instructions_per_tick(),
    );
}

/// The sizes on the target of what the RAM holds (`sizes=1`).
fn print_sizes() {
    use bodyschema_core::evolve::{ModelBank, Population};
    use bodyschema_core::exact::{Exact, InlineScores};
    use bodyschema_core::kinematics::PosedRobot;
    use problems::{axes, order};
    hprintln!(
        "bodyschema-mcu: sizes order_identifier={} axes_identifier={} order_population={} axes_population={} order_bank={} axes_bank={} order_exact={} axes_exact={} robot={} world={} posed_robot={} plant={}",
        size_of::<OrderIdentifier>(),
        size_of::<AxesIdentifier>(),
        size_of::<Population<{ order::POPULATION }>>(),
        size_of::<Population<{ axes::POPULATION }>>(),
        size_of::<ModelBank<{ order::BANK }, order::Key>>(),
        size_of::<ModelBank<{ axes::BANK }, axes::Key>>(),
        size_of::<Exact<InlineScores<{ order::EXACT }>>>(),
        size_of::<Exact<InlineScores<{ axes::EXACT }>>>(),
        size_of::<Robot>(),
        size_of::<World>(),
        size_of::<PosedRobot>(),
        size_of::<Plant>(),
    );
}

/// A model as its slots, position by position: module index and axis.
fn print_model(model: &Model) {
    for (position, slot) in model.slots().iter().enumerate() {
        let separator = if position == 0 { "" } else { "," };
        hprint!("{}{}{:?}", separator, slot.module, slot.axis);
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    match info.location() {
        Some(at) => hprintln!("bodyschema-mcu: panic={}:{}", at.file(), at.line()),
        None => hprintln!("bodyschema-mcu: panic"),
    }
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
