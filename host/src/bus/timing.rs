//! Robot time and wall-clock time: the speed factor.
//!
//! The module simulator can run the modules' motion `S` times faster than
//! real time, and the host honours the same factor. Motion itself does not
//! read a clock at all: every setpoint a module receives is one control
//! period of robot time, so a run's result does not depend on thread
//! scheduling. Only the periodic and timeout parts read the wall clock, and
//! those are divided by `S`:
//!
//! - the modules' heartbeat period and watchdog,
//! - the host's control-rate pacing, reply and heartbeat-loss timeouts.
//!
//! Operating-system scheduling does not speed up with `S`, so every scaled
//! duration has a wall-clock floor ([`Floor`]): with a large factor the host
//! runs the control loop in lock-step (as fast as the modules reply) while
//! the timeouts stay long enough that a busy machine does not trip them.

use std::time::Duration;

/// How many times faster than real time the robot runs; 1 for a real robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedFactor(f64);

/// The wall-clock floors of scaled durations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Floor {
    /// Periodic messages (heartbeats): 5 ms.
    Period,
    /// The host's hold stream between moves: 1 ms.
    Keepalive,
    /// Timeouts (reply, heartbeat loss, watchdog): 250 ms.
    Timeout,
    /// No floor (the control-rate pacing).
    None,
}

impl Floor {
    pub const fn duration(self) -> Duration {
        match self {
            Floor::Period => Duration::from_millis(5),
            Floor::Keepalive => Duration::from_millis(1),
            Floor::Timeout => Duration::from_millis(250),
            Floor::None => Duration::ZERO,
        }
    }
}

impl SpeedFactor {
    /// Real time.
    pub const REAL_TIME: SpeedFactor = SpeedFactor(1.0);

    /// `None` unless `factor` is finite and at least 1e-3.
    pub fn new(factor: f64) -> Option<SpeedFactor> {
        (factor.is_finite() && factor >= 1e-3).then_some(SpeedFactor(factor))
    }

    pub fn get(self) -> f64 {
        self.0
    }

    /// The wall-clock length of `robot_seconds` of robot time, at least
    /// `floor`.
    pub fn wall(self, robot_seconds: f64, floor: Floor) -> Duration {
        let seconds = (robot_seconds / self.0).clamp(0.0, 1.0e6);
        Duration::from_secs_f64(seconds).max(floor.duration())
    }
}

impl Default for SpeedFactor {
    fn default() -> Self {
        SpeedFactor::REAL_TIME
    }
}

impl std::str::FromStr for SpeedFactor {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        s.parse::<f64>()
            .ok()
            .and_then(SpeedFactor::new)
            .ok_or_else(|| format!("expected a speed factor >= 0.001, found `{s}`"))
    }
}
