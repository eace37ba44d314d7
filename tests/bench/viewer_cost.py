#!/usr/bin/env python3
"""What watching costs a mission: the paper scenario's lockstep ticks per second (summary.json)
without a viewer, with vantage-launch --view and no browser, and with a headless Chromium page
open on it the whole run (tests/integration/viewer_test.py's DevTools driver). Nothing is
asserted; the figures go in docs/speed.md.

Usage: viewer_cost.py BIN_DIR SOURCE_DIR DOMAIN [RUNS]   (RUNS per configuration, default 3)
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

if len(sys.argv) >= 2 and sys.argv[1] in ("-h", "--help"):
    print(__doc__.strip())
    sys.exit(0)
if len(sys.argv) < 4:
    print(__doc__.strip(), file=sys.stderr)
    sys.exit(2)
BIN, SRC, DOMAIN = sys.argv[1], sys.argv[2], int(sys.argv[3])
RUNS = int(sys.argv[4]) if len(sys.argv) > 4 else 3
sys.argv[1:] = [BIN, SRC, "/tmp", str(DOMAIN)]
sys.path.insert(0, os.path.join(SRC, "tests", "integration"))
import viewer_test  # noqa: E402  (its Browser and url_from)

PAPER = os.path.join(SRC, "deploy", "scenarios", "angle_aware_paper.yaml")


def run(tmp, k, view, browser):
    out = os.path.join(tmp, f"run{k}")
    log = os.path.join(tmp, f"run{k}.log")
    args = [os.path.join(BIN, "vantage-launch"), PAPER, "--no-plots", "--out", out, "--domain", str(DOMAIN)]
    if view:
        args.append("--view=0")
    with open(log, "w") as f:
        p = subprocess.Popen(args, stdout=f, stderr=subprocess.STDOUT)
    if browser is not None:
        browser.open(viewer_test.url_from(log, r"watch it live at (http://127\.0\.0\.1:\d+/)", p))
    p.wait()
    if p.returncode != 0:
        sys.exit(f"run {k} failed: see {log}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)["ticks_per_second"]


def main():
    tmp = tempfile.mkdtemp(prefix="vantage_viewer_cost_")
    browser = viewer_test.Browser(tmp)
    try:
        results = {}
        k = 0
        for name, view, use_browser in (("no viewer", False, False), ("--view, no browser", True, False),
                                        ("--view, a browser watching", True, True)):
            tps = []
            for _ in range(RUNS):
                tps.append(run(tmp, k, view, browser if use_browser else None))
                k += 1
                if use_browser:
                    browser.open("about:blank")
            results[name] = tps
            print(f"{name:28s} ticks/s: " + ", ".join(f"{t:.0f}" for t in tps) +
                  f"  (mean {statistics.mean(tps):.0f})", flush=True)
    finally:
        browser.close()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
