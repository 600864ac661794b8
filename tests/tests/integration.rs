//! The integration tests, one test binary (each binary links the whole
//! stack): one module per concern. `identify_loopback` is a binary of its
//! own, because the command installs the process's Ctrl-C handler.

mod bad_input;
mod loopback_bus_faults;
mod loopback_faults;
mod loopback_identify;
mod mcu_problems;
mod random_robots;
mod shipped_robots;
mod socketcan_errors;
mod statistical;
mod vcan;
