"""deploy/tools/vantage_run.py on run directories written here by hand: the values, the units
from columns.json, text columns, the snapshots, and a run from before columns.json existed."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "tools"))
import vantage_run  # noqa: E402


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def read(path):
    with open(path) as f:
        return f.read()


class VantageRunTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_metrics_units_snapshots(self):
        write(os.path.join(self.d, "metrics.csv"),
              "tick,t_s,J,x_1,active_1,x_2,active_2\n0,0,6.5,1,-,-1,CU\n1,0.05,6.25,0.75,C,-0.5,0\n")
        cols = [{"name": n, "unit": u, "meaning": n} for n, u in
                [("tick", "1"), ("t_s", "s"), ("J", "ψ·A"), ("x_1", "m"), ("active_1", "-"), ("x_2", "m"),
                 ("active_2", "-")]]
        write(os.path.join(self.d, "columns.json"), json.dumps({"metrics.csv": cols}))
        psi = np.arange(6, dtype="<f8").reshape(2, 3)
        np.save(os.path.join(self.d, "psi_0.npy"), psi)
        write(os.path.join(self.d, "snapshots.json"), json.dumps(
            {"field_x": [-2, 2], "field_y": [-1, 1],
             "snapshots": [{"tick": 0, "t_s": 0, "file": "psi_0.npy", "positions": [[1, 0.2], [-1, -0.2]]}]}))
        write(os.path.join(self.d, "summary.json"), json.dumps({"completed": True}))
        write(os.path.join(self.d, "scenario.yaml"), "coverage:\n  sigma_m: 0.25\n")
        run = vantage_run.load(self.d)
        self.assertEqual(run.kind, "angle_aware")
        np.testing.assert_array_equal(run.metrics["t_s"], [0.0, 0.05])
        np.testing.assert_array_equal(run.metrics["J"], [6.5, 6.25])
        self.assertEqual(list(run.metrics["active_1"]), ["-", "C"])
        self.assertEqual(list(run.metrics["active_2"]), ["CU", "0"])  # text by its unit, though "0" reads as a number
        self.assertEqual(run.units["t_s"], "s")
        self.assertEqual(run.drones, 2)
        self.assertTrue(run.summary["completed"])
        self.assertEqual(run.scenario_number("sigma_m", 0.1), 0.25)
        self.assertEqual(run.field_x, (-2, 2))
        np.testing.assert_array_equal(run.snapshots[0].psi, psi)
        np.testing.assert_array_equal(run.snapshots[0].positions, [[1, 0.2], [-1, -0.2]])

    def test_a_run_without_columns_json(self):
        write(os.path.join(self.d, "cao_metrics.csv"), "iteration,J,status,x_1,y_1,z_1\n0,2.5,start,0.1,0.2,0.6\n")
        run = vantage_run.load(self.d)
        self.assertEqual(run.kind, "cao")
        np.testing.assert_array_equal(run.metrics["J"], [2.5])
        self.assertEqual(list(run.metrics["status"]), ["start"])
        self.assertEqual(run.units, {})
        self.assertEqual(run.drones, 1)
        self.assertEqual(run.summary, {})

    def test_not_a_run_directory(self):
        with self.assertRaises(SystemExit) as e:
            vantage_run.load(self.d)
        self.assertIn("not a vantage run directory", str(e.exception))

    def test_settings_read_numbers_as_vantage_does(self):
        write(os.path.join(self.d, "metrics.csv"), "tick,t_s\n0,0\n")
        write(os.path.join(self.d, "scenario.yaml"),
              "# comment\ntarget:\n  theta_v_rad: [pi/3, pi/2]          # [rad] default …\n  cell_x_m: 0.02\n"
              "  theta_h_rad: [-pi, 2*pi/3]\nname: x\n")
        run = vantage_run.load(self.d)
        self.assertEqual(run.setting("target.theta_v_rad", None), [np.pi / 3, np.pi / 2])
        self.assertEqual(run.setting("target.theta_h_rad", None), [-np.pi, 2 * np.pi / 3])
        self.assertEqual(run.setting("target.cell_x_m", None), 0.02)
        self.assertEqual(run.setting("name", None), "x")
        self.assertEqual(run.setting("target.missing", 7), 7)
        self.assertEqual(run.setting("name.deeper", 7), 7)


PLOT_RUN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "tools", "plot_run.py")
MAGIC = {"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}


class PlotRunTest(unittest.TestCase):
    """plot_run.py on a small run written here: each plot in each format asked for, files that
    are what their names say, and a clear refusal of a format it does not make."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        d = self.d = self.tmp.name
        rows = ["tick,t_s,J,J_ratio,x_1,y_1,ux_1,uy_1,speed_1,I_1,w_1,J_near_1,active_1,live_1,"
                "x_2,y_2,ux_2,uy_2,speed_2,I_2,w_2,J_near_2,active_2,live_2"]
        for k in range(5):
            rows.append(f"{k},{0.05 * k},{6 - k},{(6 - k) / 6},{0.1 * k},0,0.5,0,0.5,1,0,{0.1 / (k + 1)},C,1,"
                        f"{-0.1 * k},0.5,-0.5,0,0.5,1,0,{0.2 / (k + 1)},CU,1")
        write(os.path.join(d, "metrics.csv"), "\n".join(rows) + "\n")
        np.save(os.path.join(d, "psi_0.npy"), np.linspace(1e-3, 1e3, 12).reshape(3, 4))
        write(os.path.join(d, "snapshots.json"), json.dumps(
            {"field_x": [-1.5, 1.5], "field_y": [-1, 1],
             "snapshots": [{"tick": 0, "t_s": 0, "file": "psi_0.npy", "positions": [[0, 0], [0, 0.5]]},
                           {"tick": 4, "t_s": 0.2, "file": "psi_0.npy", "positions": [[0.4, 0], [-0.4, 0.5]]}]}))
        write(os.path.join(d, "angle_coverage.json"), json.dumps(
            {"ntheta_h": 4, "ntheta_v": 2, "points": [{"point": [0, 0, 0]}],
             "records": [{"t_s": 0.2, "phi": [[[0, 0.5, 1, 0.2], [0.1, 0, 0, 0]]], "share_below_0_1": [0.625]}]}))
        write(os.path.join(d, "scenario.yaml"), "target:\n  x_m: [-1, 1]\n  y_m: [-0.5, 0.5]\n"
                                                "  theta_v_rad: [pi/3, pi/2]\ncoverage:\n  sigma_m: 0.1\n")

    def tearDown(self):
        self.tmp.cleanup()

    def plot(self, *args):
        return subprocess.run(["/usr/bin/python3", PLOT_RUN, self.d, *args], capture_output=True, text=True)

    def test_every_plot_in_every_format(self):
        r = self.plot("--formats", "png,pdf,svg")
        self.assertEqual(r.returncode, 0, r.stderr)
        for stem in ("fig2_psi_maps", "fig3a_J", "fig3b_speed_jnear", "trajectories", "fig4_angles_t0.2"):
            for fmt, magic in MAGIC.items():
                with open(os.path.join(self.d, f"{stem}.{fmt}"), "rb") as f:
                    self.assertEqual(f.read(len(magic)), magic, f"{stem}.{fmt}")
        self.assertFalse(os.path.exists(os.path.join(self.d, "share_5d.png")))  # not an exact-field run

    def test_a_lost_drone_is_drawn_as_lost(self):
        # Drone 2 out of the lockstep at ticks 2 and 3 (t = 0.1, 0.15), back at tick 4 (t = 0.2).
        path = os.path.join(self.d, "metrics.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        for k in (2, 3):
            cells = lines[1 + k].split(",")
            cells[-1] = "0"
            lines[1 + k] = ",".join(cells)
        write(path, "\n".join(lines) + "\n")
        index = json.loads(read(os.path.join(self.d, "snapshots.json")))
        index["snapshots"].insert(1, {"tick": 2, "t_s": 0.1, "file": "psi_0.npy", "positions": [[0.2, 0], [-0.2, 0.5]]})
        write(os.path.join(self.d, "snapshots.json"), json.dumps(index))
        run = vantage_run.load(self.d)
        self.assertEqual(run.live(2).tolist(), [True, True, False, False, True])
        self.assertEqual(run.live(1).tolist(), [True] * 5)
        self.assertEqual(run.lost_spans(2), [(0.1, 0.2)])
        self.assertEqual(run.lost_spans(1), [])
        r = self.plot("--formats", "svg")
        self.assertEqual(r.returncode, 0, r.stderr)
        fig2 = read(os.path.join(self.d, "fig2_psi_maps.svg"))
        self.assertIn('id="lost_drone_2_t0.1"', fig2)  # at the snapshot of its lost tick only
        self.assertNotIn('id="lost_drone_2_t0"', fig2)
        self.assertNotIn('id="lost_drone_2_t0.2"', fig2)
        self.assertNotIn('id="lost_drone_1_', fig2)
        self.assertIn("lost drone", fig2)
        fig3b = read(os.path.join(self.d, "fig3b_speed_jnear.svg"))
        self.assertIn('id="lost_2_0.1"', fig3b)
        self.assertNotIn('id="lost_1_', fig3b)
        self.assertIn('id="lost_2_0.1"', read(os.path.join(self.d, "fig3a_J.svg")))

    def test_png_alone_by_default_and_bad_formats_refused(self):
        r = self.plot()
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(os.path.join(self.d, "trajectories.png")))
        self.assertFalse(os.path.exists(os.path.join(self.d, "trajectories.pdf")))
        r = self.plot("--formats", "png,gif")
        self.assertEqual(r.returncode, 2)
        self.assertIn("--formats png,gif: each must be one of png, pdf, svg", r.stderr)


