#!/usr/bin/env python3
"""Plots of a vantage angle-aware run directory, after Shimizu et al. 2022.

  fig2_psi_maps       psi over the drone field at the snapshot times on a log colour scale, with
                      the drone field and the target box outlined, each drone's view circle
                      (radius 2 sigma, the J_near radius) and its path so far (the paper's Fig. 2);
                      a drone out of the lockstep at that time (live_i 0: its agent lost) is a
                      grey cross named "lost", without a view circle (its camera does not count)
  fig3a_J             J(t) and J/J0 (log scale) over time (Fig. 3a), the times a drone was lost
                      shaded grey and marked with its id
  fig3b_speed_jnear   ||u_i|| against J_near of drone i over time, a panel per drone (Fig. 3b);
                      while drone i was lost neither is drawn (it hovers, its controller gives no
                      command) and the span is shaded
  trajectories        every drone's path over the field, coloured by time
  fig4_angles_t<T>    phi over every (theta_h, theta_v) cell of the angle points at time T, in
                      degrees (the paper's Fig. 4), from angle_coverage.json
  share_5d            exact mode: the share of all 5-D cells with phi < 0.1 over time

Usage: plot_run.py RUN_DIR [--formats png,pdf,svg]
  --formats LIST   the files to write for each plot (default png): png for a run page, pdf or
                   svg (vector) for a paper
Reads metrics.csv, snapshots.json, psi_*.npy, angle_coverage.json and scenario.yaml (sigma, the
target box, the viewing angles) from RUN_DIR.
"""
import json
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
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

import vantage_run  # noqa: E402

publication_style(matplotlib)


def outlines(ax, run, legend=True, target_colour="w"):
    """The drone field (grey) and the target box's footprint (dashed)."""
    if run.field_x is not None:
        (x0, x1), (y0, y1) = run.field_x, run.field_y
    else:
        (x0, x1), (y0, y1) = run.setting("drone_field.x_m", [-1.5, 1.5]), run.setting("drone_field.y_m", [-1.5, 1.5])
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="0.35", lw=1.0,
                           label="drone field" if legend else None))
    tx, ty = run.setting("target.x_m", None), run.setting("target.y_m", None)
    if tx is not None and ty is not None:
        ax.add_patch(Rectangle((tx[0], ty[0]), tx[1] - tx[0], ty[1] - ty[0], fill=False, ec=target_colour, ls="--", lw=1.0,
                               label="target box" if legend else None))
    pad = 0.03 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def fig2(run_dir, run, sigma, formats):
    snaps = run.snapshots
    if not snaps:
        return
    x0, x1 = run.field_x
    y0, y1 = run.field_y
    cols = 2 if len(snaps) == 4 else min(3, len(snaps))
    rows = (len(snaps) + cols - 1) // cols
    aspect = (y1 - y0) / (x1 - x0)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols + 0.9, (3.3 * aspect + 0.6) * rows + 0.4), squeeze=False,
                             layout="constrained")
    vmax = max(float(s.psi.max()) for s in snaps) or 1.0
    norm = LogNorm(vmin=vmax * 1e-6, vmax=vmax)  # six decades: J/J0 of the paper's run ends near 10⁻⁵
    t, m = run.metrics["t_s"], run.metrics
    live = [run.live(i) for i in range(1, len(snaps[0].positions) + 1)]
    drawn = set()  # the key's entries so far (each once, whichever map has it first)
    for ax in axes.flat:
        ax.set_visible(False)
    im = None
    for k, (ax, snap) in enumerate(zip(axes.flat, snaps)):
        ax.set_visible(True)
        psi = np.clip(snap.psi, norm.vmin, None)
        im = ax.imshow(psi, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis", norm=norm,
                       interpolation="nearest")
        upto = t <= snap.t_s + 1e-9
        row = max(0, int(np.count_nonzero(upto)) - 1)  # the snapshot's own row (its tick)
        for i, p in enumerate(snap.positions, start=1):
            if f"x_{i}" in m and upto.any():
                ax.plot(m[f"x_{i}"][upto], m[f"y_{i}"][upto], color="w", lw=0.5, alpha=0.55,
                        label="path" if (k == 0 and i == 1) else None)
            if live[i - 1][row]:
                ax.add_patch(plt.Circle((p[0], p[1]), 2 * sigma, color="r", fill=False, lw=1.2,
                                        label=None if "view" in drawn else "view circle (2σ)"))
                ax.plot(p[0], p[1], "r.", ms=4)
                drawn.add("view")
            else:  # out of the lockstep: it hovers and its camera does not count (no view circle)
                ax.plot(p[0], p[1], "x", color="0.8", ms=7, mew=1.6, gid=f"lost_drone_{i}_t{snap.t_s:g}",
                        label=None if "lost" in drawn else "lost drone (hovers; not counted)")
                ax.annotate(f"{i} lost", (p[0], p[1]), xytext=(4, 4), textcoords="offset points",
                            fontsize=7, color="0.9")
                drawn.add("lost")
        outlines(ax, run, legend=k == 0)
        ax.set_title(f"t = {snap.t_s:g} s")
        if k % cols:
            ax.set_ylabel("")
        if k < len(snaps) - cols:
            ax.set_xlabel("")
    fig.colorbar(im, ax=axes, shrink=0.85, label="importance ψ (log scale)")
    # The key in a strip under the maps (grey face: the target's outline is white).
    fig.get_layout_engine().set(rect=(0.0, 0.07, 1.0, 0.93))
    handles, labels = [], []
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=True, facecolor="0.55", framealpha=1.0)
    fig.suptitle("Importance ψ over the drone field (cf. Fig. 2)")
    save(fig, run_dir, "fig2_psi_maps", formats)


