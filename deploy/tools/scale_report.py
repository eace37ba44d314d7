#!/usr/bin/env python3
"""Scale report: the scaled angle-aware scenario with the first 3, 8, 16 and 32 drones, every
agent its own process, on this host and (as root) across three namespace hosts; prints and
writes how ticks per second, the coordinator's tick time and memory grow.

  deploy/tools/scale_report.py [--out runs/scale] [--sizes 3,8,16,32] [--duration 60]
                               [--no-hosts] [--secure PKI_DIR]

Each run is a normal vantage-launch run directory under OUT (summary.json, processes.json);
OUT/report.json and OUT/report.md hold the table.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAUNCH = os.path.join(ROOT, "build", "bin", "vantage-launch")
SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "angle_aware_scale32.yaml")
MULTIHOST = os.path.join(ROOT, "deploy", "netns", "run_multihost.sh")

# The scenario's 8 × 4 grid of starts, row by row (drones.start of angle_aware_scale32.yaml).
STARTS = [[x, y] for y in (-1.5, -0.5, 0.5, 1.5) for x in (-3.5, -2.5, -1.5, -0.5, 0.5, 1.5, 2.5, 3.5)]


def run(n, where, out, duration, domain, secure):
    run_dir = os.path.join(out, f"{where}_{n:02d}")
    starts = json.dumps(STARTS[:n]).replace(" ", "")
    opts = ["--set", f"drones.count={n}", "--set", f"drones.start={starts}",
            "--set", f"time.duration_s={duration}", "--set", "output.snapshot_times_s=[]",
            "--no-plots", "--domain", str(domain)]
    if secure:
        opts += ["--secure", secure]
    if where == "one_host":
        cmd = [LAUNCH, SCENARIO, "--out", run_dir] + opts
    else:
        cmd = ["/bin/bash", MULTIHOST, "--hosts", "3", "--out", run_dir, SCENARIO, "--"] + opts
    print(f"scale_report: {n} drones, {where.replace('_', ' ')} ...", file=sys.stderr, flush=True)
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=900)
    if r.returncode != 0:
        raise SystemExit(f"scale_report: the {n}-drone run failed ({r.returncode}):\n{r.stderr[-2000:]}")
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(run_dir, "processes.json")) as f:
        procs = json.load(f)
    rss = {p["role"]: p["max_rss_kb"] / 1024.0 for p in procs}
    agents = [v for k, v in rss.items() if k.startswith("agent")]
    return {
        "drones": n, "where": where, "ticks": s["ticks"],
        "ticks_per_second": round(s["ticks_per_second"], 1),
        "coordinator_tick_ms_mean": round(s["coordinator_tick_ms_mean"], 3),
        "coordinator_tick_ms_max": round(s["coordinator_tick_ms_max"], 3),
        "coordinator_mb": round(rss.get("coordinator", 0.0), 1),
        "simulator_mb": round(rss.get("simulator", 0.0), 1),
        "agent_mb_mean": round(sum(agents) / len(agents), 1),
        "total_mb": round(sum(rss.values()), 1),
        "final_J_ratio": s["final_J_ratio"], "min_separation_m": s["min_separation_m"],
        "run": run_dir,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "scale"))
    ap.add_argument("--sizes", default="3,8,16,32")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--no-hosts", action="store_true", help="skip the three-namespace-host runs")
    ap.add_argument("--secure", default="", help="run with DDS Security (a PKI from deploy/pki/make_pki.sh)")
    ap.add_argument("--domain", type=int, default=60)
    a = ap.parse_args()
    try:
        sizes = [int(x) for x in a.sizes.split(",")]
    except ValueError:
        raise SystemExit(f"scale_report: --sizes: {a.sizes}: a comma-separated list of drone counts")
    if any(n < 1 or n > len(STARTS) for n in sizes):
        raise SystemExit(f"scale_report: --sizes: {a.sizes}: each must be 1..{len(STARTS)}")
    if not os.access(LAUNCH, os.X_OK):
        raise SystemExit(f"scale_report: build first (deploy/build.sh): no {LAUNCH}")
    os.makedirs(a.out, exist_ok=True)
    wheres = ["one_host"] + ([] if a.no_hosts or os.geteuid() != 0 else ["three_hosts"])
    rows = []
    for where in wheres:
        for n in sizes:
            rows.append(run(n, where, a.out, a.duration, a.domain + len(rows), a.secure))
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump(rows, f, indent=2)
    head = ("| where | drones | ticks/s | coordinator tick mean / max (ms) | coordinator MB | simulator MB "
            "| agent MB (mean) | all processes MB |\n|---|---|---|---|---|---|---|---|\n")
    lines = [f"| {r['where'].replace('_', ' ')} | {r['drones']} | {r['ticks_per_second']:.0f} | "
             f"{r['coordinator_tick_ms_mean']:.3f} / {r['coordinator_tick_ms_max']:.1f} | {r['coordinator_mb']:.0f} | "
             f"{r['simulator_mb']:.0f} | {r['agent_mb_mean']:.0f} | {r['total_mb']:.0f} |" for r in rows]
    table = head + "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write(table)
    print(table)


if __name__ == "__main__":
    main()
