//! What a user sees when SocketCAN is not there: the interface missing
//! (os error 19) or the kernel without CAN (os error 97), and that the
//! `ip link` advice is given only where creating the interface can work.

use bodyschema_host::bus::{SocketCan, describe_open_error, kernel_has_can};
use clap::Parser;
use std::io;

/// The start of the message for a missing `iface` on this machine's
/// kernel: with CAN, how to create the interface; without, that the kernel
/// has none.
fn expected_start(iface: &str) -> String {
    if kernel_has_can() {
        format!("CAN interface {iface} not found (os error 19)")
    } else {
        format!("cannot open {iface}: this kernel has no CAN support")
    }
}

#[test]
fn a_missing_interface_says_what_to_do_on_this_kernel() {
    let error = SocketCan::open("bsnocan0").expect_err("bsnocan0 exists?");
    let message = error.to_string();
    println!("kernel has CAN: {}; {message}", kernel_has_can());
    assert!(
        message.starts_with(&expected_start("bsnocan0")),
        "{message}"
    );
    assert_eq!(message.contains("ip link"), kernel_has_can(), "{message}");
    assert!(message.contains("tests/vcan-identify.sh"), "{message}");
}

#[test]
fn only_a_missing_interface_gets_the_ip_link_advice() {
    let missing = describe_open_error("vcan0", &io::Error::from_raw_os_error(19));
    assert!(
        missing.starts_with("CAN interface vcan0 not found (os error 19)"),
        "{missing}"
    );
    assert!(
        missing.contains("ip link add dev vcan0 type vcan && ip link set up vcan0"),
        "{missing}"
    );
    let no_can = describe_open_error("vcan0", &io::Error::from_raw_os_error(97));
    assert!(
        no_can.contains(
            "this kernel has no CAN support (socket(AF_CAN) fails with EAFNOSUPPORT, os error 97)"
        ),
        "{no_can}"
    );
    assert!(!no_can.contains("ip link"), "{no_can}");
    assert!(no_can.contains("modprobe can_raw vcan"), "{no_can}");
    assert!(no_can.contains("tests/vcan-identify.sh"), "{no_can}");
    assert!(no_can.contains("loopback"), "{no_can}");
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
    assert!(message.contains(&expected_start("bsnocan0")), "{message}");
}
