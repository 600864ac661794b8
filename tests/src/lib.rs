//! Shared helpers of the integration tests: the host and the module
//! simulator on one in-process loopback bus, each on its own endpoint and
//! thread, as they would be on vcan0, plus optional extra stations (a
//! sniffer that records every frame, a garbage injector).
//!
//! These are test helpers: a failure panics, which fails the test.
//! [`mcu_problems`] writes the firmware's problems from the configs;
//! [`random_robots`] writes seeded random robots and their problems.
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

pub mod mcu_problems;
pub mod random_robots;

use bodyschema_core::kinematics::Model;
use bodyschema_core::wire::{Message, NodeId};
use bodyschema_host::bus::timing::SpeedFactor;
use bodyschema_host::bus::{Bus, Faults, Frame, LoopbackBus, extended_frame};
use bodyschema_host::config::Problem;
use bodyschema_host::robot::{IdentifyError, IdentifyOptions, IdentifyReport, identify};
use bodyschema_host::seeds::TrialSeeds;
use bodyschema_host::simulate::trial_truth;
use bodyschema_sim::{SimOptions, SimReport, Simulator};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The speed factor of the tests: motion runs in lock-step, timeouts stay
/// at their wall-clock floors.
pub const SPEED: f64 = 1000.0;

/// The error of `bodyschema ARGS`, run in this process.
pub fn refused(args: &[&str]) -> String {
    use clap::Parser;
    let cli =
        bodyschema::Cli::try_parse_from(std::iter::once("bodyschema").chain(args.iter().copied()))
            .unwrap();
    cli.run()
        .expect_err("the command should be refused")
        .to_string()
}

/// A config of the repository's `configs/`.
pub fn problem(name: &str) -> Problem {
    let path = format!("{}/../configs/{name}", env!("CARGO_MANIFEST_DIR"));
    match Problem::load(&path) {
        Ok(problem) => problem,
        Err(e) => panic!("{e}"),
    }
}

pub fn speed() -> SpeedFactor {
    SpeedFactor::new(SPEED).unwrap_or_default()
}

/// The truth `bodyschema-sim --seed SEED` uses.
pub fn seeded_truth(problem: &Problem, seed: u64) -> Model {
    match trial_truth(problem, TrialSeeds::new(seed, 0).truth) {
        Ok(truth) => truth,
        Err(e) => panic!("{e}"),
    }
}

/// The simulator's options `bodyschema-sim --seed SEED` uses.
pub fn sim_options(seed: u64) -> SimOptions {
    SimOptions {
        seed: TrialSeeds::new(seed, 0).plant,
        ..SimOptions::default()
    }
}

/// The simulator of `problem` as `bodyschema-sim --speed 1000` runs it.
pub fn simulator(problem: &Problem, truth: Model, options: &SimOptions) -> Simulator {
    let overrides = bodyschema::modules::ModuleOverrides::default();
    match bodyschema::modules::simulator(
        problem,
        truth,
        speed(),
        overrides,
        options,
        Instant::now(),
    ) {
        Ok(sim) => sim,
        Err(e) => panic!("{e}"),
    }
}

/// What a station did, returned when the run stops.
#[derive(Debug)]
pub struct Station<T> {
    handle: JoinHandle<T>,
}

impl<T> Station<T> {
    pub fn join(self) -> T {
        match self.handle.join() {
            Ok(value) => value,
            Err(_) => panic!("a station thread panicked"),
        }
    }
}

/// A bus with the simulator running on it, and a stop flag for every
/// station.
#[derive(Debug)]
pub struct Rig {
    pub bus: LoopbackBus,
    pub stop: Arc<AtomicBool>,
    sim: Option<Station<SimReport>>,
}

impl Rig {
    /// Starts the simulator of `problem` with `truth` on a new bus.
    pub fn new(problem: &Problem, truth: Model, options: &SimOptions) -> Rig {
        Rig::with_faults(problem, truth, options, None)
    }

