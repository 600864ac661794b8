//! What the robot driver needs to know, from a problem file's `[bus]`
//! section, its robot, and command-line overrides.

use super::driver::RETRIES;
use crate::bus::timing::{Floor, SpeedFactor};
use crate::config::Problem;
use bodyschema_core::wire::{self, ModuleKind, NodeId};
use std::time::Duration;

/// One module as the driver addresses it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleSpec {
    pub node: NodeId,
    pub name: String,
    pub kind: ModuleKind,
    /// Joint limits in wire units (µrad or µm), rounded inwards so that a
    /// clamped setpoint never lies outside the configured `f32` limits.
    pub lower: i32,
    pub upper: i32,
    /// The speed the host moves this joint at: `speed_fraction` × its
    /// velocity limit, in rad/s or m/s (robot time).
    pub speed: f64,
    /// The same as the setpoint's speed-limit field (mrad/s or mm/s).
    pub speed_limit: u16,
}

/// Command-line overrides of the `[bus]` section, and the retry interval.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BusOverrides {
    pub control_rate: Option<f64>,
    pub speed_fraction: Option<f64>,
    pub discovery_timeout: Option<f64>,
    pub reply_timeout: Option<f64>,
    pub heartbeat_timeout: Option<f64>,
    /// Robot seconds between the repeats of an unanswered tick or info
    /// request, at most the reply timeout; no flag sets it [default: the
    /// reply timeout / (`RETRIES` + 1)]. Lets the loopback tests wait long
    /// for a reply (a busy machine's scheduling) and still repeat a lost
    /// frame as soon as by default.
    pub retry_interval: Option<f64>,
}

/// Everything the driver's state machine is configured with.
#[derive(Debug, Clone, PartialEq)]
pub struct DriverConfig {
    pub modules: Vec<ModuleSpec>,
    /// Robot seconds per control period (one setpoint per module).
    pub period: f64,
    pub speed: SpeedFactor,
    /// Wall time between control ticks while moving (no floor: with a large
    /// speed factor the loop runs in lock-step with the replies).
    pub tick_wall: Duration,
    /// Wall time between hold ticks while the identifier computes.
    pub keepalive_wall: Duration,
    pub reply_timeout: Duration,
    /// Wall time between the repeats of an unanswered tick or info request.
    pub retry_interval: Duration,
    pub heartbeat_timeout: Duration,
    /// Wall-clock, not scaled.
    pub discovery_timeout: Duration,
    /// After the last module appears, how long to listen for unexpected ones.
    pub discovery_grace: Duration,
    /// Control periods a move may take beyond its planned line to reach its
    /// goal before the driver gives up.
    pub settle_periods: u32,
    /// How close (wire units) a reading must be to its goal.
    pub tolerance: i32,
}

impl DriverConfig {
    /// From a loaded problem; on error, a message naming the key.
    pub fn new(
        problem: &Problem,
        speed: SpeedFactor,
        overrides: &BusOverrides,
    ) -> Result<DriverConfig, String> {
        let mut bus = problem.bus.clone();
        bus.control_rate = overrides.control_rate.unwrap_or(bus.control_rate);
        bus.speed_fraction = overrides.speed_fraction.unwrap_or(bus.speed_fraction);
        bus.discovery_timeout = overrides.discovery_timeout.unwrap_or(bus.discovery_timeout);
        bus.reply_timeout = overrides.reply_timeout.unwrap_or(bus.reply_timeout);
        bus.heartbeat_timeout = overrides.heartbeat_timeout.unwrap_or(bus.heartbeat_timeout);
        let robot = &problem.setup.robot;
        bus.validate(robot.module_count())
            .map_err(|(key, message)| {
                let flag = [
                    ("bus.control_rate", "--rate", overrides.control_rate),
                    (
                        "bus.speed_fraction",
                        "--speed-fraction",
                        overrides.speed_fraction,
                    ),
                    (
                        "bus.discovery_timeout",
                        "--discovery-timeout",
                        overrides.discovery_timeout,
                    ),
                    (
                        "bus.reply_timeout",
                        "--reply-timeout",
                        overrides.reply_timeout,
                    ),
                    (
                        "bus.heartbeat_timeout",
                        "--heartbeat-timeout",
                        overrides.heartbeat_timeout,
                    ),
                ]
                .into_iter()
                .find_map(|(k, flag, value)| value.filter(|_| k == key).map(|v| (flag, v)));
                match flag {
                    Some((flag, value)) => format!("{flag} {value}: {message}"),
                    None => format!("{}: key `{key}`: {message}", problem.source),
                }
            })?;
        let mut modules = Vec::new();
        for ((index, module), raw) in robot
            .modules()
            .iter()
            .enumerate()
            .zip(bus.node_ids(robot.module_count()))
        {
            let name = problem
                .setup
                .module_names
                .get(index)
                .cloned()
                .unwrap_or_else(|| format!("module {index}"));
            let node = NodeId::new(raw).ok_or_else(|| format!("bad node id {raw}"))?;
            let joint = &module.joint;
            let bad_limits =
                || format!("{name}: joint limits do not fit the wire's i32 micro-units");
            let lower = wire::lower_limit_to_micro(joint.lower).map_err(|_| bad_limits())?;
            let upper = wire::upper_limit_to_micro(joint.upper).map_err(|_| bad_limits())?;
            let speed = f64::from(joint.max_velocity) * bus.speed_fraction;
            if speed.is_nan() || speed <= 0.0 {
                return Err(format!(
                    "{name}: the joint's velocity limit is 0: it cannot move"
                ));
            }
            let speed_limit = wire::speed_to_milli(speed as f32)
                .map_err(|e| format!("{name}: speed limit: {e}"))?;
            modules.push(ModuleSpec {
                node,
                name,
                kind: ModuleKind::from(joint.kind),
                lower,
                upper,
                speed,
                speed_limit,
            });
        }
        let period = 1.0 / bus.control_rate;
        let heartbeat = f64::from(wire::HEARTBEAT_PERIOD_MS) / 1000.0;
        let reply_timeout = speed.wall(bus.reply_timeout, Floor::Timeout);
        let retry_interval = match overrides.retry_interval {
            None => reply_timeout / (RETRIES + 1),
            Some(seconds) if seconds.is_finite() && seconds > 0.0 => {
                speed.wall(seconds, Floor::Keepalive).min(reply_timeout)
            }
            Some(seconds) => {
                return Err(format!(
                    "retry interval {seconds}: expected a positive number of seconds"
                ));
            }
        };
        Ok(DriverConfig {
            modules,
            period,
            speed,
            tick_wall: speed.wall(period, Floor::None),
            keepalive_wall: speed.wall(period, Floor::Keepalive),
            reply_timeout,
            retry_interval,
            heartbeat_timeout: speed.wall(bus.heartbeat_timeout, Floor::Timeout),
            discovery_timeout: Duration::from_secs_f64(bus.discovery_timeout),
            discovery_grace: speed
                .wall(1.5 * heartbeat, Floor::Period)
                .max(Duration::from_millis(20)),
            // Two seconds of robot time.
            settle_periods: (2.0 * bus.control_rate).ceil().max(10.0) as u32,
            tolerance: 2,
        })
    }

    /// The module index of `node`.
    pub fn index_of(&self, node: NodeId) -> Option<usize> {
        self.modules.iter().position(|m| m.node == node)
    }

    /// `node (name)` for messages.
    pub fn label(&self, index: usize) -> String {
        match self.modules.get(index) {
            Some(m) => format!("node {} ({})", m.node.get(), m.name),
            None => format!("module {index}"),
        }
    }
}
