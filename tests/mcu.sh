#!/usr/bin/env bash
# The identifier on an emulated Cortex-M4F: builds mcu/ (bodyschema-mcu),
# runs the Baxter order and axes problems with both strategies under
# qemu-system-arm (mps2-an386, -icount shift=0: one instruction per ns of
# emulated time) and checks every run against the budgets:
#   static RAM + peak stack <= 64 KiB, flash <= 128 KiB,
#   one test selection <= 42 million instructions (250 ms at 168 MHz),
#   whole runs of the default (exact) strategy end on the truth.
# The budgets hold for the runs over the core's plant; the run over the
# in-memory CAN bus (the simulated nodes are the test harness's) is
# reported, and must succeed, but is not held to them.
# Prints one line per run, writes the figures as a JSON list (--json FILE)
# and exits non-zero when a run fails or a budget is exceeded.
#
# Run lengths: the exact strategy's runs go to the end (the confident
# stop); the paper's stop at an iteration limit set below (a whole paper
# run on order is up to 1,500 tests, hours of qemu), and so does the CAN
# run. The memory figures hold for a whole run either way (the capacities
# are the configs' own: the bank holds a whole paper run of max_iterations).
#
# The image is linked with 256 KiB of RAM (BODYSCHEMA_MCU_RAM_KIB) so that
# a run over budget still reports what it needs; the budget is checked on
# the measured figures. `cargo run` in mcu/ links the 64 KiB of memory.x.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

json=""
while [ $# -gt 0 ]; do
    case "$1" in
        --json) json="${2:?--json needs a file}"; shift 2 ;;
        *) echo "usage: bash tests/mcu.sh [--json FILE]" >&2; exit 2 ;;
    esac
done

RAM_BUDGET=65536
FLASH_BUDGET=131072
SELECTION_BUDGET=42000000
RUN_TIMEOUT=${BODYSCHEMA_MCU_TIMEOUT:-1800}

echo "== setup (thumbv7em target, qemu-system-arm)"
rustup target list --installed | grep -qx thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf
if ! command -v qemu-system-arm >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm >/dev/null
fi

echo "== build mcu/ for thumbv7em-none-eabihf"
(cd mcu && BODYSCHEMA_MCU_RAM_KIB=256 cargo build --release)
elf=mcu/target/thumbv7em-none-eabihf/release/bodyschema-mcu

