//! Writes the seeded random robots of `bodyschema_tests::random_robots` and
//! their order and axes problems into a directory, for `bodyschema check`
//! and `bodyschema simulate`:
//!
//! ```text
//! cargo run -p bodyschema-tests --example random_robots -- DIR FIRST LAST [straight|bent]
//! ```
//!
//! writes `NAME.toml`, `NAME-order.toml` and `NAME-axes.toml` for every
//! seed from FIRST to LAST, NAME being `random-SEED` (the straight family,
//! unless told) or `bent-SEED`, and prints one
//! line per robot: its name, modules per arm, and the sizes of its two
//! model spaces.

use bodyschema_tests::random_robots::{Family, random_robot};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: random_robots DIR FIRST LAST [straight|bent]";
    let (dir, first, last, family) = match args.as_slice() {
        [dir, first, last] => (dir, first, last, Family::Straight),
        [dir, first, last, family] => {
            let family = match family.as_str() {
                "straight" => Family::Straight,
                "bent" => Family::Bent,
                other => {
                    return Err(format!(
                        "family `{other}`: expected straight or bent; {usage}"
                    ));
                }
            };
            (dir, first, last, family)
        }
        _ => return Err(usage.into()),
    };
    let seed = |s: &str| {
        s.parse::<u64>()
            .map_err(|e| format!("seed `{s}`: {e} (expected a whole number)"))
    };
    let dir = std::path::Path::new(dir);
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for s in seed(first)?..=seed(last)? {
        let robot = random_robot(family, s);
        robot
            .write(dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        println!(
            "{} {:?}: {} orders, {} axes",
            robot.name,
            robot.modules_per_arm,
            robot.order_models(),
            robot.axes_models()
        );
    }
    Ok(())
}
