//! Experiments: a table of configurations run as seeded trials, set beside
//! the numbers a paper reports for them.
//!
//! An experiment file (`configs/paper-table2.toml`, compiled in as
//! `embedded:paper-table2.toml`) holds the paper's constant parameters
//! (Table I), its rows (a problem file, μ + λ, α and the paper's results)
//! and its figures. Running it gives one [`simulate::Summary`] per row;
//! [`checks`] evaluates the claims the rows must support and [`report`]
//! writes CSV, JSON, markdown and SVG.
//!
//! Not here: the trials themselves ([`crate::simulate`]), progress bars and
//! threads (the CLI).

pub mod checks;
pub mod report;

use crate::config::{Problem, SpaceName, StrategyName};
use crate::simulate::{self, NoiseOverride, Summary, TrialResult};
use bodyschema_core::identify::{Params, StopRule};
use serde::Deserialize;
use std::path::Path;
use std::time::Instant;

/// An error for the caller to print.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The experiment files shipped in `configs/`, by name.
pub const EMBEDDED: &[(&str, &str)] = &[(
    "paper-table2.toml",
    include_str!("../../../configs/paper-table2.toml"),
)];

/// An experiment: the paper's constants, its rows and its figures.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub name: String,
    pub title: String,
    /// Seed of every row unless the caller gives one.
    pub seed: u64,
    /// Largest allowed distance of a success rate from the paper's, in
    /// percentage points.
    pub tolerance_pp: f64,
    pub table1: Table1,
    #[serde(default, rename = "figure")]
    pub figures: Vec<FigureSpec>,
    #[serde(rename = "row")]
    pub rows: Vec<RowSpec>,
}

/// Table I: the parameters the paper holds constant.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1 {
    pub trials: usize,
    pub max_iterations: u32,
    pub children_per_parent: usize,
    /// Tournament size = (μ + λ) / this.
    pub tournament_divisor: usize,
    pub beta: usize,
    /// γ = (μ + λ) / this.
    pub gamma_divisor: usize,
    pub tests_per_iteration: TestsPerIteration,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestsPerIteration {
    pub order: u32,
    pub axes: u32,
}

/// One panel of a figure: the mean h_abs of the fittest model against
/// iteration for every row of one space.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    pub file: String,
    pub space: SpaceName,
    pub title: String,
}

/// One configuration and what the paper reports for it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowSpec {
    pub space: SpaceName,
    /// Problem file, or `embedded:NAME`.
    pub config: String,
    /// μ + λ.
    pub population: usize,
    /// α.
    pub alpha: usize,
    /// The strategy to run instead of the problem file's.
    #[serde(default)]
    pub strategy: Option<StrategyName>,
    pub paper: PaperRow,
    /// The collision sensor's error rates instead of the problem file's
    /// (`experiment --false-contact-rate`, `--missed-contact-rate`).
    #[serde(skip)]
    pub noise: NoiseOverride,
}

/// A Table II row as printed: rates in percent, the others `[mean, std]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperRow {
    pub success: f64,
    pub h_abs: [f64; 2],
    pub models: [f64; 2],
    pub model_rate: f64,
    pub tests: [f64; 2],
    pub length: [f64; 2],
}

pub fn space_label(space: SpaceName) -> &'static str {
    match space {
        SpaceName::Order => "order",
        SpaceName::Axes => "axes",
    }
}

