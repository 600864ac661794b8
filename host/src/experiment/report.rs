//! An experiment's outputs: `results.csv` and `results.json` (one row per
//! configuration), `NAME.md` (our rows beside the paper's, the checks, the
//! machine and wall times) and the figures as SVG.

use super::checks::{Check, Claim};
use super::{Error, Report, RowResult, space_label};
use crate::plot::{Chart, Series};
use crate::simulate::Stat;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The CSV columns, in order.
pub const CSV_HEADER: &str = "space,population,alpha,trials,seed,success_pct,h_abs_mean,h_abs_std,models_mean,models_std,\
model_rate_pct,tests_mean,tests_std,test_length_mean,test_length_std,iterations_mean,collision_pct,wall_s,\
paper_success_pct,success_diff_pp";

/// `results.csv`: a header and one line per row.
pub fn csv(report: &Report) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in &report.rows {
        let s = &r.summary;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{:.1},{:.3},{:.3},{:.1},{:.1},{:.6},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.3},{},{:.1}",
            space_label(r.row.space),
            r.row.population,
            r.row.alpha,
            s.trials,
            s.seed,
            s.success_rate * 100.0,
            s.h_abs.mean,
            s.h_abs.std,
            s.models.mean,
            s.models.std,
            s.model_rate * 100.0,
            s.tests.mean,
            s.tests.std,
            s.test_length.mean,
            s.test_length.std,
            s.iterations.mean,
            s.collision_rate * 100.0,
            s.wall_s,
            r.row.paper.success,
            s.success_rate * 100.0 - r.row.paper.success,
        );
    }
    out
}

/// `results.json`: the run, its rows (every field of `simulate --json`, the
/// paper's row and the success difference) and the checks.
pub fn json(report: &Report) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = report
        .rows
        .iter()
        .map(|r| {
            let mut value = r.summary.to_json();
            if let Some(object) = value.as_object_mut() {
                object.insert("paper".into(), serde_json::json!(r.row.paper));
                object.insert(
                    "success_diff_pp".into(),
                    serde_json::json!(r.summary.success_rate * 100.0 - r.row.paper.success),
                );
                object.insert("table1_deviations".into(), serde_json::json!(r.deviations));
                object.insert("problem".into(), serde_json::json!(r.row.config));
            }
            value
        })
        .collect();
    serde_json::json!({
        "experiment": report.spec.name,
        "title": report.spec.title,
        "trials": report.trials,
        "seed": report.seed,
        "tolerance_pp": report.spec.tolerance_pp,
        "machine": report.machine,
        "total_wall_s": report.total_wall_s,
        "rows": rows,
        "checks": report.checks(),
    })
}

fn stat(s: &Stat, precision: usize) -> String {
    format!("{:.*} ± {:.*}", precision, s.mean, precision, s.std)
}

fn pair(v: [f64; 2], precision: usize) -> String {
    let [mean, std] = v;
    format!("{mean:.precision$} ± {std:.precision$}")
}

fn signed(v: f64, precision: usize) -> String {
    // A minus sign, not a hyphen, so the column reads as numbers.
    let text = format!("{v:+.precision$}");
    text.replacen('-', "−", 1)
}

/// Our row, the paper's and the difference of means, as three table lines.
fn row_lines(out: &mut String, r: &RowResult) {
    let (s, p) = (&r.summary, &r.row.paper);
    let ours_pct = s.success_rate * 100.0;
    let _ = writeln!(
        out,
        "| {} | {} | {} | ours | {:.0} | {} | {} | {:.4} | {} | {} | {:.1} |",
        space_label(r.row.space),
        r.row.population,
        r.row.alpha,
        ours_pct,
        stat(&s.h_abs, 2),
        stat(&s.models, 0),
        s.model_rate * 100.0,
        stat(&s.tests, 1),
        stat(&s.test_length, 1),
        s.wall_s,
    );
    let _ = writeln!(
        out,
        "| | | | paper | {:.0} | {} | {} | {:.4} | {} | {} | |",
        p.success,
        pair(p.h_abs, 2),
        pair(p.models, 0),
        p.model_rate,
        pair(p.tests, 1),
        pair(p.length, 1),
    );
    let _ = writeln!(
        out,
        "| | | | Δ | **{} pp** | {} | {} | {} | {} | {} | |",
        signed(ours_pct - p.success, 0),
        signed(s.h_abs.mean - p.h_abs[0], 2),
        signed(s.models.mean - p.models[0], 0),
        signed(s.model_rate * 100.0 - p.model_rate, 4),
        signed(s.tests.mean - p.tests[0], 1),
        signed(s.test_length.mean - p.length[0], 1),
    );
}

