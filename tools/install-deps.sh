#!/usr/bin/env bash
# Installs vimu's build and test dependencies from the distribution's packages (Debian 12,
# Ubuntu 22.04+), only those that are missing, with sudo when not root.
# Usage: tools/install-deps.sh
set -euo pipefail

packages=(
  cmake ninja-build g++ clang clang-format clang-tidy pkg-config binutils
  libeigen3-dev libcli11-dev libyaml-cpp-dev libfmt-dev nlohmann-json3-dev libgpiod-dev libcpp-httplib-dev zlib1g-dev libpng-dev libzstd-dev liblz4-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  can-utils python3 python3-numpy python3-matplotlib python3-can python3-canmatrix python3-yaml python3-jsonschema python3-opencv python3-zstandard python3-lz4 prometheus nodejs npm stress-ng
  valgrind qemu-system-x86 busybox-static ccache
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
)
# libFuzzer's runtime: Debian 12 packages it as libclang-rt-dev; Ubuntu 22.04 inside
# libclang-common-14-dev (a dependency of clang there).
fuzzer_runtime_candidates=(libclang-rt-dev libclang-rt-14-dev libclang-common-14-dev)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}
is_installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}

# A program already on PATH satisfies its package: NodeSource's nodejs (on some images) bundles
# npm and conflicts with Debian's npm package.
provided_by_command() {
  case "$1" in
    nodejs) command -v node >/dev/null 2>&1 ;;
    npm) command -v npm >/dev/null 2>&1 ;;
    *) return 1 ;;
  esac
}

missing=()
for package in "${packages[@]}"; do
  is_installed "$package" || provided_by_command "$package" || missing+=("$package")
done
have_fuzzer_runtime=no
for package in "${fuzzer_runtime_candidates[@]}"; do
  if is_installed "$package"; then have_fuzzer_runtime=yes; break; fi
done

if [ ${#missing[@]} -gt 0 ] || [ "$have_fuzzer_runtime" = no ]; then
  echo "install-deps: installing ${missing[*]:-} (and a libFuzzer runtime if needed)"
  as_root apt-get update -q
  if [ "$have_fuzzer_runtime" = no ]; then
    for package in "${fuzzer_runtime_candidates[@]}"; do
      if apt-cache show "$package" >/dev/null 2>&1; then missing+=("$package"); break; fi
    done
  fi
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake_version=$(cmake --version | head -n1 | awk '{print $3}')
if ! printf '3.25\n%s\n' "$cmake_version" | sort -V -C; then
  echo "install-deps: CMake $cmake_version is too old; vimu needs 3.25 or newer (Debian 12 and Ubuntu 24.04 ship it;" >&2
  echo "  on Ubuntu 22.04 install a newer CMake, e.g. from Kitware's APT repository)." >&2
  exit 1
fi
