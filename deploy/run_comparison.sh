#!/usr/bin/env bash
# Angle-aware against angle-blind on the paper's set-up, both scored on the exact 5-D field
# (about 3 minutes on 2 cores): runs angle_aware_exact.yaml and angle_blind_paper.yaml as
# separate processes, then deploy/tools/compare_runs.py puts them side by side in
# runs/comparison/ (per-point angle coverage at t = 40 s, the 5-D share below 0.1 over time,
# J/J0). Assumes deploy/run_paper.sh (or deploy/build.sh) has built vantage.
set -euo pipefail
cd "$(dirname "$0")/.."
python=/usr/bin/python3
[ -x "$python" ] || python=python3
build/bin/vantage-launch deploy/scenarios/angle_aware_exact.yaml --out runs/angle_aware_exact --domain 43 "$@"
build/bin/vantage-launch deploy/scenarios/angle_blind_paper.yaml --out runs/angle_blind_paper --domain 44 "$@"
"$python" deploy/tools/compare_runs.py runs/angle_aware_exact runs/angle_blind_paper runs/comparison
