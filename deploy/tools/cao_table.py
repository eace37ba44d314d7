#!/usr/bin/env python3
"""Runs CAO scenarios over several seeds and optimisers (in one process each) and prints a
Markdown table of final coverage: as a share of the terrain, and of the ceiling; and, per
scenario, OUT/<scenario>_optimizers.png with every optimiser's cost and coverage over the
iterations on the first seed's terrain.

Usage: cao_table.py [--seeds 1,2,3] [--optimizers cao,hybrid,spsa,random] [--iterations N]
                    [--robots 4,10,20] [--set KEY=VALUE ...] [--tag LABEL] [--out runs/cao_table]
                    SCENARIO.yaml ...
Each run: vantage-launch SCENARIO --in-process --no-plots --set terrain.seed=S
          --set optimizer.seed=S --set optimizer.kind=K
--robots: a row per team size, each team in rows of five from the scenario's first start, as far
apart as its first two starts (robots.start set for the run); every other key as the scenario
has it, so K, alpha and run.iterations follow the team where the scenario leaves them unset.
"""
import argparse
import csv
import json
import re
import os
import statistics
import subprocess
import time
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    ap = argparse.ArgumentParser(description=" ".join(__doc__.strip().split("\n\n")[0].split()),
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("scenarios", nargs="+", help="cao scenario files (deploy/scenarios/cao_*.yaml)")
    ap.add_argument("--seeds", default="1,2,3", help="terrain and optimiser seeds, comma-separated")
    ap.add_argument("--optimizers", default="cao,hybrid,spsa,random", help="optimizer.kind values, comma-separated")
    ap.add_argument("--iterations", type=int, default=0, help="run.iterations (0: the scenario's)")
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "cao_table"), help="where the runs go")
    ap.add_argument("--launch", default=os.path.join(ROOT, "build", "bin", "vantage-launch"), help="vantage-launch")
    ap.add_argument("--set", action="append", default=[], help="extra KEY=VALUE for every run")
    ap.add_argument("--tag", default="", help="a label for the optimizer column")
    ap.add_argument("--robots", default="", help="team sizes, comma-separated (empty: the scenario's team)")
    a = ap.parse_args()
    try:
        teams = [int(t) for t in a.robots.split(",")] if a.robots else [0]
    except ValueError:
        ap.error(f"--robots {a.robots}: expected team sizes, e.g. 4,10,20")
    if any(t < 1 or t > 200 for t in teams if t) or (a.robots and not all(teams)):
        ap.error(f"--robots {a.robots}: each team size must be 1..200")
    # The plots need matplotlib: under a python3 without it, run again under Debian's (before
    # any run starts); the table alone needs nothing more.
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from vantage_python import require_matplotlib
    if not require_matplotlib(soft=True):
        print(f"cao_table.py: no matplotlib for {sys.executable}: the table only, no plots", file=sys.stderr)
    seeds = [int(s) for s in a.seeds.split(",")]
    opts = a.optimizers.split(",")
    for scen in a.scenarios:
        if not os.path.isfile(scen):
            ap.error(f"{scen}: no such scenario file")
    total = len(a.scenarios) * len(opts) * len(seeds) * len(teams)
    done = 0
    started = time.monotonic()
    print("| scenario | optimizer | initial % | final % (min–max) | ceiling % | final / ceiling % | violations | ms/iter |")
    print("|---|---|---|---|---|---|---|---|")
    for scen in a.scenarios:
        for team in teams:
            starts = team_starts(a.launch, scen, team) if team else None
            base = os.path.splitext(os.path.basename(scen))[0]
            name = f"{base}_r{team}" if team else base
            runs_by_opt = {}
            for opt in opts:
                rows = []
                for s in seeds:
                    out = os.path.join(a.out, f"{name}_{opt}{a.tag}_s{s}")
                    cmd = [a.launch, scen, "--in-process", "--no-plots", "--out", out, "--set", f"terrain.seed={s}",
                           "--set", f"optimizer.seed={s}", "--set", f"optimizer.kind={opt}"]
                    if starts:
                        cmd += ["--set", "robots.start=" + json.dumps(starts)]
                    if a.iterations:
                        cmd += ["--set", f"run.iterations={a.iterations}"]
                    for kv in a.set:
                        cmd += ["--set", kv]
                    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                    done += 1
                    elapsed = time.monotonic() - started
                    eta = elapsed / done * (total - done)
                    if r.returncode not in (0, 1):
                        print(f"[{done}/{total}] {name} {opt} seed {s}: failed: {r.stderr.strip()}", file=sys.stderr)
                        continue
                    with open(os.path.join(out, "summary.json")) as f:
                        rows.append(json.load(f))
                    print(f"[{done}/{total}] {name} {opt} seed {s}: final {rows[-1]['final_coverage_percent']:.1f} % "
                          f"({elapsed:.0f} s so far, about {eta:.0f} s left)", file=sys.stderr, flush=True)
                if not rows:
                    continue
                fin = [r["final_coverage_percent"] for r in rows]
                ini = [r["initial_coverage_percent"] for r in rows]
                ceil = [r["ceiling_percent"] for r in rows]
                share = [r["final_coverage_of_ceiling_percent"] for r in rows]
                viol = sum(r["constraint_violations"] for r in rows)
                ms = statistics.mean(r["iteration_ms"] for r in rows)
                runs_by_opt.setdefault(opt, os.path.join(a.out, f"{name}_{opt}{a.tag}_s{seeds[0]}"))
                label = f"{opt}{(' ' + a.tag) if a.tag else ''}" + (f", {team} robots, {rows[0]['iterations']} it." if team else "")
                print(f"| {base} | {label} | {statistics.mean(ini):.1f} | {statistics.mean(fin):.1f} ({min(fin):.1f}–{max(fin):.1f}) "
                      f"| {statistics.mean(ceil):.1f} | {statistics.mean(share):.1f} | {viol} | {ms:.1f} |", flush=True)
            plot_optimizers(name, runs_by_opt, a.out)


def team_starts(launch, scenario, team):
    """`team` starts in rows of five from the scenario's first start, as far apart as its first two."""
    r = subprocess.run([launch, "--print-config", scenario], capture_output=True, text=True)
    m = re.search(r"^  start: (\[\[.*?\]\])", r.stdout, re.M)
    if r.returncode != 0 or not m:
        sys.exit(f"cao_table.py: {scenario}: cannot read robots.start ({r.stderr.strip() or 'no start line'})")
    given = json.loads(m.group(1))
    x0, y0, z0 = given[0]
    step = ((given[1][0] - x0) ** 2 + (given[1][1] - y0) ** 2) ** 0.5 if len(given) > 1 else 1.0
    return [[x0 + step * (i % 5), y0 + step * (i // 5), z0] for i in range(team)]


def plot_optimizers(name, runs_by_opt, out_dir):
    """Cost and coverage over iterations, one line per optimiser, on the first seed's terrain."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for opt, run in runs_by_opt.items():
        path = os.path.join(run, "cao_metrics.csv")
        if not os.path.exists(path):
            continue
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        it = [int(r["iteration"]) for r in rows]
        ax1.plot(it, [float(r["J"]) for r in rows], label=opt)
        ax2.plot(it, [float(r["coverage_percent"]) for r in rows], label=opt)
    ax1.set_xlabel("iteration")
    ax1.set_ylabel("cost (3.11)")
    ax2.set_xlabel("iteration")
    ax2.set_ylabel("coverage [%]")
    ax1.legend(fontsize=8)
    fig.suptitle(f"{name}: every optimiser on the same terrain")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"{name}_optimizers.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
