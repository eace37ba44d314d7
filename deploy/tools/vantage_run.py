#!/usr/bin/env python3
"""A vantage run directory as numpy arrays (the plotting tools read runs through it).

    import sys; sys.path.insert(0, "deploy/tools")
    import vantage_run
    run = vantage_run.load("runs/angle_aware_paper")
    run.metrics["t_s"]        # float array, one value per row of metrics.csv (cao: cao_metrics.csv)
    run.metrics["active_1"]   # text columns (unit "-") as str arrays
    run.units["J"]            # the column's unit from columns.json ("ψ·A"), run.meanings likewise
    run.drones                # drones (robots in the cao mission), from the x_i columns
    run.summary               # summary.json as a dict ({} when absent)
    run.snapshots             # [Snapshot(tick, t_s, psi (ny, nx) array, positions (n, 2))], field_x/y
    run.scenario_text         # the run's scenario.yaml ("" when absent)
    run.setting("target.theta_v_rad", [0, 1])  # a key of it, numbers read ("pi/3" too), else the default
    run.live(2)               # bool array: drone 2 in the lockstep at each row (live_2; all True without it)
    run.lost_spans(2)         # [(t_from, t_to)]: the rows' times where drone 2 was lost, each span to
                              # the time of the next live row (or of the last row)

Runs written before columns.json existed load too: a column whose every value reads as a number
is a float array, any other a str array, and units are then unknown ("").

As a command, `deploy/tools/vantage_run.py RUN_DIR` says what a run directory holds: its kind,
rows, drones, snapshots, the summary's headline figures and every column with its unit.
"""
import csv
import json
import os
import re
from collections import namedtuple

try:
    import numpy as np
except ImportError:
    if __name__ != "__main__":
        raise
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from vantage_python import require_matplotlib

    require_matplotlib()  # runs this again under Debian's python3, or exits naming the fix

try:
    import yaml
except ImportError:  # settings then fall back to their defaults (Debian: python3-yaml)
    yaml = None

_PI = re.compile(r"^\s*([+-])?\s*(([0-9]+(\.[0-9]*)?|\.[0-9]+)\s*\*?\s*)?pi\s*(/\s*([0-9]+(\.[0-9]*)?))?\s*$")