/// The checks as markdown: a count, then one line per check under its claim.
pub fn checks_markdown(report: &Report, checks: &[Check]) -> String {
    let mut out = String::new();
    let failed = checks.iter().filter(|c| !c.pass).count();
    if failed == 0 {
        let _ = writeln!(out, "All {} checks pass.", checks.len());
    } else {
        let _ = writeln!(out, "**{failed} of {} checks FAIL.**", checks.len());
    }
    for claim in [Claim::AlphaBeats, Claim::PopulationBeats, Claim::NearPaper] {
        let of_claim: Vec<&Check> = checks.iter().filter(|c| c.claim == claim).collect();
        if of_claim.is_empty() {
            continue;
        }
        let verdict = if of_claim.iter().all(|c| c.pass) {
            "PASS"
        } else {
            "FAIL"
        };
        let _ = writeln!(out, "\n{verdict}: {}\n", claim.describe(&report.spec));
        for check in of_claim {
            let _ = writeln!(out, "- {check}");
        }
    }
    out
}

/// `NAME.md`: the table, the checks, what else was measured, the machine.
pub fn markdown(report: &Report) -> String {
    let mut out = String::new();
    let m = &report.machine;
    let _ = writeln!(out, "# {}\n", report.spec.title);
    let _ = writeln!(
        out,
        "{} trials per configuration, seed {}. Machine: {} (nproc {}), {} worker threads, {}. \
         Wall time {:.1} s in total.\n",
        report.trials, report.seed, m.cpu, m.nproc, m.threads, m.os, report.total_wall_s
    );
    out.push_str(
        "| space | μ+λ | α | | success % | h_abs(φ_g) | cand. models | cand. model rate % | tests performed | \
         total test length [rad] | wall [s] |\n",
    );
    out.push_str("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in &report.rows {
        row_lines(&mut out, r);
    }
    out.push_str("\nΔ: ours − paper, of the means; success in percentage points.\n");

    let _ = writeln!(out, "\n## Checks\n");
    out.push_str(&checks_markdown(report, &report.checks()));

    let _ = writeln!(out, "\n## Beyond Table II\n");
    out.push_str(
        "| space | μ+λ | α | iterations | collisions % of tests | rad per test | re-examined models | \
         confident rule fired (on the truth) |\n",
    );
    out.push_str("|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in &report.rows {
        let s = &r.summary;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.1} | {:.2} | {} | {} ({}) |",
            space_label(r.row.space),
            r.row.population,
            r.row.alpha,
            stat(&s.iterations, 1),
            s.collision_rate * 100.0,
            s.test_length_per_test,
            s.reexamined,
            s.confident_fired,
            s.confident_agreed,
        );
    }

    let _ = writeln!(out, "\n## Parameters\n");
    let deviating: Vec<&RowResult> = report
        .rows
        .iter()
        .filter(|r| !r.deviations.is_empty())
        .collect();
    if deviating.is_empty() {
        out.push_str("Every configuration uses the Table I parameters.\n");
    } else {
        for r in deviating {
            let _ = writeln!(
                out,
                "- {} differs from Table I: {}",
                r.row.label(),
                r.deviations.join(", ")
            );
        }
    }
    let mut configs: Vec<String> = report
        .rows
        .iter()
        .map(|r| {
            format!(
                "{} (joints = \"{}\", mutation rate {:.4})",
                r.row.config, r.summary.joints, r.summary.mutation_rate
            )
        })
        .collect();
    configs.dedup();
    let _ = writeln!(out, "\nProblem files: {}.", configs.join(", "));

    let figures = figures(report);
    if !figures.is_empty() {
        let _ = writeln!(out, "\n## Figures\n");
        for (file, chart) in &figures {
            let _ = writeln!(out, "- [{file}]({file}): {}", chart.title);
        }
    }
    out
}

/// The figures of the spec that have rows: file name and chart.
pub fn figures(report: &Report) -> Vec<(String, Chart)> {
    let mut out = Vec::new();
    for figure in &report.spec.figures {
        let rows: Vec<&RowResult> = report
            .rows
            .iter()
            .filter(|r| r.row.space == figure.space)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let mut populations: Vec<usize> = rows.iter().map(|r| r.row.population).collect();
        populations.sort_unstable();
        populations.dedup();
        let mut chart = Chart::new(
            &format!("{} ({} trials)", figure.title, report.trials),
            "iteration",
            "mean h_abs(φ_g): wrong elements of the fittest model",
        );
        for r in rows {
            chart.series.push(Series {
                label: format!("μ+λ = {}, α = {}", r.row.population, r.row.alpha),
                points: r
                    .summary
                    .mean_fittest_wrong_by_iteration
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| ((i + 1) as f64, v))
                    .collect(),
                colour: populations
                    .iter()
                    .position(|&p| p == r.row.population)
                    .unwrap_or(0),
                dotted: r.row.alpha == 1,
            });
        }
        out.push((figure.file.clone(), chart));
    }
    out
}

