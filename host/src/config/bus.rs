//! `[bus]`: how `identify` and `bodyschema-sim` talk over CAN.

use serde::Deserialize;

/// How `identify` and `bodyschema-sim` talk over CAN (`[bus]`, optional).
/// Durations are in seconds of robot time: a speed factor S divides them
/// (see `bus::timing`), except `discovery_timeout`, which is wall-clock.
#[derive(Deserialize, Debug, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BusSection {
    /// CAN node id (1..=62) of each module, in module order; omitted:
    /// module index + 1.
    #[serde(default)]
    pub nodes: Option<Vec<u8>>,
    /// Setpoints per second per module; one setpoint is one control period.
    #[serde(default = "default_control_rate")]
    pub control_rate: f64,
    /// Fraction of each joint's velocity limit the host moves at.
    #[serde(default = "default_speed_fraction")]
    pub speed_fraction: f64,
    /// Wall-clock seconds the host waits for every module's heartbeat.
    #[serde(default = "default_discovery_timeout")]
    pub discovery_timeout: f64,
    /// A module must answer each setpoint within this time.
    #[serde(default = "default_reply_timeout")]
    pub reply_timeout: f64,
    /// A module whose heartbeat is missing this long is lost.
    #[serde(default = "default_heartbeat_timeout")]
    pub heartbeat_timeout: f64,
    /// The modules' watchdog: no setpoint for this long while tracking
    /// makes a module hold and report a fault.
    #[serde(default = "default_watchdog")]
    pub watchdog: f64,
}

fn default_control_rate() -> f64 {
    100.0
}
fn default_speed_fraction() -> f64 {
    0.5
}
fn default_discovery_timeout() -> f64 {
    3.0
}
fn default_reply_timeout() -> f64 {
    0.1
}
fn default_heartbeat_timeout() -> f64 {
    0.3
}
fn default_watchdog() -> f64 {
    0.1
}

impl Default for BusSection {
    fn default() -> Self {
        BusSection {
            nodes: None,
            control_rate: default_control_rate(),
            speed_fraction: default_speed_fraction(),
            discovery_timeout: default_discovery_timeout(),
            reply_timeout: default_reply_timeout(),
            heartbeat_timeout: default_heartbeat_timeout(),
            watchdog: default_watchdog(),
        }
    }
}

impl BusSection {
    /// The node id of each of `modules` modules.
    pub fn node_ids(&self, modules: usize) -> Vec<u8> {
        match &self.nodes {
            Some(nodes) => nodes.clone(),
            None => (1..=modules).map(|n| n.min(255) as u8).collect(),
        }
    }

    /// On error: the offending key and what was expected.
    pub fn validate(&self, modules: usize) -> Result<(), (&'static str, String)> {
        let nodes = self.node_ids(modules);
        if nodes.len() != modules {
            return Err((
                "bus.nodes",
                format!(
                    "expected {modules} node ids, one per module, found {}",
                    nodes.len()
                ),
            ));
        }
        if let Some(bad) = nodes.iter().find(|n| !(1..=62).contains(*n)) {
            return Err((
                "bus.nodes",
                format!("expected node ids in 1..=62, found {bad}"),
            ));
        }
        let mut sorted = nodes.clone();
        sorted.sort_unstable();
        if let Some(pair) = sorted.windows(2).find(|w| w.first() == w.get(1)) {
            return Err((
                "bus.nodes",
                format!(
                    "expected distinct node ids, found {} twice",
                    pair.first().copied().unwrap_or(0)
                ),
            ));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(self.control_rate) && self.control_rate <= 10_000.0) {
            return Err((
                "bus.control_rate",
                "expected a rate in (0, 10000] Hz".into(),
            ));
        }
        if !(positive(self.speed_fraction) && self.speed_fraction <= 1.0) {
            return Err(("bus.speed_fraction", "expected a fraction in (0, 1]".into()));
        }
        for (key, value) in [
            ("bus.discovery_timeout", self.discovery_timeout),
            ("bus.reply_timeout", self.reply_timeout),
            ("bus.heartbeat_timeout", self.heartbeat_timeout),
            ("bus.watchdog", self.watchdog),
        ] {
            if !(positive(value) && value <= 3600.0) {
                return Err((
                    key,
                    "expected a positive number of seconds (at most 3600)".into(),
                ));
            }
        }
        Ok(())
    }
}
