#!/usr/bin/env python3
"""Plots of a vantage CAO run directory (Renzaglia et al. 2012).

  cao_cost.png       the measured cost (3.11) over iterations
  cao_coverage.png   coverage % of the terrain over iterations, with the ceiling
  cao_final_top.png  the final configuration over the terrain: height shading, each robot's
                     visible share of the terrain in its colour, the robots
  cao_final_3d.png   the same in 3-D

Usage: plot_cao.py RUN_DIR   (reads cao_metrics.csv, summary.json, terrain.npy, final_visible.npy)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vantage_python import require_matplotlib, usage_or_help  # noqa: E402

if __name__ == "__main__":
    usage_or_help(__doc__, 1)  # --help works without matplotlib
require_matplotlib()
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vantage_run  # noqa: E402


def main():
    d = sys.argv[1]
    run = vantage_run.load(d)
    s, m = run.summary, run.metrics
    it = m["iteration"].astype(int)
    label = f"{s['optimizer']}, alpha = {s['alpha']:g}, {s['robots']} robots"

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(it, m["J"], label="J (3.11)")
    ax.plot(it, m["J_measured"], lw=0.5, alpha=0.6, label="J measured")
    ax.set_xlabel("iteration")
    ax.set_ylabel("cost")
    ax.set_title(f"{s['scenario']}: cost ({label})", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cao_cost.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(it, m["coverage_percent"], label="coverage")
    ax.axhline(s["ceiling_percent"], color="k", ls="--", lw=1, label=f"ceiling {s['ceiling_percent']:.1f} %")
    ax.set_xlabel("iteration")
    ax.set_ylabel("visible terrain [%]")
    ax.set_ylim(0, 101)
    ax.set_title(f"{s['scenario']}: coverage ({label})", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cao_coverage.png"), dpi=110)
    plt.close(fig)

    z = np.load(os.path.join(d, "terrain.npy"))
    owner = np.load(os.path.join(d, "final_visible.npy"))
    x0, x1 = s["terrain"]["x"]
    y0, y1 = s["terrain"]["y"]
    pos = np.array(s["final_positions"])
    fig, ax = plt.subplots(figsize=(6.0, 5.4))
    ax.imshow(z, origin="lower", extent=(x0, x1, y0, y1), cmap="gray_r", alpha=0.9)
    cmap = plt.get_cmap("tab20", max(2, len(pos)))
    shade = np.ma.masked_where(owner == 0, owner - 1)
    ax.imshow(shade, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, alpha=0.35, vmin=0, vmax=max(1, len(pos) - 1),
              interpolation="nearest")
    for i, p in enumerate(pos):
        ax.plot(p[0], p[1], "o", color=cmap(i), mec="k", ms=7)
        ax.annotate(f"{i + 1} ({p[2]:.2f} m)", (p[0], p[1]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"final configuration: {s['final_coverage_percent']:.1f} % visible "
                 f"(ceiling {s['ceiling_percent']:.1f} %); unseen terrain unshaded", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cao_final_top.png"), dpi=110)
    plt.close(fig)

    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401
    fig = plt.figure(figsize=(7.0, 5.6))
    ax = fig.add_subplot(111, projection="3d")
    ny, nx = z.shape
    step = max(1, max(nx, ny) // 80)
    xs = np.linspace(x0, x1, nx)[::step]
    ys = np.linspace(y0, y1, ny)[::step]
    X, Y = np.meshgrid(xs, ys)
    ax.plot_surface(X, Y, z[::step, ::step], cmap="terrain", linewidth=0, alpha=0.8)
    ax.scatter(pos[:, 0], pos[:, 1], pos[:, 2], c="r", s=30, depthshade=False)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{s['scenario']}: final configuration", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cao_final_3d.png"), dpi=100)
    plt.close(fig)
    print(f"plots written to {d}")


if __name__ == "__main__":
    main()