# Section sizes from the ELF: flash = .vector_table + .text + .rodata +
# .data (its initial values), static RAM = .data + .bss + .uninit.
size_or_zero() {
    local hex
    hex=$(readelf -S -W "$elf" | awk -v name="$1" '{ for (i = 1; i < NF; i++) if ($i == name) print $(i + 4) }')
    echo $(( 16#${hex:-0} ))
}
flash=$(( $(size_or_zero .vector_table) + $(size_or_zero .text) + $(size_or_zero .rodata) + $(size_or_zero .data) ))
ram_static=$(( $(size_or_zero .data) + $(size_or_zero .bss) + $(size_or_zero .uninit) ))

# problem strategy robot extra-words (none: the whole run)
runs=(
    "order exact plant"
    "order paper plant iterations=1"
    "axes exact plant"
    "axes paper plant iterations=3"
    "axes exact can iterations=1 tests_per_iteration=2"
)

# The runs, as many at once as there are cores (BODYSCHEMA_MCU_JOBS):
# each log and exit status goes to a file, read in order below.
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
jobs_max=${BODYSCHEMA_MCU_JOBS:-$(nproc)}
echo "== ${#runs[@]} runs under qemu-system-arm, $jobs_max at a time"
for i in "${!runs[@]}"; do
    read -r problem strategy robot extra <<<"${runs[$i]}"
    words="problem=$problem strategy=$strategy robot=$robot seed=1 $extra"
    while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
    (
        timeout "$RUN_TIMEOUT" qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic \
            -icount shift=0 -semihosting-config enable=on,target=native \
            -kernel "$elf" -append "$words" >"$logs/$i.log" 2>&1 && status=0 || status=$?
        echo "$status" >"$logs/$i.status"
        # The CPU time (user + sys) of qemu: this subshell's children.
        times >"$logs/$i.times"
    ) &
done
wait

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$2"; }
failed=0
failures=0
objects=()
for i in "${!runs[@]}"; do
    read -r problem strategy robot extra <<<"${runs[$i]}"
    log=$(cat "$logs/$i.log")
    status=$(cat "$logs/$i.status")
    line=$(grep '^bodyschema-mcu: problem=' <<<"$log" || true)
    if [ -z "$line" ]; then
        echo "mcu: $problem $strategy $robot: FAILED (exit $status): $(grep -m1 'bodyschema-mcu\|qemu' <<<"$log" || echo 'no report')"
        failed=1
        failures=$((failures + 1))
        objects+=("{\"problem\": \"$problem\", \"strategy\": \"$strategy\", \"robot\": \"$robot\", \"failed\": true}")
        continue
    fi
    truth=$(field identified_truth "$line")
    tests=$(field tests "$line")
    reason=$(field reason "$line")
    stack=$(field stack_peak_bytes "$line")
    stack_build=$(field stack_build_bytes "$line")
    selection=$(field selection_instructions "$line")
    mean=$(field selection_instructions_mean "$line")
    ram=$(( ram_static + stack ))
    verdicts=()
    if [ "$robot" = plant ]; then
        [ "$ram" -le "$RAM_BUDGET" ] || verdicts+=("RAM over budget")
        [ "$flash" -le "$FLASH_BUDGET" ] || verdicts+=("flash over budget")
        [ "$selection" -le "$SELECTION_BUDGET" ] || verdicts+=("selection over budget")
    fi
    if [ "$strategy" = exact ] && [ -z "$extra" ]; then
        [ "$truth" = true ] && [ "$reason" = Confident ] || verdicts+=("did not end on the truth")
    fi
    [ "$status" -eq 0 ] || [ "$truth" = false ] || verdicts+=("exit status $status")
    ms=$(awk -v n="$selection" 'BEGIN { printf "%.0f", n / 168e3 }')
    cpu=$(awk 'NR == 2 { t = 0; for (i = 1; i <= 2; i++) { split($i, a, /[ms]/); t += a[1] * 60 + a[2] } printf "%.0f", t }' "$logs/$i.times")
    verdict="ok"
    if [ ${#verdicts[@]} -gt 0 ]; then
        verdict="FAIL: $(IFS=,; echo "${verdicts[*]}")"
        failed=1
        failures=$((failures + 1))
    fi
    echo "mcu: $problem $strategy $robot: tests $tests ($reason), truth $truth, RAM $ram_static static + $stack stack (build $stack_build) = $ram B, flash $flash B, selection max $selection instr (~${ms} ms at 168 MHz), mean $mean, qemu $cpu s CPU: $verdict"
    objects+=("{\"problem\": \"$problem\", \"strategy\": \"$strategy\", \"robot\": \"$robot\", \"seed\": 1, \"run\": \"${extra:-whole}\", \"reason\": \"$reason\", \"identified_truth\": $truth, \"tests\": $tests, \"ram_static_bytes\": $ram_static, \"stack_peak_bytes\": $stack, \"stack_build_bytes\": $stack_build, \"flash_bytes\": $flash, \"selection_instructions\": $selection, \"selection_instructions_mean\": $mean, \"identified\": \"$(field identified "$line")\", \"truth\": \"$(field truth "$line")\"}")
done

if [ -n "$json" ]; then
    {
        echo "["
        for i in "${!objects[@]}"; do
            sep=","
            [ "$i" -eq $(( ${#objects[@]} - 1 )) ] && sep=""
            echo "  ${objects[$i]}$sep"
        done
        echo "]"
    } >"$json"
    echo "mcu: figures written to $json"
fi
echo "mcu: $(( ${#runs[@]} - failures )) passed, $failures failed"
exit "$failed"
