#!/usr/bin/env python3
"""Every command README.md and docs/*.md show is run by a test.

The commands are read from the documents themselves: every line of a ```sh block and every
inline `code` span that starts with one of vantage's programs (build/bin/..., build/bench/...,
deploy/..., tests/..., the installed vantage-* executables, cmake, ctest; "… --opt" continues
vantage-launch). Each program must appear in RUNS below, which says where it runs:
  - ("here", ...): this file runs it, as a user would (through its #! line, with the PATH this
    test was given, so a python3 on PATH that is not Debian's is what a tool meets), at a small
    size, and checks its exit code and its output files;
  - ("ctest", NAME, EVIDENCE): the CTest test NAME runs it; NAME must be registered in a
    CMakeLists.txt and EVIDENCE must stand in that test's source (the program's name as the
    test spells it), so the entry cannot outlive the test.
A command shown in the docs that no entry covers fails the test, naming the document.

Usage: commands_test.py BUILD_DIR SOURCE_DIR DOMAIN|auto   (DOMAIN and DOMAIN + 1 are used)
"""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

BUILD, ROOT, DOMAIN = (None, None, None)
if __name__ == "__main__" and len(sys.argv) >= 4:
    BUILD, ROOT, DOMAIN = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), sys.argv[3]
    if DOMAIN == "auto":  # DOMAIN and DOMAIN + 1 from a block no other test holds meanwhile
        sys.path.insert(0, os.path.join(ROOT, "deploy", "tools"))
        from vantage_python import reserved_domains
        DOMAIN = reserved_domains()
    DOMAIN = int(DOMAIN)
    del sys.argv[1:4]

PROGRAM = re.compile(r"^(build/(bin|bench)/[\w.-]+|deploy/[\w./-]+\.(sh|py)|python3 tests/[\w./-]+|tests/[\w./-]+\.(sh|py)"
                     r"|vantage-[\w-]+|cmake --install|ctest|…|\.\.\.)(\s|$)")


def documents():
    return [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))


def shown_commands():
    """(document, command line) for every command the documents show."""
    out = []
    for doc in documents():
        with open(doc, encoding="utf-8") as f:
            text = f.read()
        lines = []
        for lang, body in re.findall(r"```(\w*)\n(.*?)```", text, re.S):
            if lang in ("sh", "bash", "console", ""):
                lines += [line.strip() for line in body.splitlines()]
        lines += re.findall(r"`([^`\n]+)`", re.sub(r"```.*?```", "", text, flags=re.S))
        for line in lines:
            line = re.sub(r"^S=\S+\s*$", "", line)  # a shell variable the block sets
            if PROGRAM.match(line):
                out.append((os.path.relpath(doc, ROOT), line))
    return out


def program_of(command):
    m = PROGRAM.match(command)
    p = m.group(1)
    return "build/bin/vantage-launch" if p in ("…", "...") else p


def ctest_sources():
    """CTest test name -> the text of the files its registration names (sources and scripts)."""
    tests = {}
    for cm in glob.glob(os.path.join(ROOT, "**", "CMakeLists.txt"), recursive=True):
        with open(cm) as f:
            text = f.read()
        folder = os.path.dirname(cm)
        # A test binary built with add_executable and run by add_test(... COMMAND binary ...)
        # (launch_integration_test's five entries): its sources are the entry's.
        binaries = {m.group(1): m.group(2) for m in re.finditer(r"add_executable\((\w+) ([^)]*)\)", text)}
        for m in re.finditer(r"(?:vantage_add_test\(|add_test\(NAME )(\w+)(.*?)\n\S", text + "\nx", re.S):
            name, body = m.group(1), m.group(2)
            command = re.search(r"COMMAND (\w+)", body)
            if command and command.group(1) in binaries:
                body += " " + binaries[command.group(1)]
            files = re.findall(r"([\w./{}$-]+\.(?:cpp|py|sh))", body)
            blob = body
            for rel in files:
                rel = rel.replace("${CMAKE_CURRENT_SOURCE_DIR}", folder).replace("${PROJECT_SOURCE_DIR}", ROOT)
                path = rel if os.path.isabs(rel) else os.path.join(folder, rel)
                if os.path.exists(path):
                    with open(path, errors="replace") as f:
                        blob += f.read()
            tests[name] = blob
    return tests


