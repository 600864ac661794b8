# Guest side of smoke.sh: one frame from cansend must reach candump on vcan0.
set -eu
candump -L -n 1 vcan0 >dump.txt &
dump=$!
# Resend until candump (which may not have bound its socket yet) prints it.
tries=0
while [ ! -s dump.txt ] && [ "$tries" -lt 50 ]; do
    cansend vcan0 123#DEADBEEF
    tries=$((tries + 1))
    sleep 0.1
done
if [ ! -s dump.txt ]; then
    kill "$dump"
    echo "smoke-guest: candump saw nothing after $tries sends" >&2
    exit 1
fi
wait "$dump"
echo "smoke-guest: candump saw: $(cat dump.txt) (after $tries send(s))"
grep -q ' vcan0 123#DEADBEEF$' dump.txt
