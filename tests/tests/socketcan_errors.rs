//! What a user sees when SocketCAN is not there: the interface missing
//! (os error 19) or the kernel without CAN (os error 97).
#![allow(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

use bodyschema_host::bus::{SocketCan, describe_open_error};
use clap::Parser;
use std::io;

#[test]
fn a_missing_interface_says_how_to_create_it() {
    let error = SocketCan::open("bsnocan0").expect_err("bsnocan0 exists?");
    let message = error.to_string();
    println!("{message}");
    assert!(
        message.starts_with("CAN interface bsnocan0 not found (os error 19)"),
        "{message}"
    );
    assert!(
        message.contains("ip link add dev bsnocan0 type vcan && ip link set up bsnocan0"),
        "{message}"
    );
    assert!(message.contains("tests/vcan-identify.sh"), "{message}");
}

/// This machine's kernel has no CAN: opening vcan0 fails at the interface
/// lookup with os error 19. Where vcan0 exists, there is nothing to check.
#[test]
fn opening_vcan0_here_fails_with_a_message_or_works() {
    match SocketCan::open("vcan0") {
        Ok(_) => println!("vcan0 exists here"),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("os error 19") || message.contains("os error 97"),
                "{message}"
            );
        }
    }
}

#[test]
fn a_kernel_without_can_points_to_the_vm_and_the_loopback_bus() {
    let error = io::Error::from_raw_os_error(97);
    let message = describe_open_error("vcan0", &error);
    assert!(
        message.contains(
            "this kernel has no CAN support (socket(AF_CAN) fails with EAFNOSUPPORT, os error 97)"
        ),
        "{message}"
    );
    assert!(message.contains("tests/vcan-identify.sh"), "{message}");
    assert!(message.contains("loopback"), "{message}");
    let other = describe_open_error("can0", &io::Error::from_raw_os_error(1));
    assert!(
        other.starts_with("cannot open CAN interface can0: "),
        "{other}"
    );
}

#[test]
fn the_identify_command_reports_the_missing_interface() {
    let config = format!("{}/../configs/arm4-order.toml", env!("CARGO_MANIFEST_DIR"));
    let cli = bodyschema::Cli::try_parse_from([
        "bodyschema",
        "identify",
        "--iface",
        "bsnocan0",
        "--config",
        &config,
    ])
    .unwrap();
    let message = cli.run().expect_err("identify without a bus").to_string();
    assert!(
        message.contains("CAN interface bsnocan0 not found (os error 19)"),
        "{message}"
    );
}
