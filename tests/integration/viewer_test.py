#!/usr/bin/env python3
"""vantage-view in a real browser: Debian's headless Chromium, driven over the DevTools protocol
(--remote-debugging-pipe: no WebSocket library needed), loads the page and the test reads what
it shows from the DOM, against the run's own files.

  replay   a finished in-process run: the page's tick, J/J0 and drone count are metrics.csv's
           last row, the angle maps (Fig. 4) are angle_coverage.json's, and after the slider
           moves, the row it points at (and no angle map before its time)
  live     vantage-launch --view with an agent killed mid-run: every state the page showed
           (tick k, J/J0) is row k of metrics.csv once the run is over, the drone count is the
           team's, drone 2 is shown lost after its kill, and the angle maps of t = 40 s appear
           once the coordinator has written them
  cao      the terrain mission live: the coverage shown is cao_metrics.csv's at that iteration

Screenshots of each page are kept in ARTEFACT_DIR (viewer_*.png). Exit 77 (skipped) when no
chromium is installed. Usage: viewer_test.py BIN_DIR SOURCE_DIR ARTEFACT_DIR DOMAIN|auto
"""
import ast
import base64
import csv
import json
import math
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import unittest

if len(sys.argv) < 5:
    print(__doc__, file=sys.stderr)
    sys.exit(2)
BIN, SRC, ARTEFACTS, DOMAIN = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
if DOMAIN == "auto":  # DOMAIN and DOMAIN + 1 from a block no other test holds meanwhile
    sys.path.insert(0, os.path.join(SRC, "deploy", "tools"))
    from vantage_python import reserved_domains  # noqa: E402
    DOMAIN = reserved_domains()
DOMAIN = int(DOMAIN)
del sys.argv[1:5]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PAPER = os.path.join(SRC, "deploy", "scenarios", "angle_aware_paper.yaml")
READ_PAGE = """(() => {
  const d = (id) => document.getElementById(id);
  if (!d("tick")) return { tick: "", live: "" };  // still loading
  return { tick: d("tick").dataset.value, ratio: d("j-ratio").dataset.value, drones: d("drone-count").dataset.value,
           live: d("drone-count").dataset.live, status: d("status").textContent,
           angles: d("angles-box").hidden ? "" : d("angles-title").textContent,
           marks: d("chart").dataset.marks || "", mapnote: d("map-note").textContent,
           snapshot: d("map-note").dataset.snapshot || "", top: d("bar").dataset.top || "",
           range: d("bar").dataset.range || "",
           states: [...d("drones").tBodies[0].rows].map((r) => r.cells[4].textContent) };
})()"""


class Browser:
    """One headless Chromium page, spoken to over the DevTools pipe (fd 3 in, fd 4 out)."""

    def __init__(self, tmp):
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()

        def fds():  # dup2 onto itself keeps close-on-exec: clear it on both
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
             "--remote-debugging-pipe", "--window-size=1250,800", f"--user-data-dir={tmp}/chromium", "about:blank"],
            preexec_fn=fds, close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.next_id, self.buffer, self.session = 0, b"", None
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def call(self, method, params=None, timeout=30.0):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if self.session and not method.startswith("Target."):
            msg["sessionId"] = self.session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            while b"\0" in self.buffer:
                raw, self.buffer = self.buffer.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self.next_id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply.get("result", {})
            chunk = os.read(self.from_chrome, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self.buffer += chunk
        raise TimeoutError(f"{method}: no answer in {timeout} s")

    def open(self, url):
        self.call("Page.navigate", {"url": url})

    def eval(self, expression):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression[:60]}…: {r['exceptionDetails']}")
        return r["result"].get("value")

    def screenshot(self, path):
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.call("Page.captureScreenshot", {"format": "png"})["data"]))

    def wait_for(self, predicate, timeout=20.0):
        """The page's state once predicate(state) holds; fails after `timeout` s."""
        deadline, state = time.monotonic() + timeout, None
        while time.monotonic() < deadline:
            state = self.eval(READ_PAGE)
            if predicate(state):
                return state
            time.sleep(0.1)
        raise AssertionError(f"the page never got there; it shows {state}")

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:  # noqa: BLE001 - it is going anyway
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self.to_chrome)
        os.close(self.from_chrome)


