//! `bodyschema identify`: identify the robot on a CAN bus, or, with
//! `--loopback`, the configured modules emulated in process (the module
//! simulator of `bodyschema-sim` on the in-process loopback bus, driven by
//! the same driver, with the same frames and log, as a real robot).

use super::{CliError, Total, progress_bar};
use crate::modules;
use bodyschema_core::identify::StopReason;
use bodyschema_core::kinematics::Model;
use bodyschema_host::bus::timing::SpeedFactor;
use bodyschema_host::bus::{Bus, LoopbackBus, SocketCan};
use bodyschema_host::check::structural_warnings;
use bodyschema_host::config::{Problem, SpaceName, StrategyName};
use bodyschema_host::log::CandumpWriter;
use bodyschema_host::output::check_file;
use bodyschema_host::robot::identify::describe_model;
use bodyschema_host::robot::{
    BusOverrides, FrameLog, IdentifyOptions, IdentifyReport, Progress, identify,
};
use bodyschema_host::seeds::TrialSeeds;
use bodyschema_host::simulate::trial_truth;
use bodyschema_sim::SimOptions;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// SocketCAN interface the modules are on, e.g. can0 or vcan0.
    #[arg(
        long,
        required_unless_present = "loopback",
        conflicts_with = "loopback"
    )]
    iface: Option<String>,
    /// No CAN interface: run the configured modules in process on the
    /// loopback bus (as bodyschema-sim emulates them) and drive them with
    /// the same driver, frames and log as a real robot.
    #[arg(long)]
    loopback: bool,
    /// With --loopback: the true model, e.g. "0z 2z 1z 3z" [default: drawn
    /// from the seed, as bodyschema-sim --seed draws it].
    #[arg(long, conflicts_with = "iface")]
    truth: Option<String>,
    /// Problem file, or `embedded:NAME` for a shipped config.
    #[arg(long)]
    config: String,
    /// Write every frame sent and received here, in candump -L format.
    #[arg(long)]
    log: Option<PathBuf>,
    /// Write the result as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Seed of the identifier (with --loopback also of the modules' truth
    /// and encoders) [default: the config's simulation.seed].
    #[arg(long)]
    seed: Option<u64>,
    /// Identification strategy [default: the config's algorithm.strategy].
    #[arg(long, value_enum)]
    strategy: Option<StrategyName>,
    /// Speed factor of the modules' clocks (1 for real hardware; the same
    /// as bodyschema-sim's --speed).
    #[arg(long, default_value = "1")]
    speed: SpeedFactor,
    /// Setpoints per second per module [default: the config's bus.control_rate].
    #[arg(long)]
    rate: Option<f64>,
    /// Fraction of each joint's velocity limit to move at [default: bus.speed_fraction].
    #[arg(long)]
    speed_fraction: Option<f64>,
    /// Seconds to wait for every module's heartbeat [default: bus.discovery_timeout].
    #[arg(long)]
    discovery_timeout: Option<f64>,
    /// Seconds a module may take to answer a setpoint [default: bus.reply_timeout].
    #[arg(long)]
    reply_timeout: Option<f64>,
    /// Seconds without a module's heartbeat before it counts as lost
    /// [default: bus.heartbeat_timeout].
    #[arg(long)]
    heartbeat_timeout: Option<f64>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut problem = Problem::load(&args.config)?;
    if let Some(strategy) = args.strategy {
        problem.algorithm.strategy = strategy;
    }
    if let Some(path) = &args.json {
        check_file("--json", path)?;
    }
    for warning in structural_warnings(&problem) {
        eprintln!("warning: {warning}");
    }
    let (bus, modules): (Box<dyn Bus>, Option<Modules>) = match &args.iface {
        Some(iface) => (Box::new(SocketCan::open(iface)?), None),
        None => {
            let modules = Modules::start(&problem, &args)?;
            (Box::new(modules.bus.endpoint(LOOPBACK)), Some(modules))
        }
    };
    let result = drive(&problem, &args, bus);
    let truth = modules.map(Modules::stop);
    let report = result?;
    let truth = truth.transpose()?;
    print_report(&problem, &args, &report);
    if let Some(truth) = &truth {
        let verdict = if *truth == report.model {
            "identified"
        } else {
            "not identified"
        };
        println!("truth: {truth} ({verdict})");
    }
    if let Some(path) = &args.json {
        let mut json = to_json(&problem, &report);
        if let (Some(truth), Some(fields)) = (&truth, json.as_object_mut()) {
            fields.insert("truth".into(), truth.to_string().into());
            fields.insert("identified_truth".into(), (*truth == report.model).into());
        }
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if let Some(e) = &report.session.log_error {
        return Err(format!("the frame log could not be written: {e}").into());
    }
    Ok(())
}

