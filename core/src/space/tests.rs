use super::*;
use crate::capacity::Rank;
use crate::testing;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

fn check_round_trips(space: &dyn ModelSpace, exhaustive: bool) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    if exhaustive {
        for rank in 0..space.size() {
            let model = space.unrank(rank).unwrap();
            assert_eq!(space.rank(&model), Some(rank));
        }
    }
    for _ in 0..2000 {
        let model = space.random(&mut rng);
        let rank = space.rank(&model).unwrap();
        assert!(rank < space.size());
        assert_eq!(space.unrank(rank), Some(model));
        let child = space.mutate(&model, &mut rng);
        assert!(space.rank(&child).is_some(), "mutation left the space");
    }
    assert_eq!(space.unrank(space.size()), None);
}

#[test]
fn order_space_of_two_arms_has_n_factorial_squared_models() {
    let robot = testing::robot(2, 7);
    let space = OrderSpace::new(&robot).unwrap();
    assert_eq!(space.size(), 5040 * 5040);
    assert_eq!(space.elements(), 14);
    check_round_trips(&space, false);
}

/// (10!)³ orders: more than a u64 ranks, which a host's `Rank` holds.
#[cfg(feature = "large-robots")]
#[test]
fn order_space_of_three_arms_of_ten_ranks_past_two_to_the_64() {
    let robot = testing::robot(3, 10);
    let space = OrderSpace::new(&robot).unwrap();
    let per_arm: Rank = 3_628_800;
    assert_eq!(space.size(), per_arm.pow(3));
    assert!(space.size() > Rank::from(u64::MAX));
    assert_eq!(space.arm_sizes().as_slice(), [per_arm; 3]);
    check_round_trips(&space, false);
    let last = space.unrank(space.size() - 1).unwrap();
    assert_eq!(space.rank(&last), Some(space.size() - 1));
    // The last order of every arm: its modules reversed.
    for (position, slot) in last.slots().iter().enumerate() {
        let arm_start = position / 10 * 10;
        assert_eq!(
            usize::from(slot.module),
            arm_start + 9 - (position - arm_start)
        );
    }
}

#[test]
fn order_rank_is_a_bijection_on_a_small_space() {
    let space = OrderSpace::new(&testing::robot(2, 3)).unwrap();
    assert_eq!(space.size(), 36);
    check_round_trips(&space, true);
}

/// Mean modules a child of the nominal model has moved, over 20,000.
fn mean_displaced(space: &OrderSpace, robot: &crate::kinematics::Robot) -> f64 {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let parent = Model::nominal(robot);
    let trials = 20_000;
    let mut moved = 0;
    for _ in 0..trials {
        let child = space.mutate(&parent, &mut rng);
        for (position, slot) in child.slots().iter().enumerate() {
            // Modules never change arm.
            assert_eq!(usize::from(slot.module) / 7, position / 7);
        }
        moved += space.wrong_elements(&child, &parent);
    }
    moved as f64 / trials as f64
}

#[test]
fn order_mutation_swaps_within_an_arm_about_once() {
    let robot = testing::robot(2, 7);
    let space = OrderSpace::new(&robot).unwrap();
    // The paper's 1/N over all N = 14 modules: each of 14 positions starts
    // a swap with p = 1/14 and a swap moves two modules (less when swaps
    // undo each other): about 2 per child.
    assert_eq!(space.mutation_rate(), 1.0 / 14.0);
    let mean = mean_displaced(&space, &robot);
    assert!((1.6..2.1).contains(&mean), "mean displaced modules {mean}");
    // 1/7 (one per arm of 7): about 4.
    let per_arm = space.with_mutation_rate(1.0 / 7.0).unwrap();
    assert_eq!(per_arm.mutation_rate(), 1.0 / 7.0);
    let mean = mean_displaced(&per_arm, &robot);
    assert!((3.0..4.5).contains(&mean), "mean displaced modules {mean}");
}

#[test]
fn mutation_rates_outside_zero_to_one_are_refused() {
    let robot = testing::robot(2, 7);
    let order = OrderSpace::new(&robot).unwrap();
    let axes = AxesSpace::new(&robot, &[0]).unwrap();
    for rate in [0.0, -0.1, 1.01, f32::NAN, f32::INFINITY] {
        assert_eq!(
            order.clone().with_mutation_rate(rate).err(),
            Some(SpaceError::BadMutationRate),
            "{rate}"
        );
        assert_eq!(
            axes.clone().with_mutation_rate(rate).err(),
            Some(SpaceError::BadMutationRate),
            "{rate}"
        );
    }
    assert_eq!(
        order.with_mutation_rate(1.0).map(|s| s.mutation_rate()),
        Ok(1.0)
    );
    assert_eq!(
        axes.with_mutation_rate(1e-3).map(|s| s.mutation_rate()),
        Ok(1e-3)
    );
}

#[test]
fn axes_space_keeps_known_axes() {
    let robot = testing::robot(2, 7);
    let space = AxesSpace::new(&robot, &[0]).unwrap();
    assert_eq!(space.size(), Rank::from(3u8).pow(13));
    check_round_trips(&space, false);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let nominal = Model::nominal(&robot);
    let mut changed = 0;
    for _ in 0..10_000 {
        let child = space.mutate(&nominal, &mut rng);
        assert_eq!(child.slot(0), nominal.slot(0));
        changed += space.wrong_elements(&child, &nominal);
    }
    // 13 unknown axes, each changed with p = 1/13: one per child on average.
    assert_eq!(space.mutation_rate(), 1.0 / 13.0);
    assert!((0.9..1.1).contains(&(changed as f64 / 10_000.0)));
    // A rate of 1: every unknown axis changes.
    let all = space.with_mutation_rate(1.0).unwrap();
    let child = all.mutate(&nominal, &mut rng);
    assert_eq!(all.wrong_elements(&child, &nominal), 13);
}

#[test]
fn axes_rank_is_a_bijection_on_a_small_space() {
    let space = AxesSpace::new(&testing::robot(1, 4), &[0]).unwrap();
    assert_eq!(space.size(), 27);
    check_round_trips(&space, true);
}

#[test]
fn spaces_reject_models_outside_them() {
    let robot = testing::robot(2, 3);
    let order = OrderSpace::new(&robot).unwrap();
    let axes = AxesSpace::new(&robot, &[0]).unwrap();
    let mut swapped = Model::nominal(&robot);
    swapped.slots_mut().swap(0, 1);
    let mut across_arms = Model::nominal(&robot);
    across_arms.slots_mut().swap(0, 3);
    let mut turned = Model::nominal(&robot);
    turned.slots_mut()[0].axis = Axis::X;
    assert!(order.rank(&swapped).is_some());
    assert_eq!(order.rank(&across_arms), None);
    assert_eq!(order.rank(&turned), None);
    assert_eq!(axes.rank(&swapped), None);
    assert_eq!(axes.rank(&turned), None, "position 0 is known");
    assert_eq!(
        AxesSpace::new(&robot, &[9]).err(),
        Some(SpaceError::UnknownPosition { position: 9 })
    );
}
