#!/usr/bin/env bash
# The whole test suite: unit, guard, statistics and integration tests (release build), the
# unit tests again under ASan + UBSan, firmware determinism across compilers and
# optimization levels, clang-tidy, every libFuzzer target for a bounded time, and the SocketCAN tests
# under Debian's kernel in qemu (this machine's kernel has no CAN).
#
# Independent parts run side by side: the release tests and then the real-kernel run, which
# mostly wait on real time, beside the other builds, the ASan tests, the determinism digests
# and the fuzzers. Everything runs at normal priority: the tests assert on counters and sensor
# time, so a busy processor slows them but must not fail them.
# Usage: tools/test.sh            (VIMU_FUZZ_SECONDS=N sets the time per fuzzer, default 60)
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
fuzz_seconds=${VIMU_FUZZ_SECONDS:-60}
jobs=$(nproc)
started=$(date +%s)

tools/install-deps.sh || { echo "test: installing dependencies failed"; exit 1; }
# ccache (when installed) makes a rebuild of unchanged sources cheap; a clean clone on a machine
# that ran the suite before reuses its cache.
if command -v ccache >/dev/null; then export CMAKE_CXX_COMPILER_LAUNCHER=ccache; fi

passed=0
failed=0
failed_names=()
log_dir="$root/build/test-logs"
mkdir -p "$log_dir"
rm -f "$log_dir"/*.status "$log_dir"/*.reported

elapsed() { echo "$(( $(date +%s) - started )) s"; }
fail() { failed=$((failed + 1)); failed_names+=("$1"); }

# ctest for a preset, its output in the log (safe to run in the background).
ctest_preset() {  # ctest_preset PRESET [ctest options...]
  local preset=$1
  shift
  ctest --preset "$preset" --output-on-failure "$@" >"$log_dir/ctest-$preset.log" 2>&1
}
# Adds a finished ctest log's counts to the totals.
tally_ctest() {
  local preset=$1
  local log="$log_dir/ctest-$preset.log"
  local line total bad
  grep -E "^ *[0-9]+/[0-9]+ Test|tests passed|Total Test time" "$log" | tail -n 3
  grep -E "\*\*\*Failed|\*\*\*Timeout|Not Run" "$log"
  # What the failing tests said (--output-on-failure put it in the log): their FAIL lines,
  # gtest failures and Python tracebacks, so that a CI log shows why.
  grep -E -A3 "^FAIL |^Traceback|^\[  FAILED  \]|: Failure$|Error: " "$log" | head -n 60
  line=$(grep -E "tests passed, [0-9]+ tests? failed out of [0-9]+" "$log" | tail -n1)
  if [ -z "$line" ]; then fail "ctest-$preset (no result)"; return; fi
  total=$(sed -E 's/.*out of ([0-9]+).*/\1/' <<<"$line")
  bad=$(sed -E 's/.* ([0-9]+) tests? failed.*/\1/' <<<"$line")
  passed=$((passed + total - bad))
  failed=$((failed + bad))
  [ "$bad" -eq 0 ] || failed_names+=("ctest-$preset ($bad)")
}

configure_preset() {  # configure_preset PRESET; a failure is written as the build's status
  cmake --preset "$1" >"$log_dir/configure-$1.log" 2>&1 || echo 1 >"$log_dir/build-$1.status"
}
build_preset() {  # build_preset PRESET [TARGET...] (configured before); writes build-PRESET.status
  local preset=$1
  shift
  local targets=()
  for target in "$@"; do targets+=(--target "$target"); done
  [ -e "$log_dir/build-$preset.status" ] && return 1  # its configure failed
  if cmake --build --preset "$preset" -j "$jobs" "${targets[@]}" >"$log_dir/build-$preset.log" 2>&1; then
    echo 0 >"$log_dir/build-$preset.status"
    return 0
  fi
  echo 1 >"$log_dir/build-$preset.status"
  return 1
}
build_ok() { [ "$(cat "$log_dir/build-$1.status" 2>/dev/null)" = 0 ]; }  # no side effects: for the background
built() {  # built PRESET: true if its build succeeded; counts and shows a failure once
  local preset=$1
  build_ok "$preset" && return 0
  if [ ! -e "$log_dir/build-$preset.reported" ]; then
    touch "$log_dir/build-$preset.reported"
    echo "test: configure or build of preset $preset failed:"
    tail -n 40 "$log_dir/configure-$preset.log" "$log_dir/build-$preset.log" 2>/dev/null
    fail "build-$preset"
  fi
  return 1
}

# The five fuzzers, two at a time, each for a bounded time from the committed seeds.
fuzz_targets=(fuzz_classic_reassembly fuzz_fd_frame fuzz_cobs_stream fuzz_candump_line fuzz_trajectory_file)
run_fuzzers() {
  local fuzzer running=0
  for fuzzer in "${fuzz_targets[@]}"; do
    local work="$root/build/fuzz/corpus-work/$fuzzer" artifacts="$root/build/fuzz/artifacts/$fuzzer/"
    mkdir -p "$work" "$artifacts"
    ( "$root/build/fuzz/tests/fuzz/$fuzzer" -max_total_time="$fuzz_seconds" -print_final_stats=1 \
        -artifact_prefix="$artifacts" "$work" "$root/tests/fuzz/corpus/$fuzzer" >"$log_dir/$fuzzer.log" 2>&1
      echo $? >"$log_dir/$fuzzer.status" ) &
    running=$((running + 1))
    if [ "$running" -ge 2 ]; then wait -n; running=$((running - 1)); fi
  done
  wait
}
tally_fuzzers() {
  local fuzzer
  for fuzzer in "${fuzz_targets[@]}"; do
    echo "== fuzz: $fuzzer for ${fuzz_seconds}s"
    if [ "$(cat "$log_dir/$fuzzer.status" 2>/dev/null)" = 0 ]; then
      grep -E "^Done|stat::number_of_executed_units" "$log_dir/$fuzzer.log" | head -n 2
      passed=$((passed + 1))
    else
      echo "test: $fuzzer found a problem:"; grep -E "ERROR|SUMMARY|Test unit written" "$log_dir/$fuzzer.log" | head
      fail "$fuzzer"
    fi
  done
}