class ReservedDomainsTest(unittest.TestCase):
    """vantage_python.reserved_domains: a block another process holds is passed over."""

    def test_a_held_block_is_passed_over(self):
        import vantage_python
        held = subprocess.run(["/usr/bin/python3", "-c", "import sys; sys.path.insert(0, sys.argv[1]);"
                               "import vantage_python as v; print(v.reserved_domains())",
                               os.path.dirname(vantage_python.__file__)], capture_output=True, text=True)
        self.assertEqual(held.returncode, 0, held.stderr)
        first = int(held.stdout)  # that process is gone: its block is free again
        self.assertEqual((first - 4) % 4, 0)
        self.assertTrue(4 <= first <= 96, first)
        # A holder of every block but one that is free now (blocks other tests hold, as a
        # docs_commands_test that runs this suite does, stay theirs): this process gets that one.
        import fcntl
        import tempfile

        def lock_path(k):
            return os.path.join(tempfile.gettempdir(), f"vantage-test-domains-4-4-{k}.lock")

        free = None
        for k in range(24):
            with open(lock_path(k), "a") as f:
                try:
                    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    free = k
                    break
                except OSError:
                    continue
        self.assertIsNotNone(free, "every block is held by other processes")
        script = ("import fcntl, sys, tempfile, os\n"
                  "fs = []\n"
                  "for k in range(24):\n"
                  "    if k == int(sys.argv[1]): continue\n"
                  "    f = open(os.path.join(tempfile.gettempdir(), f'vantage-test-domains-4-4-{k}.lock'), 'a')\n"
                  "    try:\n"
                  "        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB); fs.append(f)\n"
                  "    except OSError:\n"
                  "        f.close()\n"
                  "print('held', flush=True); sys.stdin.read()\n")
        holder = subprocess.Popen(["/usr/bin/python3", "-c", script, str(free)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True)
        try:
            self.assertEqual(holder.stdout.readline().strip(), "held")
            vantage_python._held.clear()
            self.assertEqual(vantage_python.reserved_domains(), 4 + 4 * free)
            self.assertEqual(vantage_python.reserved_domains(), 4 + 4 * free)  # asked again: the same
        finally:
            holder.stdin.close()
            holder.wait()
            holder.stdout.close()
            vantage_python._held.clear()


if __name__ == "__main__":
    unittest.main()