    /// The same, with the simulator's endpoint injecting `faults` into
    /// what it sends.
    pub fn with_faults(
        problem: &Problem,
        truth: Model,
        options: &SimOptions,
        faults: Option<Faults>,
    ) -> Rig {
        let bus = LoopbackBus::new();
        let stop = Arc::new(AtomicBool::new(false));
        let mut sim = simulator(problem, truth, options);
        let mut endpoint = match faults {
            Some(faults) => bus.faulty_endpoint("loopback", faults),
            None => bus.endpoint("loopback"),
        };
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            if let Err(e) = bodyschema::modules::run(&mut endpoint, &mut sim, &flag) {
                panic!("simulator: {e}");
            }
            sim.report()
        });
        Rig {
            bus,
            stop,
            sim: Some(Station { handle }),
        }
    }

    /// A bus with no simulator.
    pub fn empty() -> Rig {
        Rig {
            bus: LoopbackBus::new(),
            stop: Arc::new(AtomicBool::new(false)),
            sim: None,
        }
    }

    /// An endpoint for the host.
    pub fn host(&self) -> Box<dyn Bus> {
        Box::new(self.bus.endpoint("loopback"))
    }

    /// An endpoint for the host that injects `faults` into what it sends.
    pub fn faulty_host(&self, faults: Faults) -> Box<dyn Bus> {
        Box::new(self.bus.faulty_endpoint("loopback", faults))
    }

    /// A station that records every frame on the bus until the rig stops.
    pub fn sniffer(&self) -> Station<Vec<Frame>> {
        let mut endpoint = self.bus.endpoint("sniffer");
        let stop = Arc::clone(&self.stop);
        let handle = std::thread::spawn(move || {
            let mut frames = Vec::new();
            loop {
                let stopping = stop.load(Ordering::Relaxed);
                let wait = if stopping {
                    Duration::ZERO
                } else {
                    Duration::from_millis(10)
                };
                match endpoint.receive(wait) {
                    Ok(Some(frame)) => frames.push(frame),
                    Ok(None) if stopping => return frames,
                    Ok(None) => {}
                    Err(e) => panic!("sniffer: {e}"),
                }
            }
        });
        Station { handle }
    }

    /// A station that, once motion has started, sends one garbage frame
    /// (see [`garbage_frame`]) after each setpoint it sees, `count` in all.
    /// Returns the frames it sent.
    pub fn garbage(&self, count: usize, known: Vec<NodeId>, seed: u64) -> Station<Vec<Frame>> {
        let mut endpoint = self.bus.endpoint("garbage");
        let stop = Arc::clone(&self.stop);
        let handle = std::thread::spawn(move || {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut sent = Vec::new();
            while sent.len() < count && !stop.load(Ordering::Relaxed) {
                match endpoint.receive(Duration::from_millis(10)) {
                    Ok(Some(frame)) => {
                        if let Ok(Message::Setpoint(_)) = Message::decode(&frame) {
                            let garbage = garbage_frame(&mut rng, &known);
                            if let Err(e) = endpoint.send(&garbage) {
                                panic!("garbage: {e}");
                            }
                            sent.push(garbage);
                        }
                    }
                    Ok(None) => {}
                    Err(e) => panic!("garbage: {e}"),
                }
            }
            sent
        });
        Station { handle }
    }

    /// Stops every station; the simulator's report.
    pub fn stop(mut self) -> Option<SimReport> {
        self.stop.store(true, Ordering::Relaxed);
        self.sim.take().map(Station::join)
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// A frame no module and no host may act on: random identifiers (standard
/// and extended), lengths, bytes and remote flags, kept only if it does not
/// decode, or decodes to a message from or to a node not in `known`; a
/// quarter are valid heartbeats and states of unknown nodes.
pub fn garbage_frame(rng: &mut Xoshiro256PlusPlus, known: &[NodeId]) -> Frame {
    use bodyschema_core::wire::{Faults, Heartbeat, ModuleKind, NodeState, State, Target};
    loop {
        let roll = rng.next_u32();
        let candidate = if roll.is_multiple_of(4) {
            let node = NodeId::new(40 + (rng.next_u32() % 23) as u8);
            let Some(node) = node.filter(|n| !known.contains(n)) else {
                continue;
            };
            let message = if roll.is_multiple_of(8) {
                Message::Heartbeat(Heartbeat {
                    node,
                    position: rng.next_u32() as i32,
                    state: NodeState::Idle,
                    kind: ModuleKind::Revolute,
                    faults: Faults::NONE,
                    collision: false,
                })
            } else {
                Message::State(State {
                    node,
                    position: rng.next_u32() as i32,
                    sequence: rng.next_u32() as u16,
                    faults: Faults::NONE,
                    collision: roll.is_multiple_of(3),
                })
            };
            message.encode::<Frame>().ok()
        } else {
            let len = (rng.next_u32() % 9) as usize;
            let mut data = [0u8; 8];
            rng.fill_bytes(&mut data);
            let data = data.get(..len).unwrap_or_default();
            match rng.next_u32() % 8 {
                0 => extended_frame(rng.next_u32() & 0x1fff_ffff, data),
                1 => {
                    use embedded_can::{Frame as _, StandardId};
                    StandardId::new((rng.next_u32() & 0x7ff) as u16)
                        .and_then(|id| Frame::new_remote(id, len))
                }
                _ => Frame::standard((rng.next_u32() & 0x7ff) as u16, data),
            }
        };
        let Some(frame) = candidate else {
            continue;
        };
        let harmless = match Message::decode(&frame) {
            Err(_) => true,
            Ok(message) => match (message.target(), message.source()) {
                (Some(Target::Node(n)), _) | (_, Some(n)) => !known.contains(&n),
                // Broadcast commands (the emergency stop, clear fault, info
                // request) would act on every module.
                _ => false,
            },
        };
        if harmless {
            return frame;
        }
    }
}

/// Identify options for the tests: the test speed, no log.
pub fn options() -> IdentifyOptions {
    IdentifyOptions {
        speed: speed(),
        ..IdentifyOptions::default()
    }
}

/// How long a thread of a loopback run may go unscheduled on a busy
/// machine without failing a test that is not about timeouts: the host's
/// reply and heartbeat timeouts and the modules' watchdog of
/// [`patient`] and [`patient_options`]. The configs' 100 ms were not
/// enough under a load average of 9 on 2 cores.
pub const PATIENCE: Duration = Duration::from_secs(3);

/// The robot seconds that last `wall` at the test speed.
fn robot_seconds(wall: Duration) -> f64 {
    wall.as_secs_f64() * SPEED
}

/// The `[bus]` section of a config file that sets what [`patient`] sets,
/// for the tests that run a command on a file.
pub fn patient_bus_section() -> String {
    let patience = robot_seconds(PATIENCE);
    format!(
        "[bus]\nreply_timeout = {patience}\nheartbeat_timeout = {patience}\nwatchdog = {patience}\n"
    )
}

/// `problem` with the reply timeout, the heartbeat timeout and the
/// watchdog at [`PATIENCE`] (wall-clock time, at the test speed), for the
/// host and the simulator alike. A reply that never comes still fails the
/// run, after [`PATIENCE`].
pub fn patient(mut problem: Problem) -> Problem {
    let patience = robot_seconds(PATIENCE);
    problem.bus.reply_timeout = patience;
    problem.bus.heartbeat_timeout = patience;
    problem.bus.watchdog = patience;
    problem
}

/// The wall time after which [`patient_options`] repeat an unanswered tick:
/// a lost frame costs little (a reply later than that, on a busy machine,
/// is only a stale reply). At 25 ms (a fourth of the configs' 100 ms reply
/// timeout, as the driver repeats by default) the Baxter axes run with 1 %
/// frame loss both ways took 57 s of wall time for 12 s of CPU; at 5 ms,
/// 18 s.
pub const PATIENT_RETRY: Duration = Duration::from_millis(5);

/// [`options`] for a [`patient`] problem: an unanswered tick is repeated
/// every [`PATIENT_RETRY`].
pub fn patient_options() -> IdentifyOptions {
    IdentifyOptions {
        overrides: bodyschema_host::robot::BusOverrides {
            retry_interval: Some(robot_seconds(PATIENT_RETRY)),
            ..Default::default()
        },
        ..options()
    }
}

/// One host ↔ simulator run on a fresh loopback bus.
#[derive(Debug)]
pub struct LoopbackRun {
    pub result: Result<IdentifyReport, IdentifyError>,
    pub sim: SimReport,
}

/// Runs the simulator with `truth` and `identify` against it.
pub fn run_loopback(
    problem: &Problem,
    truth: Model,
    sim: &SimOptions,
    options: IdentifyOptions,
) -> LoopbackRun {
    let rig = Rig::new(problem, truth, sim);
    let result = identify(problem, rig.host(), options);
    let sim = rig.stop().unwrap_or_else(|| panic!("no simulator"));
    LoopbackRun { result, sim }
}

/// A writer into shared memory, for frame logs in tests.
#[derive(Debug, Clone, Default)]
pub struct SharedBuffer(pub Arc<std::sync::Mutex<Vec<u8>>>);

impl std::io::Write for SharedBuffer {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl SharedBuffer {
    pub fn text(&self) -> String {
        String::from_utf8_lossy(
            &self
                .0
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
        )
        .into_owned()
    }
}

impl Rig {
    /// A station that sends a heartbeat of `node` (not a configured module)
    /// after every frame it receives, and at least every millisecond, until
    /// the rig stops: whenever the host hears the modules, it hears this
    /// node too.
    pub fn stranger(&self, node: u8) -> Station<u64> {
        use bodyschema_core::wire::{Faults, Heartbeat, ModuleKind, NodeState};
        let mut endpoint = self.bus.endpoint("stranger");
        let stop = Arc::clone(&self.stop);
        let handle = std::thread::spawn(move || {
            let mut sent = 0;
            let Some(node) = NodeId::new(node) else {
                return 0;
            };
            let heartbeat = Message::Heartbeat(Heartbeat {
                node,
                position: 0,
                state: NodeState::Idle,
                kind: ModuleKind::Revolute,
                faults: Faults::NONE,
                collision: false,
            });
            let Ok(frame) = heartbeat.encode::<Frame>() else {
                return 0;
            };
            while !stop.load(Ordering::Relaxed) {
                if endpoint.send(&frame).is_ok() {
                    sent += 1;
                }
                let _ = endpoint.receive(Duration::from_millis(1));
            }
            sent
        });
        Station { handle }
    }
}
