//! What `check` finds in the shipped robots' descriptions alone.

use bodyschema_host::check::structural_warnings;
use bodyschema_tests::problem;

/// The modules a robot's commuting-neighbours warning names, if it has one.
fn commuting(name: &str) -> Option<String> {
    structural_warnings(&problem(name))
        .into_iter()
        .find(|w| w.contains("about their own link axis"))
}

#[test]
fn modules_that_commute_next_to_each_other_are_named() {
    let gantry = commuting("gantry6-order.toml").unwrap_or_default();
    assert!(
        gantry.starts_with("modules `base_roll`, `telescope`, `wrist_roll` each turn"),
        "{gantry}"
    );
    // One roll and a sideways stage; Baxter's joint frames are offset or turned.
    assert_eq!(commuting("snake9-order.toml"), None);
    assert_eq!(commuting("snake10-order.toml"), None);
    assert_eq!(commuting("wall7-order.toml"), None);
    assert_eq!(commuting("baxter-order.toml"), None);
    // The axes space keeps the order: nothing to swap.
    assert_eq!(commuting("gantry6-axes.toml"), None);
}
