#!/usr/bin/env python3
"""Writes two real elevation models at their real size, for the cao mission, from the sample data
Debian's matplotlib ships (python3-matplotlib: mpl-data/sample_data):

- jacksboro_80m.pgm: the USGS 3-arc-second DEM of the Jacksboro fault, Tennessee (344 x 403
  cells, 236-1,076 m), its geographic cells taken as 74.48 m x 92.46 m (an equirectangular
  approximation at the grid's mid-latitude, 36.59 N) and resampled bilinearly to square cells
  of 80 m: 375 x 397 = 148,875 cells over 30.0 km x 31.8 km. A 16-bit PGM in units of 0.1 m
  (the scenario sets terrain.cell_m: 80 and terrain.pgm_metres_per_unit: 0.1).
- topobathy_2450m.asc: the ETOPO topography and bathymetry around Vancouver Island (91 x 120
  cells, -1,437 to 2,205 m), its 1/45 x 1/30 degree cells taken as 2,450 m squares (2,473 m x
  2,433 m at 49 N, within 1 %): 294 km x 223 km, an ESRI ASCII grid, heights as given.

These are public-domain data (USGS, NOAA). The files in deploy/scenarios/terrain are this tool's
output; a test runs it again and compares the bytes.

Usage: sample_dems.py [--out DIR] [--data MATPLOTLIB_SAMPLE_DATA_DIR]
"""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = "/usr/share/matplotlib/mpl-data/sample_data"


def jacksboro(np, data, out):
    d = np.load(os.path.join(data, "jacksboro_fault_dem.npz"))
    e = d["elevation"].astype(np.float64)  # row 0 is the northern row (ymin > ymax in the file)
    lat = 36.59
    dx = float(d["dx"]) * 111320.0 * np.cos(np.radians(lat))
    dy = float(d["dy"]) * 110950.0
    ny, nx = e.shape
    cell = 80.0
    nc, nr = int(nx * dx // cell), int(ny * dy // cell)
    xs = np.clip((np.arange(nc) + 0.5) * cell / dx - 0.5, 0.0, nx - 1.0001)
    ys = np.clip((np.arange(nr) + 0.5) * cell / dy - 0.5, 0.0, ny - 1.0001)
    x0, y0 = xs.astype(int), ys.astype(int)
    fx, fy = xs - x0, (ys - y0)[:, None]
    a, b = e[np.ix_(y0, x0)], e[np.ix_(y0, x0 + 1)]
    c, g = e[np.ix_(y0 + 1, x0)], e[np.ix_(y0 + 1, x0 + 1)]
    h = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + g * fx) * fy
    units = np.rint(h * 10.0).astype(">u2")  # 0.1 m
    path = os.path.join(out, "jacksboro_80m.pgm")
    with open(path, "wb") as f:
        f.write(b"P5\n%d %d\n65535\n" % (nc, nr))
        f.write(units.tobytes())  # the northern row first, as a PGM's
    return path, nc, nr, h.min(), h.max()


def topobathy(np, data, out):
    t = np.load(os.path.join(data, "topobathy.npz"))
    z = t["topo"].astype(np.float64)  # row 0 is the southern row (latitude ascending)
    path = os.path.join(out, "topobathy_2450m.asc")
    with open(path, "w") as f:
        f.write("ncols %d\nnrows %d\nxllcorner 0\nyllcorner 0\ncellsize 2450\n" % (z.shape[1], z.shape[0]))
        for row in z[::-1]:  # the northern row first, as an ESRI grid's
            f.write(" ".join("%.1f" % v for v in row) + "\n")
    return path, z.shape[1], z.shape[0], z.min(), z.max()


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().split("\n\n")[0].replace("\n", " "),
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "deploy", "scenarios", "terrain"), help="where the files go")
    ap.add_argument("--data", default=DATA, help="matplotlib's sample_data directory")
    a = ap.parse_args()
    try:
        import numpy as np
    except ImportError:
        if sys.executable != "/usr/bin/python3" and os.path.exists("/usr/bin/python3"):
            os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
        sys.exit("sample_dems.py: needs numpy (Debian: apt-get install python3-numpy)")
    for name in ("jacksboro_fault_dem.npz", "topobathy.npz"):
        if not os.path.isfile(os.path.join(a.data, name)):
            sys.exit(f"sample_dems.py: --data {a.data}: no {name} (Debian: apt-get install python3-matplotlib)")
    os.makedirs(a.out, exist_ok=True)
    for make in (jacksboro, topobathy):
        path, nc, nr, lo, hi = make(np, a.data, a.out)
        print(f"{path}: {nc} x {nr} cells, heights {lo:.1f} to {hi:.1f} m")


if __name__ == "__main__":
    main()
