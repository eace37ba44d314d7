#!/usr/bin/env bash
# Installs what vantage needs, builds it with warnings as errors and runs every test:
# unit, DDS, integration (real processes on localhost, one DDS domain each) and a benchmark
# smoke run. Extra arguments go to ctest, e.g. -L unit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
bash deploy/build.sh -DVANTAGE_WERROR=ON
cd build
exec ctest --output-on-failure "$@"
