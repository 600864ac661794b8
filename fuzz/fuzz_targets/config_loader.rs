//! The config loader on arbitrary text: a problem file and the robot file
//! it names go through `Problem::load` (TOML, the robot, the world, the
//! space, the parameters, the bus), which returns a problem or an error
//! and never panics; a problem it loads gives the core's parameters and an
//! identifier, or an error naming the key.
//!
//! Input: the problem file, a line `----`, the robot file; the problem
//! file is saved as `problem.toml` and the robot file as `robot.toml`
//! beside it in a scratch directory.
#![no_main]

use bodyschema_host::config::Problem;
use bodyschema_host::identifier::HostIdentifier;
use bodyschema_core::identify::{Identifier, StopRule};
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if std::path::Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let dir = base.join(format!("bodyschema-fuzz-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch directory");
        dir
    })
}

fuzz_target!(|input: &[u8]| {
    let Ok(text) = std::str::from_utf8(input) else {
        return;
    };
    let (problem, robot) = text.split_once("\n----\n").unwrap_or((text, ""));
    let dir = scratch();
    let path = dir.join("problem.toml");
    std::fs::write(&path, problem).expect("write problem.toml");
    std::fs::write(dir.join("robot.toml"), robot).expect("write robot.toml");
    let Ok(loaded) = Problem::load(&path.to_string_lossy()) else {
        return;
    };
    for rule in [StopRule::Truth, StopRule::Confident] {
        let Ok(params) = loaded.params(rule) else {
            continue;
        };
        let setup = &loaded.setup;
        let identifier: Result<Box<HostIdentifier>, _> = Identifier::new(
            setup.robot.clone(),
            setup.world.clone(),
            loaded.space.clone(),
            params,
            setup.start,
            1,
            None,
        )
        .map(Box::new);
        drop(identifier);
    }
});
