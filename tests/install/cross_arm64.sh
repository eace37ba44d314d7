#!/usr/bin/env bash
# The core library builds for 64-bit ARM (a companion computer on the drone): every
# common/core/*.cpp compiled to an object with Debian's aarch64 cross compiler, the project's
# warnings as errors. x86-only code (the exact field's AVX2 clones) must be guarded.
#   cross_arm64.sh SOURCE_DIR
# Exit 77 (ctest: skipped) without the cross compiler (deploy/install_deps.sh installs it).
set -euo pipefail
src=${1:?SOURCE_DIR}
cxx=aarch64-linux-gnu-g++
command -v "$cxx" > /dev/null || { echo "cross_arm64: no $cxx (apt-get install g++-aarch64-linux-gnu)"; exit 77; }
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_arm64_XXXXXX")
trap 'rm -rf "$work"' EXIT
export cxx src work
ls "$src"/common/core/*.cpp | xargs -P 2 -I{} bash -c \
  '"$cxx" -std=c++20 -O0 -c -fopenmp-simd -Wall -Wextra -Wpedantic -Wshadow -Werror -I"$src" \
     -isystem /usr/include/eigen3 -o "$work/$(basename {}).o" {} || { echo "cross_arm64: {} fails for aarch64" >&2; exit 255; }'
n=$(ls "$work"/*.o | wc -l)
file "$work"/geometry.cpp.o 2>/dev/null | grep -q aarch64 || [ ! -x /usr/bin/file ] || { echo "cross_arm64: not an aarch64 object" >&2; exit 1; }
echo "cross_arm64: $n core sources build for aarch64"