/// The name of the in-process bus, in the log and the report.
const LOOPBACK: &str = "loopback";

impl Args {
    fn bus_name(&self) -> &str {
        self.iface.as_deref().unwrap_or(LOOPBACK)
    }
}

/// The emulated modules of `--loopback`: the module simulator on its own
/// thread and its own endpoint of the in-process bus.
struct Modules {
    bus: LoopbackBus,
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Result<Model, String>>,
}

impl Modules {
    /// The modules of `problem`, with the truth and the encoder errors of
    /// `bodyschema-sim --seed S`, S the identifier's seed, and the
    /// collision-sensor error rates of the problem file.
    fn start(problem: &Problem, args: &Args) -> Result<Modules, CliError> {
        let seeds = TrialSeeds::new(args.seed.unwrap_or(problem.simulation.seed), 0);
        let truth = match &args.truth {
            Some(spec) => {
                modules::parse_truth(problem, spec).map_err(|e| format!("--truth {e}"))?
            }
            None => trial_truth(problem, seeds.truth)?,
        };
        let options = SimOptions {
            seed: seeds.plant,
            mute_after: None,
            reboot_after: None,
            // The problem file's collision-sensor error rates.
            noise: problem
                .sensor_noise()
                .map_err(|(key, message)| format!("{key}: {message}"))?,
        };
        let overrides = modules::ModuleOverrides {
            control_rate: args.rate,
            watchdog: None,
        };
        let mut sim = modules::simulator(
            problem,
            truth,
            args.speed,
            overrides,
            &options,
            Instant::now(),
        )?;
        let bus = LoopbackBus::new();
        let mut endpoint = bus.endpoint(LOOPBACK);
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            modules::run(&mut endpoint, &mut sim, &flag)
                .map_err(|e| format!("the emulated modules: {e}"))?;
            Ok(*sim.truth())
        });
        Ok(Modules { bus, stop, thread })
    }

    /// Stops the modules; their truth.
    fn stop(self) -> Result<Model, CliError> {
        self.stop.store(true, Ordering::Relaxed);
        let result = self
            .thread
            .join()
            .map_err(|_| "the emulated modules' thread panicked".to_string())?;
        Ok(result?)
    }
}

/// The process's Ctrl-C flag. A process can install one handler only: the
/// first run installs it, and every run in the process shares its flag,
/// so that a Ctrl-C stops them all (and any started after it).
fn interrupt_flag() -> Result<Arc<AtomicBool>, CliError> {
    static FLAG: Mutex<Option<Arc<AtomicBool>>> = Mutex::new(None);
    let mut installed = FLAG.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(flag) = installed.as_ref() {
        return Ok(Arc::clone(flag));
    }
    let flag = Arc::new(AtomicBool::new(false));
    let handler = Arc::clone(&flag);
    ctrlc::set_handler(move || handler.store(true, Ordering::Relaxed))
        .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))?;
    *installed = Some(Arc::clone(&flag));
    Ok(flag)
}

