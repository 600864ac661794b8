//! The module simulator on a bus: [`simulator`] builds it from a problem
//! file's robot and `[bus]` section, [`run`] runs it on any [`Bus`]
//! (SocketCAN or the in-process loopback bus, the same code path), and
//! [`parse_truth`] reads the `--truth` model syntax. Used by the
//! `bodyschema-sim` command and `bodyschema identify --loopback`.
//!
//! The simulator itself (`bodyschema_sim`) depends on the core alone; the
//! configuration, the wall clock (scaled by the speed factor,
//! `bodyschema_host::bus::timing`) and the bus are here.

use bodyschema_core::kinematics::{Axis, Model, Slot};
use bodyschema_core::space::ModelSpace;
use bodyschema_core::wire::{self, NodeId};
use bodyschema_host::bus::timing::{Floor, SpeedFactor};
use bodyschema_host::bus::{Bus, BusError, Frame};
use bodyschema_host::config::{Problem, SpaceName};
use bodyschema_sim::{SimOptions, SimSetup, Simulator};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// `bodyschema-sim`'s overrides of the problem file's `[bus]` section
/// (omitted: the file's).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ModuleOverrides {
    /// `--rate`: setpoints per second the modules assume
    /// (`bus.control_rate`).
    pub control_rate: Option<f64>,
    /// `--watchdog`: robot seconds without a setpoint after which a tracking
    /// module holds and reports a fault (`bus.watchdog`).
    pub watchdog: Option<f64>,
}

/// The modules of `problem` at its start configuration, with `truth` as the
/// true model, their clocks `speed` times faster than real time, with the
/// `[bus]` values of `overrides` where given. Errors: the truth is not in
/// the space or touches something at the start, or the `[bus]` section is
/// invalid (naming the flag, `--rate` or `--watchdog`, when its value is
/// the cause).
pub fn simulator(
    problem: &Problem,
    truth: Model,
    speed: SpeedFactor,
    overrides: ModuleOverrides,
    options: &SimOptions,
    now: Instant,
) -> Result<Simulator, String> {
    if problem.space.rank(&truth).is_none() {
        return Err(format!(
            "the truth {truth} is not a model of {}'s {:?} space",
            problem.name(),
            problem.space_name
        )
        .to_lowercase());
    }
    let setup = &problem.setup;
    let mut bus = problem.bus.clone();
    bus.control_rate = overrides.control_rate.unwrap_or(bus.control_rate);
    bus.watchdog = overrides.watchdog.unwrap_or(bus.watchdog);
    let modules = setup.robot.module_count();
    bus.validate(modules).map_err(|(key, message)| {
        let flag = [
            ("bus.control_rate", "--rate", overrides.control_rate),
            ("bus.watchdog", "--watchdog", overrides.watchdog),
        ]
        .into_iter()
        .find_map(|(k, flag, value)| value.filter(|_| k == key).map(|v| (flag, v)));
        match flag {
            Some((flag, value)) => format!("{flag} {value}: {message}"),
            None => format!("{}: key `{key}`: {message}", problem.source),
        }
    })?;
    let nodes = bus
        .node_ids(modules)
        .into_iter()
        .map(|raw| NodeId::new(raw).ok_or_else(|| format!("bad node id {raw}")))
        .collect::<Result<Vec<_>, _>>()?;
    let names = (0..modules)
        .map(|index| {
            setup
                .module_names
                .get(index)
                .cloned()
                .unwrap_or_else(|| format!("module {index}"))
        })
        .collect();
    let heartbeat = f64::from(wire::HEARTBEAT_PERIOD_MS) / 1000.0;
    let sim_setup = SimSetup {
        robot: setup.robot.clone(),
        world: setup.world.clone(),
        start: setup.start,
        nodes,
        names,
        plant_increment: problem.simulation.plant_increment,
        sensor: problem.sensor_pdf(),
        period: 1.0 / bus.control_rate,
        heartbeat: speed.wall(heartbeat, Floor::Period),
        watchdog: speed.wall(bus.watchdog, Floor::Timeout),
    };
    Simulator::new(sim_setup, truth, options, now)
}

