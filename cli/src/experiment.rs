use super::{CliError, NoiseArgs, Total, progress_bar, thread_pool};
use bodyschema_host::config::{SpaceName, StrategyName, check_trials};
use bodyschema_host::experiment::{Machine, Report, RowSpec, Spec, report, run_row};
use bodyschema_host::output::check_dir;
use clap::Subcommand;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    which: Which,
}

#[derive(Debug, Subcommand)]
enum Which {
    /// The paper's Table II and Fig. 3: order with μ+λ ∈ {48, 90}, axes with
    /// μ+λ ∈ {30, 60}, each with α ∈ {1, 5}, Table I parameters. Writes
    /// results.csv, results.json, table2.md, fig3a.svg and fig3b.svg.
    Table2(RunArgs),
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// Trials per configuration [default: Table I's, 100].
    #[arg(long)]
    trials: Option<usize>,
    /// Seed of every configuration [default: the experiment file's].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Directory for the results (created if missing).
    #[arg(long, default_value = "out/table2")]
    out: PathBuf,
    /// Experiment file: configurations, the paper's numbers, figures.
    #[arg(long, default_value = "embedded:paper-table2.toml")]
    spec: String,
    /// Run only the configurations of one space.
    #[arg(long, value_enum)]
    space: Option<SpaceArg>,
    /// Strategy of every configuration [default: each problem file's; the
    /// shipped table2 files name `paper`].
    #[arg(long, value_enum)]
    strategy: Option<StrategyName>,
    #[command(flatten)]
    noise: NoiseArgs,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum SpaceArg {
    Order,
    Axes,
}

pub fn run(args: Args) -> Result<(), CliError> {
    match args.which {
        Which::Table2(args) => table(args),
    }
}

fn table(args: RunArgs) -> Result<(), CliError> {
    let mut spec = Spec::load(&args.spec)?;
    if let Some(space) = args.space {
        let space = match space {
            SpaceArg::Order => SpaceName::Order,
            SpaceArg::Axes => SpaceName::Axes,
        };
        spec.rows.retain(|r| r.space == space);
    }
    if let Some(strategy) = args.strategy {
        for row in &mut spec.rows {
            row.strategy = Some(strategy);
        }
    }
    let noise = args.noise.overrides()?;
    for row in &mut spec.rows {
        row.noise = noise;
    }
    let trials = args.trials.unwrap_or(spec.table1.trials);
    check_trials(trials).map_err(|message| format!("--trials {trials}: {message}"))?;
    check_dir("--out", &args.out)?;
    let seed = args.seed.unwrap_or(spec.seed);
    // Every row's problem loads before the first trial runs.
    for row in &spec.rows {
        row.problem()?;
    }
    let pool = thread_pool(args.threads)?;
    let machine = Machine::detect(pool.current_num_threads());
    eprintln!(
        "{}: {} configurations × {trials} trials, seed {seed}, {} threads",
        spec.name,
        spec.rows.len(),
        machine.threads
    );
    let started = Instant::now();
    let mut rows = Vec::new();
    for row in &spec.rows {
        rows.push(run_one(&pool, &spec, row, trials, seed)?);
    }
    let report = Report {
        spec,
        trials,
        seed,
        machine,
        rows,
        total_wall_s: started.elapsed().as_secs_f64(),
    };
    let written = report::write_all(&report, &args.out)?;
    let checks = report.checks();
    println!("{}", report::markdown(&report));
    for path in &written {
        eprintln!("wrote {}", path.display());
    }
    let failed: Vec<_> = checks.iter().filter(|c| !c.pass).collect();
    if !failed.is_empty() {
        // A report, not a test: the failures are printed, the exit status is 0.
        eprintln!("\n{} of {} checks FAIL:", failed.len(), checks.len());
        for check in failed {
            eprintln!("  {check}");
        }
    }
    Ok(())
}

fn run_one(
    pool: &rayon::ThreadPool,
    spec: &Spec,
    row: &RowSpec,
    trials: usize,
    seed: u64,
) -> Result<bodyschema_host::experiment::RowResult, CliError> {
    let bar = progress_bar(trials as u64, &row.label(), "trials", Total::Known);
    let result = pool.install(|| run_row(spec, row, trials, seed, &|_| bar.inc(1)))?;
    let s = &result.summary;
    bar.finish();
    eprintln!(
        "{:>16}: {:.0} % success, {:.1} s",
        row.label(),
        s.success_rate * 100.0,
        s.wall_s
    );
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::CliError;
    use crate::Cli;
    use clap::Parser;

    /// A four-row experiment on the 4-module test arm (M = 24).
    const SPEC: &str = r#"
name = "small"
title = "A small table"
seed = 3
tolerance_pp = 15.0

[table1]
trials = 100
max_iterations = 10
children_per_parent = 5
tournament_divisor = 1
beta = 5
gamma_divisor = 3
tests_per_iteration = { order = 30, axes = 10 }

[[figure]]
file = "small.svg"
space = "order"
title = "order of 4 modules"

[[row]]
space = "order"
config = "embedded:arm4-order.toml"
population = 6
alpha = 1
paper = { success = 50, h_abs = [1, 1], models = [20, 5], model_rate = 80, tests = [40, 20], length = [40, 20] }

[[row]]
space = "order"
config = "embedded:arm4-order.toml"
population = 6
alpha = 5
paper = { success = 60, h_abs = [1, 1], models = [20, 5], model_rate = 80, tests = [40, 20], length = [40, 20] }

[[row]]
space = "order"
config = "embedded:arm4-order.toml"
population = 12
alpha = 1
paper = { success = 70, h_abs = [1, 1], models = [20, 5], model_rate = 80, tests = [40, 20], length = [40, 20] }

[[row]]
space = "order"
config = "embedded:arm4-order.toml"
population = 12
alpha = 5
paper = { success = 80, h_abs = [1, 1], models = [20, 5], model_rate = 80, tests = [40, 20], length = [40, 20] }
"#;

    #[test]
    fn table_command_writes_every_output() -> Result<(), CliError> {
        let dir =
            std::env::temp_dir().join(format!("bodyschema-experiment-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let spec = dir.join("small.toml");
        std::fs::write(&spec, SPEC)?;
        let out = dir.join("out");
        let args = [
            "bodyschema",
            "experiment",
            "table2",
            "--trials",
            "3",
            "--threads",
            "2",
            "--spec",
        ];
        let cli = Cli::try_parse_from(args.iter().map(|s| s.to_string()).chain([
            spec.display().to_string(),
            "--out".into(),
            out.display().to_string(),
        ]))?;
        cli.run()?;
        let files = ["results.csv", "results.json", "small.md", "small.svg"];
        for file in files {
            assert!(out.join(file).is_file(), "{file} missing");
        }
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv"))?
                .lines()
                .count(),
            5
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("results.json"))?)?;
        assert_eq!(json.pointer("/trials").and_then(|v| v.as_u64()), Some(3));
        assert_eq!(
            json.pointer("/rows")
                .and_then(|v| v.as_array())
                .map(Vec::len),
            Some(4)
        );
        let markdown = std::fs::read_to_string(out.join("small.md"))?;
        // arm4-order.toml runs 10 tests per iteration, Table I 30.
        assert!(
            markdown.contains("tests per iteration = 10 (Table I: 30)"),
            "{markdown}"
        );
        assert!(markdown.contains("| order | 12 | 5 | ours |"));
        let svg = std::fs::read_to_string(out.join("small.svg"))?;
        assert!(svg.contains("μ+λ = 12, α = 5"));
        std::fs::remove_dir_all(&dir)?;
        Ok(())
    }

    #[test]
    fn zero_trials_is_an_error() {
        let cli = Cli::try_parse_from(["bodyschema", "experiment", "table2", "--trials", "0"]);
        assert!(cli.is_ok_and(|cli| cli.run().is_err_and(|e| e.to_string().contains("--trials"))));
    }
}
