//! Bad command-line input is refused before anything runs, and the error
//! names the flag, not a config key: trial counts, outputs that cannot be
//! written, overrides out of range, `bodyschema-sim --rate 0` and
//! `--watchdog 0`, collision sensor error rates that are not probabilities.
//! And the timeout flags' values in range set the driver's timeouts.

use bodyschema::modules::{ModuleOverrides, parse_truth, simulator};
use bodyschema_host::bus::timing::SpeedFactor;
use bodyschema_host::config::Problem;
use bodyschema_host::robot::{BusOverrides, DriverConfig};
use bodyschema_host::simulate::NoiseOverride;
use bodyschema_sim::SimOptions;
use bodyschema_tests::refused;
use std::time::{Duration, Instant};

#[test]
fn trial_counts_out_of_range_name_the_flag_and_the_bound() {
    for command in [
        &["simulate", "--config", "embedded:arm4-order.toml"][..],
        &["experiment", "table2"][..],
    ] {
        for trials in ["0", "100000000000"] {
            let args: Vec<&str> = command
                .iter()
                .copied()
                .chain(["--trials", trials])
                .collect();
            let message = refused(&args);
            assert!(
                message.starts_with(&format!(
                    "--trials {trials}: expected between 1 and 100000 trials"
                )),
                "{args:?}: {message}"
            );
        }
    }
}

#[test]
fn outputs_that_cannot_be_written_are_refused_before_any_trial() {
    // The whole Baxter run would take minutes: the refusal comes first.
    let message = refused(&[
        "simulate",
        "--trials",
        "100000",
        "--json",
        "/nonexistent-bodyschema/summary.json",
    ]);
    assert!(
        message.starts_with("--json /nonexistent-bodyschema/summary.json: cannot write there"),
        "{message}"
    );
    let file = std::env::temp_dir().join(format!("bodyschema-bad-out-{}", std::process::id()));
    std::fs::write(&file, "").unwrap();
    let out = file.join("table2");
    let message = refused(&["experiment", "table2", "--out", out.to_str().unwrap()]);
    std::fs::remove_file(&file).unwrap();
    assert!(message.starts_with("--out "), "{message}");
    assert!(message.contains("cannot write there"), "{message}");
}

#[test]
fn overrides_out_of_range_blame_the_flag() {
    let message = refused(&[
        "simulate",
        "--config",
        "embedded:arm4-order.toml",
        "--population",
        "7",
    ]);
    assert!(
        message.starts_with(
            "--population 7: population 7 must be between 1 and 256 and a multiple of 6"
        ),
        "{message}"
    );
    let message = refused(&[
        "simulate",
        "--config",
        "embedded:arm4-order.toml",
        "--alpha",
        "0",
    ]);
    assert!(
        message.starts_with("--alpha 0: alpha must be between 1 and 1024"),
        "{message}"
    );

    let problem = Problem::load("embedded:arm4-order.toml").unwrap();
    let overrides = BusOverrides {
        control_rate: Some(0.0),
        ..BusOverrides::default()
    };
    let message = DriverConfig::new(&problem, SpeedFactor::REAL_TIME, &overrides).unwrap_err();
    assert!(
        message.starts_with("--rate 0: expected a rate in (0, 10000] Hz"),
        "{message}"
    );
    let overrides = BusOverrides {
        reply_timeout: Some(-1.0),
        ..BusOverrides::default()
    };
    let message = DriverConfig::new(&problem, SpeedFactor::REAL_TIME, &overrides).unwrap_err();
    assert!(message.starts_with("--reply-timeout -1: "), "{message}");
    let overrides = BusOverrides {
        heartbeat_timeout: Some(0.0),
        ..BusOverrides::default()
    };
    let message = DriverConfig::new(&problem, SpeedFactor::REAL_TIME, &overrides).unwrap_err();
    assert!(
        message.starts_with("--heartbeat-timeout 0: expected a positive number of seconds"),
        "{message}"
    );
}

