#!/usr/bin/env python3
"""Which flight gives the better 3-D map: the paper's scenario flown by each controller with
cameras on, every image set reconstructed by COLMAP (vantage-reconstruct, the true poses) and
scored against the scene's truth, over several scenes.

    deploy/tools/compare_maps.py [--controllers angle_aware,angle_blind] [--seeds 1,2]
        [--duration 100] [--tau 0.01,0.02] [--set KEY=VALUE ...] [--out runs/maps]
        [--scenario deploy/scenarios/angle_aware_paper.yaml] [--mode known-poses|sfm] [--render-only]

Each cell: vantage-launch SCENARIO --in-process --set camera.enabled=true --set controller=C
--set scene.seed=S --set time.duration_s=D, then vantage-reconstruct. Writes OUT/table.md,
OUT/table.json and OUT/compare_maps.png (F-score and per-surface completeness at each τ, one bar
per controller, the scenes' mean with their range); every run stays in OUT/<controller>_s<seed>/.
A cell whose run or reconstruction failed says so; the others go on.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from vantage_python import require_matplotlib  # noqa: E402

KINDS = ["ground", "roof", "wall_+x", "wall_-x", "wall_+y", "wall_-y"]


def cell(a, controller, seed, out):
    run_dir = os.path.join(out, f"{controller}_s{seed}")
    cmd = [os.path.join(ROOT, "build", "bin", "vantage-launch"), a.scenario, "--in-process", "--no-plots", "--out",
           run_dir, "--set", "camera.enabled=true", "--set", f"controller={controller}", "--set", f"scene.seed={seed}",
           "--set", f"time.duration_s={a.duration:g}"]
    for s in a.set:
        cmd += ["--set", s]
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return {"controller": controller, "seed": seed, "failed": f"vantage-launch exit {r.returncode}: "
                                                                  f"{(r.stderr or r.stdout).strip()[-300:]}"}
    rec = [os.path.join(ROOT, "build", "bin", "vantage-reconstruct"), run_dir, "--mode", a.mode, "--quiet", "--tau"]
    rec += [f"{t:g}" for t in a.taus]
    r = subprocess.run(rec, capture_output=True, text=True)
    if r.returncode != 0:
        return {"controller": controller, "seed": seed, "failed": f"vantage-reconstruct exit {r.returncode}: "
                                                                  f"{r.stderr.strip()[-300:]}"}
    with open(os.path.join(run_dir, "reconstruction", "report.json")) as f:
        rep = json.load(f)
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    rep["controller"], rep["seed"] = controller, seed
    rep["final_J_ratio"] = summary.get("final_J_ratio")
    rep["cell_wall_s"] = time.time() - t0
    return rep


def score(rep, tau, kind=None, what="f_score"):
    s = next(x for x in rep["scores"] if abs(x["tau_m"] - tau) < 1e-12)
    return (s["all"] if kind is None else s["by_kind"][kind])[what]


def render(cells, controllers, taus):
    lines = []
    for tau in taus:
        lines.append(f"\nτ = {tau * 100:g} cm (mean over scenes, min–max in brackets)\n")
        lines.append("| controller | images | points | accuracy | completeness | F-score | " +
                     " | ".join(f"completeness {k}" for k in KINDS) + " | J/J0 |")
        lines.append("|" + "---|" * (7 + len(KINDS)))
        for c in controllers:
            ok = [r for r in cells if r["controller"] == c and not r.get("failed")]
            if not ok:
                lines.append(f"| {c} | failed | " + " |" * (5 + len(KINDS)))
                continue

            def agg(values, spec=".3f"):
                m = sum(values) / len(values)
                return f"{m:{spec}} [{min(values):{spec}}–{max(values):{spec}}]" if len(values) > 1 else f"{m:{spec}}"
            lines.append(f"| {c} | {agg([r['images'] for r in ok], '.0f')} | {agg([r['points'] for r in ok], '.0f')} | "
                         f"{agg([score(r, tau, None, 'accuracy') for r in ok])} | "
                         f"{agg([score(r, tau, None, 'completeness') for r in ok])} | "
                         f"{agg([score(r, tau) for r in ok])} | " +
                         " | ".join(agg([score(r, tau, k, 'completeness') for r in ok]) for k in KINDS) +
                         f" | {agg([r['final_J_ratio'] for r in ok], '.2e')} |")
    failed = [r for r in cells if r.get("failed")]
    for r in failed:
        lines.append(f"\n{r['controller']}, scene {r['seed']}: {r['failed']}")
    return "\n".join(lines) + "\n"


def plot(out, cells, controllers, taus, plots):
    if not plots:
        print(f"compare_maps.py: {sys.executable} has no matplotlib: compare_maps.png not drawn", file=sys.stderr)
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    labels = ["F-score", "completeness"] + KINDS
    fig, axes = plt.subplots(len(taus), 1, figsize=(11, 3.4 * len(taus)), squeeze=False)
    width = 0.8 / max(1, len(controllers))
    for ax, tau in zip(axes[:, 0], taus):
        for i, c in enumerate(controllers):
            ok = [r for r in cells if r["controller"] == c and not r.get("failed")]
            if not ok:
                continue
            vals = np.array([[score(r, tau)] + [score(r, tau, None, "completeness")] +
                             [score(r, tau, k, "completeness") for k in KINDS] for r in ok])
            mean = vals.mean(axis=0)
            err = np.vstack([mean - vals.min(axis=0), vals.max(axis=0) - mean])
            ax.bar(np.arange(len(labels)) + (i - (len(controllers) - 1) / 2) * width, mean, width, yerr=err,
                   capsize=3, label=f"{c} ({len(ok)} scenes)")
        ax.set_xticks(np.arange(len(labels)))
        ax.set_xticklabels(labels)
        ax.set_ylim(0, 1)
        ax.set_ylabel(f"τ = {tau * 100:g} cm")
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0, 0].set_title("the map each flight gives: F-score and completeness per surface (mean, min–max over scenes)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_maps.png"), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--controllers", default="angle_aware,angle_blind")
    ap.add_argument("--seeds", default="1,2", help="scene.seed values, comma-separated")
    ap.add_argument("--duration", type=float, default=100.0, help="time.duration_s of every run")
    ap.add_argument("--tau", default="0.01,0.02", help="τ values (m)")
    ap.add_argument("--mode", default="known-poses", choices=["known-poses", "sfm"])
    ap.add_argument("--scenario", default=os.path.join(ROOT, "deploy/scenarios/angle_aware_paper.yaml"))
    ap.add_argument("--set", action="append", default=[], help="one more --set for every run (repeatable)")
    ap.add_argument("--out", default="runs/maps")
    ap.add_argument("--render-only", action="store_true",
                    help="fly nothing: write table.md and the plot again from --out's table.json")
    a = ap.parse_args()
    # Before the runs, not after them: under a python3 without matplotlib this runs itself again
    # under Debian's (which has it) now, or goes on and writes the table without the plot.
    plots = require_matplotlib(soft=True)
    try:
        controllers = [c for c in a.controllers.split(",") if c]
        seeds = [int(s) for s in a.seeds.split(",")]
        a.taus = [float(t) for t in a.tau.split(",")]
    except ValueError as e:
        sys.exit(f"compare_maps.py: --seeds/--tau: {e}")
    if a.render_only:
        with open(os.path.join(a.out, "table.json")) as f:
            cells = json.load(f)["cells"]
        controllers = list(dict.fromkeys(c["controller"] for c in cells))
        table = render(cells, controllers, a.taus)
        with open(os.path.join(a.out, "table.md"), "w") as f:
            f.write(table)
        plot(a.out, cells, controllers, a.taus, plots)
        print(table)
        return
    if not os.access(os.path.join(ROOT, "build", "bin", "vantage-reconstruct"), os.X_OK):
        sys.exit("compare_maps.py: build/bin/vantage-reconstruct is not built (deploy/build.sh)")
    os.makedirs(a.out, exist_ok=True)
    cells = []
    total = len(controllers) * len(seeds)
    for n, (c, s) in enumerate([(c, s) for s in seeds for c in controllers], 1):
        print(f"[{n}/{total}] {c}, scene {s}: flying and reconstructing", file=sys.stderr, flush=True)
        r = cell(a, c, s, a.out)
        print(f"[{n}/{total}] {c}, scene {s}: " + (r["failed"] if r.get("failed") else
              f"{r['images']} images, {r['points']} points, F(2 cm) {score(r, max(a.taus)):.3f}, "
              f"{r['cell_wall_s']:.0f} s"), file=sys.stderr, flush=True)
        cells.append(r)
    table = render(cells, controllers, a.taus)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(table)
    with open(os.path.join(a.out, "table.json"), "w") as f:
        json.dump({"duration_s": a.duration, "mode": a.mode, "cells": cells}, f, indent=1)
    plot(a.out, cells, controllers, a.taus, plots)
    print(table)


if __name__ == "__main__":
    main()
