use super::*;
use crate::capacity::Rank;
use crate::kinematics::Model;
use crate::random::below;
use crate::space::{ModelSpace, OrderSpace};
use crate::testing;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeSet;
use std::vec::Vec;

const P: usize = 30;
const B: usize = 4096;
const CHILDREN_PER_PARENT: usize = 5;
const MU: usize = P / (1 + CHILDREN_PER_PARENT);

fn params(tournament: usize) -> EvolutionParams {
    EvolutionParams {
        children_per_parent: CHILDREN_PER_PARENT,
        tournament,
        seed_probability: 0.05,
        max_redraws: 50,
    }
}

/// `size` distinct random models of `space`, all entered in `bank`.
fn seeded<const N: usize, const M: usize>(
    space: &dyn ModelSpace,
    size: usize,
    rng: &mut dyn Rng,
    bank: &mut ModelBank<M>,
) -> Population<N> {
    let mut population = Population::new();
    while population.len() < size {
        let model = space.random(rng);
        let rank = space.rank(&model).unwrap();
        if bank.insert(rank).unwrap() {
            assert!(population.push(model, rank));
        }
    }
    population
}

/// Gives slot `i` the error `errors[i]` (any non-negative multiple of 0.5)
/// through eq. 4 only: tests where the sensor fired and the model predicted
/// `1 - step`.
fn set_errors<const N: usize>(population: &mut Population<N>, errors: &[f32]) {
    let mut left = errors.to_vec();
    while left.iter().any(|&e| e > 0.0) {
        let step: Vec<f32> = left.iter().map(|&e| e.min(1.0)).collect();
        let predicted: Vec<f32> = step.iter().map(|s| 1.0 - s).collect();
        population.record(true, &predicted);
        for (e, s) in left.iter_mut().zip(&step) {
            *e -= s;
        }
    }
    assert_eq!(population.error(), errors, "set_errors is exact");
}

/// Slots by fitness: lower h first, ties by lower slot.
fn by_fitness(h: &[f32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..h.len()).collect();
    order.sort_by(|&a, &b| h[a].total_cmp(&h[b]).then(a.cmp(&b)));
    order
}

fn random_errors(rng: &mut dyn Rng, n: usize) -> Vec<f32> {
    // Few distinct values, so that ties are common.
    (0..n).map(|_| below(rng, 5) as f32 * 0.5).collect()
}