#[test]
fn the_timeout_flags_set_the_drivers_wall_clock_timeouts() {
    let problem = Problem::load("embedded:arm4-order.toml").unwrap();
    let speed = SpeedFactor::new(1000.0).unwrap();
    let config = DriverConfig::new(&problem, speed, &BusOverrides::default()).unwrap();
    assert_eq!(config.heartbeat_timeout, Duration::from_millis(250));
    // Robot seconds, as the config's: 3000 at speed 1000 is 3 s.
    let overrides = BusOverrides {
        reply_timeout: Some(3000.0),
        heartbeat_timeout: Some(3000.0),
        ..BusOverrides::default()
    };
    let config = DriverConfig::new(&problem, speed, &overrides).unwrap();
    assert_eq!(config.reply_timeout, Duration::from_secs(3));
    assert_eq!(config.heartbeat_timeout, Duration::from_secs(3));
}

#[test]
fn the_retry_interval_is_a_quarter_of_the_reply_timeout_unless_given() {
    let problem = Problem::load("embedded:arm4-order.toml").unwrap();
    let speed = SpeedFactor::new(1000.0).unwrap();
    let config = DriverConfig::new(&problem, speed, &BusOverrides::default()).unwrap();
    assert_eq!(config.reply_timeout, Duration::from_millis(100));
    assert_eq!(config.retry_interval, Duration::from_millis(25));
    let given = |seconds| BusOverrides {
        retry_interval: Some(seconds),
        ..BusOverrides::default()
    };
    let config = DriverConfig::new(&problem, speed, &given(10.0)).unwrap();
    assert_eq!(config.retry_interval, Duration::from_millis(10));
    let config = DriverConfig::new(&problem, speed, &given(1e6)).unwrap();
    assert_eq!(
        config.retry_interval, config.reply_timeout,
        "at most the timeout"
    );
    for bad in [0.0, -1.0, f64::NAN] {
        let message = DriverConfig::new(&problem, speed, &given(bad)).unwrap_err();
        assert!(message.starts_with("retry interval "), "{message}");
    }
}

#[test]
fn the_simulators_rate_and_watchdog_flags_are_blamed_for_their_own_values() {
    let problem = Problem::load("embedded:arm4-order.toml").unwrap();
    let truth = parse_truth(&problem, "0z 1z 2z 3z").unwrap();
    let refused_with = |overrides: ModuleOverrides| {
        simulator(
            &problem,
            truth,
            SpeedFactor::REAL_TIME,
            overrides,
            &SimOptions::default(),
            Instant::now(),
        )
        .unwrap_err()
    };
    for bad in [0.0, -5.0, f64::NAN, 1e9] {
        let message = refused_with(ModuleOverrides {
            control_rate: Some(bad),
            ..ModuleOverrides::default()
        });
        assert!(
            message.starts_with(&format!("--rate {bad}: expected a rate in (0, 10000] Hz")),
            "{message}"
        );
        let message = refused_with(ModuleOverrides {
            watchdog: Some(bad),
            ..ModuleOverrides::default()
        });
        assert!(
            message.starts_with(&format!(
                "--watchdog {bad}: expected a positive number of seconds (at most 3600)"
            )),
            "{message}"
        );
    }
}

#[test]
fn collision_sensor_rates_out_of_range_blame_the_flag() {
    for command in [
        &["simulate", "--config", "embedded:arm4-order.toml"][..],
        &["experiment", "table2"][..],
    ] {
        for flag in ["--false-contact-rate", "--missed-contact-rate"] {
            for value in ["1.5", "-0.1", "NaN"] {
                let given = format!("{flag}={value}");
                let args: Vec<&str> = command.iter().copied().chain([given.as_str()]).collect();
                let message = refused(&args);
                assert!(
                    message.starts_with(&format!(
                        "{flag} {value}: expected a probability from 0 to 1"
                    )),
                    "{args:?}: {message}"
                );
            }
        }
    }
    // `bodyschema-sim` checks its flags with the same function.
    let error = NoiseOverride::from_flags(Some(0.01), Some(2.0)).unwrap_err();
    assert!(
        error.starts_with("--missed-contact-rate 2: expected a probability from 0 to 1"),
        "{error}"
    );
    let ok = NoiseOverride::from_flags(None, Some(0.02)).unwrap();
    let mut problem = Problem::load("embedded:arm4-order.toml").unwrap();
    ok.apply(&mut problem);
    let noise = problem.sensor_noise().unwrap();
    assert_eq!((noise.false_contact(), noise.missed_contact()), (0.0, 0.02));
}
