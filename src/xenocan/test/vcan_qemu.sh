#!/usr/bin/env bash
# Run a SocketCAN test binary on vcan0 inside qemu (TCG) with a stock Debian
# kernel: our own kernel has no AF_CAN and no vcan (docs/xenocan.md, Tests).
#
#   vcan_qemu.sh BINARY [CACHE_DIR]
#
# BINARY must be static (it runs alone in a busybox initramfs).  The kernel
# and its CAN modules are downloaded once (apt-get download, nothing is
# installed) and kept in CACHE_DIR (default build/xenocan_qemu).  Prints the
# guest's console; exits with the binary's status, 3 when the guest gave no
# result line, and 77 (with a line "SKIP: reason") where qemu cannot run.
set -euo pipefail
binary=${1:?usage: vcan_qemu.sh BINARY [CACHE_DIR]}
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cache=${2:-"$here/../../../build/xenocan_qemu"}

# shellcheck source=qemu_kernel.sh
. "$here/qemu_kernel.sh"
qemu_check_tools
[ -f "$binary" ] || { echo "no test binary $binary" >&2; exit 2; }
qemu_kernel "$cache" can can-raw can-dev vcan

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root="$work/root"
qemu_busybox_root "$root" sh mount ip insmod poweroff sync cat echo sleep
cp "$binary" "$root/bin/check"
cat > "$root/init" <<'INIT'
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
exec > /dev/console 2>&1
for m in $(cat /modules/modules.order); do insmod /modules/$m || echo "insmod $m failed"; done
ip link set lo up
ip link add dev vcan0 type vcan && ip link set vcan0 up || echo "no vcan0"
/bin/check vcan0
echo "check-exit: $?"
sync
poweroff -f
INIT
qemu_boot "$root" "$work" xenocan-socketcan 90 256
