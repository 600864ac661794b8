#!/usr/bin/env bash
# Success and tests against the collision sensor's flip rate (false and
# missed contacts at the same rate), for the default strategy (exact, on
# configs/baxter-order.toml and baxter-axes.toml, confident stop rule) and
# the paper's method (configs/paper-order.toml and paper-axes.toml, its
# reading and Table II's best rows, truth stop rule). Prints the
# docs/reliability.md table; each row's JSON goes to out/noise/.
#
#   bash tests/noise-figures.sh [EXACT_TRIALS [PAPER_TRIALS [THREADS]]]
#
# Defaults: 20 exact and 10 paper trials per point, one thread, seed 1,
# flip rates 0, 0.5, 1, 2 and 5 % (RATES="0 0.005 ..." overrides them).
# BODYSCHEMA=PATH runs that binary instead of building one;
# RUNS="baxter-axes:exact:20 paper-axes:paper:10" picks configs, strategies
# and trial counts.
set -euo pipefail

exact_trials=${1:-20}
paper_trials=${2:-10}
threads=${3:-1}
rates=${RATES:-0 0.005 0.01 0.02 0.05}
cd "$(dirname "$0")/.."
if [[ -n ${BODYSCHEMA:-} ]]; then
    bin=$BODYSCHEMA                 # a bodyschema binary already built
else
    cargo build --release -q -p bodyschema
    bin=target/release/bodyschema
fi
out=out/noise
mkdir -p "$out"

field() { sed -n "s/^ *\"$1\": *\([^,]*\),\?$/\1/p" "$2" | head -1; }

[[ -n ${NO_HEADER:-} ]] || echo "| problem | strategy | flip rate % | trials | success % | wrong flags % of tests | tests mean ± std (median) | wall s |"
[[ -n ${NO_HEADER:-} ]] || echo "|---|---|---:|---:|---:|---:|---|---:|"
runs=${RUNS:-baxter-order:exact:$exact_trials baxter-axes:exact:$exact_trials \
paper-order:paper:$paper_trials paper-axes:paper:$paper_trials}
for run in $runs; do
    IFS=: read -r config strategy trials <<<"$run"
    for rate in $rates; do
        json=$out/$config-$strategy-$rate.json
        echo "$config $strategy flip $rate: $trials trials" >&2
        "$bin" simulate --config "configs/$config.toml" --strategy "$strategy" \
            --trials "$trials" --seed 1 --threads "$threads" \
            --false-contact-rate "$rate" --missed-contact-rate "$rate" \
            --json "$json" >"$out/$config-$strategy-$rate.txt" 2>/dev/null
        printf '| %s | %s | %s | %s | %.0f | %.2f | %.1f ± %.1f (%s) | %.0f |\n' \
            "$config" "$strategy" "$(awk "BEGIN { print $rate * 100 }")" "$trials" \
            "$(awk "BEGIN { print $(field success_rate "$json") * 100 }")" \
            "$(awk "BEGIN { print $(field sensor_error_rate "$json") * 100 }")" \
            "$(field tests_mean "$json")" "$(field tests_std "$json")" \
            "$(field tests_median "$json")" "$(field wall_s "$json")"
    done
done