def number(value):
    """A scenario number as vantage reads it: 0.5, 1e-4, or a multiple of pi ("pi/3", "-2*pi")."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    m = _PI.match(str(value))
    if not m:
        return float(value)
    v = np.pi * (float(m.group(3)) if m.group(2) else 1.0)
    if m.group(5):
        v /= float(m.group(6))
    return -v if m.group(1) == "-" else v


def _numbers(value):
    if isinstance(value, list):
        return [_numbers(v) for v in value]
    try:
        return number(value)
    except (TypeError, ValueError):
        return value

Snapshot = namedtuple("Snapshot", "tick t_s psi positions")


class Run:
    def __init__(self, path):
        self.path = path
        self.kind = "cao" if os.path.exists(os.path.join(path, "cao_metrics.csv")) else "angle_aware"
        self.csv_name = "cao_metrics.csv" if self.kind == "cao" else "metrics.csv"
        self.units, self.meanings = {}, {}
        columns = os.path.join(path, "columns.json")
        if os.path.exists(columns):
            with open(columns) as f:
                for c in json.load(f).get(self.csv_name, []):
                    self.units[c["name"]] = c["unit"]
                    self.meanings[c["name"]] = c["meaning"]
        self.metrics = self._read_csv(os.path.join(path, self.csv_name))
        self.drones = len([k for k in self.metrics if re.fullmatch(r"x_\d+", k)])
        self.summary = self._json("summary.json") or {}
        self.scenario_text = ""
        try:
            with open(os.path.join(path, "scenario.yaml")) as f:
                self.scenario_text = f.read()
        except OSError:
            pass
        self.snapshots, self.field_x, self.field_y = [], None, None
        index = self._json("snapshots.json")
        if index:
            self.field_x, self.field_y = tuple(index["field_x"]), tuple(index["field_y"])
            for s in index["snapshots"]:
                self.snapshots.append(Snapshot(s.get("tick"), float(s["t_s"]),
                                               np.load(os.path.join(path, s["file"])),
                                               np.array(s["positions"], dtype=float).reshape(-1, 2)))

    def _json(self, name):
        p = os.path.join(self.path, name)
        if not os.path.exists(p):
            return None
        with open(p) as f:
            return json.load(f)

    def _read_csv(self, p):
        if not os.path.exists(p):
            raise SystemExit(f"{self.path}: no {self.csv_name}: not a vantage run directory")
        with open(p, newline="") as f:
            rows = list(csv.reader(f))
        if len(rows) < 2:
            raise SystemExit(f"{p}: no rows")
        header, body = rows[0], rows[1:]
        out = {}
        for j, name in enumerate(header):
            values = [r[j] for r in body]
            if self.units.get(name) == "-":
                out[name] = np.array(values, dtype=str)
                continue
            try:
                out[name] = np.array([float(v) for v in values])
            except ValueError:
                out[name] = np.array(values, dtype=str)
        return out

    def live(self, i):
        """Whether drone i was in the lockstep at each row: its live_i column (1/0); every row True
        when the run has no such column (runs written before it existed)."""
        c = self.metrics.get(f"live_{i}")
        rows = len(next(iter(self.metrics.values())))
        return np.ones(rows, dtype=bool) if c is None else np.asarray(c, dtype=float) > 0.5

    def lost_spans(self, i, steps=None):
        """The spans of `steps` (default the t_s column; cao: iteration) where drone i was lost, as
        [(from, to)]: from the first lost row's step to the next live row's step, or to the last
        row's step when it stayed lost."""
        if steps is None:
            steps = self.metrics["iteration" if self.kind == "cao" else "t_s"]
        live, spans, start = self.live(i), [], None
        for k, alive in enumerate(live):
            if not alive and start is None:
                start = k
            elif alive and start is not None:
                spans.append((float(steps[start]), float(steps[k])))
                start = None
        if start is not None:
            spans.append((float(steps[start]), float(steps[-1])))
        return spans

    def setting(self, key, default):
        """The run's scenario value at a dotted key ("coverage.sigma_m"), numbers (and lists of
        them) read as vantage reads them; `default` when the key or PyYAML is absent."""
        node = self._scenario()
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                return default
            node = node[part]
        return default if node is None else _numbers(node)

    def _scenario(self):
        if yaml is None or not self.scenario_text:
            return {}
        try:
            return yaml.safe_load(self.scenario_text) or {}
        except yaml.YAMLError:
            return {}

    def scenario_number(self, key, default):
        """A number `key: value` from the run's scenario.yaml (the first match), else `default`."""
        m = re.search(re.escape(key) + r":\s*([0-9.eE+-]+)", self.scenario_text)
        return float(m.group(1)) if m else default


def load(path):
    return Run(path)


def describe(run):
    """The lines `vantage_run.py RUN_DIR` prints."""
    rows = len(next(iter(run.metrics.values()))) if run.metrics else 0
    lines = [f"{run.path}: {run.kind} run, {rows} rows, {run.drones} drones, {len(run.snapshots)} snapshots"]
    for key in ("completed", "final_J_ratio", "min_separation_m", "ticks_per_s", "refused_steps"):
        if key in run.summary:
            lines.append(f"  {key}: {run.summary[key]}")
    for name in run.metrics:
        unit = run.units.get(name, "")
        lines.append(f"  column {name}" + (f" [{unit}]" if unit else ""))
    return lines


if __name__ == "__main__":
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from vantage_python import usage_or_help

    (run_dir,) = usage_or_help(__doc__, 1)
    if not os.path.isdir(run_dir):
        raise SystemExit(f"vantage_run.py: {run_dir}: no such run directory")
    print("\n".join(describe(load(run_dir))))
