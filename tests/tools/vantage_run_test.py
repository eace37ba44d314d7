"""deploy/tools/vantage_run.py on run directories written here by hand: the values, the units
from columns.json, text columns, the snapshots, and a run from before columns.json existed."""
import json
import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "tools"))
import vantage_run  # noqa: E402


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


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


if __name__ == "__main__":
    unittest.main()
