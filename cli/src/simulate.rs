use super::{CliError, NoiseArgs, Total, progress_bar, thread_pool};
use bodyschema_core::identify::StopRule;
use bodyschema_host::check::structural_warnings;
use bodyschema_host::config::{Problem, StrategyName, check_trials};
use bodyschema_host::output::check_file;
use bodyschema_host::simulate::{Summary, TrialResult, run_trials};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Problem file, or `embedded:NAME` for a shipped config.
    #[arg(long, default_value = "embedded:baxter-order.toml")]
    config: String,
    /// Trials to run [default: the config's].
    #[arg(long)]
    trials: Option<usize>,
    /// Seed of the run [default: the config's].
    #[arg(long)]
    seed: Option<u64>,
    /// μ + λ; the tournament size and γ follow unless the config sets them.
    #[arg(long)]
    population: Option<usize>,
    /// α: proposals per test (1 = random motions).
    #[arg(long)]
    alpha: Option<usize>,
    /// Identification strategy [default: the config's algorithm.strategy].
    #[arg(long, value_enum)]
    strategy: Option<StrategyName>,
    /// Which rule ends a trial: `truth` (the paper's: the fittest model
    /// equals the hidden truth) or `confident` (the rule a real robot uses;
    /// success is then judged against the truth afterwards) [default:
    /// confident for the exact strategy, truth for the paper's].
    #[arg(long, value_enum)]
    stop_rule: Option<StopRuleArg>,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Write the summary as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    noise: NoiseArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum StopRuleArg {
    Truth,
    Confident,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let noise = args.noise.overrides()?;
    let mut problem = Problem::load(&args.config)?;
    noise.apply(&mut problem);
    if let Some(population) = args.population {
        problem.algorithm.population = population;
    }
    if let Some(alpha) = args.alpha {
        problem.algorithm.alpha = alpha;
    }
    if let Some(strategy) = args.strategy {
        problem.algorithm.strategy = strategy;
    }
    let params = problem
        .params(match (args.stop_rule, problem.algorithm.strategy) {
            (Some(StopRuleArg::Truth), _) | (None, StrategyName::Paper) => StopRule::Truth,
            (Some(StopRuleArg::Confident), _) | (None, StrategyName::Exact) => StopRule::Confident,
        })
        .map_err(|(key, message)| {
            let flag = match key {
                "algorithm.population" => args.population.map(|v| ("--population", v)),
                "algorithm.alpha" => args.alpha.map(|v| ("--alpha", v)),
                _ => None,
            };
            match flag {
                Some((flag, value)) => format!("{flag} {value}: {message}"),
                None => format!("{}: key `{key}`: {message}", problem.source),
            }
        })?;
    if let Some(trials) = args.trials {
        check_trials(trials).map_err(|message| format!("--trials {trials}: {message}"))?;
    }
    let trials = args.trials.unwrap_or(problem.simulation.trials);
    let seed = args.seed.unwrap_or(problem.simulation.seed);
    if let Some(path) = &args.json {
        check_file("--json", path)?;
    }
    for warning in structural_warnings(&problem) {
        eprintln!("warning: {warning}");
    }

    let bar = progress_bar(trials as u64, &problem.name(), "trials", Total::Known);
    let started = Instant::now();
    let results = thread_pool(args.threads)?
        .install(|| run_trials(&problem, &params, seed, trials, &|_| bar.inc(1)))?;
    bar.finish_and_clear();
    let summary = Summary::new(
        &problem,
        &params,
        seed,
        &results,
        started.elapsed().as_secs_f64(),
    );

    println!(
        "{}: {} space, M = {}, strategy {}, μ+λ = {}, α = {}, {} trials, seed {}",
        summary.config,
        summary.space,
        summary.model_space_size,
        summary.strategy,
        summary.population,
        summary.alpha,
        trials,
        seed
    );
    println!(
        "joints: {} reading, mutation rate {:.4}",
        summary.joints, summary.mutation_rate
    );
    if summary.false_contact_rate > 0.0 || summary.missed_contact_rate > 0.0 {
        println!(
            "collision sensor: false contacts {:.2} %, missed contacts {:.2} %: {:.2} % of all tests wrong",
            summary.false_contact_rate * 100.0,
            summary.missed_contact_rate * 100.0,
            summary.sensor_error_rate * 100.0
        );
    }
    println!(
        "| space | μ+λ | α | success % | h_abs(φ_g) | cand. models | cand. model rate % | tests performed | total test length [rad] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!("{}", summary.table_row());
    println!(
        "test length per test {:.2} rad, collisions {:.1} % of tests, iterations {:.1}",
        summary.test_length_per_test,
        summary.collision_rate * 100.0,
        summary.iterations
    );
    println!(
        "confident stop rule: fired in {} of {} trials, on the truth in {} ({} fired on a wrong model)",
        summary.confident_fired,
        trials,
        summary.confident_agreed,
        summary.confident_fired - summary.confident_agreed
    );
    println!(
        "tests: median {:.0}, largest {}; ended indistinguishable (exact strategy): {}, the truth among the models left in {}, the models left orders of commuting neighbours in {}",
        summary.tests_median,
        summary.tests_max,
        summary.indistinguishable,
        summary.indistinguishable_truth_left,
        summary.indistinguishable_commuting
    );
    println!("wall time {:.1} s", summary.wall_s);
    if let Some(path) = &args.json {
        let mut json = summary.to_json();
        if let Some(object) = json.as_object_mut() {
            let per_trial = results.iter().map(TrialResult::to_json).collect();
            object.insert("per_trial".into(), serde_json::Value::Array(per_trial));
        }
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}
