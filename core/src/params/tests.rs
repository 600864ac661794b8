use super::*;
use std::string::ToString;

#[test]
fn table1_is_the_papers_table() {
    let order = Params::table1(PaperProblem::Order, 90, 5);
    assert_eq!(order.population, 90);
    assert_eq!(order.evolution.children_per_parent, 5, "λ/μ = 5");
    assert_eq!(order.evolution.tournament, 90, "tournament μ + λ");
    assert_eq!(order.selection.proposals, 5, "α");
    assert_eq!(order.selection.samples, 5, "β = 5");
    assert_eq!(order.selection.judges, 30, "γ = (μ + λ)/3");
    assert_eq!(order.tests_per_iteration, 30);
    assert_eq!(order.max_iterations, 50);
    assert_eq!(order.stop_rule, StopRule::Truth);
    assert_eq!(order.strategy, Strategy::Paper);
    assert_eq!(order.check(), Ok(()));
    assert_eq!(order.check_capacity(90, 16384, 5040 * 5040), Ok(()));

    let axes = Params::table1(PaperProblem::Axes, 30, 1);
    assert_eq!(axes.tests_per_iteration, 10);
    assert_eq!(axes.selection.judges, 10);
    assert_eq!(axes.evolution.tournament, 30);
    assert_eq!(axes.check(), Ok(()));
    assert_eq!(Params::table1_gamma(2), 1, "γ is at least 1");
}

#[test]
fn values_that_would_run_for_ever_are_out_of_range() {
    let ok = Params::table1(PaperProblem::Order, 48, 1);
    let with = |change: &dyn Fn(&mut Params)| {
        let mut p = ok;
        change(&mut p);
        p.check()
    };
    let refused = |parameter| Err(Error::Parameter(parameter));
    assert_eq!(
        with(&|p| p.selection.proposals = usize::MAX),
        refused(Parameter::Alpha)
    );
    assert_eq!(with(&|p| p.selection.proposals = MAX_ALPHA), Ok(()));
    assert_eq!(
        with(&|p| p.evolution.max_redraws = u32::MAX),
        refused(Parameter::MaxRedraws)
    );
    assert_eq!(with(&|p| p.evolution.max_redraws = MAX_REDRAWS), Ok(()));
    assert_eq!(
        with(&|p| p.tests_per_iteration = u32::MAX),
        refused(Parameter::TestsPerIteration)
    );
    assert_eq!(
        with(&|p| {
            p.max_iterations = 1001;
            p.tests_per_iteration = 100;
        }),
        refused(Parameter::MaxIterations),
        "100,100 tests in all"
    );
    assert_eq!(
        with(&|p| {
            p.max_iterations = 1000;
            p.tests_per_iteration = 100;
        }),
        Ok(())
    );
    assert_eq!(
        with(&|p| p.exact.proposals = usize::MAX),
        refused(Parameter::ExactProposals)
    );
}

#[test]
fn capacity_errors_say_which_capacity() {
    let p = Params::table1(PaperProblem::Order, 90, 5);
    assert_eq!(
        p.check_capacity(48, 16384, 1 << 40),
        Err(Error::PopulationSize {
            population: 90,
            capacity: 48,
            per_family: 6
        })
    );
    assert_eq!(
        p.check_capacity(90, 16384, 24),
        Err(Error::PopulationExceedsSpace {
            population: 90,
            models: 24
        })
    );
    assert_eq!(
        p.check_capacity(90, 1000, 1 << 40),
        Err(Error::BankTooSmall {
            needed: 90 + 75 * 49,
            capacity: 1000
        })
    );
}

#[test]
fn the_message_names_the_parameter_and_its_bound() {
    assert_eq!(
        Parameter::Alpha.to_string(),
        "alpha must be between 1 and 1024"
    );
    assert_eq!(
        Parameter::MaxRedraws.to_string(),
        "max_redraws must be between 1 and 100000"
    );
    assert!(
        Parameter::MaxIterations
            .to_string()
            .contains("at most 100000 tests in all"),
    );
    assert_eq!(
        Error::Parameter(Parameter::ExactSample).to_string(),
        "exact.sample must be between 1 and 256"
    );
}