impl Spec {
    /// Parses an experiment file's text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Spec, Error> {
        let spec: Spec = toml::from_str(text).map_err(|e| format!("{source}: {e}"))?;
        spec.validate().map_err(|e| format!("{source}: {e}"))?;
        Ok(spec)
    }

    /// Loads `spec`: a path, or `embedded:NAME` for a shipped experiment.
    pub fn load(spec: &str) -> Result<Spec, Error> {
        if let Some(name) = spec.strip_prefix(crate::config::EMBEDDED_PREFIX)
            && let Some((_, text)) = EMBEDDED.iter().find(|(n, _)| *n == name)
        {
            return Spec::parse(text, spec);
        }
        let text = std::fs::read_to_string(spec)
            .map_err(|e| format!("{spec}: cannot read the file: {e}"))?;
        Spec::parse(&text, spec)
    }

    /// The paper's Table II.
    pub fn table2() -> Result<Spec, Error> {
        Spec::load("embedded:paper-table2.toml")
    }

    fn validate(&self) -> Result<(), String> {
        if self.rows.is_empty() {
            return Err("key `row`: expected at least one row".into());
        }
        if !(self.tolerance_pp.is_finite() && self.tolerance_pp >= 0.0) {
            return Err("key `tolerance_pp`: expected a number >= 0".into());
        }
        if self.table1.tournament_divisor == 0 || self.table1.gamma_divisor == 0 {
            return Err("key `table1`: divisors must be at least 1".into());
        }
        for (i, row) in self.rows.iter().enumerate() {
            if row.population == 0 || row.alpha == 0 {
                return Err(format!(
                    "key `row[{i}]`: population and alpha must be at least 1"
                ));
            }
            let same = self.rows.iter().take(i).any(|r| {
                (r.space, r.population, r.alpha) == (row.space, row.population, row.alpha)
            });
            if same {
                return Err(format!(
                    "key `row[{i}]`: a second row for the same space, population and alpha"
                ));
            }
        }
        for (i, figure) in self.figures.iter().enumerate() {
            let file = Path::new(&figure.file);
            if file.components().count() != 1 || file.extension().is_none_or(|e| e != "svg") {
                return Err(format!(
                    "key `figure[{i}].file`: expected a plain `NAME.svg`"
                ));
            }
        }
        Ok(())
    }
}

impl RowSpec {
    /// `order μ+λ=48 α=1`.
    pub fn label(&self) -> String {
        format!(
            "{} μ+λ={} α={}",
            space_label(self.space),
            self.population,
            self.alpha
        )
    }

    /// The row's problem with its population and α, and the core
    /// parameters (tournament and γ follow the population unless the
    /// problem file sets them).
    pub fn problem(&self) -> Result<(Problem, Params), Error> {
        let mut problem = Problem::load(&self.config)?;
        if problem.space_name != self.space {
            return Err(format!(
                "{}: row {} names the {} space, the problem file is of the {} space",
                self.config,
                self.label(),
                space_label(self.space),
                space_label(problem.space_name)
            )
            .into());
        }
        problem.algorithm.population = self.population;
        problem.algorithm.alpha = self.alpha;
        if let Some(strategy) = self.strategy {
            problem.algorithm.strategy = strategy;
        }
        self.noise.apply(&mut problem);
        let params = problem.params(StopRule::Truth).map_err(|(key, message)| {
            format!(
                "{} (row {}): key `{key}`: {message}",
                problem.source,
                self.label()
            )
        })?;
        Ok((problem, params))
    }
}

impl Table1 {
    /// Where `params` (for a row of `space`) differ from Table I.
    pub fn deviations(&self, space: SpaceName, params: &Params) -> Vec<String> {
        let mut out = Vec::new();
        let mut expect = |name: &str, ours: usize, paper: usize| {
            if ours != paper {
                out.push(format!("{name} = {ours} (Table I: {paper})"));
            }
        };
        let population = params.population;
        expect(
            "max iterations",
            params.max_iterations as usize,
            self.max_iterations as usize,
        );
        expect(
            "children per parent",
            params.evolution.children_per_parent,
            self.children_per_parent,
        );
        expect(
            "tournament size",
            params.evolution.tournament,
            population / self.tournament_divisor,
        );
        let tests = match space {
            SpaceName::Order => self.tests_per_iteration.order,
            SpaceName::Axes => self.tests_per_iteration.axes,
        };
        expect(
            "tests per iteration",
            params.tests_per_iteration as usize,
            tests as usize,
        );
        expect("β", params.selection.samples, self.beta);
        expect(
            "γ",
            params.selection.judges,
            (population / self.gamma_divisor).max(1),
        );
        out
    }
}

/// The machine a run was made on.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Machine {
    /// Logical CPUs available to the process.
    pub nproc: usize,
    /// `model name` of `/proc/cpuinfo`.
    pub cpu: String,
    /// Kernel release.
    pub os: String,
    /// Worker threads of the run.
    pub threads: usize,
}

impl Machine {
    pub fn detect(threads: usize) -> Machine {
        let nproc = std::thread::available_parallelism().map_or(1, |n| n.get());
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|info| {
                info.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        let os = std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|r| format!("Linux {}", r.trim()))
            .unwrap_or_else(|_| std::env::consts::OS.into());
        Machine {
            nproc,
            cpu,
            os,
            threads: if threads == 0 { nproc } else { threads },
        }
    }
}

