//! `bodyschema-sim --iface vcan0 --config configs/baxter-order.toml
//! [--truth SPEC | --seed S] [--rate HZ] [--watchdog SECONDS] [--speed S]`:
//! every module of a configured robot as a CAN node on a SocketCAN
//! interface.

use bodyschema::modules::{ModuleOverrides, parse_truth, run, simulator};
use bodyschema_host::bus::timing::SpeedFactor;
use bodyschema_host::bus::{Bus, SocketCan};
use bodyschema_host::config::Problem;
use bodyschema_host::seeds::TrialSeeds;
use bodyschema_host::simulate::{NoiseOverride, trial_truth};
use bodyschema_sim::SimOptions;
use clap::Parser;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Emulate every module of a configured chain as a CAN node.
#[derive(Debug, Parser)]
#[command(
    name = "bodyschema-sim",
    version,
    about = "Emulated bodyschema joint modules on a CAN bus"
)]
struct Args {
    /// SocketCAN interface, e.g. vcan0.
    #[arg(long)]
    iface: String,
    /// Problem file, or `embedded:NAME` for a shipped config.
    #[arg(long)]
    config: String,
    /// The true model, e.g. "0z 2z 1z 3z" [default: drawn from the seed].
    #[arg(long)]
    truth: Option<String>,
    /// Seed of the truth (as `simulate --seed S` draws trial 0's) and of
    /// the encoder errors [default: the config's simulation.seed].
    #[arg(long)]
    seed: Option<u64>,
    /// Control rate the modules assume, setpoints per second [default: the
    /// config's bus.control_rate].
    #[arg(long)]
    rate: Option<f64>,
    /// Seconds of robot time (divided by --speed) without a setpoint after
    /// which a tracking module holds and reports a fault [default: the
    /// config's bus.watchdog].
    #[arg(long, value_name = "SECONDS")]
    watchdog: Option<f64>,
    /// Run the modules' clocks this many times faster than real time.
    #[arg(long, default_value = "1")]
    speed: SpeedFactor,
    /// Fault injection: NODE:N makes node NODE fall silent after N setpoints.
    #[arg(long, value_name = "NODE:N")]
    mute_after: Option<String>,
    /// Fault injection: NODE:N makes node NODE restart (power-on state)
    /// instead of answering its setpoint N + 1.
    #[arg(long, value_name = "NODE:N")]
    reboot_after: Option<String>,
    /// Chance that a test's collision sensor reports a contact on a free
    /// move, 0 to 1 [default: the config's simulation.false_contact_rate].
    #[arg(long, value_name = "P")]
    false_contact_rate: Option<f32>,
    /// Chance that a test's collision sensor misses a contact, 0 to 1
    /// [default: the config's simulation.missed_contact_rate].
    #[arg(long, value_name = "P")]
    missed_contact_rate: Option<f32>,
}

/// `NODE:N` of `--FLAG`.
fn node_count(flag: &str, spec: Option<&String>) -> Result<Option<(u8, u64)>, String> {
    let Some(spec) = spec else {
        return Ok(None);
    };
    spec.split_once(':')
        .and_then(|(n, k)| Some((n.parse::<u8>().ok()?, k.parse::<u64>().ok()?)))
        .map(Some)
        .ok_or_else(|| format!("--{flag} `{spec}`: expected NODE:N"))
}

fn main() -> ExitCode {
    match run_main(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bodyschema-sim: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run_main(args: Args) -> Result<(), String> {
    let mut problem = Problem::load(&args.config).map_err(|e| e.to_string())?;
    let seed = args.seed.unwrap_or(problem.simulation.seed);
    let seeds = TrialSeeds::new(seed, 0);
    let truth = match &args.truth {
        Some(spec) => parse_truth(&problem, spec)?,
        None => trial_truth(&problem, seeds.truth).map_err(|e| e.to_string())?,
    };
    let mute_after = node_count("mute-after", args.mute_after.as_ref())?;
    let reboot_after = node_count("reboot-after", args.reboot_after.as_ref())?;
    NoiseOverride::from_flags(args.false_contact_rate, args.missed_contact_rate)?
        .apply(&mut problem);
    let noise = problem
        .sensor_noise()
        .map_err(|(key, message)| format!("{key}: {message}"))?;
    let options = SimOptions {
        seed: seeds.plant,
        mute_after,
        reboot_after,
        noise,
    };
    let overrides = ModuleOverrides {
        control_rate: args.rate,
        watchdog: args.watchdog,
    };
    let mut sim = simulator(
        &problem,
        truth,
        args.speed,
        overrides,
        &options,
        Instant::now(),
    )?;
    let mut bus = SocketCan::open(&args.iface).map_err(|e| e.to_string())?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    println!("truth: {truth}");
    println!(
        "bodyschema-sim: {} modules of {} on {} (nodes {}), {} Hz, speed x{}",
        sim.nodes().len(),
        problem.name(),
        bus.name(),
        sim.nodes()
            .iter()
            .map(|n| n.config.node.get().to_string())
            .collect::<Vec<_>>()
            .join(","),
        args.rate.unwrap_or(problem.bus.control_rate),
        args.speed.get()
    );
    run(&mut bus, &mut sim, &stop).map_err(|e| e.to_string())?;
    let report = sim.report();
    for node in &report.nodes {
        println!(
            "node {} ({}): {:?}, faults {}, setpoints {}, emergency stops {}, contacts {}",
            node.node.get(),
            node.name,
            node.state,
            node.faults,
            node.record.setpoints,
            node.record.emergency_stops,
            node.record.contacts
        );
    }
    let invalid: u64 = report.stats.invalid.values().sum();
    println!(
        "bodyschema-sim: frames received {}, sent {}, invalid {invalid}",
        report.stats.frames_received, report.stats.frames_sent
    );
    Ok(())
}
