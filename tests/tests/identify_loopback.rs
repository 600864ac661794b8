//! `bodyschema identify --loopback`: the command itself, in this process,
//! against the modules it starts on the in-process bus. Its own test binary,
//! because the command installs the process's Ctrl-C handler (once: the
//! runs here share it).

use bodyschema_host::log::parse_log;
use bodyschema_tests::{patient_bus_section, problem, seeded_truth};
use clap::Parser;

/// Runs `bodyschema identify --loopback --speed 1000` with `extra` flags
/// on a copy of `config` (next to `json`) whose `[bus]` timeouts and
/// watchdog are the patient ones (`patient_bus_section`): at the default 100 ms, a thread
/// descheduled that long on a busy machine ends the run with "no reply".
/// Its JSON record into `json`; the record.
#[allow(clippy::unwrap_used, reason = "a test helper: a panic fails its test")]
fn identify_loopback(
    config: &std::path::Path,
    json: &std::path::Path,
    extra: &[&str],
) -> serde_json::Value {
    let robot_dir = config.parent().unwrap().display().to_string();
    let patient = std::fs::read_to_string(config)
        .unwrap()
        .replace("robot = \"", &format!("robot = \"{robot_dir}/"))
        + "\n"
        + &patient_bus_section();
    let copy = json.with_file_name("patient.toml");
    std::fs::write(&copy, patient).unwrap();
    let base = ["bodyschema", "identify", "--loopback", "--config"];
    let tail = ["--speed", "1000", "--json", json.to_str().unwrap()];
    let args: Vec<&str> = base
        .iter()
        .copied()
        .chain([copy.to_str().unwrap()])
        .chain(extra.iter().copied())
        .chain(tail)
        .collect();
    bodyschema::Cli::try_parse_from(args)
        .unwrap()
        .run()
        .unwrap();
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn identify_loopback_finds_the_simulated_truth_and_says_so() {
    let dir = std::env::temp_dir().join(format!("bodyschema-loopback-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, log) = (dir.join("run.json"), dir.join("run.log"));
    let config = format!("{}/../configs/arm4-order.toml", env!("CARGO_MANIFEST_DIR"));
    let record = identify_loopback(
        config.as_ref(),
        &json,
        &["--seed", "1", "--log", log.to_str().unwrap()],
    );
    // The truth is the one `bodyschema-sim --seed 1` draws; the loopback
    // identification of arm4 with seed 1 finds it (as the loopback
    // integration test does, driver and simulator wired by hand).
    let truth = seeded_truth(&problem("arm4-order.toml"), 1).to_string();
    assert_eq!(record["truth"], truth.as_str());
    assert_eq!(record["model"], truth.as_str());
    assert_eq!(record["identified_truth"], true);
    assert_eq!(record["invalid_frames"], 0);
    // The log is the candump log of every frame, on the bus "loopback".
    let text = std::fs::read_to_string(&log).unwrap();
    let frames = parse_log(&text).unwrap();
    let sent = record["frames_sent"].as_u64().unwrap();
    let received = record["frames_received"].as_u64().unwrap();
    assert_eq!(frames.len() as u64, sent + received);
    assert!(
        text.lines().all(|l| l.contains(" loopback ")),
        "{}",
        text.lines().next().unwrap_or("")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn loopback_and_iface_exclude_each_other_and_truth_needs_loopback() {
    let base = [
        "bodyschema",
        "identify",
        "--config",
        "embedded:arm4-order.toml",
    ];
    let with = |extra: &[&str]| {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        bodyschema::Cli::try_parse_from(args).map(|_| ())
    };
    assert!(with(&["--loopback"]).is_ok());
    assert!(with(&["--iface", "vcan0"]).is_ok());
    for bad in [
        &[][..],
        &["--loopback", "--iface", "vcan0"][..],
        &["--iface", "vcan0", "--truth", "0z 1z 2z 3z"][..],
    ] {
        assert!(with(bad).is_err(), "{bad:?}");
    }
}

/// Two rolls about their own link axis, of one radius, next to each other
/// in the truth: swapped, the arm has the same shape at every
/// configuration. The run ends with the two orders tied, and says that
/// they differ only in the order of modules that commute.
#[test]
fn identify_loopback_says_when_the_models_left_are_commuting_twins() {
    let dir = std::env::temp_dir().join(format!("bodyschema-twins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let module = |name: &str, axis: &str, length: f32| {
        format!(
            "[[arm.module]]\nname = \"{name}\"\n\
             joint = {{ kind = \"revolute\", axis = \"{axis}\", lower = -2.5, upper = 2.5, velocity = 2.0 }}\n\
             next = {{ xyz = [0.0, 0.0, {length}], rpy = [0.0, 0.0, 0.0] }}\n\
             capsules = [{{ a = [0.0, 0.0, 0.0], b = [0.0, 0.0, {length}], radius = 0.04 }}]\n\n"
        )
    };
    let robot = "neighbour_skip = 1\nstart = [0.0, 0.0, 0.0]\n[defaults]\naccuracy = 0.0017\n\n\
                 [[arm]]\nname = \"arm\"\nmount = { xyz = [0.0, 0.0, 0.1], rpy = [0.0, 0.0, 0.0] }\n\n"
        .to_string()
        + &module("pitch", "y", 0.3)
        + &module("roll_a", "z", 0.2)
        + &module("roll_b", "z", 0.25)
        + "[[obstacle]]\nname = \"floor\"\nhalf_space = { normal = [0.0, 0.0, 1.0], offset = 0.0 }\n\n\
           [[obstacle]]\nname = \"post\"\nbox = { min = [0.3, -0.1, 0.0], max = [0.5, 0.1, 0.6] }\n";
    std::fs::write(dir.join("twins.toml"), robot).unwrap();
    let order = std::fs::read_to_string(format!(
        "{}/../configs/arm4-order.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("robot = \"arm4.toml\"", "robot = \"twins.toml\"")
        + "\n[exact]\npatience = 5\n";
    std::fs::write(dir.join("twins-order.toml"), order).unwrap();
    let (config, json) = (dir.join("twins-order.toml"), dir.join("run.json"));
    let record = identify_loopback(&config, &json, &["--truth", "0y 1z 2z"]);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(record["stop_reason"], "Indistinguishable", "{record}");
    let tied = record["tied"].as_array().unwrap().iter();
    let mut left: Vec<&str> = std::iter::once(&record["model"])
        .chain(tied)
        .map(|m| m.as_str().unwrap())
        .collect();
    left.sort_unstable();
    assert_eq!(left, ["[0y 1z 2z]", "[0y 2z 1z]"]);
    assert_eq!(record["tied_commute"], true);
}
