#!/usr/bin/env bash
# Installs what vantage needs, builds it and runs the paper's Section VI scenario end to end as
# separate processes (simulator, coordinator, three agents) over Fast DDS.
# The run record and plots land in runs/angle_aware_paper/. Extra arguments go to
# vantage-launch, e.g. --set time.duration_s=60 or --in-process.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
bash deploy/build.sh
exec build/bin/vantage-launch deploy/scenarios/angle_aware_paper.yaml --out runs/angle_aware_paper "$@"
