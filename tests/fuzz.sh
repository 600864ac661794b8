#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for SECONDS seconds each and prints
# the executions and the crashes per target. Not part of CI (nightly,
# libFuzzer). Installs the nightly toolchain and cargo-fuzz if missing.
#
#   bash tests/fuzz.sh 60            # every target, 60 s each
#   bash tests/fuzz.sh 600 wire_decoder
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
cargo +nightly fuzz build -O >/dev/null

printf '%-16s %14s %8s  %s\n' target executions crashes artifacts
failed=0
for target in "${targets[@]}"; do
    work=target/corpus/$target
    mkdir -p "$work" "artifacts/$target"
    before=$(find "artifacts/$target" -type f | wc -l)
    log=target/fuzz-$target.log
    set +e
    cargo +nightly fuzz run -O "$target" "$work" "corpus/$target" -- \
        -max_total_time="$seconds" -print_final_stats=1 >"$log" 2>&1
    status=$?
    set -e
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    if [[ -z $runs ]]; then
        # A crash ends the run before the final stats: the last status line.
        runs=$(grep -o '^#[0-9]*' "$log" | tr -d '#' | tail -1)
    fi
    after=$(find "artifacts/$target" -type f | wc -l)
    crashes=$((after - before))
    if (( status != 0 && crashes == 0 )); then
        crashes="?"
    fi
    printf '%-16s %14s %8s  %s\n' "$target" "${runs:-0}" "$crashes" \
        "$( ((after > before)) && echo "fuzz/artifacts/$target (log: fuzz/$log)" )"
    if (( status != 0 )); then
        failed=1
    fi
done
exit $failed
