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
//! Operating-system scheduling does not speed up with `S`, so a scaled
//! duration is never shorter than a wall-clock floor ([`Floor`]), unless
//! its real-time value already is: `wall = min(d, max(d / S, floor))`. At
//! `S = 1` every duration is exactly the configured one; with a large factor
//! the host runs the control loop in lock-step (as fast as the modules
//! reply) while the timeouts stay long enough that a busy machine does not
//! trip them.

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

    /// The wall-clock length of `robot_seconds` of robot time: divided by
    /// the factor, at least `floor`, at most the real-time length.
    pub fn wall(self, robot_seconds: f64, floor: Floor) -> Duration {
        let real = Duration::from_secs_f64(robot_seconds.clamp(0.0, 1.0e6));
        let scaled = Duration::from_secs_f64((robot_seconds / self.0).clamp(0.0, 1.0e6));
        scaled.max(floor.duration()).min(real)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_time_is_the_configured_time_and_fast_time_has_floors() {
        let real = SpeedFactor::REAL_TIME;
        assert_eq!(real.wall(0.1, Floor::Timeout), Duration::from_millis(100));
        assert_eq!(real.wall(0.01, Floor::Keepalive), Duration::from_millis(10));
        let fast = SpeedFactor::new(1000.0).unwrap_or_default();
        assert_eq!(fast.wall(0.01, Floor::None), Duration::from_micros(10));
        assert_eq!(fast.wall(0.01, Floor::Keepalive), Duration::from_millis(1));
        assert_eq!(fast.wall(0.3, Floor::Timeout), Duration::from_millis(250));
        assert_eq!(fast.wall(0.1, Floor::Timeout), Duration::from_millis(100));
        assert_eq!(fast.wall(100.0, Floor::Timeout), Duration::from_millis(250));
        let slow = SpeedFactor::new(0.5).unwrap_or_default();
        assert_eq!(slow.wall(0.1, Floor::Timeout), Duration::from_millis(100));
        assert!(SpeedFactor::new(0.0).is_none());
        assert!(SpeedFactor::new(f64::NAN).is_none());
        assert!("fast".parse::<SpeedFactor>().is_err());
        assert_eq!("1000".parse::<SpeedFactor>(), Ok(fast));
    }
}
