//! bodyschema-sim: every module of a configured chain as a CAN node on one
//! bus, the "robot" that `bodyschema identify` drives when there is no
//! hardware.
//!
//! Each node sends heartbeats at 10 Hz and one state reply per setpoint,
//! tracks its setpoint within its velocity limit, reports its encoder
//! reading (within ±Δq of the true position), raises the collision flag
//! from the core's [`Plant`](bodyschema_core::plant::Plant) (motion blocks
//! at contact; the flag stays raised until the joint is commanded back into
//! free space), runs a watchdog and obeys the emergency stop: the module
//! behaviour of `docs/protocol.md`.
//!
//! - [`node`]: one module's state and encoder;
//! - [`sim`]: all modules and the plant, sans I/O;
//! - [`run`]: the I/O loop on any [`Bus`] (SocketCAN or the in-process
//!   loopback bus, the same code path);
//! - [`parse_truth`]: the `--truth` model syntax.
//!
//! Motion advances per setpoint received (one control period each), never
//! per clock tick, so a run's result does not depend on scheduling; only
//! heartbeats and the watchdog read the clock, scaled by the speed factor
//! (`bodyschema_host::bus::timing`).

pub mod node;
pub mod sim;

pub use sim::{NodeSummary, SimOptions, SimReport, SimStats, Simulator};

use bodyschema_core::kinematics::{Axis, Model, Slot};
use bodyschema_host::bus::{Bus, BusError, Frame};
use bodyschema_host::config::Problem;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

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
    use bodyschema_core::space::ModelSpace;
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
            bodyschema_host::config::SpaceName::Order => {
                "a permutation of each arm's own modules, each with its own axis"
            }
            bodyschema_host::config::SpaceName::Axes => {
                "every module at its own position, the known axes as built"
            }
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
