#!/usr/bin/env bash
# Proves the harness: boots the VM (or uses the host's vcan with
# --host-if-possible), sends a frame with cansend and sees it in candump.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if "$here/run-in-vm.sh" --with-can-utils --guest "$here/smoke-guest.sh" --timeout 180 "$@"; then
    echo "vm-smoke: 1 passed, 0 failed"
else
    echo "vm-smoke: 0 passed, 1 failed (see the run-in-vm messages above)" >&2
    exit 1
fi
