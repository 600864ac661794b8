//! `bodyschema identify --loopback`: the command itself, in this process,
//! against the modules it starts on the in-process bus. Its own test binary,
//! because the command installs the process's Ctrl-C handler.

use bodyschema_host::log::parse_log;
use bodyschema_tests::{problem, seeded_truth};
use clap::Parser;

#[test]
fn identify_loopback_finds_the_simulated_truth_and_says_so() {
    let dir = std::env::temp_dir().join(format!("bodyschema-loopback-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, log) = (dir.join("run.json"), dir.join("run.log"));
    let config = format!("{}/../configs/arm4-order.toml", env!("CARGO_MANIFEST_DIR"));
    let args = [
        "bodyschema",
        "identify",
        "--loopback",
        "--config",
        &config,
        "--seed",
        "1",
        "--speed",
        "1000",
        "--json",
        json.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
    ];
    bodyschema::Cli::try_parse_from(args)
        .unwrap()
        .run()
        .unwrap();
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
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
