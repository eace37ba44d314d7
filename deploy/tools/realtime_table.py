#!/usr/bin/env python3
"""What delay and loss cost in real time: the paper scenario flown with vantage-launch
--real-time over a grid of link latencies and losses, beside the lockstep run.

    deploy/tools/realtime_table.py --rate 10 --out runs/realtime-table [--latency 0,20,50,100,200]
        [--loss 0,0.1,0.3] [--domain 226] [--scenario deploy/scenarios/angle_aware_paper.yaml]

Each cell is one run (separate processes) with network.latency_ms = L (simulated ms, on every
topic, on receipt in every process: a sample's trip is one such hold) and network.loss = X.
Prints a Markdown table and writes table.md and table.json into --out; every run's record
stays in --out/L<latency>_loss<loss>/. A cell whose run failed says so; the others go on.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

yaml = None  # imported in main(), after the interpreter check

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from vantage_python import require_matplotlib  # noqa: E402


def fence_excursion(run_dir, field):
    """The largest distance any drone stood outside the drone field in metrics.csv (0: never)."""
    (x0, x1), (y0, y1) = field
    worst = 0.0
    with open(os.path.join(run_dir, "metrics.csv")) as f:
        for row in csv.DictReader(f):
            i = 1
            while f"x_{i}" in row:
                x, y = float(row[f"x_{i}"]), float(row[f"y_{i}"])
                worst = max(worst, x0 - x, x - x1, y0 - y, y - y1)
                i += 1
    return worst


def run(launch, scenario, out, domain, sets, real_time):
    cmd = [launch, scenario, "--out", out, "--domain", str(domain), "--no-plots"]
    if real_time:
        cmd.append("--real-time")
    for s in sets:
        cmd += ["--set", s]
    started = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - started
    summary_path = os.path.join(out, "summary.json")
    if p.returncode != 0 or not os.path.exists(summary_path):
        tail = p.stdout.strip().splitlines()[-3:]
        return {"failed": True, "code": p.returncode, "why": " / ".join(tail), "wall_s": wall}
    with open(summary_path) as f:
        s = json.load(f)
    s["wall_s"] = wall
    return s


def q(s, role_prefix, key, which):
    """The worst (largest) quantile `which` of figure `key` over the processes named role_prefix*."""
    vals = []
    for name, f in s.get("real_time", {}).items():
        if name.startswith(role_prefix) and isinstance(f.get(key), dict) and f[key].get(which) is not None:
            vals.append(f[key][which])
    return max(vals) if vals else float("nan")


def fmt(v, spec):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return format(v, spec)


def render(lock, rows):
    """The Markdown table of the lockstep run and the cells."""
    head = ("| latency (ms) | loss | J/J0 at end | t(J/J0 < 0.01) (s) | min separation (m) | fence excursion (m) "
            "| commands timed out / too old on arrival | refused steps | control period p50 / p99 (ms) "
            "| pose age p50 / p99 (ms) | command age p50 / p99 (ms) | patch age p99 (ms) | unobserved (s) "
            "| deadline misses |")
    lines = [head, "|" + "---|" * 14]
    t01 = lock.get("time_to_J_ratio", {}).get("0.01") if not lock.get("failed") else None
    lines.append(f"| lockstep | 0 | {fmt(lock.get('final_J_ratio'), '.3g')} | {fmt(t01, '.1f')} | "
                 f"{fmt(lock.get('min_separation_m'), '.4f')} | 0 | — | — | — | — | — | — | 0 | — |")
    for s in rows:
        if s.get("failed"):
            lines.append(f"| {s['latency_ms']:g} | {100 * s['loss']:g} % | failed (exit {s['code']}): {s['why']} |" +
                         " |" * 11)
            continue
        t = s.get("time_to_J_ratio", {}).get("0.01")
        sim = s.get("real_time", {}).get("simulator", {})
        lines.append(
            f"| {s['latency_ms']:g} | {100 * s['loss']:g} % | {fmt(s['final_J_ratio'], '.3g')} | {fmt(t, '.1f')} | "
            f"{fmt(s.get('min_separation_physics_m'), '.4f')} | {fmt(s['fence_excursion_m'], '.3f')} | "
            f"{s.get('commands_timed_out', 0)} / {sim.get('commands_expired_on_arrival', 0)} | "
            f"{s.get('refused_steps', 0)} | "
            f"{fmt(q(s, 'agent', 'control_period_ms', 'p50'), '.1f')} / {fmt(q(s, 'agent', 'control_period_ms', 'p99'), '.1f')} | "
            f"{fmt(q(s, 'agent', 'pose_age_ms', 'p50'), '.1f')} / {fmt(q(s, 'agent', 'pose_age_ms', 'p99'), '.1f')} | "
            f"{fmt(q(s, 'simulator', 'command_age_ms', 'p50'), '.0f')} / {fmt(q(s, 'simulator', 'command_age_ms', 'p99'), '.0f')} | "
            f"{fmt(q(s, 'agent', 'patch_age_ms', 'p99'), '.1f')} | {fmt(s.get('unobserved_s'), '.2f')} | "
            f"{s.get('deadline_misses', 0)} |")
    return "\n".join(lines) + "\n"


def read_ratio(run_dir):
    t, r = [], []
    with open(os.path.join(run_dir, "metrics.csv")) as f:
        for row in csv.DictReader(f):
            t.append(float(row["t_s"]))
            r.append(float(row["J_ratio"]))
    return t, r


def plot_panels(out, lock_dir, rows, latencies, losses, rate, plots=True):
    """realtime_J.png / .pdf: J/J0(t), one panel per loss, one curve per latency, the lockstep
    run in each panel. plots=False (no matplotlib here): says so and draws nothing."""
    if not plots:
        print(f"realtime_table.py: {sys.executable} has no matplotlib: realtime_J.png not drawn "
              f"(apt-get install python3-matplotlib)", file=sys.stderr)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(losses), figsize=(4.2 * len(losses), 3.6), sharey=True, squeeze=False)
    lock = read_ratio(lock_dir) if lock_dir else None
    colours = plt.cm.viridis([i / max(1, len(latencies) - 1) for i in range(len(latencies))])
    for ax, loss in zip(axes[0], losses):
        if lock:
            ax.semilogy(*lock, color="black", lw=2.2, ls="--", label="lockstep")
        for colour, lat in zip(colours, latencies):
            cell = next((s for s in rows if s["latency_ms"] == lat and s["loss"] == loss and not s.get("failed")), None)
            if cell is None:
                continue
            ax.semilogy(*read_ratio(os.path.join(out, f"L{lat:g}_loss{loss:g}")), color=colour, lw=1.3,
                        label=f"{lat:g} ms")
        ax.set_title(f"loss {100 * loss:g} %")
        ax.set_xlabel("t (s)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("J / J0")
    axes[0][-1].legend(title="latency", fontsize=8)
    fig.suptitle(f"paper scenario in real time at rate {rate:g}: J/J0 per link impairment")
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"realtime_J.{ext}"), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, default=10.0, help="time.rate of every real-time run")
    ap.add_argument("--latency", default="0,20,50,100,200", help="network.latency_ms values (simulated ms)")
    ap.add_argument("--loss", default="0,0.1,0.3", help="network.loss values")
    ap.add_argument("--domain", type=int, default=226)
    ap.add_argument("--scenario", default=os.path.join(ROOT, "deploy/scenarios/angle_aware_paper.yaml"))
    ap.add_argument("--launch", default=os.path.join(ROOT, "build/bin/vantage-launch"))
    ap.add_argument("--set", action="append", default=[], help="one more --set for every run (repeatable)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--render-only", action="store_true",
                    help="run nothing: render table.md and the plot again from --out's table.json and runs")
    a = ap.parse_args()
    # Before the runs, not after them: under a python3 without matplotlib this runs itself again
    # under Debian's (which has it), or goes on without the plot, the table still written.
    plots = require_matplotlib(soft=True)
    try:
        global yaml
        import yaml  # python3-yaml (Debian): the fence excursion reads the run's drone field
    except ImportError:
        sys.exit(f"realtime_table.py: {sys.executable} has no yaml module: apt-get install python3-yaml "
                 f"(deploy/install_deps.sh does), or run the tool with a python3 that has it")
    if a.render_only:
        with open(os.path.join(a.out, "table.json")) as f:
            d = json.load(f)
        rows = d["cells"]
        lats = sorted({c["latency_ms"] for c in rows})
        losses = sorted({c["loss"] for c in rows})
        lock_dir = os.path.join(a.out, "lockstep")
        plot_panels(a.out, None if d["lockstep"].get("failed") else lock_dir, rows, lats, losses, d["rate"], plots)
        table = render(d["lockstep"], rows)
        with open(os.path.join(a.out, "table.md"), "w") as f:
            f.write(table)
        print(table)
        return
    try:
        latencies = [float(x) for x in a.latency.split(",")]
        losses = [float(x) for x in a.loss.split(",")]
    except ValueError as e:
        sys.exit(f"realtime_table.py: --latency/--loss: {e}")
    if not os.access(a.launch, os.X_OK):
        sys.exit(f"realtime_table.py: {a.launch} is not an executable (build first, or --launch)")
    os.makedirs(a.out, exist_ok=True)
    field = None
    rows = []
    lock_dir = os.path.join(a.out, "lockstep")
    print(f"lockstep reference run -> {lock_dir}", file=sys.stderr, flush=True)
    lock = run(a.launch, a.scenario, lock_dir, a.domain, a.set, False)
    cells = [(lat, loss) for lat in latencies for loss in losses]
    for n, (lat, loss) in enumerate(cells, 1):
        d = os.path.join(a.out, f"L{lat:g}_loss{loss:g}")
        print(f"[{n}/{len(cells)}] latency {lat:g} ms, loss {100 * loss:g} % -> {d}", file=sys.stderr, flush=True)
        sets = a.set + [f"time.rate={a.rate:g}", f"network.latency_ms={lat:g}", f"network.loss={loss:g}"]
        s = run(a.launch, a.scenario, d, a.domain, sets, True)
        s["latency_ms"], s["loss"] = lat, loss
        if not s.get("failed"):
            if field is None:
                with open(os.path.join(d, "scenario.yaml")) as f:
                    sc = yaml.safe_load(f)
                field = (sc["drone_field"]["x_m"], sc["drone_field"]["y_m"])
            s["fence_excursion_m"] = fence_excursion(d, field)
        rows.append(s)
    table = render(lock, rows)
    plot_panels(a.out, lock_dir if not lock.get("failed") else None, rows, latencies, losses, a.rate, plots)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(table)
    with open(os.path.join(a.out, "table.json"), "w") as f:
        json.dump({"rate": a.rate, "lockstep": lock, "cells": rows}, f, indent=1)
    print(table)


if __name__ == "__main__":
    main()