# Firmware determinism: the frames are bit-identical at -O0 (debug), -O1 (asan), -O3
# (release) and with clang (fuzz preset), by a digest of every frame byte.
determinism() {
  local motion preset
  for motion in static course; do
    for preset in release asan debug fuzz; do
      if build_ok "$preset"; then
        echo "$preset=$("$root/build/$preset/tests/bench/count_firmware_steps" 200000 "$motion" 2>&1 | tail -n1)"
      fi
    done >"$log_dir/determinism-$motion.log"
  done
}
tally_determinism() {
  local motion
  for motion in static course; do
    sed 's/^/  /' "$log_dir/determinism-$motion.log"
    if [ "$(sed 's/^[a-z]*=//' "$log_dir/determinism-$motion.log" | sort -u | wc -l)" -eq 1 ] &&
       [ "$(wc -l <"$log_dir/determinism-$motion.log")" -ge 4 ]; then
      echo "== determinism ($motion): identical frames from release, asan, debug and fuzz"
      passed=$((passed + 1))
    else
      echo "test: determinism ($motion) failed: the builds disagree or some are missing"
      fail "determinism-$motion"
    fi
  done
}

# 1. Release build (everything; the CPU is free), and the other presets configured.
echo "== configure and build: release ($(elapsed))"
configure_preset release
build_preset release
built release || true
for preset in asan debug fuzz; do configure_preset "$preset"; done

# 2. In the foreground, the parts that wait on real time, one after the other: the release tests
#    (-j 3x the cores: most wait on real time; tests/CMakeLists.txt weights the CPU-bound ones
#    by PROCESSORS), then the real-kernel run in qemu. Beside them, everything that only needs
#    CPU: clang-tidy throughout; the fuzz build, then the fuzzers (two at a time, each for a bounded time)
#    beside the ASan build of the unit-test programs and their run, the debug program of the
#    determinism check and the determinism digests.
echo "== release tests and the real-kernel run; beside them the asan, debug and fuzz builds and runs ($(elapsed))"
( side_step() { echo "$1 done at $(elapsed)" >>"$log_dir/side-times.log"; }
  : >"$log_dir/side-times.log"
  # clang-tidy only parses (no build), about 5 CPU-minutes: from the start, beside everything.
  ( tools/tidy.sh "$root/build/tidy" >"$log_dir/tidy.log" 2>&1; echo $? >"$log_dir/tidy.status" ) & tidy=$!
  # The fuzz build first: the fuzzers are bounded by wall time, so they run beside the rest.
  build_preset fuzz "${fuzz_targets[@]}" count_firmware_steps; side_step "fuzz build"  # what the fuzzers and determinism run
  fuzzers=""
  if build_ok fuzz && [ -x "$root/build/fuzz/tests/fuzz/fuzz_candump_line" ]; then run_fuzzers & fuzzers=$!; fi
  build_preset asan unit_test_programs count_firmware_steps; side_step "asan build"
  build_ok asan && ctest_preset asan -j "$jobs"; side_step "asan tests"
  build_preset debug count_firmware_steps; side_step "debug build"
  determinism; side_step "determinism"
  wait "$tidy"; side_step "clang-tidy"
  [ -n "$fuzzers" ] && wait "$fuzzers"; side_step "fuzzers" ) &
side=$!
if built release; then
  ctest_preset release -j $((3 * jobs))
  tally_ctest release
fi
rk_log="$log_dir/realkernel.log"
if [ -x "$root/build/release/tools/vimu" ]; then
  echo "== real-kernel CAN (qemu) ($(elapsed))"
  tests/realkernel/run.sh "$root/build/release" >"$rk_log" 2>&1
fi
echo "== waiting for the builds and runs beside ($(elapsed))"
wait "$side"

sed 's/^/  beside: /' "$log_dir/side-times.log"
for preset in asan debug fuzz; do built "$preset" || true; done
if build_ok asan; then echo "== asan unit tests"; tally_ctest asan; fi
tally_determinism
echo "== clang-tidy (.clang-tidy: function size, const member functions)"
tail -n 3 "$log_dir/tidy.log"
if [ "$(cat "$log_dir/tidy.status" 2>/dev/null)" = 0 ]; then passed=$((passed + 1)); else fail "clang-tidy"; fi
if build_ok fuzz; then tally_fuzzers; fi
if [ -x "$root/build/release/tools/vimu" ]; then
  echo "== real-kernel CAN (qemu)"
  cat "$rk_log"
  rk_line=$(grep -E "^realkernel: [0-9]+ passed, [0-9]+ failed" "$rk_log" | tail -n1)
  if [ -n "$rk_line" ]; then
    rk_passed=$(awk '{print $2}' <<<"$rk_line")
    rk_failed=$(awk '{print $4}' <<<"$rk_line")
    passed=$((passed + rk_passed))
    failed=$((failed + rk_failed))
    [ "$rk_failed" -eq 0 ] || failed_names+=("realkernel ($rk_failed)")
  else
    fail "realkernel (no result)"
  fi
fi

echo
if [ "$failed" -ne 0 ]; then echo "failed: ${failed_names[*]}"; fi
echo "vimu: $passed passed, $failed failed in $(elapsed)"
[ "$failed" -eq 0 ]
