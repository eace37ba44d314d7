#!/usr/bin/env bash
# Installs what vantage needs, builds it with warnings as errors and runs every test:
# unit, DDS, integration (real processes on localhost, one DDS domain each) and a benchmark
# smoke run. Extra arguments go to ctest, e.g. -L unit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
bash deploy/build.sh -DVANTAGE_WERROR=ON
cd build
rc=0
ctest --output-on-failure "$@" || rc=$?
if [ "$rc" -ne 0 ]; then
  # The tail of a long log is what a CI page shows: name the failed cases and their first
  # failure lines last, so the cause is on screen (the whole output is above, and in
  # build/Testing/Temporary/LastTest.log).
  log=Testing/Temporary/LastTest.log
  echo "---- first failures (whole output above, and in build/$log) ----"
  grep -E -A3 ': Failure$|did not finish within|kept for a look' "$log" | cut -c1-300 | head -n 30 || true
  echo "---- failed cases ----"
  grep -E '^\[  FAILED  \] [A-Za-z]' "$log" | grep -v ' listed below' | sort -u | head -n 10 || true
fi
exit "$rc"
