//! The claims an experiment's rows must support, each evaluated to a PASS or
//! a FAIL with the numbers behind it:
//!
//! - within a space and population, a larger α beats a smaller one in
//!   success rate (Table II: α = 5 beats α = 1);
//! - within a space and α, a larger population beats a smaller one;
//! - every success rate is within the spec's tolerance of the paper's.
//!
//! "Beats" is strict: a tie fails.

use super::{RowResult, Spec, space_label};
use std::fmt;

/// Which claim a check is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    AlphaBeats,
    PopulationBeats,
    NearPaper,
}

impl Claim {
    pub fn describe(self, spec: &Spec) -> String {
        match self {
            Claim::AlphaBeats => {
                "for each population size, the larger α beats the smaller in success rate".into()
            }
            Claim::PopulationBeats => {
                "at the same α, the larger population beats the smaller in success rate".into()
            }
            Claim::NearPaper => {
                format!(
                    "every success rate is within {} percentage points of the paper's",
                    spec.tolerance_pp
                )
            }
        }
    }
}

/// One evaluated check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    pub claim: Claim,
    pub pass: bool,
    /// What was compared, with the numbers.
    pub detail: String,
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {}",
            if self.pass { "PASS" } else { "FAIL" },
            self.detail
        )
    }
}

fn percent(row: &RowResult) -> f64 {
    row.summary.success_rate * 100.0
}

/// Pairs of rows that agree on `same` and are consecutive in `order`.
fn ladder<K: PartialEq, O: Ord>(
    rows: &[RowResult],
    same: impl Fn(&RowResult) -> K,
    order: impl Fn(&RowResult) -> O,
) -> Vec<(&RowResult, &RowResult)> {
    let mut groups: Vec<(K, Vec<&RowResult>)> = Vec::new();
    for row in rows {
        let key = same(row);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(row),
            None => groups.push((key, vec![row])),
        }
    }
    let mut pairs = Vec::new();
    for (_, mut members) in groups {
        members.sort_by_key(|r| order(r));
        pairs.extend(members.windows(2).filter_map(|w| match w {
            [lo, hi] => Some((*lo, *hi)),
            _ => None,
        }));
    }
    pairs
}