/// Runs many generations and checks the invariants of section III-A after
/// each one.
fn check_generations(tournament: usize, seed: u64, generations: usize) {
    let robot = testing::robot(2, 5);
    let space = OrderSpace::new(&robot).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut bank: ModelBank<B> = ModelBank::new();
    let mut population: Population<P> = seeded(&space, P, &mut rng, &mut bank);
    let mut stats = EvolutionStats::default();
    let params = params(tournament);
    let mut redraws_seen = false;

    for generation in 0..generations {
        let errors = random_errors(&mut rng, P);
        set_errors(&mut population, &errors);
        let old_ranks = population.ranks().to_vec();
        let old_models = population.models().to_vec();
        assert!(old_ranks.iter().all(|&r| bank.contains(r)));
        let bank_before = bank.clone();
        let stats_before = stats;
        assert_eq!(
            old_ranks.iter().collect::<BTreeSet<_>>().len(),
            P,
            "premise: distinct models"
        );

        evolve(
            &space,
            &mut population,
            &mut bank,
            MU,
            &params,
            &mut rng,
            &mut stats,
        );
        let reexamined = (stats.reexamined - stats_before.reexamined) as usize;
        redraws_seen |= stats.redraws > stats_before.redraws;
        let order = by_fitness(&errors);
        let ranks = population.ranks();
        let context = format_args!("generation {generation}, tournament {tournament}");

        // (c) constant size.
        assert_eq!(population.len(), P, "{context}");
        assert_eq!(ranks.len(), P);
        // Every rank names its model.
        for (model, &rank) in population.models().iter().zip(ranks) {
            assert_eq!(space.rank(model), Some(rank), "{context}");
        }
        // (a) elitism: the fittest of t is at slot 0 of t + 1.
        assert_eq!(ranks[0], old_ranks[order[0]], "{context}");
        assert_eq!(population.models()[0], old_models[order[0]]);

        // (d) parents: μ distinct models of the old population.
        let parent_slots: Vec<usize> = ranks[..MU]
            .iter()
            .map(|r| {
                old_ranks
                    .iter()
                    .position(|o| o == r)
                    .expect("a parent is an old model")
            })
            .collect();
        assert_eq!(
            parent_slots.iter().collect::<BTreeSet<_>>().len(),
            MU,
            "{context}: a parent chosen twice"
        );
        // Deterministic tournament: parent i (i >= 1) won among
        // min(tournament, P - i) entrants drawn from the models not chosen
        // yet, so it is fitter than at least that many minus one of them.
        for (i, &slot) in parent_slots.iter().enumerate().skip(1) {
            let chosen_before = &parent_slots[..i];
            let beaten = (0..P)
                .filter(|s| !chosen_before.contains(s) && *s != slot)
                .filter(|&s| population_fitter(&errors, slot, s))
                .count();
            let entrants = tournament.clamp(1, P - i);
            assert!(
                beaten + 1 >= entrants,
                "{context}: parent {i} beats {beaten} but won a tournament of {entrants}"
            );
        }

        // (b) children are new unless the stats say they were re-examined.
        let children = &ranks[MU..];
        let old_children = children
            .iter()
            .filter(|r| bank_before.contains(**r))
            .count();
        assert_eq!(old_children, reexamined, "{context}");
        assert!(children.iter().all(|r| bank.contains(*r)), "{context}");
        assert_eq!(
            bank.len(),
            bank_before.len() + children.len() - reexamined,
            "{context}"
        );
        // Nobody enters twice in one generation.
        assert_eq!(ranks.iter().collect::<BTreeSet<_>>().len(), P, "{context}");

        // (f) h and the miss counts restart at zero.
        assert!(population.error().iter().all(|&h| h == 0.0), "{context}");
        assert!(population.misses().iter().all(|&m| m == 0), "{context}");
    }
    // Premises: the space is large enough that nothing was re-examined, but
    // the bank did turn children away.
    assert_eq!(stats.reexamined, 0);
    assert!(
        redraws_seen,
        "no child was ever redrawn: the bank was never exercised"
    );
}

fn population_fitter(h: &[f32], a: usize, b: usize) -> bool {
    h[a] < h[b] || (h[a] == h[b] && a < b)
}

#[test]
fn evolution_invariants_hold_over_many_generations() {
    for (tournament, seed) in [(1, 1), (2, 2), (3, 3), (7, 4)] {
        check_generations(tournament, seed, 140);
    }
}

#[test]
fn full_tournament_picks_the_mu_fittest_in_order() {
    let robot = testing::robot(2, 5);
    let space = OrderSpace::new(&robot).unwrap();
    for tournament in [P, P + 10, usize::MAX] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let mut bank: ModelBank<B> = ModelBank::new();
        let mut population: Population<P> = seeded(&space, P, &mut rng, &mut bank);
        let mut stats = EvolutionStats::default();
        for _ in 0..50 {
            let errors = random_errors(&mut rng, P);
            set_errors(&mut population, &errors);
            let old_ranks = population.ranks().to_vec();
            evolve(
                &space,
                &mut population,
                &mut bank,
                MU,
                &params(tournament),
                &mut rng,
                &mut stats,
            );
            let expected: Vec<Rank> = by_fitness(&errors)[..MU]
                .iter()
                .map(|&s| old_ranks[s])
                .collect();
            assert_eq!(&population.ranks()[..MU], &expected[..]);
        }
    }
}