/// One row's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RowResult {
    pub row: RowSpec,
    pub summary: Summary,
    /// Where the row's parameters differ from Table I.
    pub deviations: Vec<String>,
}

/// A finished experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub spec: Spec,
    pub trials: usize,
    pub seed: u64,
    pub machine: Machine,
    pub rows: Vec<RowResult>,
    pub total_wall_s: f64,
}

impl Report {
    pub fn checks(&self) -> Vec<checks::Check> {
        checks::evaluate(&self.spec, &self.rows)
    }
}

/// Runs one row: `trials` seeded trials on the current rayon pool.
pub fn run_row(
    spec: &Spec,
    row: &RowSpec,
    trials: usize,
    seed: u64,
    progress: &(dyn Fn(&TrialResult) + Sync),
) -> Result<RowResult, Error> {
    let (problem, params) = row.problem()?;
    let started = Instant::now();
    let results = simulate::run_trials(&problem, &params, seed, trials, progress)
        .map_err(|e| format!("{} (row {}): {e}", problem.source, row.label()))?;
    let summary = Summary::new(
        &problem,
        &params,
        seed,
        &results,
        started.elapsed().as_secs_f64(),
    );
    Ok(RowResult {
        row: row.clone(),
        summary,
        deviations: spec.table1.deviations(row.space, &params),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_has_the_papers_eight_configurations() -> Result<(), Error> {
        let spec = Spec::table2()?;
        let mut keys: Vec<_> = spec
            .rows
            .iter()
            .map(|r| (space_label(r.space), r.population, r.alpha))
            .collect();
        keys.sort();
        assert_eq!(
            keys,
            [
                ("axes", 30, 1),
                ("axes", 30, 5),
                ("axes", 60, 1),
                ("axes", 60, 5),
                ("order", 48, 1),
                ("order", 48, 5),
                ("order", 90, 1),
                ("order", 90, 5)
            ]
        );
        assert_eq!(spec.table1.trials, 100);
        assert_eq!(spec.figures.len(), 2);
        Ok(())
    }

    #[test]
    fn table2_rows_load_with_table1_parameters() -> Result<(), Error> {
        let spec = Spec::table2()?;
        for row in &spec.rows {
            let (problem, params) = row.problem()?;
            // The paper's reading: q by chain position, its mutation rates.
            assert_eq!(problem.joints, crate::config::JointsName::Position);
            let rate = match row.space {
                SpaceName::Order => 1.0 / 14.0,
                SpaceName::Axes => 1.0 / 13.0,
            };
            assert_eq!(problem.space.mutation_rate(), rate, "{}", row.label());
            assert_eq!(params.population, row.population);
            assert_eq!(params.selection.proposals, row.alpha);
            // The shipped configs follow Table I, whatever μ + λ.
            assert_eq!(
                spec.table1.deviations(row.space, &params),
                Vec::<String>::new(),
                "{}",
                row.label()
            );
        }
        Ok(())
    }

    #[test]
    fn bad_specs_are_rejected_with_the_key() {
        let text = include_str!("../../../configs/paper-table2.toml");
        let unknown = text.replace("tolerance_pp = 15.0", "tolerance_pp = 15.0\nbogus = 1");
        assert!(Spec::parse(&unknown, "x.toml").is_err_and(|e| e.to_string().contains("bogus")));
        let duplicate = text.replace("population = 48\nalpha = 5", "population = 48\nalpha = 1");
        assert!(Spec::parse(&duplicate, "x.toml").is_err_and(|e| e.to_string().contains("row[1]")));
        let path = text.replace("file = \"fig3a.svg\"", "file = \"../fig3a.svg\"");
        assert!(Spec::parse(&path, "x.toml").is_err_and(|e| e.to_string().contains("figure[0]")));
    }

    #[test]
    fn a_row_of_the_wrong_space_is_an_error() -> Result<(), Error> {
        let mut row = Spec::table2()?.rows.swap_remove(0);
        row.space = SpaceName::Axes;
        assert!(
            row.problem()
                .is_err_and(|e| e.to_string().contains("order space"))
        );
        Ok(())
    }
}