/// Every check of `rows`, claim by claim, rows in spec order.
pub fn evaluate(spec: &Spec, rows: &[RowResult]) -> Vec<Check> {
    let mut checks = Vec::new();
    for (lo, hi) in ladder(rows, |r| (r.row.space, r.row.population), |r| r.row.alpha) {
        checks.push(Check {
            claim: Claim::AlphaBeats,
            pass: percent(hi) > percent(lo),
            detail: format!(
                "{} μ+λ={}: α={} {:.0} % vs α={} {:.0} %",
                space_label(hi.row.space),
                hi.row.population,
                hi.row.alpha,
                percent(hi),
                lo.row.alpha,
                percent(lo)
            ),
        });
    }
    for (lo, hi) in ladder(rows, |r| (r.row.space, r.row.alpha), |r| r.row.population) {
        checks.push(Check {
            claim: Claim::PopulationBeats,
            pass: percent(hi) > percent(lo),
            detail: format!(
                "{} α={}: μ+λ={} {:.0} % vs μ+λ={} {:.0} %",
                space_label(hi.row.space),
                hi.row.alpha,
                hi.row.population,
                percent(hi),
                lo.row.population,
                percent(lo)
            ),
        });
    }
    for row in rows {
        let difference = percent(row) - row.row.paper.success;
        checks.push(Check {
            claim: Claim::NearPaper,
            // Rates are k / trials: allow for their rounding in percent.
            pass: difference.abs() <= spec.tolerance_pp + 1e-9,
            detail: format!(
                "{}: {:.0} % vs the paper's {:.0} % ({:+.0} pp)",
                row.row.label(),
                percent(row),
                row.row.paper.success,
                difference
            ),
        });
    }
    checks
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::experiment::{Error, RowSpec};
    use crate::simulate::{Stat, Summary};

    /// A summary with only the fields the reports read filled in.
    pub(crate) fn summary(row: &RowSpec, success_rate: f64) -> Summary {
        let stat = |mean: f64| Stat {
            mean,
            std: mean / 2.0,
        };
        Summary {
            config: "synthetic".into(),
            space: space_label(row.space).into(),
            population: row.population,
            alpha: row.alpha,
            joints: "module".into(),
            mutation_rate: 1.0 / 14.0,
            trials: 20,
            seed: 7,
            success_rate,
            h_abs: stat(2.0),
            models: stat(1500.0),
            model_rate: 1500.0 / 25_401_600.0,
            model_space_size: 25_401_600,
            tests: stat(1200.0),
            test_length: stat(1800.0),
            test_length_per_test: 1.5,
            collision_rate: 0.4,
            iterations: stat(40.0),
            strategy: "paper".into(),
            tests_median: 1200.0,
            tests_max: 1500,
            indistinguishable: 0,
            indistinguishable_truth_left: 0,
            indistinguishable_commuting: 0,
            confident_fired: 0,
            confident_agreed: 0,
            reexamined: 0,
            false_contact_rate: 0.0,
            missed_contact_rate: 0.0,
            sensor_error_rate: 0.0,
            wall_s: 1.25,
            mean_fittest_wrong_by_iteration: (0..50).map(|i| 8.0 * 0.95f64.powi(i)).collect(),
        }
    }

    /// The Table II rows with our success rate set to the paper's plus
    /// `offset(row)` percentage points.
    pub(crate) fn rows(offset: impl Fn(&RowSpec) -> f64) -> Result<(Spec, Vec<RowResult>), Error> {
        let spec = Spec::table2()?;
        let rows = spec
            .rows
            .iter()
            .map(|row| RowResult {
                row: row.clone(),
                summary: summary(row, (row.paper.success + offset(row)) / 100.0),
                deviations: Vec::new(),
            })
            .collect();
        Ok((spec, rows))
    }

    #[test]
    fn the_papers_own_numbers_pass_every_check() -> Result<(), Error> {
        let (spec, rows) = rows(|_| 0.0)?;
        let checks = evaluate(&spec, &rows);
        // 4 α pairs, 4 population pairs, 8 rows.
        assert_eq!(checks.len(), 16);
        assert!(checks.iter().all(|c| c.pass), "{checks:#?}");
        let count = |claim| checks.iter().filter(|c| c.claim == claim).count();
        assert_eq!(
            (
                count(Claim::AlphaBeats),
                count(Claim::PopulationBeats),
                count(Claim::NearPaper)
            ),
            (4, 4, 8)
        );
        Ok(())
    }

    #[test]
    fn ties_and_far_rows_fail() -> Result<(), Error> {
        // Order μ+λ=48: α=1 27 + 22 = 49 % ties α=5 at 49 %; it is also 22 pp
        // from the paper.
        let (spec, rows) = rows(|r| {
            if (r.population, r.alpha) == (48, 1) {
                22.0
            } else {
                0.0
            }
        })?;
        let failed: Vec<String> = evaluate(&spec, &rows)
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.to_string())
            .collect();
        assert_eq!(
            failed,
            [
                "FAIL order μ+λ=48: α=5 49 % vs α=1 49 %",
                "FAIL order α=1: μ+λ=90 43 % vs μ+λ=48 49 %",
                "FAIL order μ+λ=48 α=1: 49 % vs the paper's 27 % (+22 pp)",
            ]
        );
        Ok(())
    }

    #[test]
    fn tolerance_is_inclusive() -> Result<(), Error> {
        let (spec, rows) = rows(|r| if r.alpha == 5 { -15.0 } else { 0.0 })?;
        let near: Vec<bool> = evaluate(&spec, &rows)
            .iter()
            .filter(|c| c.claim == Claim::NearPaper)
            .map(|c| c.pass)
            .collect();
        assert_eq!(near, [true; 8]);
        Ok(())
    }
}