#[test]
fn exhausted_space_re_examines_and_keeps_the_size() {
    // 3! = 6 models, all in the first population: every child is old.
    let robot = testing::robot(1, 3);
    let space = OrderSpace::new(&robot).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let mut bank: ModelBank<16> = ModelBank::new();
    let mut population: Population<6> = seeded(&space, 6, &mut rng, &mut bank);
    let mut stats = EvolutionStats::default();
    let params = EvolutionParams {
        children_per_parent: 2,
        tournament: 2,
        seed_probability: 0.1,
        max_redraws: 5,
    };
    set_errors(&mut population, &[1.0, 0.5, 0.0, 1.5, 0.5, 2.0]);
    let old_ranks = population.ranks().to_vec();
    evolve(
        &space,
        &mut population,
        &mut bank,
        2,
        &params,
        &mut rng,
        &mut stats,
    );
    assert_eq!(population.len(), 6);
    assert_eq!(population.ranks()[0], old_ranks[2], "slot 2 had h = 0");
    assert_eq!(
        stats.reexamined, 4,
        "all λ = 4 children were examined before"
    );
    assert_eq!(bank.len(), 6);
}

#[test]
fn sizes_other_than_mu_times_one_plus_lambda_over_mu() {
    let robot = testing::robot(2, 5);
    let space = OrderSpace::new(&robot).unwrap();
    for (size, expected) in [(20, 20), (30, 30), (31, 30)] {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(size as u64);
        let mut bank: ModelBank<B> = ModelBank::new();
        let mut population: Population<32> = seeded(&space, size, &mut rng, &mut bank);
        let mut stats = EvolutionStats::default();
        evolve(
            &space,
            &mut population,
            &mut bank,
            MU,
            &params(3),
            &mut rng,
            &mut stats,
        );
        assert_eq!(population.len(), expected, "size {size}");
    }
}

#[test]
fn evolve_leaves_an_empty_population_alone() {
    let robot = testing::robot(1, 3);
    let space = OrderSpace::new(&robot).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let mut bank: ModelBank<16> = ModelBank::new();
    let mut population: Population<6> = Population::new();
    let mut stats = EvolutionStats::default();
    evolve(
        &space,
        &mut population,
        &mut bank,
        2,
        &params(2),
        &mut rng,
        &mut stats,
    );
    assert!(population.is_empty());
    assert!(bank.is_empty());
}

fn population_of<const N: usize>(n: usize) -> Population<N> {
    let model = Model::nominal(&testing::robot(1, 3));
    let mut population = Population::new();
    for rank in 0..n as Rank {
        assert!(population.push(model, rank));
    }
    population
}

#[test]
fn record_is_eq_4_with_a_miss_counter() {
    let mut population: Population<4> = population_of(4);
    assert_eq!(population.error(), &[0.0; 4]);
    population.record(true, &[1.0, 0.25, 0.0, 0.5]);
    assert_eq!(population.error(), &[0.0, 0.75, 1.0, 0.5]);
    // |c - c_m| > 0.5 is a miss; exactly 0.5 is not.
    assert_eq!(population.misses(), &[0, 1, 1, 0]);
    population.record(false, &[0.5, 0.25, 1.0, 0.75]);
    assert_eq!(population.error(), &[0.5, 1.0, 2.0, 1.25]);
    assert_eq!(population.misses(), &[0, 1, 2, 1]);
}

#[test]
fn push_refuses_when_full_and_clear_empties() {
    let mut population: Population<2> = population_of(2);
    let model = population.models()[0];
    assert!(!population.push(model, 9));
    assert_eq!(population.ranks(), &[0, 1]);
    assert!(population.contains_rank(1));
    assert!(!population.contains_rank(9));
    population.clear();
    assert!(population.is_empty());
    assert_eq!(population.fittest(), None);
    let mut out = [7u16; 3];
    assert_eq!(population.fittest_k(3, &mut out), 0);
}