/// Writes every output into `dir` (created if missing); returns the paths.
pub fn write_all(report: &Report, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut written = Vec::new();
    let mut write = |name: &str, text: String| -> Result<(), Error> {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };
    write("results.csv", csv(report))?;
    write(
        "results.json",
        serde_json::to_string_pretty(&json(report))? + "\n",
    )?;
    write(&format!("{}.md", report.spec.name), markdown(report))?;
    for (file, chart) in figures(report) {
        write(&file, chart.render()?)?;
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::checks::tests::rows;
    use crate::experiment::{Machine, Report};

    fn report() -> Result<Report, Error> {
        let (spec, rows) = rows(|r| if r.alpha == 1 { 3.0 } else { -20.0 })?;
        Ok(Report {
            spec,
            trials: 20,
            seed: 7,
            machine: Machine {
                nproc: 2,
                cpu: "Test CPU".into(),
                os: "Linux test".into(),
                threads: 2,
            },
            rows,
            total_wall_s: 10.0,
        })
    }

    #[test]
    fn csv_has_a_header_and_one_line_per_row() -> Result<(), Error> {
        let text = csv(&report()?);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 9);
        let columns = CSV_HEADER.split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == columns));
        assert_eq!(
            lines.get(1).copied(),
            Some(
                "order,48,1,20,7,30.0,2.000,1.000,1500.0,750.0,0.005905,1200.00,600.00,1800.00,900.00,40.00,40.00,1.250,27,3.0"
            )
        );
        Ok(())
    }

    #[test]
    fn json_rows_carry_the_paper_and_the_difference() -> Result<(), Error> {
        let value = json(&report()?);
        let rows = value
            .pointer("/rows")
            .and_then(|v| v.as_array())
            .map_or(0, Vec::len);
        assert_eq!(rows, 8);
        assert_eq!(
            value
                .pointer("/rows/3/paper/success")
                .and_then(|v| v.as_f64()),
            Some(84.0)
        );
        assert_eq!(
            value
                .pointer("/rows/3/success_diff_pp")
                .and_then(|v| v.as_f64()),
            Some(-20.0)
        );
        assert_eq!(
            value.pointer("/machine/cpu").and_then(|v| v.as_str()),
            Some("Test CPU")
        );
        assert_eq!(
            value
                .pointer("/checks")
                .and_then(|v| v.as_array())
                .map_or(0, Vec::len),
            16
        );
        Ok(())
    }

    #[test]
    fn markdown_sets_rows_beside_the_paper_and_lists_failures() -> Result<(), Error> {
        let text = markdown(&report()?);
        assert!(
            text.contains("| order | 48 | 1 | ours | 30 | 2.00 ± 1.00 | 1500 ± 750 | 0.0059 |"),
            "{text}"
        );
        assert!(
            text.contains(
                "| | | | paper | 27 | 3.83 ± 2.86 | 1886 ± 328 | 0.0074 | 1387.0 ± 235.0 |"
            )
        );
        assert!(text.contains("| | | | Δ | **+3 pp** | −1.83 | −386 |"));
        assert!(text.contains("Test CPU (nproc 2), 2 worker threads"));
        // α = 5 rows are 20 pp below the paper: those 4 fail, and order
        // μ+λ=48 α=5 (29 %) no longer beats α=1 (30 %).
        assert!(text.contains("**5 of 16 checks FAIL.**"), "{text}");
        assert!(text.contains("- FAIL order μ+λ=48: α=5 29 % vs α=1 30 %"));
        assert!(text.contains("FAIL: every success rate is within 15 percentage points"));
        assert!(text.contains("PASS: at the same α"));
        assert!(text.contains("Every configuration uses the Table I parameters."));
        assert!(
            text.contains("(joints = \"module\", mutation rate 0.0714)"),
            "{text}"
        );
        assert!(text.contains("[fig3a.svg](fig3a.svg)"));
        Ok(())
    }

    #[test]
    fn one_figure_per_space_dotted_for_random_motions() -> Result<(), Error> {
        let figures = figures(&report()?);
        let names: Vec<&str> = figures.iter().map(|(f, _)| f.as_str()).collect();
        assert_eq!(names, ["fig3a.svg", "fig3b.svg"]);
        for (_, chart) in &figures {
            let styles: Vec<(usize, bool)> =
                chart.series.iter().map(|s| (s.colour, s.dotted)).collect();
            assert_eq!(styles, [(0, true), (0, false), (1, true), (1, false)]);
            assert!(
                chart
                    .series
                    .iter()
                    .all(|s| s.points.len() == 50 && s.points.first() == Some(&(1.0, 8.0)))
            );
        }
        Ok(())
    }
}
