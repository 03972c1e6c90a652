#!/usr/bin/env bash
# Real SocketCAN tests on a machine whose kernel has no CAN: boots Debian's own kernel under
# qemu (software emulation is enough), loads the CAN modules, creates vcan0 (MTU 72) and
# vcan1 (MTU 16), and runs tests/realkernel/guest_checks.py inside, chrooted into this
# machine's root mounted read-only over 9p. qemu's exit status does not carry the result:
# the guest prints "VIMU-REALKERNEL-RESULT passed=N failed=M" and this script parses it.
# The recipe is ../shared/notes/real-kernel-can.md's.
# Usage: tests/realkernel/run.sh [BUILD_DIR]   (default build/release; VIMU_REALKERNEL_QUICK=1
#        for short runs; VIMU_REALKERNEL_CACHE=DIR for the kernel cache)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$repo/build/release}" && pwd)
cache=${VIMU_REALKERNEL_CACHE:-$repo/build/realkernel-cache}
quick=${VIMU_REALKERNEL_QUICK:-0}
mkdir -p "$cache"

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }
for tool in qemu-system-x86_64 busybox; do
  if ! command -v "$tool" >/dev/null; then
    echo "realkernel: installing qemu-system-x86 and busybox-static"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends qemu-system-x86 busybox-static
    break
  fi
done

# Debian's kernel, unpacked into the cache (no initramfs trigger, nothing in /boot).
kernel_dir="$cache/kernel"
if ! ls "$kernel_dir"/boot/vmlinuz-* >/dev/null 2>&1; then
  package=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
  [ -n "$package" ] || { echo "realkernel: no linux-image package found (apt-get update?)"; exit 1; }
  echo "realkernel: downloading $package"
  (cd "$cache" && rm -f ./*.deb && apt-get download "$package" >/dev/null 2>&1) ||
    { echo "realkernel: apt-get download $package failed"; exit 1; }
  rm -rf "$kernel_dir" && dpkg -x "$cache"/*.deb "$kernel_dir" && rm -f "$cache"/*.deb
fi
vmlinuz=$(ls "$kernel_dir"/boot/vmlinuz-* | head -n1)
version=${vmlinuz##*/vmlinuz-}

# A small initramfs: busybox, the modules in load order, and /init.
initrd_dir=$(mktemp -d)
trap 'rm -rf "$initrd_dir"' EXIT
mkdir -p "$initrd_dir"/{bin,proc,sys,dev,host,modules}
cp "$(command -v busybox)" "$initrd_dir/bin/busybox"
for applet in sh mount insmod mkdir poweroff chroot echo cat sleep; do ln -s busybox "$initrd_dir/bin/$applet"; done
modules="virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci netfs fscache 9pnet 9pnet_virtio 9p can can-dev can-raw vcan"
order=()
for module in $modules; do
  # By file name (modinfo needs kmod and a depmod run); '-' and '_' are the same to the kernel.
  dashed=${module//_/-}
  underscored=${module//-/_}
  file=$(find "$kernel_dir/lib/modules/$version" \( -name "$dashed.ko*" -o -name "$underscored.ko*" \) | head -n1)
  if [ -z "$file" ]; then
    if grep -qE "/($dashed|$underscored)\.ko" "$kernel_dir/lib/modules/$version/modules.builtin"; then continue; fi  # built in
    echo "realkernel: module $module not found in $version"; exit 1
  fi
  name=$(basename "$file")
  case "$name" in
    *.ko.xz) xz -dc "$file" >"$initrd_dir/modules/${name%.xz}"; name=${name%.xz} ;;
    *) cp "$file" "$initrd_dir/modules/$name" ;;
  esac
  order+=("$name")
done
checks_args="$build/tools/vimu $build/tests/realkernel/socketcan_check $quick"
cat >"$initrd_dir/init" <<INIT
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for module in ${order[*]}; do insmod /modules/\$module || echo "realkernel: insmod \$module failed"; done
mount -t 9p -o trans=virtio,version=9p2000.L,ro host /host || echo "VIMU-REALKERNEL-RESULT passed=0 failed=1 (9p mount)"
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mount -t tmpfs run /host/run
mkdir -p /host/run/vimu
echo "realkernel: guest up, running checks"
chroot /host /usr/bin/python3 -B $repo/tests/realkernel/guest_checks.py $checks_args
echo "realkernel: guest checks exited \$?"
poweroff -f
INIT
chmod +x "$initrd_dir/init"
initrd="$cache/initrd.cpio.gz"
(cd "$initrd_dir" && find . | busybox cpio -o -H newc 2>/dev/null | gzip -1) >"$initrd"

log="$build/realkernel.log"
echo "realkernel: booting $version under qemu (console in $log)"
timeout 1800 qemu-system-x86_64 -m 3072 -smp 2 -nographic -no-reboot -kernel "$vmlinuz" -initrd "$initrd" \
  -append "console=ttyS0 quiet panic=-1" \
  -virtfs local,path=/,mount_tag=host,security_model=none,readonly=on,multidevs=remap </dev/null >"$log" 2>&1 || true
grep -E "^(ok|FAIL|     )|realkernel:" "$log" | sed 's/\r$//' || true
result=$(grep -a "VIMU-REALKERNEL-RESULT" "$log" | tail -n1 | tr -d '\r')
if [ -z "$result" ]; then
  echo "realkernel: no result line from the guest (see $log)"
  exit 1
fi
echo "$result"
passed=$(sed -E 's/.*passed=([0-9]+).*/\1/' <<<"$result")
failed=$(sed -E 's/.*failed=([0-9]+).*/\1/' <<<"$result")
echo "realkernel: $passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
