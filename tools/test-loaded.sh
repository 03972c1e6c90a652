#!/usr/bin/env bash
# tools/test.sh on a busy machine: a clean clone of this checkout's HEAD, with stress-ng loading
# every core (nice 0) beside it, run RUNS times in a row. Prints each run's last line; exits
# non-zero if any run failed. Logs: CLONE_DIR.run-N.log.
# Usage: tools/test-loaded.sh [RUNS] [CLONE_DIR]     (defaults: 2, /tmp/vimu-loaded)
set -uo pipefail
runs=${1:-2}
clone=${2:-/tmp/vimu-loaded}
source_dir=$(cd "$(dirname "$0")/.." && pwd)
command -v stress-ng >/dev/null || { echo "test-loaded: needs stress-ng (apt-get install stress-ng)"; exit 2; }
rm -rf "$clone" && git clone -q "$source_dir" "$clone" || exit 1
git -C "$clone" log --oneline -1
stress-ng --cpu "$(nproc)" --timeout 0 >/dev/null 2>&1 &
stress=$!
trap 'kill "$stress" 2>/dev/null' EXIT
status=0
for run in $(seq 1 "$runs"); do
  started=$(date +%s)
  (cd "$clone" && bash tools/test.sh) >"$clone.run-$run.log" 2>&1 || status=1
  echo "run $run: $(( $(date +%s) - started )) s: $(tail -n 1 "$clone.run-$run.log")"
done
exit "$status"
