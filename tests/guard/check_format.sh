#!/usr/bin/env bash
# Every C++ file of the source tree is as clang-format 14 writes it under the tree's
# .clang-format. Another major version formats some constructs differently: it is skipped
# (exit 77) rather than failing on a style difference that is not ours.
# Usage: check_format.sh SOURCE_DIR | check_format.sh --self-test (a misformatted file fails)
set -uo pipefail
if [ "${1:-}" = --self-test ]; then
  work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
  mkdir -p "$work/host" && cp "$(dirname "$0")/../../.clang-format" "$work/"
  printf 'int  main( ) {return 0;}\n' > "$work/host/bad.cpp"
  "$0" "$work"
  status=$?
  [ "$status" = 77 ] && exit 77
  echo "self-test: a misformatted file gives exit $status (1 expected)"
  [ "$status" = 1 ]
  exit
fi
cd "${1:?source dir}" || exit 1
format=$(command -v clang-format-14 || command -v clang-format) || { echo "skipped: no clang-format"; exit 77; }
major=$("$format" --version | sed -n 's/.*version \([0-9]*\).*/\1/p')
[ "$major" = 14 ] || { echo "skipped: $format is version $major; the tree is formatted by 14"; exit 77; }
mapfile -t files < <(find firmware protocol drivers host boards tools tests \
  -path '*/build' -prune -o \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -print 2>/dev/null | sort)
bad=0
for file in "${files[@]}"; do
  if ! "$format" --dry-run -Werror "$file" >/dev/null 2>&1; then
    echo "FAIL $file: not formatted (clang-format -i $file)"
    bad=$((bad + 1))
  fi
done
echo "${#files[@]} C++ files checked, $bad not formatted"
[ "$bad" = 0 ]
