//! The command line: `simulate`, `experiment` and `identify`.

mod experiment;
mod identify;
mod simulate;

use clap::{Parser, Subcommand};

/// Identify a modular robot arm's module order or joint axes from its
/// collision sensors.
#[derive(Debug, Parser)]
#[command(name = "bodyschema", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run seeded trials in process against a simulated robot and print a
    /// Table II row.
    Simulate(simulate::Args),
    /// Run a paper's table of configurations and set the results beside the
    /// paper's: CSV, JSON, markdown and SVG figures.
    Experiment(experiment::Args),
    /// Identify the robot on a CAN bus: discover the modules, stream the
    /// identifier's tests as setpoints, print the model.
    Identify(identify::Args),
}

/// An error for the user: printed as `error: ...`, exit status 1.
pub type CliError = Box<dyn std::error::Error + Send + Sync>;

impl Cli {
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            Command::Simulate(args) => simulate::run(args),
            Command::Experiment(args) => experiment::run(args),
            Command::Identify(args) => identify::run(args),
        }
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub(crate) fn progress_bar(len: u64, label: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template(
        "{prefix:>16} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    bar
}

/// A rayon pool of `threads` threads (0: one per core).
pub(crate) fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, CliError> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?)
}
