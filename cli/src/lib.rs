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

/// `--false-contact-rate` and `--missed-contact-rate` of `simulate`,
/// `experiment` and `bodyschema-sim`: the simulated collision sensor's
/// error rates, each a probability.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct NoiseArgs {
    /// Chance that the simulated collision sensor reports a contact on a
    /// free test, 0 to 1 [default: the config's
    /// simulation.false_contact_rate, 0].
    #[arg(long, value_name = "P")]
    pub false_contact_rate: Option<f32>,
    /// Chance that it misses the contact of a test that touches, 0 to 1
    /// [default: the config's simulation.missed_contact_rate, 0].
    #[arg(long, value_name = "P")]
    pub missed_contact_rate: Option<f32>,
}

impl NoiseArgs {
    /// The rates given, checked: an error names the flag.
    pub fn overrides(self) -> Result<bodyschema_host::simulate::NoiseOverride, CliError> {
        for (flag, rate) in [
            ("--false-contact-rate", self.false_contact_rate),
            ("--missed-contact-rate", self.missed_contact_rate),
        ] {
            if let Some(rate) = rate
                && !(0.0..=1.0).contains(&rate)
            {
                return Err(
                    format!("{flag}: expected a probability from 0 to 1, found {rate}").into(),
                );
            }
        }
        Ok(bodyschema_host::simulate::NoiseOverride {
            false_contact_rate: self.false_contact_rate,
            missed_contact_rate: self.missed_contact_rate,
        })
    }
}
