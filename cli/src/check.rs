//! `bodyschema check`: what a robot and problem allow, before any motion.

use super::CliError;
use bodyschema_core::space::ModelSpace;
use bodyschema_host::check::{CheckReport, check, structural_warnings};
use bodyschema_host::config::Problem;
use bodyschema_host::experiment::space_label;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Problem file, or `embedded:NAME` for a shipped config.
    #[arg(long)]
    config: String,
    /// Random candidate models (free at the start) the motions are tried on.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=100))]
    models: u16,
    /// Random motions per arm, each from the start pose to a uniform point
    /// within the arm's joint limits.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u16).range(1..=10000))]
    motions: u16,
    /// Seed of the candidates and motions [default: the config's
    /// simulation.seed].
    #[arg(long)]
    seed: Option<u64>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let problem = Problem::load(&args.config)?;
    let seed = args.seed.unwrap_or(problem.simulation.seed);
    println!(
        "check: {}: {} space, M = {}, {} motions per arm of {} candidates, seed {seed}",
        problem.name(),
        space_label(problem.space_name),
        problem.space.size(),
        args.motions,
        args.models,
    );
    let report = check(
        &problem,
        usize::from(args.models),
        usize::from(args.motions),
        seed,
    );
    for line in report_lines(&report) {
        println!("{line}");
    }
    for warning in structural_warnings(&problem) {
        println!("warning: {warning}");
    }
    Ok(())
}

/// The report, one finding a line.
fn report_lines(report: &CheckReport) -> Vec<String> {
    let start = &report.start;
    let mut lines = vec![match &start.described {
        None => "start: the robot as described is free".to_string(),
        Some(contact) => format!("start: the robot as described is in contact: {contact}"),
    }];
    let mut candidates = format!(
        "start: {} of {} random candidates are free",
        start.free, start.drawn
    );
    if let Some(example) = &start.example {
        candidates += &format!("; in one of the others {example}");
    }
    lines.push(candidates);
    if report.models == 0 {
        lines.push("motions: none tried, no candidate is free at the start".into());
        return lines;
    }
    for arm in &report.arms {
        let touched: Vec<String> = arm
            .touched
            .iter()
            .map(|(what, count)| format!("{what} {count}"))
            .collect();
        let touched = if touched.is_empty() {
            String::new()
        } else {
            format!(" ({})", touched.join(", "))
        };
        lines.push(format!(
            "arm `{}`: reaches at most {:.2} m from its mount; {} of {} motions touch something{touched}",
            arm.arm, arm.reach, arm.contacts, arm.motions
        ));
    }
    if !report.untouched.is_empty() {
        let names: Vec<String> = report.untouched.iter().map(|n| format!("`{n}`")).collect();
        lines.push(format!(
            "untouched: the links of {} touched nothing in any motion",
            names.join(", ")
        ));
    }
    if report.indistinct.is_empty() {
        lines.push(format!(
            "told apart: every one-element change of the {} candidates changed some motion's contact",
            report.models
        ));
    } else {
        let changes: Vec<&str> = report
            .indistinct
            .iter()
            .map(|i| i.change.as_str())
            .collect();
        lines.push(format!(
            "never told apart by any motion tried: {} ({} of them)",
            changes.join("; "),
            changes.len()
        ));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_names_the_start_each_arm_and_what_is_never_told_apart() {
        let problem = Problem::load("embedded:arm4-order.toml").unwrap();
        let lines = report_lines(&check(&problem, 2, 20, 1));
        assert_eq!(lines[0], "start: the robot as described is free");
        assert!(lines[1].starts_with("start: "), "{}", lines[1]);
        assert!(lines[1].contains("of 1000 random candidates are free"));
        let arm = lines.iter().find(|l| l.starts_with("arm `")).unwrap();
        assert!(arm.contains("reaches at most"), "{arm}");
        assert!(arm.contains("of 40 motions touch something"), "{arm}");
        let last = lines.last().unwrap();
        assert!(
            last.starts_with("told apart:") || last.starts_with("never told apart"),
            "{last}"
        );
    }
}