/// Runs the driver and the identifier on `bus`.
fn drive(problem: &Problem, args: &Args, bus: Box<dyn Bus>) -> Result<IdentifyReport, CliError> {
    let interrupt = interrupt_flag()?;
    let log: Option<FrameLog> = match &args.log {
        Some(path) => {
            let file = std::fs::File::create(path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
            let out: Box<dyn Write + Send> = Box::new(BufWriter::new(file));
            Some(CandumpWriter::new(out, args.bus_name()))
        }
        None => None,
    };
    let max_tests = u64::from(problem.algorithm.max_iterations)
        * u64::from(problem.algorithm.tests_per_iteration);
    let bar = progress_bar(max_tests, &problem.name(), "tests", Total::AtMost);
    let progress_bar = bar.clone();
    let options = IdentifyOptions {
        speed: args.speed,
        overrides: BusOverrides {
            control_rate: args.rate,
            speed_fraction: args.speed_fraction,
            discovery_timeout: args.discovery_timeout,
            reply_timeout: args.reply_timeout,
            heartbeat_timeout: args.heartbeat_timeout,
            retry_interval: None,
        },
        seed: args.seed,
        interrupt,
        log,
        progress: Some(Box::new(move |p: &Progress| {
            progress_bar.set_position(u64::from(p.tests));
            if let Some(model) = p.fittest {
                progress_bar.set_message(format!("iteration {} fittest {model}", p.iteration));
            }
        })),
    };
    eprintln!(
        "identify: {} on {}: waiting for {} modules",
        problem.name(),
        args.bus_name(),
        problem.setup.robot.module_count()
    );
    let result = identify(problem, bus, options);
    bar.finish_and_clear();
    Ok(result?)
}

fn print_report(problem: &Problem, args: &Args, report: &IdentifyReport) {
    let d = &report.discovery;
    let nodes: Vec<String> = d
        .heartbeats
        .iter()
        .map(|h| h.node.get().to_string())
        .collect();
    println!(
        "identify: {} on {}: {} modules found (nodes {}) in {:.2} s",
        problem.name(),
        args.bus_name(),
        d.heartbeats.len(),
        nodes.join(","),
        d.waited.as_secs_f64()
    );
    let start: Vec<String> = report
        .start
        .as_slice()
        .iter()
        .map(|q| format!("{q:.4}"))
        .collect();
    println!("start: [{}]", start.join(" "));
    println!("model: {}", report.model);
    let with_axes = problem.space_name == SpaceName::Axes;
    for line in describe_model(problem, &report.model, with_axes) {
        println!("chain: {line}");
    }
    let o = &report.outcome;
    match o.confident {
        Some((iteration, _)) if report.confident => println!(
            "stop rule: confident, fired at iteration {iteration} after {} tests",
            o.tests
        ),
        _ if o.reason == StopReason::Indistinguishable => println!(
            "stop rule: confident, did not fire: no motion tried could tell the models left apart; the model is one of {}, unconfirmed",
            report.tied.len() + 1
        ),
        _ => println!(
            "stop rule: confident, did not fire: stopped at the iteration limit ({}); the model is the fittest, unconfirmed",
            o.iterations
        ),
    }
    for model in &report.tied {
        println!("tied: {model}");
    }
    if report.tied_commute {
        println!(
            "tied: each differs only in the order of neighbouring modules that turn or slide about their own link axis: they commute, so the rest of the arm moves alike with any of them"
        );
    }
    println!(
        "tests {}, collisions {}, iterations {}, test length {:.2}, mean time per test {:.4} s",
        o.tests,
        o.collisions,
        o.iterations,
        report.test_length,
        report.mean_test_time().as_secs_f64()
    );
    let s = &report.session.stats;
    println!(
        "frames: sent {}, received {}, invalid {}, from unknown nodes {}; {:.0} frames/s; {} control periods; wall {:.2} s",
        s.frames_sent,
        s.frames_received,
        s.invalid_total(),
        s.unknown_node,
        report.frame_rate(),
        report.control_periods,
        report.wall.as_secs_f64()
    );
    if let Some(path) = &args.log {
        println!(
            "log: {} ({} lines)",
            path.display(),
            report.session.log_lines
        );
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The JSON record of `identify --json`.
pub fn to_json(problem: &Problem, report: &IdentifyReport) -> serde_json::Value {
    let setup = &problem.setup;
    let positions: Vec<serde_json::Value> = report
        .model
        .slots()
        .iter()
        .enumerate()
        .map(|(position, slot)| {
            serde_json::json!({
                "position": position,
                "module": slot.module,
                "name": setup.module_names.get(usize::from(slot.module)),
                "axis": AXES.get(slot.axis.index()),
            })
        })
        .collect();
    let o = &report.outcome;
    let s = &report.session.stats;
    serde_json::json!({
        "config": problem.name(),
        "space": format!("{:?}", problem.space_name).to_lowercase(),
        "model": report.model.to_string(),
        "positions": positions,
        "chain": describe_model(problem, &report.model, problem.space_name == SpaceName::Axes),
        "tests": o.tests,
        "collisions": o.collisions,
        "iterations": o.iterations,
        "models_examined": o.models_examined,
        "stop_rule": "confident",
        "stop_rule_fired": report.confident,
        "stop_reason": format!("{:?}", o.reason),
        "tied": report.tied.iter().map(|m| m.to_string()).collect::<Vec<_>>(),
        "tied_commute": report.tied_commute,
        "seed": report.seed,
        "start": report.start.as_slice(),
        "test_length": report.test_length,
        "mean_test_s": report.mean_test_time().as_secs_f64(),
        "control_periods": report.control_periods,
        "wall_s": report.wall.as_secs_f64(),
        "frames_sent": s.frames_sent,
        "frames_received": s.frames_received,
        "frame_rate": report.frame_rate(),
        "setpoints": s.setpoints,
        "setpoints_clamped": s.clamped,
        "invalid_frames": s.invalid_total(),
        "invalid_by_kind": s.invalid,
        "unknown_node_frames": s.unknown_node,
        "stale_replies": s.stale_replies,
        "foreign_commands": s.foreign_commands,
    })
}