#[test]
fn fittest_breaks_ties_by_slot() {
    let mut population: Population<5> = population_of(5);
    set_errors(&mut population, &[1.0, 0.5, 0.5, 2.0, 0.5]);
    assert_eq!(population.fittest(), Some(1));
    assert!(population.fitter(1, 2) && !population.fitter(2, 1));
    assert!(population.fitter(4, 0) && !population.fitter(0, 4));
    assert!(!population.fitter(1, 1));
    // A slot past the end loses to every real slot.
    assert!(population.fitter(3, 5) && !population.fitter(5, 3));

    let mut out = [99u16; 5];
    assert_eq!(population.fittest_k(3, &mut out), 3);
    assert_eq!(&out[..3], &[1, 2, 4]);
    assert_eq!(population.fittest_k(5, &mut out), 5);
    assert_eq!(out, [1, 2, 4, 0, 3]);
    // k above the population or the buffer is cut to what fits.
    let mut short = [99u16; 2];
    assert_eq!(population.fittest_k(9, &mut short), 2);
    assert_eq!(short, [1, 2]);
    assert_eq!(population.fittest_k(0, &mut out), 0);

    let mut equal: Population<5> = population_of(5);
    set_errors(&mut equal, &[0.5; 5]);
    assert_eq!(equal.fittest(), Some(0));
    assert_eq!(equal.fittest_k(5, &mut out), 5);
    assert_eq!(out, [0, 1, 2, 3, 4]);
}

#[test]
fn fittest_k_matches_a_stable_sort() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for _ in 0..500 {
        let n = 1 + below(&mut rng, 12);
        let mut population: Population<12> = population_of(n);
        let errors = random_errors(&mut rng, n);
        set_errors(&mut population, &errors);
        let order = by_fitness(&errors);
        assert_eq!(population.fittest(), Some(order[0]));
        for k in 0..=n + 1 {
            let mut out = [99u16; 12];
            let written = population.fittest_k(k, &mut out);
            assert_eq!(written, k.min(n));
            let got: Vec<usize> = out[..written].iter().map(|&s| usize::from(s)).collect();
            assert_eq!(got, &order[..written], "h = {errors:?}, k = {k}");
        }
    }
}

#[test]
fn bank_is_a_sorted_set_that_refuses_when_full() {
    let mut bank: ModelBank<3> = ModelBank::new();
    assert!(bank.is_empty());
    assert_eq!(bank.capacity(), 3);
    assert_eq!(bank.insert(9), Ok(true));
    assert_eq!(bank.insert(3), Ok(true));
    assert_eq!(bank.insert(9), Ok(false));
    assert_eq!(bank.insert(5), Ok(true));
    assert_eq!(bank.len(), 3);
    assert!(bank.is_full());
    assert_eq!(bank.insert(4), Err(BankFull));
    assert_eq!(bank.insert(Rank::MAX), Err(BankFull));
    // Full, but already there: not an error.
    assert_eq!(bank.insert(3), Ok(false));
    assert_eq!(bank.len(), 3);
    for (rank, inside) in [(3, true), (4, false), (5, true), (9, true), (0, false)] {
        assert_eq!(bank.contains(rank), inside, "rank {rank}");
    }
}

#[test]
fn bank_matches_a_reference_set_for_random_inserts() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(21);
    let mut bank: ModelBank<256> = ModelBank::new();
    let mut reference = BTreeSet::new();
    for _ in 0..1000 {
        let rank = below(&mut rng, 400) as Rank;
        let added = bank.insert(rank);
        if reference.contains(&rank) {
            assert_eq!(added, Ok(false));
        } else if reference.len() < 256 {
            assert_eq!(added, Ok(true));
            reference.insert(rank);
        } else {
            assert_eq!(added, Err(BankFull));
        }
        assert_eq!(bank.len(), reference.len());
    }
    assert!(bank.is_full());
    for rank in 0..400 {
        assert_eq!(
            bank.contains(rank),
            reference.contains(&rank),
            "rank {rank}"
        );
    }
}
