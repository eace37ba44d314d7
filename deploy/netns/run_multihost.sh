#!/usr/bin/env bash
# Runs a mission across simulated hosts on this machine (network namespaces joined by a
# bridge, deploy/netns/hosts.sh): the simulator on host 1, the coordinator on host 2, the
# agents round-robin over all hosts starting at host 3, each bound to its host's address.
# The namespaces are made for the run and removed after it, whatever happens. Needs root.
#
#   deploy/netns/run_multihost.sh [options] [SCENARIO] [-- vantage-launch options]
#     --hosts N             simulated hosts (default 3)
#     --discovery-server    no multicast on the hosts; a Fast DDS discovery server
#                           (fast-discovery-server) on host 1 does the discovery instead
#     --cut-link I@S:D      unplug host I's cable S seconds after the mission starts ticking
#                           (metrics.csv has its first row), for D seconds
#     --one-way              with --cut-link: host I still sends but hears nothing meanwhile
#     --out DIR             run directory (default runs/multihost-<time>)
# Every other vantage-launch option goes after --, e.g. -- --secure pki --set time.duration_s=60
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
hosts=3 ds=0 cut="" oneway=0 out="" scenario="$root/deploy/scenarios/angle_aware_paper.yaml"
while [ $# -gt 0 ]; do
  case $1 in
    --hosts) hosts=${2:?--hosts N}; shift 2 ;;
    --discovery-server) ds=1; shift ;;
    --cut-link) cut=${2:?--cut-link I@S:D}; shift 2 ;;
    --one-way) oneway=1; shift ;;
    --out) out=${2:?--out DIR}; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    -*) echo "run_multihost.sh: unknown option $1 (see the header of $0)" >&2; exit 2 ;;
    *) scenario=$1; shift ;;
  esac
done
[[ $hosts =~ ^[0-9]+$ ]] && [ "$hosts" -ge 1 ] && [ "$hosts" -le 64 ] || { echo "run_multihost.sh: --hosts: $hosts: must be 1..64" >&2; exit 2; }
if [ -n "$cut" ] && ! [[ $cut =~ ^([0-9]+)@([0-9.]+):([0-9.]+)$ ]]; then
  echo "run_multihost.sh: --cut-link: $cut: expected I@S:D, e.g. 3@2.5:3" >&2; exit 2
fi
if [ "$ds" = 1 ]; then
  for a in "$@"; do
    if [ "$a" = --secure ]; then
      echo "run_multihost.sh: --discovery-server with --secure is not supported: Fast DDS 2.9 derives a secure" \
           "participant's GUID prefix from its certificate, and ROS_DISCOVERY_SERVER clients look for the" \
           "server by its fixed one; use multicast discovery (the default) for a secure mission" >&2
      exit 2
    fi
  done
fi
[ "$(id -u)" -eq 0 ] || { echo "run_multihost.sh: needs root (ip netns)" >&2; exit 1; }
launch="$root/build/bin/vantage-launch"
[ -x "$launch" ] || { echo "run_multihost.sh: build first (deploy/build.sh): no $launch" >&2; exit 1; }
[ -n "$out" ] || out="$root/runs/multihost-$(date +%Y%m%d-%H%M%S)"

prefix="vm$(( $$ % 100000 ))"
subnet=$(( $$ % 250 ))
ds_pid="" cut_pid=""
cleanup() {
  [ -z "$cut_pid" ] || kill "$cut_pid" 2>/dev/null || true
  [ -z "$ds_pid" ] || kill "$ds_pid" 2>/dev/null || true
  "$here/hosts.sh" down "$prefix"
}
trap cleanup EXIT
"$here/hosts.sh" up "$prefix" "$hosts" "$subnet"
placement=""
for i in $(seq 1 "$hosts"); do
  placement+="${placement:+,}$prefix-h$i=$("$here/hosts.sh" ip "$prefix" "$i" "$subnet")"
done
ip1=$("$here/hosts.sh" ip "$prefix" 1 "$subnet")
if [ "$ds" = 1 ]; then
  "$here/hosts.sh" nomulticast "$prefix" "$hosts"
  mkdir -p "$out/logs"
  ip netns exec "$prefix-h1" fast-discovery-server -i 0 -l "$ip1" -p 11811 > "$out/logs/discovery_server.log" 2>&1 &
  ds_pid=$!
  export ROS_DISCOVERY_SERVER="$ip1:11811"
  echo "run_multihost.sh: discovery server on $prefix-h1 ($ROS_DISCOVERY_SERVER), multicast off"
fi
if [ -n "$cut" ]; then
  [[ $cut =~ ^([0-9]+)@([0-9.]+):([0-9.]+)$ ]]
  # This run's metrics.csv, not one an earlier run left in --out (the launcher clears it first).
  since=$(mktemp); trap 'rm -f "$since"; cleanup' EXIT
  (for _ in $(seq 600); do
     [ "$out/metrics.csv" -nt "$since" ] && [ "$(wc -l < "$out/metrics.csv" 2>/dev/null || echo 0)" -ge 2 ] && break
     sleep 0.1
   done
   if [ "$oneway" = 1 ]; then down=deafen up=hear what="deaf (it still sends)"; else down=cut up=plug what="unplugged"; fi
   sleep "${BASH_REMATCH[2]}"; "$here/hosts.sh" "$down" "$prefix" "${BASH_REMATCH[1]}"
   echo "run_multihost.sh: host ${BASH_REMATCH[1]} $what for ${BASH_REMATCH[3]} s" >&2
   sleep "${BASH_REMATCH[3]}"; "$here/hosts.sh" "$up" "$prefix" "${BASH_REMATCH[1]}"
   echo "run_multihost.sh: host ${BASH_REMATCH[1]} back" >&2) &
  cut_pid=$!
fi
set +e
# In the background, so that a SIGTERM or SIGINT of this script (a test's deadline, ^C) reaches
# the launcher, which stops its processes, and the EXIT trap then removes the namespaces.
ip netns exec "$prefix-h1" "$launch" "$scenario" --out "$out" --dds-interface "$ip1" --hosts "$placement" "$@" &
launch_pid=$!
trap 'kill -TERM "$launch_pid" 2>/dev/null; wait "$launch_pid"; exit 143' TERM
trap 'kill -INT "$launch_pid" 2>/dev/null; wait "$launch_pid"; exit 130' INT
wait "$launch_pid"
rc=$?
set -e
exit $rc
