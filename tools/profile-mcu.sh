#!/usr/bin/env bash
# Where the Cortex-M image spends its instructions, per sample and per function: qemu traces
# every instruction (-d exec -singlestep) for two run lengths; the difference over the extra
# samples leaves out configuration. Slow (tens of seconds); for finding hot spots, not timing.
# Usage: tools/profile-mcu.sh [--motion static|course] [--errors profile|all] [TOP]   (default course, all, 30)
set -euo pipefail
cd "$(dirname "$0")/.."
motion=course errors=all top=30
while [ $# -gt 0 ]; do
  case "$1" in
    --motion) motion=$2; shift 2 ;;
    --errors) errors=$2; shift 2 ;;
    *) top=$1; shift ;;
  esac
done
tools/mcu.sh --count 1 >/dev/null 2>&1 || { tools/mcu.sh --count 1 >/dev/null; exit 1; }
elf=build/mcu-cortex-m4/boards/mps2_an386/vimu_mcu_mps2_an386.elf
work=$(mktemp -d "${TMPDIR:-/tmp}/vimu-profile.XXXXXX")
trap 'rm -rf "$work"' EXIT
for count in 60 260; do
  printf 'profile=course motion=%s seed=1 count=%s errors=%s' "$motion" "$count" "$errors" > "$work/settings.txt"
  qemu-system-arm -M mps2-an386 -display none -monitor none -semihosting -serial null -serial null \
    -device "loader,file=$work/settings.txt,addr=0x00010000" -kernel "$elf" -d exec,nochain -singlestep -D "$work/trace.log"
  awk '{ print $NF }' "$work/trace.log" | sort | uniq -c | awk '{ print $2, $1 }' | sort > "$work/counts-$count.txt"
  rm -f "$work/trace.log"
done
echo "instructions per sample by function ($motion motion, errors=$errors; samples 61-260):"
join -a 2 -e 0 -o 0,1.2,2.2 "$work/counts-60.txt" "$work/counts-260.txt" |
  awk '{ d = ($3 - $2) / 200; total += d; if (d > 0) print int(d + 0.5), $1 } END { print int(total + 0.5), "TOTAL" }' |
  sort -rn | head -n "$top" | c++filt | cut -c1-150
