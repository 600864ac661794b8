#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for SECONDS seconds each and prints
# the executions and the crashes per target. Not part of CI (nightly,
# libFuzzer). Installs the nightly toolchain and cargo-fuzz if missing.
#
#   bash tests/fuzz.sh 60            # every target, 60 s each
#   bash tests/fuzz.sh 600 wire_decoder
#   RUNS=100000000 bash tests/fuzz.sh 3600 wire_decoder   # stop at 10^8
#
# The targets are built without a sanitizer (the workspace forbids unsafe
# code, so AddressSanitizer only slowed them, eight times for the wire
# decoder) and with debug assertions, so that an arithmetic overflow is a
# crash too; SANITIZER=address builds them with ASan. Each runs on one core.
# The wire decoder's inputs are at most 14 bytes: a flags byte, 4 of
# identifier, a length and 8 of data.
#
# The committed seeds are in fuzz/corpus/TARGET; what a run adds goes to
# fuzz/target/corpus/TARGET, crashes to fuzz/artifacts/TARGET.
set -euo pipefail

seconds=${1:?usage: tests/fuzz.sh SECONDS [TARGET...]}
shift
if ! [[ $seconds =~ ^[0-9]+$ ]] || (( seconds == 0 )); then
    echo "tests/fuzz.sh: SECONDS must be a positive whole number, found \`$seconds\`" >&2
    exit 2
fi
cd "$(dirname "$0")/../fuzz"
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz
targets=("$@")
if (( ${#targets[@]} == 0 )); then
    mapfile -t targets < <(cargo +nightly fuzz list)
fi
build=(-O --debug-assertions --sanitizer "${SANITIZER:-none}")
cargo +nightly fuzz build "${build[@]}" >/dev/null

printf '%-16s %14s %10s %8s  %s\n' target executions exec/s crashes artifacts
failed=0
for target in "${targets[@]}"; do
    work=target/corpus/$target
    mkdir -p "$work" "artifacts/$target"
    # Slow units are reported, not counted as crashes.
    before=$(find "artifacts/$target" -type f ! -name 'slow-unit-*' | wc -l)
    log=target/fuzz-$target.log
    options=(-max_total_time="$seconds" -print_final_stats=1)
    [[ -z ${RUNS:-} ]] || options+=(-runs="$RUNS")
    [[ $target != wire_decoder ]] || options+=(-max_len=14)
    set +e
    cargo +nightly fuzz run "${build[@]}" "$target" "$work" "corpus/$target" -- \
        "${options[@]}" >"$log" 2>&1
    status=$?
    set -e
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    if [[ -z $runs ]]; then
        # A crash ends the run before the final stats: the last status line.
        runs=$(grep -o '^#[0-9]*' "$log" | tr -d '#' | tail -1)
    fi
    after=$(find "artifacts/$target" -type f ! -name 'slow-unit-*' | wc -l)
    crashes=$((after - before))
    if (( status != 0 && crashes == 0 )); then
        crashes="?"
    fi
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    printf '%-16s %14s %10s %8s  %s\n' "$target" "${runs:-0}" "${rate:-?}" "$crashes" \
        "$( ((after > before)) && echo "fuzz/artifacts/$target (log: fuzz/$log)" )"
    if (( status != 0 )); then
        failed=1
    fi
done
exit $failed