def read(path):
    with open(path) as f:
        return f.read()


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def url_from(log_path, pattern, proc, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(log_path):
            with open(log_path) as f:
                m = re.search(pattern, f.read())
            if m:
                return m.group(1)
        if proc.poll() is not None:
            raise AssertionError(f"{proc.args[0]} ended (code {proc.returncode}) before it served: see {log_path}")
        time.sleep(0.05)
    raise AssertionError(f"no URL in {log_path} within {timeout} s")


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def npy_values(path):
    """The float64 values of a version 1.0 .npy file, read here without numpy."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:6] == b"\x93NUMPY" and data[6] == 1, path
    length = struct.unpack("<H", data[8:10])[0]
    header = ast.literal_eval(data[10:10 + length].decode("latin1"))
    assert header["descr"] == "<f8" and not header["fortran_order"], header
    body = data[10 + length:]
    return struct.unpack(f"<{len(body) // 8}d", body)


def psi_top(run):
    """The decade above ψ's initial maximum: the coordinator's snapshot of tick 0."""
    with open(os.path.join(run, "snapshots.json")) as f:
        first = json.load(f)["snapshots"][0]
    assert first["tick"] == 0, first
    return str(math.ceil(math.log10(max(npy_values(os.path.join(run, first["file"]))))))


def marks(page):
    """The chart's lost/rejoined marks as [(kind, drone, t)]."""
    return [(k, int(d), float(t)) for k, d, t in (m.split(" ") for m in page["marks"].split(";") if m)]


@unittest.skipIf(CHROMIUM is None, "no chromium")
class Viewer(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="vantage_viewer_")
        self.browser = Browser(self.tmp)
        os.makedirs(ARTEFACTS, exist_ok=True)

    def tearDown(self):
        self.browser.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_replay_shows_the_runs_rows(self):
        run = os.path.join(self.tmp, "run")
        subprocess.run([os.path.join(BIN, "vantage-launch"), PAPER, "--in-process", "--no-plots", "--out", run,
                        "--set", "time.duration_s=45"], check=True, stdout=subprocess.DEVNULL)
        log = os.path.join(self.tmp, "view.log")
        with open(log, "w") as out:
            view = subprocess.Popen([os.path.join(BIN, "vantage-view"), run, "--port", "0"], stdout=out, stderr=out)
        try:
            url = url_from(log, r"(http://127\.0\.0\.1:\d+/)", view)
            self.browser.open(url)
            rows = rows_of(os.path.join(run, "metrics.csv"))
            drones = len([k for k in rows[0] if re.fullmatch(r"x_\d+", k)])
            s = self.browser.wait_for(lambda s: s["tick"] != "")
            self.assertEqual(s["tick"], rows[-1]["tick"])
            self.assertEqual(s["ratio"], rows[-1]["J_ratio"])  # the CSV's own text
            self.assertEqual(int(s["drones"]), drones)
            self.assertEqual(s["states"], ["live"] * drones)
            self.assertEqual(s["top"], psi_top(run))
            self.assertEqual(s["marks"], "")  # nobody was lost
            with open(os.path.join(run, "snapshots.json")) as f:
                snaps = [x["t_s"] for x in json.load(f)["snapshots"]]
            end = float(rows[-1]["t_s"])  # the last row's step starts at 44.95 s: the map of 45 s is after it
            last = max(t for t in snaps if t <= end)
            self.assertEqual(float(s["snapshot"]), last)
            self.assertEqual(s["mapnote"], f"ψ: the snapshot of t = {last:.2f} s, the newest at or before t = {end:.2f} s.")
            # Fig. 4 of the angle time the run reached (output.angle_times_s: 40 s).
            with open(os.path.join(run, "angle_coverage.json")) as f:
                angles = json.load(f)
            self.assertEqual(s["angles"], f"φ over every viewing angle at t = {angles['records'][-1]['t_s']:g} s (cf. Fig. 4)")
            self.browser.screenshot(os.path.join(ARTEFACTS, "viewer_replay.png"))
            # The slider: frame 250 is tick 250 (900 rows, none left out).
            self.browser.eval('(() => { const s = document.getElementById("slider"); s.value = "250";'
                              ' s.dispatchEvent(new Event("input")); })()')
            s = self.browser.wait_for(lambda s: s["tick"] == "250")
            self.assertEqual(s["ratio"], rows[250]["J_ratio"])
            self.assertEqual(s["angles"], "")  # t = 12.5 s: before the angle time
            # The map shown is the newest snapshot before t = 12.5 s, and the page says so.
            before = max(t for t in snaps if t <= 12.5)
            self.assertEqual(float(s["snapshot"]), before)
            self.assertIn(f"the snapshot of t = {before:.2f} s, the newest at or before t = 12.50 s", s["mapnote"])
        finally:
            stop(view)

    def test_live_mission_with_a_killed_agent(self):
        run = os.path.join(self.tmp, "live")
        log = os.path.join(self.tmp, "launch.log")
        with open(log, "w") as out:
            # 10 ms on every sample keeps the lockstep near 40 ticks/s: time for the page to look.
            launch = subprocess.Popen([os.path.join(BIN, "vantage-launch"), PAPER, "--no-plots", "--out", run,
                                       "--domain", str(DOMAIN), "--view=0", "--set", "time.duration_s=45",
                                       "--set", "network.latency_ms=10", "--kill-agent", "2@8"],
                                      stdout=out, stderr=subprocess.STDOUT)
        seen = []
        try:
            url = url_from(log, r"watch it live at (http://127\.0\.0\.1:\d+/)", launch)
            self.browser.open(url)
            first = self.browser.wait_for(lambda s: s["tick"] not in ("", "0"))
            self.assertEqual(first["status"].split(" ")[0], "live")
            shot = False
            while launch.poll() is None:
                try:
                    s = self.browser.eval(READ_PAGE)
                except RuntimeError:
                    break  # the viewer stopped with the mission
                if s["tick"]:
                    seen.append(s)
                if not shot and s["live"] == "2":
                    self.browser.screenshot(os.path.join(ARTEFACTS, "viewer_live.png"))
                    shot = True
                time.sleep(0.25)
        finally:
            stop(launch)
        self.assertEqual(launch.returncode, 0, read(log))
        rows = {r["tick"]: r for r in rows_of(os.path.join(run, "metrics.csv"))}
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
        ticks = sorted({int(s["tick"]) for s in seen})
        self.assertGreaterEqual(len(ticks), 10, f"the page showed only ticks {ticks}")
        for s in seen:
            # The metrics sample's double, printed by JavaScript: the same number as the CSV's text
            # (row k is the step from t_k; the last state, after the last step, is the summary's).
            want = rows[s["tick"]]["J_ratio"] if s["tick"] in rows else summary["final_J_ratio"]
            self.assertEqual(float(s["ratio"]), float(want), s)
            self.assertEqual(s["drones"], "3")
        lost = [s for s in seen if s["live"] == "2"]
        self.assertTrue(lost, "the page never showed drone 2 lost")
        self.assertEqual(lost[-1]["states"], ["live", "lost", "live"])
        # It was lost only after the kill at t = 8 s (tick 160) and for good (it is not restarted).
        self.assertGreater(min(int(s["tick"]) for s in lost), 160)
        self.assertTrue(all(s["live"] == "2" for s in seen if int(s["tick"]) > max(int(x["tick"]) for x in lost)))
        self.assertTrue(shot)
        # The chart marks drone 2's loss once, where the run record has it: the first row without
        # it, give or take the few ticks between the coordinator's row and the simulator's pose
        # that the page reads (a best-effort stream: it may skip a pose), and the page's colour
        # scale is ψ's initial maximum's, though it opened after tick 0.
        first_lost = min(float(r["t_s"]) for r in rows.values() if r["live_2"] == "0")
        lost_marks = [m for m in marks(seen[-1]) if m[:2] == ("lost", 2)]
        self.assertEqual(len(lost_marks), 1, seen[-1]["marks"])
        self.assertGreaterEqual(lost_marks[0][2], first_lost - 0.1)
        self.assertLessEqual(lost_marks[0][2], first_lost + 0.5)
        self.assertFalse([m for m in marks(seen[-1]) if m[1] != 2], seen[-1]["marks"])
        self.assertEqual({s["top"] for s in seen}, {psi_top(run)})
        # The angle maps (Fig. 4, written by the coordinator at t = 40 s) appear once written, not before.
        self.assertTrue(any(s["angles"].startswith("φ over every viewing angle at t = 40 s") for s in seen),
                        "the page never showed the angle maps of t = 40 s")
        self.assertFalse([s for s in seen if s["angles"] and int(s["tick"]) < 800])

    def test_terrain_mission_live(self):
        run = os.path.join(self.tmp, "cao")
        log = os.path.join(self.tmp, "cao.log")
        scenario = os.path.join(SRC, "deploy", "scenarios", "cao_iv1_1.yaml")
        with open(log, "w") as out:
            launch = subprocess.Popen([os.path.join(BIN, "vantage-launch"), scenario, "--no-plots", "--out", run,
                                       "--domain", str(DOMAIN + 1), "--view=0", "--set", "run.iterations=25",
                                       "--set", "network.latency_ms=10"], stdout=out, stderr=subprocess.STDOUT)
        seen = []
        try:
            url = url_from(log, r"watch it live at (http://127\.0\.0\.1:\d+/)", launch)
            self.browser.open(url)
            self.browser.wait_for(lambda s: s["tick"] != "", timeout=60)
            self.browser.screenshot(os.path.join(ARTEFACTS, "viewer_cao.png"))
            while launch.poll() is None:
                try:
                    s = self.browser.eval(READ_PAGE)
                except RuntimeError:
                    break
                if s["tick"]:
                    seen.append(s)
                time.sleep(0.25)
        finally:
            stop(launch)
        self.assertEqual(launch.returncode, 0, read(log))
        rows = {r["iteration"]: r for r in rows_of(os.path.join(run, "cao_metrics.csv"))}
        self.assertGreaterEqual(len({s["tick"] for s in seen}), 3)
        robots = len([k for k in next(iter(rows.values())) if re.fullmatch(r"x_\d+", k)])
        heights = npy_values(os.path.join(run, "terrain.npy"))
        for s in seen:
            self.assertAlmostEqual(100 * float(s["ratio"]), float(rows[s["tick"]]["coverage_percent"]), delta=1e-9)
            self.assertEqual(int(s["drones"]), robots)
            # The shading runs from the lowest ground to the highest.
            self.assertEqual([float(v) for v in s["range"].split(" ")], [min(heights), max(heights)])


if __name__ == "__main__":
    if CHROMIUM is None:
        print("viewer_test: no chromium (apt-get install chromium): skipped", file=sys.stderr)
        sys.exit(77)
    unittest.main(verbosity=2)
