//! bodyschema-host: the Linux library behind the `bodyschema` command:
//! configuration, in-process simulation, experiments and reports, the CAN
//! buses and the robot driver. The algorithm itself lives in
//! `bodyschema-core`; everything here feeds it. The command line is the
//! `bodyschema` crate (`cli/`).

pub mod bus;
pub mod check;
pub mod config;
pub mod experiment;
pub mod identifier;
pub mod log;
pub mod output;
pub mod plot;
pub mod robot;
pub mod seeds;
pub mod simulate;
pub mod space;
