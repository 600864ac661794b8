#!/usr/bin/env bash
# Run a guest script next to a real SocketCAN vcan0 bus: inside Debian's own
# kernel under qemu (TCG), or directly on the host when its kernel has vcan.
# See tests/vm/README.md.
set -euo pipefail

usage() {
    cat <<'EOF'
usage: tests/vm/run-in-vm.sh --guest SCRIPT [options]

  --guest SCRIPT       sh script to run next to vcan0 (required); its exit
                       status becomes this script's exit status
  --bin PATH           program to put in /bin (on PATH), with its ldd libraries;
                       repeatable
  --file SRC:DEST      file or folder to copy to DEST, relative to the guest's
                       working directory (the VM's /); repeatable
  --with-can-utils     also put candump, cansend, cangen, canplayer in /bin
  --timeout SECONDS    kill the VM after this long (default 120)
  --mem MB             VM memory (default 512)
  --log FILE           console log (default target/vm-logs/GUEST-NAME.log)
  --host-if-possible   run on the host, without a VM, if its kernel has vcan
  -h, --help           this text

env: BODYSCHEMA_VM_CACHE  kernel cache folder (default target/vm-cache)
EOF
}

die() { echo "run-in-vm: error: $*" >&2; exit 2; }
say() { echo "run-in-vm: $*" >&2; }

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cache=${BODYSCHEMA_VM_CACHE:-$repo/target/vm-cache}
modules=(can can-raw can-dev vcan)   # load order: vcan needs can-dev
can_utils=(/usr/bin/candump /usr/bin/cansend /usr/bin/cangen /usr/bin/canplayer)

bins=() files=() guest="" timeout_s=120 mem=512 log="" with_can_utils=0 host_ok=0
while (($#)); do
    case $1 in
        --guest) guest=${2:?--guest needs a script}; shift ;;
        --bin) bins+=("${2:?--bin needs a path}"); shift ;;
        --file) files+=("${2:?--file needs SRC:DEST}"); shift ;;
        --timeout) timeout_s=${2:?--timeout needs seconds}; shift ;;
        --mem) mem=${2:?--mem needs megabytes}; shift ;;
        --log) log=${2:?--log needs a file}; shift ;;
        --with-can-utils) with_can_utils=1 ;;
        --host-if-possible) host_ok=1 ;;
        -h | --help) usage; exit 0 ;;
        *) usage >&2; die "unknown argument '$1'" ;;
    esac
    shift
done
[[ -n $guest ]] || { usage >&2; die "--guest SCRIPT is required"; }
[[ -f $guest ]] || die "guest script '$guest' not found"
[[ $timeout_s =~ ^[0-9]+$ && $mem =~ ^[0-9]+$ ]] || die "--timeout and --mem take whole numbers"
for b in "${bins[@]}"; do
    [[ -f $b && -x $b ]] || die "--bin '$b' is not an executable file (built it yet?)"
done
for f in "${files[@]}"; do
    [[ $f == *:* && -e ${f%%:*} ]] || die "--file '$f': expected SRC:DEST with an existing SRC"
done
log=${log:-$repo/target/vm-logs/$(basename "$guest" .sh).log}
mkdir -p "$(dirname "$log")"

