#!/usr/bin/env bash
# Run a SocketCAN test binary on vcan0 inside qemu (TCG) with a stock Debian
# kernel: our own kernel has no AF_CAN and no vcan (spec/vcan-qemu.md).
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

skip() { echo "SKIP: $*"; exit 77; }
for tool in qemu-system-x86_64 busybox cpio gzip depmod modprobe apt-get dpkg-deb; do
  command -v "$tool" >/dev/null || skip "$tool not found (Debian packages: qemu-system-x86 busybox-static cpio kmod)"
done
busybox_bin=$(command -v busybox)
# ldd fails on a static binary: a dynamic busybox would find no libc in the guest.
if ldd "$busybox_bin" >/dev/null 2>&1; then skip "$busybox_bin is not static (Debian package busybox-static)"; fi
[ -f "$binary" ] || { echo "no test binary $binary" >&2; exit 2; }

# The generic flavour has CAN (the cloud one has CONFIG_CAN off).
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
[ -n "$pkg" ] || skip "apt-cache knows no linux-image-amd64 (no Debian package lists?)"
ver=${pkg#linux-image-}
kdir="$cache/$ver"
if [ ! -f "$kdir/vmlinuz" ] || [ ! -f "$kdir/modules.order" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  (cd "$tmp" && apt-get download -q "$pkg" >/dev/null 2>&1) || skip "cannot download $pkg (no Debian mirror reachable?)"
  dpkg-deb -x "$tmp"/"$pkg"_*.deb "$tmp/kroot"
  # Debian 13's kernel ships its modules in /usr/lib/modules (merged /usr);
  # depmod -b and modprobe -d look in lib/modules below the root they get.
  if [ ! -e "$tmp/kroot/lib/modules" ] && [ -d "$tmp/kroot/usr/lib/modules" ]; then
    mkdir -p "$tmp/kroot/lib"
    ln -s ../usr/lib/modules "$tmp/kroot/lib/modules"
  fi
  depmod -b "$tmp/kroot" "$ver"
  mkdir -p "$kdir.part.$$"
  cp "$tmp/kroot/boot/vmlinuz-$ver" "$kdir.part.$$/vmlinuz"
  : > "$kdir.part.$$/modules.order"
  for module in can can-raw can-dev vcan; do
    modprobe -d "$tmp/kroot" -S "$ver" --show-depends "$module" | awk '$1 == "insmod" {print $2}' |
      while read -r path; do
        name=$(basename "$path")
        name=${name%.xz}
        grep -qx "$name" "$kdir.part.$$/modules.order" && continue
        case "$path" in
          *.xz) xz -dc "$path" > "$kdir.part.$$/$name" ;;
          *) cp "$path" "$kdir.part.$$/$name" ;;
        esac
        echo "$name" >> "$kdir.part.$$/modules.order"
      done
  done
  rm -rf "$kdir"  # an incomplete cache
  # A run beside this one may have filled it meanwhile: then keep theirs.
  mv -T "$kdir.part.$$" "$kdir" 2>/dev/null || rm -rf "$kdir.part.$$"
  rm -rf "$tmp"
  trap - EXIT
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root="$work/root"
mkdir -p "$root"/{bin,sbin,proc,sys,dev,tmp,modules}
cp "$busybox_bin" "$root/bin/busybox"
for applet in sh mount ip insmod poweroff sync cat echo sleep; do ln -s busybox "$root/bin/$applet"; done
cp "$kdir"/*.ko "$kdir/modules.order" "$root/modules/"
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
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"

set +e
timeout 90 qemu-system-x86_64 -accel tcg -cpu max -m 256 -smp 1 \
  -kernel "$kdir/vmlinuz" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" \
  -nographic -no-reboot -nic none -nodefaults -serial stdio < /dev/null | tr -d '\r' | tee "$work/console"
set -e
grep -q "^xenocan-socketcan: " "$work/console" || { echo "no result line from the guest" >&2; exit 3; }
code=$(sed -n 's/^check-exit: \([0-9]*\).*/\1/p' "$work/console" | tail -n 1)
exit "${code:-3}"
