//! bodyschema host: configuration, in-process simulation, reports, and the
//! drivers of the command-line tool. The algorithm itself lives in
//! `bodyschema-core`; everything here feeds it.

pub mod bus;
pub mod check;
pub mod cli;
pub mod config;
pub mod experiment;
pub mod log;
pub mod output;
pub mod plot;
pub mod robot;
pub mod simulate;
pub mod space;