def lost_bands(ax, run, t, only=None):
    """Shades the times a drone was out of the lockstep (its live_i column 0: the agent lost, the
    drone hovering), each band named in the SVG as lost_<i>_<from>; returns the key's handle
    ([] when no drone was lost)."""
    handles = []
    for i in [only] if only else range(1, run.drones + 1):
        for t0, t1 in run.lost_spans(i, t):
            h = ax.axvspan(t0, t1, color="0.6", alpha=0.3, lw=0, gid=f"lost_{i}_{t0:g}",
                           label="drone lost (hovers; not counted)" if only else "a drone lost (hovers)")
            if not only:
                ax.annotate(str(i), (t0, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -10),
                            textcoords="offset points", fontsize=7, color="0.3")
            handles = [h]
    return handles


def fig3(run_dir, run, formats):
    m = run.metrics
    t, J, ratio = m["t_s"], m["J"], m["J_ratio"]
    unit = run.units.get("J", "")
    fig, ax = plt.subplots(figsize=(6.4, 3.8), layout="constrained")
    a = ax.plot(t, J, "C0-", label=f"J [{unit}]" if unit else "J")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"J [{unit}]" if unit else "J", color="C0")
    ax2 = ax.twinx()
    b = ax2.semilogy(t, np.maximum(ratio, 1e-12), "C2--", lw=1, label="J / J0 (log scale)")
    ax2.set_ylabel("J / J0", color="C2")
    c = lost_bands(ax, run, t)
    ax.legend(a + b + c, [h.get_label() for h in a + b + c], loc="upper right")
    ax.set_title("Objective J(t) (cf. Fig. 3a)")
    save(fig, run_dir, "fig3a_J", formats)

    n = run.drones
    cols = 1 if n <= 3 else (2 if n <= 8 else 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 if cols == 1 else 3.6 * cols, 2.3 * rows + 0.6), squeeze=False,
                             sharex=True, layout="constrained")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    jn = run.units.get("J_near_1", "")
    jn_label = f"J_near [{jn}]" if jn else "J_near"
    lost_key = []
    for i, ax in enumerate(axes.flat[:n], start=1):
        live = run.live(i)  # a lost drone hovers: no command of its controller, so no speed drawn
        a = ax.plot(t, np.where(live, m[f"speed_{i}"], np.nan), color="C0", lw=0.8,
                    label="‖u_i‖, the drone's speed [m/s]")
        ax.set_ylabel("‖u‖ [m/s]", color="C0")
        ax2 = ax.twinx()
        b = ax2.plot(t, np.where(live, m[f"J_near_{i}"], np.nan), color="C1", lw=1.2,
                     label=f"{jn_label}, the importance within 2σ of it")
        ax2.set_ylabel(jn_label, color="C1")
        c = lost_bands(ax, run, t, only=i)
        ax.set_title(f"drone {i}" + (" (lost for a while)" if c else ""))
        lost_key = c or lost_key
    for c in range(min(cols, n)):  # the lowest panel of each column carries the time axis
        low = axes[(n - 1 - c) // cols, c]
        low.xaxis.set_tick_params(labelbottom=True)
        low.set_xlabel("t [s]")
    # One key for every panel, in a strip under them (two entries a line).
    key = a + b + lost_key
    lines = (len(key) + 1) // 2
    strip = (0.15 + 0.2 * lines) / (2.3 * rows + 0.6)  # inches of the key over the figure height
    fig.get_layout_engine().set(rect=(0.0, strip, 1.0, 1.0 - strip))
    fig.legend(key, [h.get_label() for h in key], loc="lower center", ncol=2, frameon=False)
    fig.suptitle("Speed and J_near of each drone (cf. Fig. 3b)")
    save(fig, run_dir, "fig3b_speed_jnear", formats)


def trajectories(run_dir, run, formats):
    fig, ax = plt.subplots(figsize=(5.6, 4.8), layout="constrained")
    lc = paths_by_time(ax, run, run.metrics["t_s"])
    outlines(ax, run, target_colour="k")
    fig.colorbar(lc, ax=ax, label="t [s]")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=4, frameon=False)
    ax.set_title(f"Paths of the {run.drones} drones, coloured by time")
    save(fig, run_dir, "trajectories", formats)


