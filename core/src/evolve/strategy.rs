use super::{BankKey, ModelBank, Population};
use crate::random::{below, chance};
use crate::space::ModelSpace;
use rand_core::Rng;

/// The knobs of one evolution step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvolutionParams {
    /// λ/μ.
    pub children_per_parent: usize,
    /// Deterministic tournament size; `>= population` picks the fittest.
    pub tournament: usize,
    /// Chance that a child is a fresh random model instead of a mutant.
    pub seed_probability: f32,
    /// Draws allowed to find a child the bank has not seen.
    pub max_redraws: u32,
}

/// What the evolution steps have done, summed over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EvolutionStats {
    /// Children drawn again because the bank had them.
    pub redraws: u64,
    /// Children admitted although examined before, because no unseen one
    /// was found within `max_redraws` draws (small, nearly exhausted spaces).
    pub reexamined: u64,
}

/// One generation: choose `parents` (μ) parents (the fittest, then μ − 1 by
/// deterministic tournament, none twice), give each λ/μ children not in the
/// bank, and replace the population with parents then children, all with
/// h = 0. The population keeps its size when it is
/// `parents · (1 + children_per_parent)`, as the identifier ensures; a
/// smaller one keeps its size by giving the last parents fewer children, a
/// larger one shrinks to that product. The caller makes sure the bank has
/// room for λ more ranks.
///
/// Slot order of the result (the tie-break of the next iteration): the
/// previous fittest, the other parents in the order they were chosen, then
/// the children grouped by parent in the same order.
pub fn evolve<S: ModelSpace + ?Sized, const P: usize, const B: usize, K: BankKey>(
    space: &S,
    population: &mut Population<P>,
    bank: &mut ModelBank<B, K>,
    parents: usize,
    params: &EvolutionParams,
    rng: &mut dyn Rng,
    stats: &mut EvolutionStats,
) {
    let Some(fittest) = population.fittest() else {
        return;
    };
    let size = population.len();
    let parents = parents.clamp(1, size);

    let mut chosen: heapless::Vec<u16, P> = heapless::Vec::new();
    let mut remaining: heapless::Vec<u16, P> = (0..size as u16)
        .filter(|&i| usize::from(i) != fittest)
        .collect();
    // `chosen` holds at most `parents <= size <= P` slots: never refused.
    if chosen.push(fittest as u16).is_err() {
        return;
    }
    while chosen.len() < parents && !remaining.is_empty() {
        // Entrants: the first `entrants` of `remaining` after a partial shuffle.
        let entrants = params.tournament.clamp(1, remaining.len());
        if entrants < remaining.len() {
            for t in 0..entrants {
                let j = t + below(rng, remaining.len() - t);
                remaining.swap(t, j);
            }
        }
        let winner = (0..entrants)
            .reduce(|best, t| {
                let (a, b) = (remaining.get(t), remaining.get(best));
                match (a, b) {
                    (Some(&a), Some(&b)) if population.fitter(usize::from(a), usize::from(b)) => t,
                    _ => best,
                }
            })
            .unwrap_or(0);
        if chosen.push(remaining.swap_remove(winner)).is_err() {
            break;
        }
    }

    let old = core::mem::take(population);
    for &slot in &chosen {
        if let (Some(model), Some(&rank)) = (
            old.models().get(usize::from(slot)),
            old.ranks().get(usize::from(slot)),
        ) {
            population.push(*model, rank);
        }
    }
    'parents: for &slot in &chosen {
        let (Some(parent), Some(&parent_rank)) = (
            old.models().get(usize::from(slot)),
            old.ranks().get(usize::from(slot)),
        ) else {
            continue;
        };
        for _ in 0..params.children_per_parent {
            if population.len() >= size {
                break 'parents;
            }
            let mut fallback = None;
            let mut admitted = false;
            for _ in 0..params.max_redraws.max(1) {
                let child = if chance(rng, params.seed_probability) {
                    space.random(rng)
                } else {
                    space.mutate(parent, rng)
                };
                let Some(rank) = space.rank(&child) else {
                    continue;
                };
                if population.contains_rank(rank) {
                    continue;
                }
                if bank.contains(rank) {
                    stats.redraws += 1;
                    fallback.get_or_insert((child, rank));
                    continue;
                }
                // Never refused: the identifier is built only with a bank
                // that holds every model a run may examine. A full bank
                // would end the children here, unrecorded models being
                // ones that could be examined twice.
                if bank.insert(rank).is_err() {
                    break 'parents;
                }
                population.push(child, rank);
                admitted = true;
                break;
            }
            if !admitted {
                // Everything nearby has been examined: re-examine one rather
                // than shrink the population.
                let (child, rank) = fallback.unwrap_or((*parent, parent_rank));
                stats.reexamined += 1;
                population.push(child, rank);
            }
        }
    }
}