# program -> where it runs. "here" entries name the test method of Commands below.
RUNS = {
    "deploy/run_paper.sh": ("here", "test_run_paper"),
    "deploy/run_tests.sh": ("ci", ".ci/run"),  # CI runs it: .ci/run must call it
    "deploy/install_deps.sh": ("here", "test_run_paper"),  # run_paper.sh runs it first
    "deploy/build.sh": ("here", "test_run_paper"),
    "build/bin/vantage-launch": ("here", "test_launch_forms"),
    "deploy/run_comparison.sh": ("here", "test_comparison"),
    "deploy/tools/compare_runs.py": ("here", "test_comparison"),
    "deploy/tools/plot_run.py": ("here", "test_plot_and_describe"),
    "deploy/tools/vantage_run.py": ("here", "test_plot_and_describe"),
    "deploy/tools/realtime_table.py": ("here", "test_realtime_table"),
    "deploy/tools/cao_table.py": ("here", "test_cao_table"),
    "deploy/tools/sample_dems.py": ("here", "test_sample_dems"),
    "deploy/tools/fault_campaign.py": ("ctest", "fault_campaign_short", "fault_campaign.py"),
    "build/bin/vantage-reconstruct": ("ctest", "reconstruct_test", "vantage-reconstruct"),
    "vantage-reconstruct": ("ctest", "reconstruct_test", "vantage-reconstruct"),
    "deploy/tools/plot_reconstruction.py": ("ctest", "reconstruct_test", "plot_reconstruction.py"),
    "deploy/tools/compare_maps.py": ("ctest", "reconstruct_test", "compare_maps.py"),
    "tests/tools/reconstruct_test.py": ("ctest", "reconstruct_test", "reconstruct_test.py"),
    "deploy/tools/scale_report.py": ("here", "test_every_tool_says_how_to_use_it"),
    "deploy/pki/make_pki.sh": ("ctest", "launch_security", "make_pki.sh"),
    "deploy/netns/run_multihost.sh": ("ctest", "launch_multihost", "run_multihost.sh"),
    "deploy/netns/hosts.sh": ("ctest", "launch_multihost", "run_multihost.sh"),
    "build/bin/vantage-view": ("ctest", "viewer_browser_test", "vantage-view"),
    "build/bin/vantage-intruder": ("ctest", "launch_security", "vantage-intruder"),
    "build/bench/core_bench": ("ctest", "core_bench_smoke", "core_bench"),
    "build/bench/cao_bench": ("ctest", "cao_bench_smoke", "cao_bench"),
    "build/bench/wal_bench": ("ctest", "wal_bench_smoke", "wal_bench"),
    "build/bench/lockstep_bench": ("here", "test_benches"),
    "build/bench/gap_cost_bench": ("here", "test_benches"),
    "python3 tests/bench/viewer_cost.py": ("here", "test_every_tool_says_how_to_use_it"),
    "vantage-launch": ("here", "test_launch_forms"),  # the installed name of build/bin/vantage-launch
    "vantage-view": ("ctest", "viewer_browser_test", "vantage-view"),
    "vantage-intruder": ("ctest", "launch_security", "vantage-intruder"),
    "vantage-standin": ("ctest", "launch_realtime", "vantage-standin"),
    "vantage-coordinator": ("ctest", "launch_runs", "vantage-coordinator"),
    "vantage-simulator": ("ctest", "launch_runs", "vantage-simulator"),
    "vantage-agent": ("ctest", "launch_runs", "vantage-agent"),
    "vantage-launch:": None,  # the start of what vantage-launch prints, not a command
    "cmake --install": ("ctest", "install_package_test", "cmake --install"),
    "ctest": ("here", "test_unit_label"),
}


