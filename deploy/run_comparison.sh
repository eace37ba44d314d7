#!/usr/bin/env bash
# Angle-aware against angle-blind on the paper's set-up, both scored on the exact 5-D field
# (about 3 minutes on 2 cores): runs angle_aware_exact.yaml and angle_blind_paper.yaml as
# separate processes, then deploy/tools/compare_runs.py puts them side by side in
# runs/comparison/ (per-point angle coverage at t = 40 s, the 5-D share below 0.1 over time,
# J/J0). Assumes deploy/run_paper.sh (or deploy/build.sh) has built vantage.
#
#   deploy/run_comparison.sh [--domain D] [vantage-launch options]
#     --domain D   the first run on domain D, the second on D + 1 (default 43)
# Every other option goes to both vantage-launch runs, e.g. --set time.duration_s=60.
set -euo pipefail
cd "$(dirname "$0")/.."
domain=43
args=()
while [ $# -gt 0 ]; do
  case $1 in
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --domain) domain=${2:?--domain D}; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
[[ $domain =~ ^[0-9]+$ ]] && [ "$domain" -le 231 ] || { echo "run_comparison.sh: --domain: $domain: must be 0..231" >&2; exit 2; }
python=/usr/bin/python3
[ -x "$python" ] || python=python3
build/bin/vantage-launch deploy/scenarios/angle_aware_exact.yaml --out runs/angle_aware_exact --domain "$domain" "${args[@]}"
build/bin/vantage-launch deploy/scenarios/angle_blind_paper.yaml --out runs/angle_blind_paper --domain $((domain + 1)) "${args[@]}"
"$python" deploy/tools/compare_runs.py runs/angle_aware_exact runs/angle_blind_paper runs/comparison
