#!/usr/bin/env python3
"""vantage-reconstruct end to end on a small scene: a short paper run with cameras (in one
process, 320 x 240 images at 2 Hz), reconstructed by COLMAP with the true poses and scored against
the scene's truth with asserted bounds; then the refusals a user meets: no colmap (named with the
package to install), a run directory without an image set, a bad --mode.

Usage: reconstruct_test.py BIN_DIR SOURCE_DIR   (skipped, exit 77, when colmap is not installed)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

BIN, SRC = (os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])) if len(sys.argv) >= 3 else (None, None)
del sys.argv[1:3]


def run(cmd, timeout=900):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


class Reconstruct(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="vantage_reconstruct_")
        cls.run_dir = os.path.join(cls.tmp, "run")
        r = run([os.path.join(BIN, "vantage-launch"), os.path.join(SRC, "deploy/scenarios/angle_aware_paper.yaml"),
                 "--in-process", "--no-plots", "--out", cls.run_dir, "--set", "camera.enabled=true", "--set",
                 "time.duration_s=12", "--set", "camera.width_px=320", "--set", "camera.height_px=240", "--set",
                 "camera.rate_hz=2"])
        assert r.returncode == 0, r.stdout + r.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_a_small_scene_reconstructs_within_bounds(self):
        r = run([os.path.join(BIN, "vantage-reconstruct"), self.run_dir, "--tau", "0.01", "0.02"])
        self.assertEqual(r.returncode, 0, r.stdout[-2000:] + r.stderr[-3000:])
        self.assertIn("[4/4] scoring", r.stderr)  # the progress display
        with open(os.path.join(self.run_dir, "reconstruction", "report.json")) as f:
            rep = json.load(f)
        with open(os.path.join(self.run_dir, "images.csv")) as f:
            images = len(f.readlines()) - 1
        self.assertEqual(rep["images"], images)
        self.assertGreater(rep["points"], 500)
        at = {s["tau_m"]: s for s in rep["scores"]}
        # With the true poses the points are where the surface is: nearly all within 2 cm.
        self.assertGreater(at[0.02]["all"]["accuracy"], 0.9)
        # The ground, seen by every image, is partly covered; completeness grows with τ.
        self.assertGreater(at[0.02]["by_kind"]["ground"]["completeness"], 0.3)
        self.assertGreater(at[0.02]["all"]["completeness"], at[0.01]["all"]["completeness"])
        # F is the harmonic mean of the two.
        # What the poses alone predicted is beside it: a share of the surface, per kind too.
        pred = rep["predicted_by_poses"]
        self.assertGreater(pred["share"], 0.3)
        self.assertLessEqual(pred["share"], 1.0)
        self.assertEqual(sorted(pred["by_kind"]), sorted(at[0.02]["by_kind"]))
        a, c = at[0.02]["all"]["accuracy"], at[0.02]["all"]["completeness"]
        self.assertAlmostEqual(at[0.02]["all"]["f_score"], 2 * a * c / (a + c), places=12)
        self.assertTrue(os.path.getsize(os.path.join(self.run_dir, "reconstruction", "points.ply")) > 16 * 500)
        # The picture of it, as the README shows (deploy/tools/plot_reconstruction.py).
        r = run([os.path.join(SRC, "deploy", "tools", "plot_reconstruction.py"), self.run_dir])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertGreater(os.path.getsize(os.path.join(self.run_dir, "reconstruction", "reconstruction.png")), 50000)

    def test_compare_maps_tabulates_each_controller(self):
        # docs/mapping.md's comparison at a small size: two controllers, one scene, 5 s each.
        out = os.path.join(self.tmp, "maps")
        r = run([os.path.join(SRC, "deploy", "tools", "compare_maps.py"), "--controllers", "angle_aware,angle_blind",
                 "--seeds", "3", "--duration", "5", "--tau", "0.02", "--out", out, "--set", "camera.width_px=320",
                 "--set", "camera.height_px=240", "--set", "camera.rate_hz=2"])
        self.assertEqual(r.returncode, 0, r.stderr[-3000:])
        with open(os.path.join(out, "table.json")) as f:
            cells = json.load(f)["cells"]
        self.assertEqual(sorted(c["controller"] for c in cells), ["angle_aware", "angle_blind"])
        for c in cells:
            self.assertFalse(c.get("failed"), c)
            self.assertEqual(c["seed"], 3)
            self.assertGreater(c["images"], 10)
        self.assertIn("| angle_blind |", r.stdout)
        self.assertGreater(os.path.getsize(os.path.join(out, "compare_maps.png")), 20000)

    def test_refusals_name_the_problem(self):
        r = run([os.path.join(BIN, "vantage-reconstruct"), self.run_dir, "--colmap", "/nonexistent/colmap"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("apt-get install colmap", r.stderr)
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty, exist_ok=True)
        r = run([os.path.join(BIN, "vantage-reconstruct"), empty])
        self.assertEqual(r.returncode, 2)
        self.assertIn("camera.enabled", r.stderr)
        r = run([os.path.join(BIN, "vantage-reconstruct"), self.run_dir, "--mode", "dense"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--mode", r.stderr)


if __name__ == "__main__":
    if BIN is None:
        raise SystemExit(__doc__)
    if shutil.which("colmap") is None:
        print("colmap is not installed: skipped (apt-get install colmap)")
        sys.exit(77)
    unittest.main()
