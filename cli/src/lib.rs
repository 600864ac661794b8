//! The `bodyschema` command: `simulate`, `experiment`, `identify` (on a
//! CAN bus, or `--loopback` against the module simulator in process) and
//! `check`, on top of the `bodyschema-host` library; and [`modules`], the
//! module simulator on a bus, which the `bodyschema-sim` command runs.

mod check;
mod experiment;
mod identify;
pub mod modules;
mod simulate;

use bodyschema_host::simulate::NoiseOverride;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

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
    /// Check a robot and problem before any motion: whether the start pose
    /// is free, how far the arms reach, how often random motions make
    /// contact, and which candidates no motion tried tells apart.
    Check(check::Args),
}

/// An error for the user: printed as `error: ...`, exit status 1.
pub type CliError = Box<dyn std::error::Error + Send + Sync>;

impl Cli {
    pub fn run(self) -> Result<(), CliError> {
        match self.command {
            Command::Simulate(args) => simulate::run(args),
            Command::Experiment(args) => experiment::run(args),
            Command::Identify(args) => identify::run(args),
            Command::Check(args) => check::run(args),
        }
    }
}

/// What the length of a progress bar is: the count the run will reach
/// (trials), or the most it may reach (tests until an iteration limit,
/// where a stop rule usually ends the run long before).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Total {
    Known,
    AtMost,
}

/// Progress on stderr: a bar on a terminal; otherwise (a log file, CI) a
/// line every [`PLAIN_INTERVAL`] with the count done, the time elapsed and
/// an estimate of the time left, so that a long run shows it is alive.
pub(crate) fn progress_bar(
    len: u64,
    label: &str,
    unit: &'static str,
    total: Total,
) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    let template = match total {
        Total::Known => "{prefix:>16} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}",
        Total::AtMost => {
            "{prefix:>16} [{bar:40}] {pos}/{len} (at most) {elapsed_precise} eta at most {eta}"
        }
    };
    let style = indicatif::ProgressStyle::with_template(template)
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(label.to_string());
    if !std::io::stderr().is_terminal() {
        plain_progress(&bar, label.to_string(), unit, total);
    }
    bar
}

/// How often progress is printed when stderr is not a terminal.
pub const PLAIN_INTERVAL: Duration = Duration::from_secs(5);

/// Prints [`plain_line`]s for `bar` until it is finished or dropped.
fn plain_progress(bar: &indicatif::ProgressBar, label: String, unit: &'static str, kind: Total) {
    let weak = bar.downgrade();
    let started = Instant::now();
    std::thread::spawn(move || {
        let mut next = started + PLAIN_INTERVAL;
        loop {
            std::thread::sleep(Duration::from_millis(100));
            let Some(bar) = weak.upgrade() else {
                return;
            };
            if bar.is_finished() {
                return;
            }
            let now = Instant::now();
            if now < next {
                continue;
            }
            next += PLAIN_INTERVAL;
            let total = bar.length().unwrap_or(0);
            eprintln!(
                "{}",
                plain_line(&label, unit, bar.position(), total, kind, now - started)
            );
        }
    });
}

/// One progress line: `baxter-order: 37/100 trials, 1m 12s elapsed, about
/// 2m 03s left`. The estimate assumes the rest goes at the pace so far.
pub fn plain_line(
    label: &str,
    unit: &str,
    done: u64,
    total: u64,
    kind: Total,
    elapsed: Duration,
) -> String {
    let (unit_bound, left_bound) = match kind {
        Total::Known => ("", "about"),
        Total::AtMost => (" (at most)", "at most"),
    };
    let left = if done == 0 {
        "no estimate yet".to_string()
    } else {
        let rest = elapsed.as_secs_f64() * total.saturating_sub(done) as f64 / done as f64;
        format!("{left_bound} {} left", minutes(rest))
    };
    format!(
        "{label}: {done}/{total} {unit}{unit_bound}, {} elapsed, {left}",
        minutes(elapsed.as_secs_f64())
    )
}

/// `42s`, `3m 07s`, `1h 02m`.
fn minutes(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, (s % 3600) / 60),
    }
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
    /// The rates given, checked: an error names the flag and its value.
    pub fn overrides(self) -> Result<NoiseOverride, CliError> {
        Ok(NoiseOverride::from_flags(
            self.false_contact_rate,
            self.missed_contact_rate,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_progress_lines_say_done_elapsed_and_left() {
        use Total::{AtMost, Known};
        let line = |label, unit, done, total, kind, seconds| {
            plain_line(label, unit, done, total, kind, Duration::from_secs(seconds))
        };
        assert_eq!(
            line("baxter-order", "trials", 25, 100, Known, 72),
            "baxter-order: 25/100 trials, 1m 12s elapsed, about 3m 36s left"
        );
        assert_eq!(
            line("arm4", "tests", 0, 60, AtMost, 5),
            "arm4: 0/60 tests (at most), 5s elapsed, no estimate yet"
        );
        assert_eq!(
            line("x", "trials", 1, 100, Known, 3600),
            "x: 1/100 trials, 1h 00m elapsed, about 99h 00m left"
        );
        // Up to an iteration limit the estimate is a bound, and says so.
        assert_eq!(
            line("snake9", "tests", 15, 1500, AtMost, 180),
            "snake9: 15/1500 tests (at most), 3m 00s elapsed, at most 4h 57m left"
        );
    }
}