def plot_angles(ax_row, record, index, theta_v_deg, title_prefix=""):
    """One row of Fig. 4: phi over (theta_h, theta_v) per point, angles in degrees."""
    nth, ntv = index["ntheta_h"], index["ntheta_v"]
    th = np.linspace(-180.0, 180.0, nth + 1)
    tv = np.linspace(theta_v_deg[0], theta_v_deg[1], ntv + 1)
    im = None
    for k, (ax, phi, share, pt) in enumerate(zip(ax_row, record["phi"], record["share_below_0_1"], index["points"])):
        grid = np.array(phi)  # [itv][ith]
        im = ax.pcolormesh(th, tv, grid, cmap="viridis", vmin=0.0, vmax=1.0, shading="flat")
        q = pt["point"]
        ax.set_title(f"{title_prefix}[{q[0]:g}, {q[1]:g}, {q[2]:g}] m: {100 * share:.0f} % < 0.1")
        ax.set_xlabel("θh [deg]")
        ax.set_xticks([-120, -60, 0, 60, 120])
        if k == 0:
            ax.set_ylabel("θv [deg]")
    return im


def theta_v_degrees(run):
    tv = run.setting("target.theta_v_rad", [np.pi / 3, np.pi / 2])
    return [float(np.degrees(tv[0])), float(np.degrees(tv[1]))]


def fig4(run_dir, run, formats):
    path = os.path.join(run_dir, "angle_coverage.json")
    if not os.path.exists(path):
        return
    with open(path) as f:
        index = json.load(f)
    for record in index["records"]:
        n = len(index["points"])
        fig, axes = plt.subplots(1, n, figsize=(3.4 * n + 0.8, 3.0), squeeze=False, sharey=True, layout="constrained")
        im = plot_angles(axes[0], record, index, theta_v_degrees(run))
        fig.colorbar(im, ax=axes, shrink=0.9, label="φ")
        fig.suptitle(f"φ over every viewing angle at t = {record['t_s']:g} s (cf. Fig. 4)")
        save(fig, run_dir, f"fig4_angles_t{record['t_s']:g}", formats)


def share_5d(run_dir, run, formats):
    if "share_5d_below_0_1" not in run.metrics:
        return
    t, share = run.metrics["t_s"], run.metrics["share_5d_below_0_1"]
    fig, ax = plt.subplots(figsize=(6.4, 3.8), layout="constrained")
    ax.plot(t, share)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("share of 5-D cells with φ < 0.1")
    ax.set_ylim(0, 1)
    ax.set_title("Readiness for 3-D reconstruction")
    save(fig, run_dir, "share_5d", formats)


def main():
    run_dir, formats = run_dir_and_formats(sys.argv[1:], "plot_run.py")
    run = vantage_run.load(run_dir)
    sigma = run.setting("coverage.sigma_m", 0.1)
    fig2(run_dir, run, sigma, formats)
    fig3(run_dir, run, formats)
    trajectories(run_dir, run, formats)
    fig4(run_dir, run, formats)
    share_5d(run_dir, run, formats)
    print(f"plots ({', '.join(formats)}) written to {run_dir}")


if __name__ == "__main__":
    main()
