//! Why the driver stopped: every error names the modules concerned.

use super::RETRIES;
use bodyschema_core::wire::Faults;
use std::fmt;
use std::time::Duration;

/// Why the driver stopped. Module names are in the messages.
#[derive(Debug, Clone, PartialEq)]
pub enum DriverError {
    /// Discovery timed out or found modules that are not configured.
    Discovery {
        /// `node N (name)` of each expected module that sent no heartbeat.
        missing: Vec<String>,
        /// Node ids that sent heartbeats but are not configured.
        unexpected: Vec<u8>,
        waited: Duration,
    },
    /// Modules that did not answer the info request.
    NoInfo { missing: Vec<String> },
    /// A module's info frame does not match the configuration.
    InfoMismatch { module: String, message: String },
    /// A module's heartbeat position is outside its joint limits.
    OutsideLimits { module: String, position: f64 },
    /// Modules that did not answer a setpoint in time.
    NoReply {
        modules: Vec<String>,
        sequence: u16,
        timeout: Duration,
    },
    /// A module's heartbeat stopped.
    Lost { module: String, silent: Duration },
    /// A module's heartbeat says it is in its power-on state again.
    Restarted { module: String },
    /// A module reported a fault.
    ModuleFault { module: String, faults: Faults },
    /// A module did not reach its goal in time.
    NotReached {
        module: String,
        reading: f64,
        goal: f64,
    },
    /// A module still reports a collision after backing off.
    StillInContact { modules: Vec<String> },
    /// The target is not one finite value per module.
    BadTarget,
    /// Ctrl-C, or the caller's interrupt flag.
    Interrupted,
    /// The bus failed.
    Bus(String),
    /// The driver's user went away, or gave up for a reason of its own.
    Aborted(String),
}

impl fmt::Display for DriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriverError::Discovery {
                missing,
                unexpected,
                waited,
            } => {
                write!(f, "discovery failed after {:.1} s:", waited.as_secs_f64())?;
                if !missing.is_empty() {
                    write!(f, " no heartbeat from {}", missing.join(", "))?;
                }
                if !unexpected.is_empty() {
                    if !missing.is_empty() {
                        f.write_str(";")?;
                    }
                    let nodes: Vec<String> = unexpected.iter().map(u8::to_string).collect();
                    write!(
                        f,
                        " heartbeats from node(s) {} that the configuration does not have",
                        nodes.join(", ")
                    )?;
                }
                Ok(())
            }
            DriverError::NoInfo { missing } => {
                write!(f, "no info frame from {}", missing.join(", "))
            }
            DriverError::InfoMismatch { module, message } => write!(f, "{module}: {message}"),
            DriverError::OutsideLimits { module, position } => write!(
                f,
                "{module} is at {position:.6}, outside its joint limits: move it inside by hand first"
            ),
            DriverError::NoReply {
                modules,
                sequence,
                timeout,
            } => write!(
                f,
                "{} sent no state reply to setpoint {sequence} within {} ms ({RETRIES} repeats)",
                modules.join(", "),
                timeout.as_millis()
            ),
            DriverError::Restarted { module } => write!(
                f,
                "{module} restarted during the run (its heartbeat reports the power-on state): \
                 what it did since is unknown"
            ),
            DriverError::Lost { module, silent } => write!(
                f,
                "{module} was lost: no heartbeat for {} ms",
                silent.as_millis()
            ),
            DriverError::ModuleFault { module, faults } => {
                write!(f, "{module} reports a fault: {faults}")
            }
            DriverError::NotReached {
                module,
                reading,
                goal,
            } => write!(
                f,
                "{module} did not reach its goal {goal:.6} (it reads {reading:.6})"
            ),
            DriverError::StillInContact { modules } => write!(
                f,
                "{} still report a collision after backing off to the move's start",
                modules.join(", ")
            ),
            DriverError::BadTarget => f.write_str("the target is not one finite value per module"),
            DriverError::Interrupted => f.write_str("interrupted"),
            DriverError::Bus(message) => f.write_str(message),
            DriverError::Aborted(reason) => f.write_str(reason),
        }
    }
}

impl std::error::Error for DriverError {}
