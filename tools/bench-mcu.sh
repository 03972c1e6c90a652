#!/usr/bin/env bash
# The Cortex-M4 image's budget: flash and RAM (arm-none-eabi-size), the worst-case stack from
# the call graph and the measured high water, and instructions per sample under qemu
# (-icount shift=0) for static and course motion with every error term on and serial framing,
# beside x86's callgrind count for the same workload (tools/bench-firmware.sh: classic framing).
# Usage: tools/bench-mcu.sh [SAMPLES]   (default 4000)
set -euo pipefail
cd "$(dirname "$0")/.."
samples=${1:-4000}
tools/mcu.sh --count 1 >/dev/null 2>&1 || { tools/mcu.sh --count 1 >/dev/null; exit 1; }
build=build/mcu-cortex-m4
elf=$build/boards/mps2_an386/vimu_mcu_mps2_an386.elf
echo "== image $elf"
arm-none-eabi-size -A "$elf" | awk '$1 ~ /^\.(text|ARM.exidx|init_array|data|bss|stack)$/ { print "   " $1, $2, "bytes" }'
arm-none-eabi-size "$elf" | awk 'NR == 2 { printf "   flash %d bytes (text + data), RAM %d bytes (data + bss + stack region)\n", $1 + $2, $2 + $3 }'
python3 boards/mps2_an386/stack_bound.py "$build" "$elf" | tail -n1 | sed 's/^/   /'
for motion in static course; do
  for errors in all profile; do
    line=$(tools/mcu.sh --count "$samples" --motion "$motion" --errors "$errors" --icount 2>&1 >/dev/null | grep -E "instructions per sample|stack_bytes")
    echo "== $motion motion, errors=$errors, serial framing: $(echo "$line" | grep -o '[0-9]* instructions per sample (max [0-9]*)'); measured stack $(echo "$line" | grep -o 'stack_bytes=[0-9]*' | cut -d= -f2) bytes"
  done
done
