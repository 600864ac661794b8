//! Configuration files: TOML into core types.
//!
//! A problem file (`configs/baxter-order.toml`) names a robot file (robot
//! and world, `configs/baxter.toml`) and holds the algorithm and simulation
//! parameters. Unknown keys are errors. Every error names the file, the key
//! and what was expected, with the line where the parser knows it.
//!
//! The configs of `configs/` are also compiled in, so the binary runs
//! without them on disk (`embedded:baxter-order.toml`).
//!
//! - `source`: where the text comes from (a path or an embedded config) and
//!   TOML parsing with file, line and key in every error;
//! - `problem`: the problem file, `[problem]`, `[simulation]`, and the
//!   loaded [`Problem`];
//! - `algorithm`: `[algorithm]` and `[exact]`, and the core parameters
//!   they give;
//! - `bus`: `[bus]`;
//! - `robot`: the robot-and-world file and the loaded [`RobotSetup`].

mod algorithm;
mod bus;
mod problem;
mod robot;
mod source;
#[cfg(test)]
mod tests;

pub use algorithm::{AlgorithmSection, ExactSection, SensorPdfName, StrategyName};
pub use bus::BusSection;
pub use problem::{JointsName, MAX_TRIALS, Problem, SimulationSection, SpaceName, check_trials};
pub use robot::RobotSetup;
pub use source::{EMBEDDED, EMBEDDED_PREFIX};

use std::fmt;

/// A config that could not be used: where, which key, what was wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    pub file: String,
    pub line: Option<usize>,
    /// Dotted path of the key (`algorithm.alpha`), empty for the whole file.
    pub key: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.key.is_empty() {
            write!(f, ": key `{}`", self.key)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ConfigError {}