def run(cmd, timeout=600, **kw):
    """Runs cmd from the repository root with this test's environment; returns the result."""
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout, **kw)


class Commands(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="vantage_commands_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def ok(self, r, what):
        self.assertEqual(r.returncode, 0, f"{what}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}")

    def test_every_shown_command_is_run_by_a_test(self):
        tests = ctest_sources()
        shown = shown_commands()
        self.assertGreater(len(shown), 60)
        missing = [f"{doc} shows `{cmd}`" for doc, cmd in shown if program_of(cmd) not in RUNS]
        self.assertEqual(missing, [], f"commands no test runs (add them to RUNS in {__file__})")
        for doc, cmd in shown:
            prog = program_of(cmd)
            entry = RUNS[prog]
            if entry is None:
                continue
            if entry[0] == "ci":
                with open(os.path.join(ROOT, entry[1])) as f:
                    self.assertIn(prog, f.read(), f"{entry[1]} does not run {prog}")
            elif entry[0] == "here":
                self.assertTrue(hasattr(self, entry[1]), f"RUNS[{prog}] names no test method {entry[1]}")
            else:
                _, name, evidence = entry
                self.assertIn(name, tests, f"RUNS[{prog}]: no CTest test {name}")
                self.assertIn(evidence, tests[name], f"RUNS[{prog}]: {name} does not run {evidence}")

    def test_run_paper(self):
        out = os.path.join(ROOT, "runs", "angle_aware_paper")
        r = run(["deploy/run_paper.sh", "--set", "time.duration_s=5", "--domain", str(DOMAIN), "--no-plots"])
        self.ok(r, "deploy/run_paper.sh")
        self.assertIn("mission complete", r.stdout)
        with open(os.path.join(out, "summary.json")) as f:
            self.assertTrue(json.load(f)["completed"])

    def test_launch_forms(self):
        launch = os.path.join(BUILD, "bin", "vantage-launch")
        for args in (["--print-config", "deploy/scenarios/example_five_drones.yaml"],
                     ["--print-config", "--mission", "angle_aware"], ["--print-config", "--mission", "cao"],
                     ["--scenario-reference"]):
            self.ok(run([launch] + args), "vantage-launch " + " ".join(args))
        with open(os.path.join(ROOT, "docs", "scenarios.md"), encoding="utf-8") as f:
            self.assertEqual(run([launch, "--scenario-reference"]).stdout, f.read(),
                             "docs/scenarios.md is not what vantage-launch --scenario-reference prints")
        # The real DEM at its real size (README): a few iterations in process, K and alpha derived.
        out = os.path.join(self.tmp, "jacksboro")
        r = run([launch, "deploy/scenarios/cao_jacksboro_m10.yaml", "--in-process", "--no-plots", "--out", out,
                 "--set", "run.iterations=3"])
        self.ok(r, "cao_jacksboro_m10 --in-process")
        self.assertNotIn("warning", r.stdout + r.stderr)
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual((summary["alpha"], summary["alpha_derived"], summary["warnings"]), (3000.0, True, []))
        for scenario in ("example_five_drones", "example_terrain_file"):
            out = os.path.join(self.tmp, scenario)
            r = run([launch, f"deploy/scenarios/{scenario}.yaml", "--out", out, "--domain", str(DOMAIN + 1),
                     "--no-plots", "--set", "time.duration_s=3" if scenario == "example_five_drones" else
                     "run.iterations=5"])
            self.ok(r, scenario)

    def test_comparison(self):
        r = run(["deploy/run_comparison.sh", "--domain", str(DOMAIN), "--set", "time.duration_s=10", "--set",
                 "output.angle_times_s=[5]", "--set", "output.snapshot_times_s=[0,10]", "--no-plots"])
        self.ok(r, "deploy/run_comparison.sh")
        for png in ("compare_angles_t5.png", "compare_share_5d.png", "compare_J.png"):
            self.assertGreater(os.path.getsize(os.path.join(ROOT, "runs", "comparison", png)), 10000, png)

    def test_the_launchers_plots_of_a_run_dir_with_a_quote_and_a_space(self):
        # The launcher's own plot step (no --no-plots): the run directory is one argument to the
        # plot tool, whatever its name holds (it was a shell command line, which a quote broke).
        out = os.path.join(self.tmp, "it's a \"run\" $HOME")
        r = run([os.path.join(BUILD, "bin", "vantage-launch"), "deploy/scenarios/angle_aware_paper.yaml", "--out", out,
                 "--in-process", "--plots", "png", "--set", "time.duration_s=4", "--set",
                 "output.snapshot_times_s=[0,4]", "--set", "output.angle_times_s=[2]"])
        self.ok(r, "vantage-launch with plots")
        self.assertNotIn("plots failed", r.stdout + r.stderr)
        self.assertGreaterEqual(len(glob.glob(os.path.join(glob.escape(out), "*.png"))), 3, os.listdir(out))

    def test_plot_and_describe(self):
        out = os.path.join(self.tmp, "plotted")
        self.ok(run([os.path.join(BUILD, "bin", "vantage-launch"), "deploy/scenarios/angle_aware_paper.yaml", "--out",
                     out, "--domain", str(DOMAIN + 1), "--in-process", "--no-plots", "--set", "time.duration_s=4",
                     "--set", "output.snapshot_times_s=[0,4]", "--set", "output.angle_times_s=[2]"]), "in-process run")
        r = run(["deploy/tools/plot_run.py", out, "--formats", "png,svg"])
        self.ok(r, "plot_run.py")
        pngs = glob.glob(os.path.join(out, "*.png"))
        self.assertGreaterEqual(len(pngs), 3, pngs)
        r = run(["deploy/tools/vantage_run.py", out])
        self.ok(r, "vantage_run.py")
        self.assertIn("angle_aware run, 80 rows, 3 drones, 2 snapshots", r.stdout)
        self.assertIn("column t_s [s]", r.stdout)
        # Again under a python3 first on PATH that has no numpy or matplotlib (a pyenv or venv
        # one): a copy of Debian's interpreter run with -S (no site packages) stands in for it.
        # The tools run themselves again under /usr/bin/python3, which has both.
        fake = os.path.join(self.tmp, "bare_python")
        os.makedirs(fake, exist_ok=True)
        shutil.copy("/usr/bin/python3", os.path.join(fake, "python3-bare"))
        with open(os.path.join(fake, "python3"), "w") as f:
            f.write(f'#!/bin/sh\nexec {fake}/python3-bare -S "$@"\n')
        os.chmod(os.path.join(fake, "python3"), 0o755)
        env = dict(os.environ, PATH=fake + os.pathsep + os.environ.get("PATH", ""))
        self.assertNotEqual(run(["python3", "-c", "import numpy"], env=env).returncode, 0, "the bare python has numpy")
        for cmd in (["deploy/tools/vantage_run.py", out], ["deploy/tools/plot_run.py", out]):
            r = run(cmd, env=env)
            self.ok(r, " ".join(cmd) + " under a python3 without numpy")
        self.assertIn("3 drones", run(["deploy/tools/vantage_run.py", out], env=env).stdout)

    def test_realtime_table(self):
        out = os.path.join(self.tmp, "rt_table")
        r = run(["deploy/tools/realtime_table.py", "--rate", "10", "--latency", "0", "--loss", "0", "--domain",
                 str(DOMAIN), "--out", out, "--set", "time.duration_s=4"])
        self.ok(r, "realtime_table.py")
        with open(os.path.join(out, "table.json")) as f:
            table = json.load(f)
        self.assertEqual(len(table["cells"]), 1)
        self.assertFalse(table["cells"][0].get("failed"), table["cells"][0])
        self.assertTrue(os.path.exists(os.path.join(out, "table.md")))
        self.assertGreater(os.path.getsize(os.path.join(out, "realtime_J.png")), 5000)

    def test_cao_table(self):
        out = os.path.join(self.tmp, "cao_table")
        r = run(["deploy/tools/cao_table.py", "--seeds", "1", "--optimizers", "cao", "--iterations", "5", "--out", out,
                 "deploy/scenarios/cao_iv1_1.yaml"])
        self.ok(r, "cao_table.py")
        self.assertIn("cao_iv1_1", r.stdout)
        # --robots: a row per team size, each with its own default budget (300 + 6M + 1).
        r = run(["deploy/tools/cao_table.py", "--seeds", "1", "--optimizers", "cao", "--robots", "1,2", "--set",
                 "run.iterations=0", "--set", "optimizer.L=3", "--out", out, "deploy/scenarios/cao_iv1_1.yaml"],
                timeout=900)
        self.ok(r, "cao_table.py --robots")
        self.assertIn("cao, 1 robots, 303 it.", r.stdout)
        self.assertIn("cao, 2 robots, 303 it.", r.stdout)
        with open(os.path.join(out, "cao_iv1_1_r2_cao_s1", "summary.json")) as f:
            summary = json.load(f)
        self.assertEqual(len(summary["final_positions"]), 2)
        r = run(["deploy/tools/cao_table.py", "--robots", "4,x", "deploy/scenarios/cao_iv1_1.yaml"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--robots 4,x", r.stderr)

    def test_sample_dems(self):
        # The shipped real DEMs are what the tool makes from Debian's matplotlib sample data.
        out = os.path.join(self.tmp, "dems")
        r = run(["deploy/tools/sample_dems.py", "--out", out])
        self.ok(r, "sample_dems.py")
        for name in ("jacksboro_80m.pgm", "topobathy_2450m.asc"):
            with open(os.path.join(out, name), "rb") as a, \
                    open(os.path.join(ROOT, "deploy", "scenarios", "terrain", name), "rb") as b:
                self.assertEqual(a.read(), b.read(), f"{name} differs from what sample_dems.py makes")
        self.assertIn("375 x 397 cells", r.stdout)

    def test_benches(self):
        # One benchmark of each, the smallest: that they start, run and report.
        for bench, pick in (("lockstep_bench", "RawPingPong"), ("gap_cost_bench", "range:10000/guard:0")):
            r = run([os.path.join(BUILD, "bench", bench), f"--benchmark_filter={pick}"], timeout=300)
            self.ok(r, bench)
            self.assertIn(pick.split("/")[0], r.stdout)

    def test_unit_label(self):
        # What docs/development.md shows, from the build directory: the unit tests alone.
        r = subprocess.run(["ctest", "-L", "unit"], cwd=BUILD, capture_output=True, text=True, timeout=600)
        self.ok(r, "ctest -L unit")
        passed = re.search(r"100% tests passed, 0 tests failed out of (\d+)", r.stdout)
        self.assertIsNotNone(passed, r.stdout[-1500:])
        self.assertGreaterEqual(int(passed.group(1)), 5)
        self.assertNotIn("launch_", r.stdout)

    def test_every_tool_says_how_to_use_it(self):
        tools = sorted(glob.glob(os.path.join(ROOT, "deploy", "tools", "*.py")))
        tools.append(os.path.join(ROOT, "tests", "bench", "viewer_cost.py"))
        for tool in tools:
            if os.path.basename(tool) == "vantage_python.py":
                continue  # a module of the tools, not a command
            self.assertTrue(os.access(tool, os.X_OK), f"{tool} is not executable")
            r = run([tool, "--help"], timeout=60)
            self.ok(r, f"{tool} --help")
            self.assertGreater(len(r.stdout), 80, f"{tool} --help printed almost nothing")


if __name__ == "__main__":
    if BUILD is None:
        raise SystemExit(__doc__)
    unittest.main()
