# Guest side of tests/vcan-identify.sh: bodyschema-sim and bodyschema
# identify on vcan0. Checks that the identified model is the simulator's
# truth and that the candump log parses back (can-utils' canplayer reads
# every line and prints it back identically, and every line has the -L
# format). Runs in the VM under busybox sh, or on a host with vcan0.
#
# Timeouts: the host's reply and heartbeat-loss timeouts and the modules'
# watchdog are PATIENCE seconds of wall time (default 10), not the config's
# 100 ms: the emulated guest of a busy machine leaves a process unscheduled
# for longer than that. At 3 s, a module's watchdog tripped once in the
# guest beside the workspace tests and the firmware's qemu run. A setpoint
# still unanswered after its repeats, or a module silent for PATIENCE,
# still fails the run.
set -eu
config=configs/arm4-order.toml
seed=${SEED:-1}
speed=${SPEED:-100}
patience=${PATIENCE:-10}
# The flags take robot seconds, as the config does: wall seconds x speed.
patient=$((patience * speed))
iface=vcan0
fail() { echo "identify-guest: FAIL: $*"; exit 1; }
# Centiseconds since boot (busybox date has no %N).
now_cs() { read -r up _ </proc/uptime; echo "${up%.*}${up#*.}"; }

bodyschema-sim --iface "$iface" --config "$config" --seed "$seed" --speed "$speed" \
    --watchdog "$patient" >sim.txt 2>&1 &
sim=$!
i=0
while ! grep -q '^truth: ' sim.txt 2>/dev/null; do
    i=$((i + 1))
    [ "$i" -lt 200 ] || { cat sim.txt; fail "bodyschema-sim did not start"; }
    sleep 0.05
done
truth=$(sed -n 's/^truth: //p' sim.txt)
echo "identify-guest: simulator up, truth $truth"

t0=$(now_cs)
status=0
bodyschema identify --iface "$iface" --config "$config" --seed "$seed" --speed "$speed" \
    --reply-timeout "$patient" --heartbeat-timeout "$patient" \
    --log /tmp/identify.log --json /tmp/identify.json >identify.txt 2>identify.err || status=$?
t1=$(now_cs)
kill -INT "$sim" 2>/dev/null || true
wait "$sim" || true
cat identify.txt
[ "$status" -eq 0 ] || { cat identify.err; cat sim.txt; fail "bodyschema identify exited with $status"; }
echo "identify-guest: identify took $(((t1 - t0) / 100)).$(((t1 - t0) % 100 / 10)) s of wall time, timeouts ${patience} s"
grep -E '^node ' sim.txt | head -n 4

model=$(sed -n 's/^model: //p' identify.txt)
[ -n "$model" ] || fail "no model line"
[ "$model" = "$truth" ] || fail "identified $model, the truth is $truth"
echo "identify-guest: model $model equals the truth"
grep -qF "\"model\": \"$model\"" /tmp/identify.json || fail "the JSON lacks the model"

# The log: one line per frame sent and received, in the -L format...
lines=$(wc -l </tmp/identify.log)
sent=$(sed -n 's/^ *"frames_sent": \([0-9]*\).*/\1/p' /tmp/identify.json)
received=$(sed -n 's/^ *"frames_received": \([0-9]*\).*/\1/p' /tmp/identify.json)
[ "$lines" -eq $((sent + received)) ] || fail "log has $lines lines, sent + received = $((sent + received))"
bad=$(grep -cvE '^\([0-9]{10}\.[0-9]{6}\) vcan0 ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]{2}){0,8}$' /tmp/identify.log || true)
[ "$bad" -eq 0 ] || fail "$bad log lines are not candump -L lines"
# ...that canplayer reads back: it prints every line it parsed.
if command -v canplayer >/dev/null; then
    canplayer -t -I /tmp/identify.log stdout=vcan0 >/tmp/replayed.log || fail "canplayer rejected the log"
    cmp -s /tmp/identify.log /tmp/replayed.log || {
        diff /tmp/identify.log /tmp/replayed.log | head -n 5
        fail "canplayer read the log back differently"
    }
    echo "identify-guest: canplayer read all $lines log lines back identically"
fi
stale=$(sed -n 's/^ *"stale_replies": \([0-9]*\).*/\1/p' /tmp/identify.json)
echo "identify-guest: log $lines lines ($sent sent, $received received), $stale stale replies"
