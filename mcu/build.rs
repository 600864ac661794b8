//! Puts `link/memory.x` where the linker finds it (in `$OUT_DIR`, not the
//! crate root, so that `BODYSCHEMA_MCU_RAM_KIB` can resize its RAM).
//!
//! The problems the firmware runs are `generated/problems.rs`, generated from the
//! shipped configs in the host workspace (`bodyschema_tests::mcu_problems`,
//! checked by its integration test `mcu_problems`), so that this build
//! does not compile the host library.

// A build script reports an unwritable OUT_DIR or a bad variable by failing.
#![allow(clippy::expect_used)]

use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    // `BODYSCHEMA_MCU_RAM_KIB` links with more RAM than the part has, so
    // that a run over the 64 KiB budget still reports what it needs
    // (`tests/mcu.sh` checks the budget on the measured figures).
    let memory = std::fs::read_to_string("link/memory.x").expect("link/memory.x is readable");
    let memory = match std::env::var("BODYSCHEMA_MCU_RAM_KIB") {
        Ok(kib) => {
            let kib: u32 = kib
                .parse()
                .expect("BODYSCHEMA_MCU_RAM_KIB is a number of KiB");
            memory.replace(
                "RAM   : ORIGIN = 0x20000000, LENGTH = 64K",
                &format!("RAM   : ORIGIN = 0x20000000, LENGTH = {kib}K"),
            )
        }
        Err(_) => memory,
    };
    std::fs::write(out.join("memory.x"), memory).expect("OUT_DIR is writable");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=link/memory.x");
    println!("cargo:rerun-if-env-changed=BODYSCHEMA_MCU_RAM_KIB");
    println!("cargo:rerun-if-changed=build.rs");
}
