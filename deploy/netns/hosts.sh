#!/usr/bin/env bash
# Simulated hosts on one machine: network namespaces joined by a bridge (FASTDDS-NOTES,
# "Several hosts on one machine"). Everything lives in namespaces this script makes: a switch
# namespace PREFIX-sw holding the bridge, and hosts PREFIX-h1 .. PREFIX-hN, each with eth0 on a
# private subnet (10.77.S.(10+i)/24) cabled by a veth pair to the bridge. The machine's own
# network is not touched. Needs root (ip netns).
#
#   hosts.sh up PREFIX N [SUBNET]   make N hosts (SUBNET: the S in 10.77.S.0/24, default 0)
#   hosts.sh down PREFIX            remove every namespace of PREFIX (and so their links)
#   hosts.sh ip PREFIX I [SUBNET]   print host I's address
#   hosts.sh cut PREFIX I           unplug host I's cable (its veth end on the switch goes down)
#   hosts.sh plug PREFIX I          plug it back in
#   hosts.sh deafen PREFIX I        a one-way cut: host I still sends, but hears nothing (the
#                                   switch's port to it holds a queue of length 0)
#   hosts.sh hear PREFIX I          undo deafen
#   hosts.sh nomulticast PREFIX N   turn multicast off on every host (a network without it)
set -euo pipefail
usage() { sed -n 2,19p "$0" >&2; exit 2; }
[ $# -ge 2 ] || usage
cmd=$1 prefix=$2
[[ $prefix =~ ^[a-z][a-z0-9]{0,7}$ ]] || { echo "hosts.sh: PREFIX: $prefix: 1-8 lower-case letters/digits" >&2; exit 2; }
ip_of() { echo "10.77.${2:-0}.$((10 + $1))"; }
case $cmd in
  up)
    n=${3:?hosts.sh up PREFIX N}; subnet=${4:-0}
    [[ $n =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 200 ] || { echo "hosts.sh: N: $n: must be 1..200" >&2; exit 2; }
    ip netns add "$prefix-sw"
    ip -n "$prefix-sw" link add br0 type bridge
    ip -n "$prefix-sw" link set br0 up
    ip -n "$prefix-sw" link set lo up
    for i in $(seq 1 "$n"); do
      ns="$prefix-h$i"
      ip netns add "$ns"
      ip -n "$prefix-sw" link add "p$i" type veth peer name eth0 netns "$ns"
      ip -n "$prefix-sw" link set "p$i" master br0 up
      ip -n "$ns" link set lo up
      ip -n "$ns" addr add "$(ip_of "$i" "$subnet")/24" dev eth0
      ip -n "$ns" link set eth0 up
      ip -n "$ns" route add 224.0.0.0/4 dev eth0  # multicast discovery goes out on the bridge
    done
    echo "hosts.sh: $n hosts $prefix-h1..$prefix-h$n on 10.77.$subnet.0/24 (switch $prefix-sw)"
    ;;
  down)
    for ns in $(ip netns list | awk '{print $1}' | grep -E "^$prefix-(sw|h[0-9]+)$" || true); do
      ip netns pids "$ns" 2>/dev/null | while read -r pid; do kill -9 "$pid" 2>/dev/null || true; done
      ip netns del "$ns"
    done
    ;;
  ip) ip_of "${3:?hosts.sh ip PREFIX I}" "${4:-0}" ;;
  cut) ip -n "$prefix-sw" link set "p${3:?}" down ;;
  plug) ip -n "$prefix-sw" link set "p${3:?}" up ;;
  deafen) tc -n "$prefix-sw" qdisc replace dev "p${3:?}" root pfifo limit 0 ;;
  hear) tc -n "$prefix-sw" qdisc del dev "p${3:?}" root 2>/dev/null || true ;;
  nomulticast)
    for i in $(seq 1 "${3:?hosts.sh nomulticast PREFIX N}"); do
      ip -n "$prefix-h$i" link set eth0 multicast off
      ip -n "$prefix-h$i" route del 224.0.0.0/4 dev eth0 2>/dev/null || true
    done
    ;;
  *) usage ;;
esac