# Install the Debian packages that are missing; apt-get update only then.
need_packages() {
    local missing=() p
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed' || missing+=("$p")
    done
    ((${#missing[@]})) || return 0
    say "installing ${missing[*]}"
    apt-get update -qq || die "apt-get update failed (network? root?)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null \
        || die "apt-get install ${missing[*]} failed"
}

# Copy each program, and the shared libraries ldd lists for it, into $1
# at the same paths.
copy_with_libs() {
    local root=$1 dest=$2 prog lib
    shift 2
    mkdir -p "$root$dest"
    for prog in "$@"; do
        rm -f "$root$dest/$(basename "$prog")"   # may be a busybox applet link
        # Without debug info (binutils' strip, there with the linker): the
        # initramfs is packed here and unpacked in the emulated guest.
        strip --strip-debug -o "$root$dest/$(basename "$prog")" "$prog"
        if ldd "$prog" 2>/dev/null | grep -q 'not found'; then
            die "ldd '$prog' reports missing libraries: $(ldd "$prog" | grep 'not found' | tr -s ' \t\n' ' ')"
        fi
        for lib in $(ldd "$prog" 2>/dev/null | grep -o '/[^ ]*' || true); do
            [[ -e $root$lib ]] && continue
            mkdir -p "$root$(dirname "$lib")"
            cp -L "$lib" "$root$lib"
        done
    done
}

# Copy each --file SRC:DEST below $1.
copy_files() {
    local root=$1 f dest
    for f in "${files[@]}"; do
        dest=$root/${f#*:}
        mkdir -p "$(dirname "$dest")"
        cp -a "${f%%:*}" "$dest"
    done
}

# True if vcan0 is up on the host, creating it if the kernel can.
host_has_vcan() {
    if [[ -e /sys/class/net/vcan0 ]]; then
        (($(cat /sys/class/net/vcan0/flags) & 1)) || ip link set up vcan0 2>/dev/null
        return
    fi
    command -v ip >/dev/null || return 1
    if command -v modprobe >/dev/null; then
        modprobe -q vcan 2>/dev/null || true
        modprobe -q can-raw 2>/dev/null || true
    fi
    ip link add dev vcan0 type vcan 2>/dev/null || return 1
    created_vcan=1
    ip link set up vcan0
}

created_vcan=0
work=$(mktemp -d "${TMPDIR:-/tmp}/run-in-vm.XXXXXX")
# shellcheck disable=SC2317  # called by the EXIT trap
cleanup() {
    rm -rf "$work"
    if ((created_vcan)); then ip link del dev vcan0 2>/dev/null || true; fi
}
trap cleanup EXIT

if ((host_ok)) && host_has_vcan; then
    ((with_can_utils)) && need_packages can-utils
    say "host kernel has vcan0: running $guest on the host, no VM"
    mkdir -p "$work/bin"
    ((${#bins[@]})) && cp -L "${bins[@]}" "$work/bin/"
    copy_files "$work"
    script=$(realpath "$guest")
    rc=0
    (cd "$work" && PATH=$work/bin:$PATH timeout "$timeout_s" sh "$script") 2>&1 \
        | tee "$log" || rc=$?
    echo "HOST-EXIT: $rc"
    exit "$rc"
fi
((host_ok)) && say "host kernel has no vcan: using the VM"

packages=(qemu-system-x86 busybox-static cpio iproute2 xz-utils)
((with_can_utils)) && packages+=(can-utils)
need_packages "${packages[@]}"

# The kernel: Debian's linux-image package, unpacked once into the cache;
# only vmlinuz and the CAN modules (decompressed) are kept.
fetch_kernel() {
    local pkg tmp m ko
    flock 9
    kdir=$(find "$cache" -maxdepth 2 -name .complete -printf '%h\n' 2>/dev/null | sort -V | tail -n1)
    [[ -n $kdir ]] && return
    pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-/ {print $2; exit}')
    if [[ -z $pkg ]]; then
        apt-get update -qq || die "apt-get update failed"
        pkg=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/ {print $2; exit}')
    fi
    [[ -n $pkg ]] || die "apt-cache depends linux-image-amd64 names no kernel package"
    say "downloading $pkg into $cache (once)"
    tmp=$cache/$pkg.tmp
    rm -rf "$tmp" && mkdir -p "$tmp/x"
    (cd "$tmp" && apt-get download -qq "$pkg" 2>/dev/null) \
        || { apt-get update -qq && (cd "$tmp" && apt-get download -qq "$pkg"); } \
        || die "apt-get download $pkg failed"
    dpkg -x "$tmp"/*.deb "$tmp/x"
    kdir=$cache/$pkg
    rm -rf "$kdir" && mkdir -p "$kdir"
    cp "$tmp"/x/boot/vmlinuz-* "$kdir/vmlinuz"
    for m in "${modules[@]}"; do
        ko=$(find "$tmp/x" -path '*/modules/*/kernel/*' \( -name "$m.ko" -o -name "$m.ko.xz" \) | head -n1)
        [[ -n $ko ]] || die "$pkg has no module $m.ko (or .ko.xz)"
        case $ko in
            *.xz) xz -dc "$ko" >"$kdir/$m.ko" ;;
            *) cp "$ko" "$kdir/$m.ko" ;;
        esac
        echo "${ko#"$tmp"/x/}" >>"$kdir/modules.txt"
    done
    rm -rf "$tmp"
    touch "$kdir/.complete"
}
mkdir -p "$cache"
fetch_kernel 9>"$cache/.lock"
say "kernel: $(basename "$kdir") ($(head -n1 "$kdir/modules.txt"))"

# The initramfs.
root=$work/root
mkdir -p "$root"/{bin,proc,sys,dev,tmp,lib/modules}
cp /bin/busybox "$root/bin/busybox"
for applet in $(busybox --list); do
    [[ $applet == busybox ]] || ln -s busybox "$root/bin/$applet"
done
copy_with_libs "$root" /bin /usr/sbin/ip
((with_can_utils)) && copy_with_libs "$root" /bin "${can_utils[@]}"
((${#bins[@]})) && copy_with_libs "$root" /bin "${bins[@]}"
copy_files "$root"
for m in "${modules[@]}"; do cp "$kdir/$m.ko" "$root/lib/modules/"; done
cp "$guest" "$root/guest.sh"
cat >"$root/init" <<EOF
#!/bin/sh
export PATH=/bin HOME=/
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
exec </dev/console >/dev/console 2>&1
fail() { echo "VM-ERROR: \$*"; poweroff -f; }
for m in ${modules[*]}; do
    insmod /lib/modules/\$m.ko || fail "insmod \$m.ko failed"
done
ip link add dev vcan0 type vcan || fail "ip link add dev vcan0 type vcan failed"
ip link set up vcan0 || fail "ip link set up vcan0 failed"
echo "VM: vcan0 up"
cd /
sh /guest.sh
echo "VM-EXIT: \$?"
poweroff -f
EOF
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet) | gzip -1 >"$work/initramfs.cpio.gz"

say "booting ($(du -h "$work/initramfs.cpio.gz" | cut -f1) initramfs, ${mem} MB, timeout ${timeout_s} s); log: $log"
start=$(date +%s%N)
rc=0
timeout -k 5 "$timeout_s" qemu-system-x86_64 -accel tcg -m "$mem" -nographic -no-reboot -nic none \
    -kernel "$kdir/vmlinuz" -initrd "$work/initramfs.cpio.gz" \
    -append "console=ttyS0 panic=-1 quiet" </dev/null 2>&1 \
    | sed -u 's/\r$//' | tee "$log" || rc=$?
ms=$((($(date +%s%N) - start) / 1000000))
say "boot to poweroff: $((ms / 1000)).$((ms % 1000 / 100)) s"

status=$(sed -n 's/^VM-EXIT: \([0-9]*\)$/\1/p' "$log" | tail -n1)
if [[ -z $status ]]; then
    if ((rc == 124 || rc == 137)); then
        say "FAILED: timed out after ${timeout_s} s with no VM-EXIT line (raise --timeout?); log: $log"
    elif grep -q '^VM-ERROR:' "$log"; then
        say "FAILED: VM setup: $(grep '^VM-ERROR:' "$log" | head -n1); log: $log"
    else
        say "FAILED: the VM stopped (qemu status $rc) without a VM-EXIT line: boot failure? log: $log"
    fi
    exit 1
fi
((status == 0)) || say "guest script $guest exited with status $status"
exit "$status"
