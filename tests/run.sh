#!/usr/bin/env bash
# The test command of README.md: installs what the tests need, then runs
#   1. the workspace tests (unit, integration, loopback host <-> simulator),
#   2. the no_std core built for a Cortex-M4F (thumbv7em-none-eabihf),
#   3. the identifier on an emulated Cortex-M4F: tests/mcu.sh (the Baxter
#      runs under qemu-system-arm, checked against the RAM, flash and
#      selection-time budgets),
#   4. identification over a real SocketCAN vcan0 bus: in a qemu VM with
#      Debian's kernel where this kernel has no vcan (tests/vm/), directly
#      on the host where it has.
# Each step prints its own summary line; the script stops at the first failure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

echo "== setup"
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf

echo "== cargo test --workspace"
cargo test --workspace
if ip link show vcan0 >/dev/null 2>&1; then
    echo "== the in-process vcan0 test (vcan0 exists here)"
    cargo test -p bodyschema-tests --test integration -- --ignored vcan::
fi

echo "== core for thumbv7em-none-eabihf"
cargo build --release -p bodyschema-core --target thumbv7em-none-eabihf
echo "thumbv7em: 1 passed, 0 failed"

echo "== the identifier on an emulated Cortex-M4F"
bash tests/mcu.sh

echo "== identify over vcan0"
tests/vcan-identify.sh --host-if-possible
