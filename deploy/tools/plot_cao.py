#!/usr/bin/env python3
"""Plots of a vantage CAO run directory (Renzaglia et al. 2012).

  cao_cost            the measured cost (3.11) over iterations
  cao_coverage        coverage % of the terrain over iterations, with the ceiling
  cao_trajectories    each robot's path over the terrain's height map, coloured by iteration
  cao_final_top       the final configuration over the terrain: height shading, each robot's
                      visible share of the terrain in its colour, the robots
  cao_final_3d        the same in 3-D

Usage: plot_cao.py RUN_DIR [--formats png,pdf,svg]
  --formats LIST   the files to write for each plot (default png): png for a run page, pdf or
                   svg (vector) for a paper
Reads cao_metrics.csv, summary.json, terrain.npy and final_visible.npy from RUN_DIR.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vantage_python import (paths_by_time, publication_style, require_matplotlib, run_dir_and_formats,  # noqa: E402
                            save, usage_or_help)

if __name__ == "__main__":
    usage_or_help(__doc__, 1, 3)  # --help works without matplotlib
require_matplotlib()
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vantage_run  # noqa: E402

publication_style(matplotlib)


def trajectories(d, run, z, extent, formats):
    s = run.summary
    it = run.metrics["iteration"]
    fig, ax = plt.subplots(figsize=(6.0, 5.0), layout="constrained")
    hm = ax.imshow(z, origin="lower", extent=extent, cmap="gray_r", alpha=0.8)
    fig.colorbar(hm, ax=ax, shrink=0.8, pad=0.01, label="terrain height [m]")
    lc = paths_by_time(ax, run, it, lw=1.3)
    fig.colorbar(lc, ax=ax, shrink=0.8, pad=0.01, label="CAO iteration")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{s.get('scenario', '')}: paths of the {run.drones} robots, coloured by iteration")
    save(fig, d, "cao_trajectories", formats)


def main():
    d, formats = run_dir_and_formats(sys.argv[1:], "plot_cao.py")
    run = vantage_run.load(d)
    s, m = run.summary, run.metrics
    it = m["iteration"].astype(int)
    label = f"{s['optimizer']}, alpha = {s['alpha']:g}, {s['robots']} robots"
    if s.get("time_mode") == "real_time":
        label += f", real time at rate {s.get('rate', 1):g}"

    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    ax.plot(it, m["J"], label="J (3.11)")
    ax.plot(it, m["J_measured"], lw=0.5, alpha=0.6, label="J measured")
    ax.set_xlabel("iteration")
    ax.set_ylabel(f"cost [{run.units['J']}]" if run.units.get("J") else "cost")
    ax.set_title(f"{s['scenario']}: cost ({label})", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, d, "cao_cost", formats)

    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    ax.plot(it, m["coverage_percent"], label="coverage")
    ax.axhline(s["ceiling_percent"], color="k", ls="--", lw=1, label=f"ceiling {s['ceiling_percent']:.1f} %")
    ax.set_xlabel("iteration")
    ax.set_ylabel("visible terrain [%]")
    ax.set_ylim(0, 101)
    ax.set_title(f"{s['scenario']}: coverage ({label})", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, d, "cao_coverage", formats)

    z = np.load(os.path.join(d, "terrain.npy"))
    owner = np.load(os.path.join(d, "final_visible.npy"))
    x0, x1 = s["terrain"]["x"]
    y0, y1 = s["terrain"]["y"]
    pos = np.array(s["final_positions"])
    trajectories(d, run, z, (x0, x1, y0, y1), formats)
    fig, ax = plt.subplots(figsize=(6.0, 5.4), layout="constrained")
    hm = ax.imshow(z, origin="lower", extent=(x0, x1, y0, y1), cmap="gray_r", alpha=0.9)
    fig.colorbar(hm, ax=ax, shrink=0.8, pad=0.01, label="terrain height [m]")
    cmap = plt.get_cmap("tab20", max(2, len(pos)))
    shade = np.ma.masked_where(owner == 0, owner - 1)
    ax.imshow(shade, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, alpha=0.35, vmin=0, vmax=max(1, len(pos) - 1),
              interpolation="nearest")
    for i, p in enumerate(pos):
        ax.plot(p[0], p[1], "o", color=cmap(i), mec="k", ms=7)
        ax.annotate(f"{i + 1} (z = {p[2]:.2f} m)", (p[0], p[1]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"final configuration: {s['final_coverage_percent']:.1f} % visible "
                 f"(ceiling {s['ceiling_percent']:.1f} %); unseen terrain unshaded", fontsize=9)
    ax.set_aspect("equal")
    save(fig, d, "cao_final_top", formats)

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
    save(fig, d, "cao_final_3d", formats)
    print(f"plots ({', '.join(formats)}) written to {d}")


if __name__ == "__main__":
    main()
