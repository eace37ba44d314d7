#!/usr/bin/env python3
"""Side-by-side comparison of two vantage angle-aware runs (e.g. angle_aware_exact.yaml against
angle_blind_paper.yaml), both scored on the same 5-D field.

  compare_angles_t<T>.png  phi over every viewing angle of each angle point at time T, one row
                           per run (the paper's Fig. 4a against 4b)
  compare_share_5d.png     the share of all 5-D cells with phi < 0.1 over time (exact mode)
  compare_J.png            J/J0 over time, log scale

Usage: compare_runs.py RUN_A RUN_B OUT_DIR
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vantage_python import require_matplotlib, usage_or_help  # noqa: E402

if __name__ == "__main__":
    usage_or_help(__doc__, 3)  # --help works without matplotlib
require_matplotlib()
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vantage_run  # noqa: E402
from plot_run import plot_angles, theta_v_degrees  # noqa: E402


def label(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    return f"{s.get('controller', '?')} ({s.get('scenario', os.path.basename(run_dir))})", s


def main():
    a, b, out = sys.argv[1:]
    os.makedirs(out, exist_ok=True)
    runs = [a, b]
    labels = [label(r) for r in runs]
    loaded = [vantage_run.load(r) for r in runs]
    theta_v = [theta_v_degrees(run) for run in loaded]  # each run's own θv range (its scenario)
    angles = []
    for r in runs:
        with open(os.path.join(r, "angle_coverage.json")) as f:
            angles.append(json.load(f))
    for rec_i, rec in enumerate(angles[0]["records"]):
        n = len(angles[0]["points"])
        fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 7.0), squeeze=False)
        fig.subplots_adjust(hspace=0.55)
        im = None
        for row, (idx, (name, _), tv) in enumerate(zip(angles, labels, theta_v)):
            im = plot_angles(axes[row], idx["records"][rec_i], idx, tv, title_prefix=f"{name.split()[0]} ")
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="phi")
        fig.suptitle(f"phi over every viewing angle at t = {rec['t_s']:g} s: {labels[0][0]} (top) "
                     f"vs {labels[1][0]} (bottom)", fontsize=10)
        fig.savefig(os.path.join(out, f"compare_angles_t{rec['t_s']:g}.png"), dpi=110)
        plt.close(fig)

    data = [run.metrics for run in loaded]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for d, (name, _) in zip(data, labels):
        if "share_5d_below_0_1" in d:
            ax.plot(d["t_s"], d["share_5d_below_0_1"], label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("share of 5-D cells with phi < 0.1")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_share_5d.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for d, (name, _) in zip(data, labels):
        ax.semilogy(d["t_s"], np.maximum(d["J_ratio"], 1e-12), label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("J / J0")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_J.png"), dpi=110)
    plt.close(fig)

    for name, s in labels:
        print(f"{name}: final J/J0 {s.get('final_J_ratio'):.3g}, 5-D share < 0.1 {s.get('share_5d_below_0_1')}, "
              f"angle share < 0.1 per point {s.get('angle_share_below_0_1')}")
    print(f"plots written to {out}")


if __name__ == "__main__":
    main()
