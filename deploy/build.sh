#!/usr/bin/env bash
# Configures and builds vantage (Release) into ./build with two jobs. Extra arguments go to
# CMake's configure step, e.g. -DVANTAGE_WERROR=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
else
  cmake -S . -B build "$@" >/dev/null
fi
cmake --build build -j2
