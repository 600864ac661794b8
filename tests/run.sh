#!/usr/bin/env bash
# The test command of README.md: installs what the tests need, then runs
#   1. the workspace tests (unit, integration, loopback host <-> simulator),
#   2. beside them, the identifier on an emulated Cortex-M4F: tests/mcu.sh
#      (builds the firmware, and so the no_std core, for
#      thumbv7em-none-eabihf, and checks the Baxter runs under
#      qemu-system-arm against the RAM, flash and selection-time budgets),
#   3. beside the workspace tests once they are built, identification
#      over a real SocketCAN vcan0 bus: in a qemu VM with Debian's kernel
#      where this kernel has no vcan (tests/vm/), directly on the host
#      where it has.
# Each step prints its own summary line and, when it ends, its wall time and
# the CPU time (user + sys) of its processes; the last line sums them up.
# The script stops at the first failure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# CPU seconds (user + sys) of this shell's finished child processes.
cpu_seconds() {
    awk -v hz="$(getconf CLK_TCK)" '{ printf "%.1f", ($16 + $17) / hz }' "/proc/$$/stat"
}
summary=()
step_label="" step_wall=0 step_cpu=0
# Ends the running step (if any) and prints its times; starts the step
# labelled $1 (in the times) with the heading $2.
step() {
    if [[ -n $step_label ]]; then
        local wall cpu
        wall=$(awk -v a="$step_wall" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
        cpu=$(awk -v a="$step_cpu" -v b="$(cpu_seconds)" 'BEGIN { printf "%.0f", b - a }')
        echo "run.sh: $step_label: $wall s wall, $cpu s CPU"
        summary+=("$step_label $wall/$cpu")
    fi
    step_label=${1:-}
    [[ -n $step_label ]] || return 0
    echo "== ${2:-$1}"
    step_wall=$EPOCHREALTIME
    step_cpu=$(cpu_seconds)
}
started=$EPOCHREALTIME

step setup
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf

# The firmware's build and its single-threaded qemu runs leave a core idle
# most of the time: they run beside the workspace tests and the vcan0
# identification, their output held back and printed when those are done.
# At the same priority: the whole Baxter order run is a single thread of
# about 160 s that starts after the firmware's build, so the firmware must
# not wait for the tests' build (at nice 19 in a scheduler autogroup of its
# own it did: its order run started 348 s in, and the command took 507 s).
step test+mcu+vcan "cargo test --workspace; beside it the identifier on an emulated Cortex-M4F, and beside the tests identify over vcan0"
mcu_log=$(mktemp) vcan_log=$(mktemp) vcan_pid=""
# Each in a process group of its own, so that a failure or Ctrl-C here
# also stops its qemu runs (set -e: a failed workspace test ends the
# script).
setsid bash tests/mcu.sh >"$mcu_log" 2>&1 &
mcu_pid=$!
trap 'kill -- "-$mcu_pid" 2>/dev/null || true; [ -z "$vcan_pid" ] || kill -- "-$vcan_pid" 2>/dev/null || true; rm -f "$mcu_log" "$vcan_log"' EXIT
cargo test --workspace --no-run
# And the two binaries the VM runs, as they are, not as test harnesses.
cargo build --profile test --quiet --workspace --tests --bins
# Beside the tests, which leave part of the cores idle while they wait on
# their loopback buses and wall-clock timeouts.
setsid tests/vcan-identify.sh --prebuilt --host-if-possible >"$vcan_log" 2>&1 &
vcan_pid=$!
cargo test --workspace
vcan_status=0
wait "$vcan_pid" || vcan_status=$?
echo "== identify over vcan0 (tests/vcan-identify.sh)"
cat "$vcan_log"
[ "$vcan_status" -eq 0 ] || { echo "run.sh: tests/vcan-identify.sh failed" >&2; exit "$vcan_status"; }
# On vcan0 too: after the identification there, not beside it.
if ip link show vcan0 >/dev/null 2>&1; then
    echo "== the in-process vcan0 test (vcan0 exists here)"
    cargo test -p bodyschema-tests --test integration -- --ignored vcan::
fi
mcu_status=0
wait "$mcu_pid" || mcu_status=$?
echo "== the identifier on an emulated Cortex-M4F (tests/mcu.sh)"
cat "$mcu_log"
[ "$mcu_status" -eq 0 ] || { echo "run.sh: tests/mcu.sh failed" >&2; exit "$mcu_status"; }
step

total=$(awk -v a="$started" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.0f", b - a }')
cpu=$(cpu_seconds)
echo "run.sh: all passed in $total s wall, ${cpu%.*} s CPU; per step, wall/CPU seconds: $(IFS=,; echo "${summary[*]}" | sed 's/,/, /g')"
