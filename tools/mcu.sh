#!/usr/bin/env bash
# The firmware on a microcontroller: builds the Cortex-M4 image (boards/mps2_an386, preset
# mcu-cortex-m4) and runs it under qemu-system-arm (machine mps2-an386).
#
# Usage: tools/mcu.sh [--count N] [--seed S] [--motion static|course] [--profile P] [--node N]
#                     [--errors profile|all] [--link stdout|pty] [--icount] [--wait-reader S]
#   --errors all: every error term on (the firmware benchmarks' workload), else the profile's.
#   --link stdout (default): the firmware's UART byte stream (COBS packets of CAN FD frames, as
#       `vimu emulate --link serial:` sends) on stdout, as fast as qemu runs it; e.g.
#       tools/mcu.sh --count 20000 --seed 11 --motion course | vimu decode --serial -
#   --link pty: one sample per SysTick period (real time); prints "pty /dev/pts/N" on stdout,
#       waits for a reader (vimu host --link serial:/dev/pts/N) before the firmware starts, and
#       after the last sample until that reader has read every byte (then the pty closes).
#   --icount: qemu counts instructions (-icount shift=0: one SysTick tick = 40 instructions);
#       the report on stderr then gives instructions per sample.
# stderr: the ELF's path, then the board's report line (samples, SysTick ticks, stack used).
# Exit status: the firmware's (0 ok, 2 bad settings, 3 bad configuration, 4 hard fault).
# Needs gcc-arm-none-eabi, libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib, qemu-system-arm.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
count=2000 seed=1 motion=static profile=course node=0 errors=profile link=stdout icount=0 wait_reader=30
while [ $# -gt 0 ]; do
  case "$1" in
    --count) count=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --motion) motion=$2; shift 2 ;;
    --profile) profile=$2; shift 2 ;;
    --node) node=$2; shift 2 ;;
    --errors) errors=$2; shift 2 ;;
    --link) link=$2; shift 2 ;;
    --icount) icount=1; shift ;;
    --wait-reader) wait_reader=$2; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "mcu.sh: unknown option '$1' (--help)" >&2; exit 2 ;;
  esac
done
case "$link" in stdout|pty) ;; *) echo "mcu.sh: --link must be stdout or pty, not '$link'" >&2; exit 2 ;; esac
for tool in arm-none-eabi-g++ qemu-system-arm cmake; do
  command -v "$tool" >/dev/null || { echo "mcu.sh: $tool is missing (tools/install-deps.sh installs it)" >&2; exit 2; }
done

build="$root/build/mcu-cortex-m4"
if [ ! -f "$build/build.ninja" ]; then
  cmake --preset mcu-cortex-m4 -S "$root" >/dev/null
fi
if ! log=$(cmake --build "$build" 2>&1); then
  echo "$log" >&2
  echo "mcu.sh: the image did not build" >&2
  exit 1
fi
elf="$build/boards/mps2_an386/vimu_mcu_mps2_an386.elf"
echo "mcu.sh: image $elf" >&2

work=$(mktemp -d "${TMPDIR:-/tmp}/vimu-mcu.XXXXXX")
trap 'rm -rf "$work"' EXIT
paced=0
[ "$link" = pty ] && paced=1
# The settings text, in the provisioning sector (0x00010000, boards/mps2_an386/mps2_an386.ld).
printf 'profile=%s motion=%s seed=%s count=%s node=%s paced=%s errors=%s' "$profile" "$motion" "$seed" "$count" "$node" \
  "$paced" "$errors" \
  > "$work/settings.txt"
qemu=(qemu-system-arm -M mps2-an386 -display none -semihosting
      -device "loader,file=$work/settings.txt,addr=0x00010000" -kernel "$elf")
[ "$icount" = 1 ] && qemu+=(-icount shift=0)

report() {
  local line
  line=$(cat "$work/report.txt" 2>/dev/null || true)
  [ -n "$line" ] && echo "$line" >&2
  if [ "$icount" = 1 ] && [[ "$line" == *"step_ticks="* ]]; then
    # One SysTick tick (25 MHz) = 40 instructions at -icount shift=0.
    echo "$line" | awk '{for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
      if (v["samples"] > 0) printf "mcu.sh: %d samples: %.0f instructions per sample (max %d), %.0f more for the UART\n",
        v["samples"], 40 * v["step_ticks"] / v["samples"], 40 * v["step_ticks_max"], 40 * v["uart_ticks"] / v["samples"] }' >&2
  fi
}

if [ "$link" = stdout ]; then
  status=0
  "${qemu[@]}" -monitor none -serial stdio -serial "file:$work/report.txt" < /dev/null || status=$?
  report
  exit "$status"
fi

# pty: qemu starts halted (-S); the monitor on a pipe lets it go once a reader has the pty open.
coproc QEMU { "${qemu[@]}" -S -monitor stdio -serial pty -serial "file:$work/report.txt" 2> "$work/qemu.err"; }
qemu_pid=$QEMU_PID
pty=""
# qemu names the pty on its monitor output ("char device redirected to /dev/pts/N").
while IFS= read -r -t 10 line <&"${QEMU[0]}"; do
  if [[ "$line" =~ (/dev/pts/[0-9]+) ]]; then pty=${BASH_REMATCH[1]}; break; fi
done
if [ -z "$pty" ]; then
  cat "$work/qemu.err" >&2
  echo "mcu.sh: qemu gave no pty" >&2
  exit 1
fi
echo "pty $pty"
reader_found=0
for _ in $(seq 1 $((wait_reader * 20))); do
  for fd in /proc/[0-9]*/fd/*; do
    case "$fd" in "/proc/$qemu_pid/"*|"/proc/$$/"*) continue ;; esac
    if [ "$(readlink "$fd" 2>/dev/null)" = "$pty" ]; then reader_found=1; break 2; fi
  done
  sleep 0.05
done
if [ "$reader_found" = 0 ]; then
  echo "quit" >&"${QEMU[1]}"
  echo "mcu.sh: no reader opened $pty within $wait_reader s (--wait-reader)" >&2
  exit 1
fi
echo "cont" >&"${QEMU[1]}"
# After its report the image holds the link until a byte comes back (at most 10 s): a pty that
# closes discards what its reader has not read, so the byte goes once the reader's queue is empty.
while kill -0 "$qemu_pid" 2>/dev/null && ! grep -q '^vimu-mcu: samples=' "$work/report.txt" 2>/dev/null; do
  sleep 0.05
done
if kill -0 "$qemu_pid" 2>/dev/null; then
  python3 - "$pty" <<'EOF_DRAIN' || true
import fcntl, os, struct, sys, termios, time
fd = os.open(sys.argv[1], os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
deadline, empty_since = time.monotonic() + 30, None
while time.monotonic() < deadline:
    queued = struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0" * 4))[0]
    now = time.monotonic()
    empty_since = (empty_since or now) if queued == 0 else None
    if empty_since is not None and now - empty_since >= 0.2:
        break
    time.sleep(0.02)
os.write(fd, b"\n")
EOF_DRAIN
fi
status=0
wait "$qemu_pid" || status=$?
report
exit "$status"
