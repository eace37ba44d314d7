#!/usr/bin/env python3
"""Plots of a vantage angle-aware run directory, after Shimizu et al. 2022.

  fig2_psi_maps.png   psi over the drone field at the snapshot times, each drone's view circle
                      (radius 2 sigma, the J_near radius) in red (the paper's Fig. 2)
  fig3a_J.png         J(t) and J/J0 on a log scale (Fig. 3a)
  fig3b_speed_jnear.png  ||u_1|| against J_near of drone 1 over time (Fig. 3b)
  trajectories.png    every drone's path over the field
  fig4_angles_t<T>.png  phi over every (theta_h, theta_v) cell of the angle points at time T
                      (the paper's Fig. 4), from angle_coverage.json
  share_5d.png        exact mode: the share of all 5-D cells with phi < 0.1 over time

Usage: plot_run.py RUN_DIR
Reads metrics.csv, snapshots.json, psi_*.npy and scenario.yaml (for sigma) from RUN_DIR.
"""
import json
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


def fig2(run_dir, run, sigma):
    snaps = run.snapshots
    if not snaps:
        return
    x0, x1 = run.field_x
    y0, y1 = run.field_y
    cols = min(3, len(snaps))
    rows = (len(snaps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.8 * rows), squeeze=False)
    vmax = float(snaps[0].psi.max()) or 1.0
    for ax in axes.flat:
        ax.set_visible(False)
    for ax, snap in zip(axes.flat, snaps):
        ax.set_visible(True)
        im = ax.imshow(snap.psi, origin="lower", extent=(x0, x1, y0, y1), cmap="jet", vmin=0.0, vmax=vmax)
        for p in snap.positions:
            ax.add_patch(plt.Circle((p[0], p[1]), 2 * sigma, color="red", fill=False, lw=1.5))
            ax.plot(p[0], p[1], "r.", ms=4)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(f"t = {snap.t_s:.0f} s")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="importance psi")
    fig.suptitle("Importance psi over the drone field (cf. Fig. 2)")
    fig.savefig(os.path.join(run_dir, "fig2_psi_maps.png"), dpi=110)
    plt.close(fig)


def fig3(run_dir, run):
    m = run.metrics
    t, J, ratio = m["t_s"], m["J"], m["J_ratio"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(t, J, "b-")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("J")
    ax2 = ax.twinx()
    ax2.semilogy(t, np.maximum(ratio, 1e-12), "g--", lw=1)
    ax2.set_ylabel("J / J0 (log)", color="g")
    ax.set_title("Objective J(t) (cf. Fig. 3a)")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "fig3a_J.png"), dpi=110)
    plt.close(fig)

    speed, jnear = m["speed_1"], m["J_near_1"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(t, speed, color="tab:blue", lw=0.8, label="||u_1|| [m/s]")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("||u_1|| [m/s]", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(t, jnear, color="tab:orange", lw=1.2, label="J_near")
    ax2.set_ylabel("J_near", color="tab:orange")
    ax.set_title("Speed of drone 1 and J_near (cf. Fig. 3b)")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "fig3b_speed_jnear.png"), dpi=110)
    plt.close(fig)


def trajectories(run_dir, run):
    n = run.drones
    fig, ax = plt.subplots(figsize=(5.0, 5.0))
    for i in range(1, n + 1):
        x, y = run.metrics[f"x_{i}"], run.metrics[f"y_{i}"]
        ax.plot(x, y, lw=0.8, label=f"drone {i}")
        ax.plot(x[0], y[0], "ko", ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8)
    ax.set_title("Paths (start: black dot)")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "trajectories.png"), dpi=110)
    plt.close(fig)


def plot_angles(ax_row, record, index, title_prefix=""):
    """One row of Fig. 4: a polar-like (theta_h, theta_v) map of phi per point."""
    nth, ntv = index["ntheta_h"], index["ntheta_v"]
    th = np.linspace(-np.pi, np.pi, nth + 1)
    for ax, phi, share, pt in zip(ax_row, record["phi"], record["share_below_0_1"], index["points"]):
        grid = np.array(phi)  # [itv][ith]
        im = ax.pcolormesh(np.degrees(th), np.arange(ntv + 1), grid, cmap="jet", vmin=0.0, vmax=1.0,
                           shading="flat")
        q = pt["point"]
        ax.set_title(f"{title_prefix}[{q[0]:g}, {q[1]:g}, {q[2]:g}]: {100 * share:.0f}% < 0.1", fontsize=9)
        ax.set_xlabel("theta_h [deg]")
        ax.set_ylabel("theta_v cell (0 = lowest)")
    return im


def fig4(run_dir):
    path = os.path.join(run_dir, "angle_coverage.json")
    if not os.path.exists(path):
        return
    with open(path) as f:
        index = json.load(f)
    for record in index["records"]:
        n = len(index["points"])
        fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.4), squeeze=False)
        im = plot_angles(axes[0], record, index)
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="phi")
        fig.suptitle(f"phi over every viewing angle at t = {record['t_s']:g} s (cf. Fig. 4)")
        fig.savefig(os.path.join(run_dir, f"fig4_angles_t{record['t_s']:g}.png"), dpi=110)
        plt.close(fig)


def share_5d(run_dir, run):
    if "share_5d_below_0_1" not in run.metrics:
        return
    t, share = run.metrics["t_s"], run.metrics["share_5d_below_0_1"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(t, share)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("share of 5-D cells with phi < 0.1")
    ax.set_ylim(0, 1)
    ax.set_title("Readiness for 3-D reconstruction")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "share_5d.png"), dpi=110)
    plt.close(fig)


def main():
    run_dir = sys.argv[1]
    run = vantage_run.load(run_dir)
    sigma = run.scenario_number("sigma_m", 0.1)
    fig2(run_dir, run, sigma)
    fig3(run_dir, run)
    trajectories(run_dir, run)
    fig4(run_dir)
    share_5d(run_dir, run)
    print(f"plots written to {run_dir}")


if __name__ == "__main__":
    main()
