#!/usr/bin/env bash
# Real vcan: bodyschema-sim and bodyschema identify on vcan0, in Debian's
# kernel under qemu (tests/vm/run-in-vm.sh), or directly on this host with
# --host-if-possible when its kernel has vcan. The guest
# (tests/vm/identify-guest.sh) checks the identified model against the
# simulator's truth and parses the candump log back.
#
#   tests/vcan-identify.sh [--prebuilt] [--host-if-possible] [other run-in-vm.sh options]
#
# --prebuilt: the binaries are built already (the `cargo build` below);
# cargo is not called, so this can run beside a `cargo test`, which holds
# the build folder's lock until its tests end.
#
# Env: SEED (default 1), SPEED (speed factor, default 100), PATIENCE (wall
# seconds of the reply, heartbeat and watchdog timeouts, default 10; at most
# 3600 / SPEED, the timeouts' bound in robot seconds), CARGO
# (cargo).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
started=$(date +%s%N)
prebuilt=0
if [[ ${1:-} == --prebuilt ]]; then
    prebuilt=1
    shift
fi
# The test profile and the package and target selection of `cargo test
# --workspace` (so its features too): after the workspace tests only the
# two binaries are compiled and linked.
((prebuilt)) || "${CARGO:-cargo}" build --profile test --quiet --workspace --tests --bins
built=$(date +%s%N)
env_file=$(mktemp)
trap 'rm -f "$env_file"' EXIT
# The guest script reads SEED/SPEED/PATIENCE; pass them through a prefix.
{
    echo "SEED=${SEED:-1}"
    echo "SPEED=${SPEED:-100}"
    echo "PATIENCE=${PATIENCE:-10}"
    cat tests/vm/identify-guest.sh
} >"$env_file"
rc=0
tests/vm/run-in-vm.sh --guest "$env_file" --log target/vm-logs/identify-guest.log \
    --bin target/debug/bodyschema --bin target/debug/bodyschema-sim \
    --file configs/arm4-order.toml:configs/arm4-order.toml --file configs/arm4.toml:configs/arm4.toml \
    --with-can-utils --timeout 600 "$@" || rc=$?
done=$(date +%s%N)
echo "vcan-identify: build $(((built - started) / 1000000)) ms, run $(((done - built) / 1000000)) ms (boot to poweroff and guest)"
if ((rc == 0)); then
    echo "vcan-identify: 1 passed, 0 failed"
else
    echo "vcan-identify: 0 passed, 1 failed (see target/vm-logs/identify-guest.log)" >&2
    exit 1
fi
