#!/usr/bin/env bash
# The whole test suite: unit, guard, statistics and integration tests (release build), the
# unit tests again under ASan + UBSan, firmware determinism across compilers and
# optimization levels, every libFuzzer target for a bounded time, and the SocketCAN tests
# under Debian's kernel in qemu (this machine's kernel has no CAN).
# Usage: tools/test.sh            (VIMU_FUZZ_SECONDS=N sets the time per fuzzer, default 60)
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
fuzz_seconds=${VIMU_FUZZ_SECONDS:-60}
jobs=$(nproc)

tools/install-deps.sh || { echo "test: installing dependencies failed"; exit 1; }

passed=0
failed=0
failed_names=()
log_dir="$root/build/test-logs"
mkdir -p "$log_dir"

# Runs ctest for a preset and adds its counts to the totals.
run_ctest() {
  local preset=$1
  local log="$log_dir/ctest-$preset.log"
  ctest --preset "$preset" -j "$jobs" 2>&1 | tee "$log"
  local line total bad
  line=$(grep -E "tests passed, [0-9]+ tests? failed out of [0-9]+" "$log" | tail -n1)
  if [ -z "$line" ]; then
    failed=$((failed + 1)); failed_names+=("ctest-$preset (no result)"); return
  fi
  total=$(sed -E 's/.*out of ([0-9]+).*/\1/' <<<"$line")
  bad=$(sed -E 's/.* ([0-9]+) tests? failed.*/\1/' <<<"$line")
  passed=$((passed + total - bad))
  failed=$((failed + bad))
  [ "$bad" -eq 0 ] || failed_names+=("ctest-$preset ($bad)")
}

build_preset() {  # build_preset PRESET [TARGET...]
  local preset=$1
  shift
  local targets=()
  for target in "$@"; do targets+=(--target "$target"); done
  echo "== configure and build: $preset ${*:-}"
  if cmake --preset "$preset" >"$log_dir/configure-$preset.log" 2>&1 &&
     cmake --build --preset "$preset" -j "$jobs" "${targets[@]}" >"$log_dir/build-$preset.log" 2>&1; then
    return 0
  fi
  echo "test: configure or build of preset $preset failed:"
  tail -n 40 "$log_dir/configure-$preset.log" "$log_dir/build-$preset.log" 2>/dev/null
  failed=$((failed + 1)); failed_names+=("build-$preset")
  return 1
}

# 1. Release: unit, guard and integration tests.
build_preset release && run_ctest release
# 2. ASan + UBSan: the unit tests.
build_preset asan && run_ctest asan
# 3. Determinism: the firmware's frames are bit-identical at -O0 (debug), -O2 (asan),
#    -O3 (release) and with clang (fuzz preset), checked by a digest of every frame byte.
determinism_builds=(release asan)
if build_preset debug count_firmware_steps; then determinism_builds+=(debug); fi
if build_preset fuzz; then determinism_builds+=(fuzz); fi
for motion in static course; do
  digests=()
  for preset in "${determinism_builds[@]}"; do
    digests+=("$preset=$("$root/build/$preset/tests/bench/count_firmware_steps" 200000 "$motion" 2>&1 | tail -n1)")
  done
  printf '  %s\n' "${digests[@]}"
  if [ "$(printf '%s\n' "${digests[@]}" | sed 's/^[a-z]*=//' | sort -u | wc -l)" -eq 1 ] && [ ${#digests[@]} -ge 4 ]; then
    echo "== determinism ($motion): identical frames from ${determinism_builds[*]}"
    passed=$((passed + 1))
  else
    echo "test: determinism ($motion) failed: the builds disagree or some are missing"
    failed=$((failed + 1)); failed_names+=("determinism-$motion")
  fi
done

# 4. Fuzzers, each for a bounded time from the committed seeds.
if [ -x "$root/build/fuzz/tests/fuzz/fuzz_candump_line" ]; then
  for fuzzer in fuzz_classic_reassembly fuzz_fd_frame fuzz_cobs_stream fuzz_candump_line fuzz_trajectory_file; do
    work="$root/build/fuzz/corpus-work/$fuzzer"
    artifacts="$root/build/fuzz/artifacts/$fuzzer/"
    mkdir -p "$work" "$artifacts"
    echo "== fuzz: $fuzzer for ${fuzz_seconds}s"
    if "$root/build/fuzz/tests/fuzz/$fuzzer" -max_total_time="$fuzz_seconds" -print_final_stats=1 \
         -artifact_prefix="$artifacts" "$work" "$root/tests/fuzz/corpus/$fuzzer" >"$log_dir/$fuzzer.log" 2>&1; then
      grep -E "^Done|stat::number_of_executed_units" "$log_dir/$fuzzer.log" | head -n 2
      passed=$((passed + 1))
    else
      echo "test: $fuzzer found a problem:"; grep -E "ERROR|SUMMARY|Test unit written" "$log_dir/$fuzzer.log" | head
      failed=$((failed + 1)); failed_names+=("$fuzzer")
    fi
  done
fi

# 5. Real-kernel SocketCAN: Debian's kernel under qemu with vcan0 (tests/realkernel/run.sh).
if [ -x "$root/build/release/tools/vimu" ]; then
  echo "== real-kernel CAN (qemu)"
  rk_log="$log_dir/realkernel.log"
  tests/realkernel/run.sh "$root/build/release" 2>&1 | tee "$rk_log"
  rk_line=$(grep -E "^realkernel: [0-9]+ passed, [0-9]+ failed" "$rk_log" | tail -n1)
  if [ -n "$rk_line" ]; then
    rk_passed=$(awk '{print $2}' <<<"$rk_line")
    rk_failed=$(awk '{print $4}' <<<"$rk_line")
    passed=$((passed + rk_passed))
    failed=$((failed + rk_failed))
    [ "$rk_failed" -eq 0 ] || failed_names+=("realkernel ($rk_failed)")
  else
    failed=$((failed + 1)); failed_names+=("realkernel (no result)")
  fi
fi

echo
if [ "$failed" -ne 0 ]; then echo "failed: ${failed_names[*]}"; fi
echo "vimu: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
