#!/usr/bin/env bash
# clang-tidy over every C++ translation unit of the tree with the checks in .clang-tidy
# (function size, const member functions); exits non-zero on any finding. Configures a
# non-unity build for its compile commands (nothing is compiled) and drops the GCC-only
# flags of the firmware's builds, which clang does not take.
# Usage: tools/tidy.sh [BUILD_DIR]   (default build/tidy)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/tidy}
tidy=$(command -v clang-tidy) || { echo "tidy: clang-tidy is not installed (Debian: clang-tidy)"; exit 1; }
runner=$(command -v run-clang-tidy) || { echo "tidy: run-clang-tidy is not installed (Debian: clang-tidy)"; exit 1; }
mkdir -p "$dir/tidy" "$dir/self-test"
# The checks must be able to fail: a function of 90 lines and a method that could be const.
{ echo "int f(int x) {"; for i in $(seq 90); do echo "  x += $i;"; done; echo "  return x;"; echo "}"
  echo "struct S { int v = 0; int get() { return v; } };"; } >"$dir/self-test/too_long.cpp"
findings=$("$tidy" --config-file=.clang-tidy "$dir/self-test/too_long.cpp" -- -std=c++20 2>&1 | grep -cE "readability-(function-size|make-member-function-const)" || true)
[ "$findings" -eq 2 ] || { echo "tidy: self-test: expected 2 findings in a planted file, got $findings"; exit 1; }
cmake --preset debug -B "$dir" >"$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; exit 1; }
python3 - "$dir/compile_commands.json" "$dir/tidy/compile_commands.json" <<'PY'
import json, re, sys
commands = json.load(open(sys.argv[1]))
gcc_only = re.compile(r" -(mgeneral-regs-only|mstringop-strategy=\S+|fconstexpr-ops-limit=\S+)")
for entry in commands:
    # The firmware's compile-time tables take more constexpr steps than Clang's default, also
    # in the tests that include them.
    entry["command"] = gcc_only.sub("", entry["command"]).replace(" -c ", " -fconstexpr-steps=1073741824 -c ", 1)
json.dump(commands, open(sys.argv[2], "w"), indent=1)
print(f"tidy: {len(commands)} translation units")
PY
# Sources of this tree only (not a build folder's generated unity files).
"$runner" -clang-tidy-binary "$tidy" -p "$dir/tidy" -quiet -j "$(nproc)" "^$(pwd)/(protocol|firmware|drivers|host|boards|tools|tests)/" \
  >"$dir/tidy.log" 2>&1 && status=0 || status=$?
sed -i 's/\x1b\[[0-9;]*m//g' "$dir/tidy.log"  # no colour codes in a CI log
grep -E "(warning|error): " "$dir/tidy.log" | sort -u | head -n 80 || true
if [ "$status" -ne 0 ]; then
  echo "tidy: findings above (whole log: $dir/tidy.log)"
  exit 1
fi
echo "tidy: no findings"