/// Longest the loop waits for a frame before it looks at the stop flag.
const MAX_WAIT: Duration = Duration::from_millis(20);

/// Runs `sim` on `bus` until `stop` is set; then takes the frames already
/// queued (an emergency stop sent just before the stop is obeyed) and
/// returns. A bus-off transmitter loses what the modules send; any other
/// bus error ends the run.
pub fn run(bus: &mut dyn Bus, sim: &mut Simulator, stop: &AtomicBool) -> Result<(), BusError> {
    let mut out: Vec<Frame> = Vec::new();
    let send = |bus: &mut dyn Bus, out: &mut Vec<Frame>| -> Result<(), BusError> {
        for frame in out.drain(..) {
            match bus.send(&frame) {
                // The modules' transmitters are off the bus; they still
                // listen (and obey the emergency stop).
                Err(BusError::BusOff { .. }) => {}
                other => other?,
            }
        }
        Ok(())
    };
    loop {
        // Everything that has arrived first, then the clocks: a thread that
        // was descheduled for a while must not trip a watchdog whose
        // setpoints are waiting in its queue.
        while let Some(frame) = bus.receive(Duration::ZERO)? {
            sim.handle_frame(Instant::now(), &frame, &mut out);
            send(bus, &mut out)?;
        }
        if stop.load(Ordering::Relaxed) {
            return Ok(());
        }
        let now = Instant::now();
        let deadline = sim.poll(now, &mut out);
        send(bus, &mut out)?;
        let wait = deadline.saturating_duration_since(now).min(MAX_WAIT);
        if let Some(frame) = bus.receive(wait)? {
            sim.handle_frame(Instant::now(), &frame, &mut out);
            send(bus, &mut out)?;
        }
    }
}

/// Parses a model in the `Model` display syntax, `0z 2z 1z 3z` or
/// `[0z 2z 1z 3z]`: one module index per chain position, with its axis (`x`,
/// `y`, `z`; omitted: the module's own), and checks it is in the problem's
/// space.
pub fn parse_truth(problem: &Problem, spec: &str) -> Result<Model, String> {
    let robot = &problem.setup.robot;
    let text = spec.trim();
    let text = text.strip_prefix('[').unwrap_or(text);
    let text = text.strip_suffix(']').unwrap_or(text);
    let mut slots = Vec::new();
    for token in text.split([' ', ',']).filter(|t| !t.is_empty()) {
        let digits = token.trim_end_matches(|c: char| c.is_ascii_alphabetic());
        let axis_text = token.get(digits.len()..).unwrap_or("");
        let module: u8 = digits
            .parse()
            .map_err(|_| format!("`{token}`: expected a module index and an axis, e.g. `2z`"))?;
        let nominal = robot
            .module(usize::from(module))
            .ok_or_else(|| format!("`{token}`: the robot has no module {module}"))?
            .joint
            .axis;
        let axis = match axis_text {
            "" => nominal,
            "x" | "X" => Axis::X,
            "y" | "Y" => Axis::Y,
            "z" | "Z" => Axis::Z,
            other => {
                return Err(format!(
                    "`{token}`: unknown axis `{other}` (expected x, y or z)"
                ));
            }
        };
        slots.push(Slot { module, axis });
    }
    if slots.len() != robot.module_count() {
        return Err(format!(
            "`{spec}`: expected {} chain positions, found {}",
            robot.module_count(),
            slots.len()
        ));
    }
    let model = Model::from_slots(&slots).ok_or_else(|| format!("`{spec}`: too many positions"))?;
    if problem.space.rank(&model).is_none() {
        let hint = match problem.space_name {
            SpaceName::Order => "a permutation of each arm's own modules, each with its own axis",
            SpaceName::Axes => "every module at its own position, the known axes as built",
        };
        return Err(format!(
            "`{spec}` is not a model of {}'s space (expected {hint})",
            problem.name()
        ));
    }
    Ok(model)
}

#[cfg(test)]
mod tests;
