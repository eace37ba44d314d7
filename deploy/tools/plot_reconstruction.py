#!/usr/bin/env python3
"""The reconstructed points over the true surface, after vantage-reconstruct RUN_DIR.

Usage: plot_reconstruction.py RUN_DIR [--formats png,pdf,svg]

Writes RUN_DIR/reconstruction/reconstruction.png (and the other formats asked for): from above
and from two sides, the true surface (truth.ply, grey) and the reconstructed points
(reconstruction/points.ply) coloured by their distance to the truth, with the F-score table of
reconstruction/report.json in the title.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vantage_python import require_matplotlib, run_dir_and_formats, save, usage_or_help  # noqa: E402

if __name__ == "__main__":
    usage_or_help(__doc__, 1, 3)  # --help works without matplotlib
    RUN_DIR, FORMATS = run_dir_and_formats(sys.argv[1:], "plot_reconstruction.py")
require_matplotlib()
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_ply(path):
    """A binary little-endian PLY of float and uchar vertex properties, as a dict of arrays."""
    with open(path, "rb") as f:
        props, n = [], 0
        while True:
            line = f.readline().decode("ascii", "replace").strip()
            if line.startswith("element vertex"):
                n = int(line.split()[2])
            elif line.startswith("property"):
                _, kind, name = line.split()
                props.append((name, "<f4" if kind == "float" else "u1"))
            elif line == "end_header":
                break
            elif not line and f.tell() > 1 << 16:
                raise SystemExit(f"{path}: no end_header")
        data = np.frombuffer(f.read(), dtype=np.dtype(props), count=n)
    return {name: data[name] for name, _ in props}


def main():
    rec_dir = os.path.join(RUN_DIR, "reconstruction")
    for need in (os.path.join(RUN_DIR, "truth.ply"), os.path.join(rec_dir, "points.ply"),
                 os.path.join(rec_dir, "report.json")):
        if not os.path.exists(need):
            raise SystemExit(f"plot_reconstruction.py: {need}: missing (run vantage-reconstruct {RUN_DIR} first)")
    truth = read_ply(os.path.join(RUN_DIR, "truth.ply"))
    pts = read_ply(os.path.join(rec_dir, "points.ply"))
    with open(os.path.join(rec_dir, "report.json")) as f:
        report = json.load(f)
    keep = np.arange(0, len(truth["x"]), max(1, len(truth["x"]) // 60000))
    err = np.where(pts["error"] < 0, np.nan, pts["error"])
    worst = max(s["tau_m"] for s in report["scores"])
    fig, axes = plt.subplots(3, 1, figsize=(9, 11), gridspec_kw={"height_ratios": [2.2, 1, 1]})
    views = [("x", "y", "from above"), ("x", "z", "from -y"), ("y", "z", "from +x")]
    sc = None
    for ax, (a, b, title) in zip(axes, views):
        ax.scatter(truth[a][keep], truth[b][keep], s=0.2, c="0.75", rasterized=True, label="true surface")
        sc = ax.scatter(pts[a], pts[b], s=1.5, c=err, cmap="viridis", vmin=0, vmax=worst, rasterized=True,
                        label="reconstructed")
        ax.set_xlabel(f"{a} (m)")
        ax.set_ylabel(f"{b} (m)")
        ax.set_title(title)
        pad = 0.05
        ax.set_xlim(truth[a].min() - pad, truth[a].max() + pad)
        ax.set_ylim(truth[b].min() - pad, truth[b].max() + pad)
        ax.set_aspect("equal", adjustable="box")
    axes[0].legend(loc="upper right", fontsize=8, markerscale=8)
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label="distance to the true surface (m)")
    lines = "\n".join(f"τ = {s['tau_m'] * 100:g} cm: F {s['all']['f_score']:.2f} (accuracy {s['all']['accuracy']:.2f}, "
                       f"completeness {s['all']['completeness']:.2f})" for s in report["scores"])
    fig.suptitle(f"{report['points']} points from {report['images']} images ({report['mode']})\n{lines}", fontsize=10)
    save(fig, rec_dir, "reconstruction", FORMATS)
    print(f"plot written to {os.path.join(rec_dir, 'reconstruction.' + FORMATS[0])}")


if __name__ == "__main__":
    main()
