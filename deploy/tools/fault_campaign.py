#!/usr/bin/env python3
"""Randomised fault campaign (the method of Jepsen and of FoundationDB's simulation testing).

Each seed draws one schedule: a mission (the angle-aware paper scenario or the cao IV.1.1 case,
shortened), and one to three faults from: SIGKILL of an agent (with or without a restart), of
the coordinator, of the simulator (both are restarted from their logs by the launcher), a pause
of any process (SIGSTOP, then SIGCONT), samples lost on receipt (network.loss), and a second
mission on the same DDS domain; besides, one angle-aware schedule in five has a rogue peer that
knows the mission id (vantage-intruder, plain mode): an outsider that commands every drone, or a
forger that joins the running mission and speaks in every other role (future poses, a clock and
metrics saying "done", a drone's state, patches with stop_tick, 5 MB poses); and, drawn apart,
one schedule in five of either mission has an RTPS forger from the start (vantage-intruder --as
gap-forger: no participant of the mission, it reads GUIDs and ports from the clear discovery data
and forges, every 20 ms from a plain UDP socket, a GAP for 1..10^6 and a HEARTBEAT at 5,000 for
every writer of every vantage process, restarted and renewed ones as they appear; half of them
first hear every participant's announcement on an unused initial peer's port and replay it from
that socket, so the guard admits them, and send HEARTBEATs at 10^9 instead); and, drawn apart
in one schedule in seven or so, a discovery flood (vantage-intruder --as participant-flood: 10^4
invented participants announced from one socket, ten rounds); in one in ten, an insider who
says a drone is done from before the mission starts (vantage-intruder --as done-insider); and, each
drawn apart in one schedule in five, an agent killed before the first tick (with or without a
restart), an agent paused for 3-12 s (longer than the lease: dropped, taken back, or still
paused at the end), and a killed coordinator or simulator whose log loses its last 1-50 records
with 0-40 bytes of the first left torn (a power cut), and a second launcher started on the
same run directory while the mission flies (it must refuse, exit 2, naming the first). The schedule
runs as real processes through vantage-launch, and the invariants are checked after it:

  - no hang: the launcher ends before the deadline (else it is killed, and that is a violation);
  - exit 0 means a complete run: summary.json says completed, the angle-aware minimum separation
    is at least safety.d_ca_m, the cao run has 0 terrain constraint violations;
  - a failure names its cause: a process and what its log says (never "the mission hung");
    only a schedule that leaves no agent of a cao mission alive may fail, and must, and one
    whose lost log tail took ticks nobody says again may fail, naming them ("the run cannot go
    on"), never by a stall;
  - no orphan: no process of the run's mission id is left once the launcher has ended;
  - recoverable schedules (no agent killed, pauses under a quarter of the lease — an agent's
    liveliness lease is half of it —, any loss, any coordinator or simulator kill, a rogue peer,
    all of whose commands must be dropped, an RTPS forger) give the crash-free result to the byte: metrics.csv
    (or cao_metrics.csv) equal to the in-process run's;
  - a second mission on the same domain completes with the same, correct result.

With --real-time every schedule flies in real time (time.mode: real_time, at --rate, 5 by
default): the same draws, and the same invariants but two. No run is owed the in-process bytes
(nothing in real time is: the wall clock decides where a flight ends), and the angle-aware
separation is the one at every physics step (min_separation_physics_m); a second mission on
the domain must complete, correct by those invariants.

Usage:
  deploy/tools/fault_campaign.py [--seeds N] [--first S] [--out DIR] [--domain D|auto] [--keep]
                                 [--real-time [--rate R]]
Prints one line per schedule and a summary; writes DIR/campaign.json. Exit 1 when any invariant
was violated. Needs a build (build/bin).
"""
import argparse
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "build", "bin")
LAUNCH = os.path.join(BIN, "vantage-launch")
PAPER = os.path.join(ROOT, "deploy", "scenarios", "angle_aware_paper.yaml")
CAO = os.path.join(ROOT, "deploy", "scenarios", "cao_iv1_1.yaml")
D_CA = 0.5
LEASE_S = 2.0


def draw(seed):
    """One schedule from `seed`: a dict that says everything the run does."""
    rng = random.Random(seed)
    mission = "cao" if rng.random() < 0.3 else "angle_aware"
    sched = {"seed": seed, "mission": mission, "faults": [], "pauses": [], "loss": 0.0, "twin": False, "rogue": False,
             "gap_forger": False}
    if mission == "angle_aware":
        sched["length"] = 60.0  # simulated seconds (1200 ticks)
        agents = 3
        span = (3.0, 55.0)
    else:
        sched["length"] = 40  # CAO iterations
        agents = 4
        span = (2, 36)
    for _ in range(rng.randint(1, 3)):
        kind = rng.choice(["agent", "agent", "coordinator", "simulator", "pause", "loss", "twin"])
        if kind == "agent":
            a = rng.randint(1, agents)
            t = round(rng.uniform(*span), 2) if mission == "angle_aware" else rng.randint(*span)
            f = {"kill": f"agent {a}", "at": t}
            if rng.random() < 0.5:
                f["restart_at"] = round(t + rng.uniform(1.0, 4.0), 2) if mission == "angle_aware" else t + rng.randint(1, 3)
            sched["faults"].append(f)
        elif kind in ("coordinator", "simulator"):
            t = round(rng.uniform(*span), 2) if mission == "angle_aware" else rng.randint(*span)
            sched["faults"].append({"kill": kind, "at": t})
        elif kind == "pause":
            target = rng.choice(["coordinator", "simulator", "agent 1", f"agent {agents}"])
            sched["pauses"].append({"target": target, "after_s": round(rng.uniform(0.2, 1.0), 2),
                                    "for_s": round(rng.uniform(0.1, 1.2), 2)})
        elif kind == "loss":  # both missions repair their lost samples
            sched["loss"] = rng.choice([0.02, 0.05])
        else:
            sched["twin"] = mission == "angle_aware"
    # Drawn from a stream of its own, so the other draws of a seed stay what they were. A flood
    # of samples on a per-drone topic evicts the agents' own from the readers' keep-last history;
    # both lockstep missions repair that, and both face the forger too (docs/faults.md).
    rogue_rng = random.Random(seed * 7919 + 1)
    sched["rogue"] = rogue_rng.choice(["outsider", "forger"]) if rogue_rng.random() < 0.2 else False
    # The RTPS forger: a stream of its own too (common/dds/rtps_guard.hpp refuses its datagrams).
    sched["gap_forger"] = random.Random(seed * 104729 + 5).random() < 0.2
    # Half of them first replay (forge) every participant's announcement from their socket, which
    # the guard then admits as another of that participant's (it cannot tell): their HEARTBEATs
    # say 10^9 and must be dropped by the HEARTBEAT bound, their GAPs by the GAP bounds.
    if sched["gap_forger"]:
        sched["gap_forger"] = "replaying" if random.Random(seed * 104729 + 6).random() < 0.5 else "plain"
    # A discovery flood (a stream of its own): from one socket, 10^4 participants invented from
    # a copy of a process's announcement, ten rounds a second apart (the guard binds four live
    # ones to a socket and drops the rest: docs/faults.md).
    sched["participant_flood"] = random.Random(seed * 104729 + 7).random() < 0.15
    # An insider who says a drone is done before the mission starts (vantage-intruder --as
    # done-insider: plain mode, anyone may write a drone's partition), a stream of its own: the
    # agent's first state is ready, so no process takes the insider for the drone's agent.
    insider = random.Random(seed * 104729 + 8)
    sched["done_insider"] = insider.randint(1, agents) if insider.random() < 0.1 else 0
    # Issue 28's kinds, each from a stream of its own: an agent killed before the first tick
    # (the team starts without it after run.boot_wait_s; a restart lets it join), an agent
    # paused for longer than the lease (dropped, taken back when it goes on, or still paused when
    # the mission ends), and a killed coordinator or simulator whose log loses its tail (a power
    # cut): the run resumes, or fails at once naming the lost ticks.
    boot = random.Random(seed * 15485863 + 11)
    if boot.random() < 0.2:
        f = {"kill": f"agent {boot.randint(1, agents)}", "at": 0, "boot": True}
        if boot.random() < 0.5:
            f["restart_at"] = 0.05 if mission == "angle_aware" else 1
        sched["faults"].append(f)
    long_pause = random.Random(seed * 32452843 + 17)
    if long_pause.random() < 0.2:
        sched["pauses"].append({"target": f"agent {long_pause.randint(1, agents)}",
                                "after_s": round(long_pause.uniform(0.2, 1.0), 2),
                                "for_s": round(long_pause.uniform(3.0, 12.0), 2)})
    # A second launcher on the same run directory while the mission flies: it must refuse
    # (exit 2, naming the first) and leave the first's record untouched.
    sched["shared_out"] = random.Random(seed * 67867967 + 29).random() < 0.2
    tail = random.Random(seed * 49979687 + 23)
    if tail.random() < 0.2:
        t = round(tail.uniform(*span), 2) if mission == "angle_aware" else tail.randint(*span)
        sched["faults"].append({"kill": tail.choice(["coordinator", "simulator"]), "at": t,
                                "lose_records": tail.choice([1, 1, 2, 5, 9, 50]), "torn_bytes": tail.randint(0, 40)})
    return sched


def lost_tail(sched):
    """A coordinator or simulator whose log loses its tail: resuming may be impossible."""
    return any(f.get("lose_records", 0) > 0 for f in sched["faults"])


def recoverable(sched):
    """The crash-free result is owed to the byte: nothing a drone's flight depends on was lost."""
    if any(f["kill"].startswith("agent") for f in sched["faults"]):
        return False
    # A pause longer than the lease makes the others declare the process lost; under that it is
    # only a delay.
    return all(p["for_s"] < LEASE_S / 4 for p in sched["pauses"])


def must_fail(sched):
    """A cao schedule that kills every agent and restarts none cannot complete."""
    if sched["mission"] != "cao":
        return False
    killed = {f["kill"] for f in sched["faults"] if f["kill"].startswith("agent") and "restart_at" not in f}
    return len(killed) == 4


def launch_args(sched, out, domain, mission_id):
    if sched["mission"] == "angle_aware":
        a = [LAUNCH, PAPER, "--set", f"time.duration_s={sched['length']}"]
    else:
        a = [LAUNCH, CAO, "--set", f"run.iterations={sched['length']}"]
    a += ["--out", out, "--domain", str(domain), "--mission-id", mission_id, "--no-plots"]
    if sched.get("rate"):
        a += ["--real-time", "--set", f"time.rate={sched['rate']}"]
    if sched["loss"] > 0:
        a += ["--set", f"network.loss={sched['loss']}", "--set", f"network.seed={sched['seed']}"]
    when = "at_s" if sched["mission"] == "angle_aware" else "at_iteration"
    tails = []
    for f in sched["faults"]:
        if f["kill"].startswith("agent"):
            n = f["kill"].split()[1]
            a += ["--kill-agent", f"{n}@{f['at']}"]
            if "restart_at" in f:
                a += ["--restart-agent", f"{n}@{f['restart_at']}"]
        elif f.get("lose_records"):  # the scenario's form: the command line has no lost tail
            tails.append(f"{{{when}: {f['at']}, kill: {f['kill']}, lose_records: {f['lose_records']}, "
                         f"torn_bytes: {f['torn_bytes']}}}")
        else:
            a += [f"--kill-{f['kill']}", str(f["at"])]
    if tails:
        a += ["--set", "faults=[" + ", ".join(tails) + "]"]
    if any(f.get("boot") for f in sched["faults"]):
        a += ["--set", "run.boot_wait_s=2"]
    return a


def processes_of(mission_id):
    """pid → command line of every live (not zombie) process started for `mission_id`."""
    out = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
            with open(f"/proc/{pid}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        # The id as a whole argument: "campaign-11" is a prefix of its twin's "campaign-11-twin".
        if state != "Z" and f" --mission-id {mission_id} " in cmd + " " and "vantage-" in cmd:
            out[int(pid)] = cmd
    return out


def role_pid(mission_id, target):
    needle = {"coordinator": "vantage-coordinator", "simulator": "vantage-simulator"}.get(target)
    if needle is None:
        needle = f"vantage-agent --id {target.split()[1]} "
    for pid, cmd in processes_of(mission_id).items():
        if needle in cmd + " ":
            return pid
    return None


def reference(sched, cache, work):
    """The in-process run of the same scenario, length and mission (cached)."""
    key = (sched["mission"], sched["length"])
    if key not in cache:
        out = os.path.join(work, f"ref_{sched['mission']}_{sched['length']}")
        shutil.rmtree(out, ignore_errors=True)
        if sched["mission"] == "angle_aware":
            a = [LAUNCH, PAPER, "--set", f"time.duration_s={sched['length']}"]
        else:
            a = [LAUNCH, CAO, "--set", f"run.iterations={sched['length']}"]
        a += ["--out", out, "--no-plots", "--in-process"]
        subprocess.run(a, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, timeout=300)
        name = "metrics.csv" if sched["mission"] == "angle_aware" else "cao_metrics.csv"
        with open(os.path.join(out, name), "rb") as f:
            cache[key] = f.read()
    return cache[key]


def run(sched, work, domain, cache, deadline_s=180):
    mid = f"campaign-{sched['seed']}"
    out = os.path.join(work, f"seed_{sched['seed']}")
    shutil.rmtree(out, ignore_errors=True)
    violations = []
    log = open(out + ".out", "w")
    insider = None
    if sched.get("done_insider"):  # before the mission: its 'done' is there when the agents start
        insider = subprocess.Popen([os.path.join(BIN, "vantage-intruder"), "--domain", str(domain), "--mission-id", mid,
                                    "--as", "done-insider", "--own", str(sched["done_insider"]),
                                    "--seconds", str(deadline_s), "--out", out + ".insider.json"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs = [subprocess.Popen(launch_args(sched, out, domain, mid), stdout=log, stderr=subprocess.STDOUT)]
    twin_out = None
    if sched["twin"]:
        twin_out = out + "_twin"
        shutil.rmtree(twin_out, ignore_errors=True)
        twin = {**sched, "faults": [], "loss": 0.0, "pauses": []}
        procs.append(subprocess.Popen(launch_args(twin, twin_out, domain, mid + "-twin"), stdout=open(twin_out + ".out", "w"),
                                      stderr=subprocess.STDOUT))
    rogue = None
    if sched["rogue"]:
        drones = "3" if sched["mission"] == "angle_aware" else "4"
        rogue = subprocess.Popen([os.path.join(BIN, "vantage-intruder"), "--domain", str(domain), "--mission-id", mid,
                                  "--as", sched["rogue"], "--drones", drones, "--target", "1", "--seconds", str(deadline_s),
                                  "--out", out + ".rogue.json"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    gap_forger = None
    if sched.get("gap_forger"):
        replay = ["--replay"] if sched["gap_forger"] == "replaying" else []
        gap_forger = subprocess.Popen([os.path.join(BIN, "vantage-intruder"), "--domain", str(domain), "--as", "gap-forger",
                                       *replay, "--seconds", str(deadline_s), "--out", out + ".gap.json"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    flood = None
    if sched.get("participant_flood"):  # it hears on initial peer 62, the replaying forger on 63
        flood = subprocess.Popen([os.path.join(BIN, "vantage-intruder"), "--domain", str(domain), "--as",
                                  "participant-flood", "--capture-pid", "62", "--participants", "10000",
                                  "--rounds", "10", "--seconds", str(deadline_s), "--out", out + ".flood.json"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    start = time.monotonic()
    metrics = os.path.join(out, "metrics.csv" if sched["mission"] == "angle_aware" else "cao_metrics.csv")
    pauses = sorted(sched["pauses"], key=lambda p: p["after_s"])
    ticking_at = None
    intruding = None  # the second launcher on the same run directory (shared_out)
    while any(p.poll() is None for p in procs) and time.monotonic() - start < deadline_s:
        if ticking_at is None and os.path.exists(metrics) and os.path.getsize(metrics) > 2000:
            ticking_at = time.monotonic()
            if sched.get("shared_out"):
                with open(out + ".shared.out", "w") as shared_log:
                    intruding = subprocess.Popen(launch_args({**sched, "faults": [], "pauses": [], "loss": 0.0,
                                                              "length": 5 if sched["mission"] == "angle_aware" else 3},
                                                             out, domain, mid + "-shared"),
                                                 stdout=shared_log, stderr=subprocess.STDOUT)
        if ticking_at is not None and pauses and time.monotonic() - ticking_at >= pauses[0]["after_s"]:
            p = pauses.pop(0)
            pid = role_pid(mid, p["target"])
            if pid is not None:
                try:  # the process may end meanwhile (the launcher stops a mission that ended)
                    os.kill(pid, signal.SIGSTOP)
                    time.sleep(p["for_s"])
                    os.kill(pid, signal.SIGCONT)
                except ProcessLookupError:
                    pass
        time.sleep(0.02)
    for p in procs:
        if p.poll() is None:
            violations.append("hang: the launcher did not end within %d s" % deadline_s)
            p.kill()
            p.wait()
    for intruder, report in ((rogue, out + ".rogue.json"), (gap_forger, out + ".gap.json"),
                             (flood, out + ".flood.json"), (insider, out + ".insider.json")):
        if intruder is None:
            continue
        intruder.terminate()
        try:
            intruder.wait(timeout=10)
        except subprocess.TimeoutExpired:
            intruder.kill()
            intruder.wait()
        if os.path.exists(report):
            os.remove(report)
    if intruding is not None:
        try:
            intruding.wait(timeout=60)
        except subprocess.TimeoutExpired:
            intruding.kill()
            intruding.wait()
        with open(out + ".shared.out") as f:
            said = f.read()
        os.remove(out + ".shared.out")
        if intruding.returncode != 2 or "is the run directory of another vantage-launch" not in said:
            violations.append(f"a second launcher on the run directory exited {intruding.returncode} instead of "
                              f"refusing: {said.strip()[-200:]}")
    log.close()
    wall = time.monotonic() - start
    time.sleep(0.3)
    left = processes_of(mid)
    if sched["twin"]:
        left.update(processes_of(mid + "-twin"))
    if left:
        violations.append(f"orphans: {sorted(left)}")
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)  # ours: started for this schedule's mission id
            except OSError:
                pass
    rc = procs[0].returncode
    with open(out + ".out") as f:
        text = f.read()
    summary = {}
    try:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        pass
    if rc == 0:
        if not summary.get("completed", False):
            violations.append("exit 0 without a completed summary")
        separation = "min_separation_physics_m" if sched.get("rate") else "min_separation_m"
        if sched["mission"] == "angle_aware" and not summary.get(separation, 0.0) >= D_CA - 1e-9:
            violations.append(f"separation {summary.get(separation)} < d_ca {D_CA}")
        if sched["mission"] == "cao" and summary.get("constraint_violations", -1) != 0:
            violations.append(f"{summary.get('constraint_violations')} terrain constraint violations")
        if must_fail(sched):
            violations.append("exit 0 although every cao agent was killed")
        if recoverable(sched) and not sched.get("rate"):
            with open(metrics, "rb") as f:
                if f.read() != reference(sched, cache, work):
                    violations.append("a recoverable schedule differs from the crash-free run")
    elif rc is not None:
        cause = [l for l in text.splitlines() if "stopping the mission" in l]
        if not cause or "the mission hung" in cause[0] or "did not start" in cause[0]:
            violations.append(f"exit {rc} without a named cause: {cause[0] if cause else text.strip()[-200:]}")
        # A lost log tail may end the run, but only by naming the lost ticks (no stall).
        named_gap = lost_tail(sched) and any("the run cannot go on" in l for l in cause)
        if not must_fail(sched) and not named_gap:
            violations.append(f"exit {rc}: {cause[0] if cause else '?'}")
    if sched["twin"] and procs[1].returncode is not None:
        if procs[1].returncode != 0:
            violations.append(f"the second mission on the domain exited {procs[1].returncode}")
        elif sched.get("rate"):
            try:
                with open(os.path.join(twin_out, "summary.json")) as f:
                    twin_summary = json.load(f)
            except (OSError, ValueError):
                twin_summary = {}
            if not twin_summary.get("completed", False) or not twin_summary.get("min_separation_physics_m", 0.0) >= D_CA - 1e-9:
                violations.append("the second mission on the domain is not complete and separated")
        else:
            with open(os.path.join(twin_out, "metrics.csv"), "rb") as f:
                if f.read() != reference(sched, cache, work):
                    violations.append("the second mission on the domain differs from the crash-free run")
    return {"schedule": sched, "exit": rc, "wall_s": round(wall, 2), "violations": violations, "out": out}


def describe(s):
    parts = [s["mission"] + (f" in real time at rate {s['rate']:g}" if s.get("rate") else "")]
    parts += [f"kill {f['kill']}@{f['at']}" + (" before the first tick" if f.get("boot") else "")
              + (f" losing {f['lose_records']} log records ({f['torn_bytes']} bytes torn)" if f.get("lose_records") else "")
              + (f" restart@{f['restart_at']}" if "restart_at" in f else "") for f in s["faults"]]
    parts += [f"pause {p['target']} {p['for_s']}s" for p in s["pauses"]]
    if s["loss"]:
        parts.append(f"loss {s['loss']:.0%}")
    if s["twin"]:
        parts.append("second mission")
    if s["rogue"]:
        parts.append("rogue " + s["rogue"])
    if s.get("gap_forger"):
        parts.append("RTPS forger" + (" replaying announcements" if s["gap_forger"] == "replaying" else ""))
    if s.get("participant_flood"):
        parts.append("discovery flood")
    if s.get("done_insider"):
        parts.append(f"insider says drone {s['done_insider']} is done")
    if s.get("shared_out"):
        parts.append("second launcher on the run directory")
    return ", ".join(parts)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20, help="schedules to run (default 20)")
    ap.add_argument("--first", type=int, default=1, help="first seed (default 1)")
    ap.add_argument("--out", default="runs/fault_campaign", help="work directory (default runs/fault_campaign)")
    ap.add_argument("--domain", default="auto",
                    help="DDS domain of the runs (0..232), or auto (the default): a block no other "
                         "campaign or test on this machine holds meanwhile (vantage_python.reserved_domains)")
    ap.add_argument("--keep", action="store_true", help="keep the run directories of passing schedules")
    ap.add_argument("--real-time", action="store_true", help="fly every schedule in real time (time.mode: real_time)")
    ap.add_argument("--rate", type=float, default=5.0, help="with --real-time: time.rate (default 5)")
    args = ap.parse_args()
    if args.real_time and not 0 < args.rate <= 100:
        sys.exit("fault_campaign: --rate must be in (0, 100]")
    if not os.access(LAUNCH, os.X_OK):
        sys.exit(f"fault_campaign: {LAUNCH} not found: build vantage first (deploy/build.sh)")
    if args.domain == "auto":
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from vantage_python import reserved_domains
        args.domain = reserved_domains()
    elif re.fullmatch(r"[0-9]{1,3}", args.domain) and 0 <= int(args.domain) <= 232:
        args.domain = int(args.domain)
    else:
        sys.exit(f"fault_campaign: --domain {args.domain}: must be 0..232 or auto")
    if args.seeds < 1:
        sys.exit("fault_campaign: --seeds must be >= 1")
    os.makedirs(args.out, exist_ok=True)
    cache, results, failed = {}, [], 0
    t0 = time.monotonic()
    for i, seed in enumerate(range(args.first, args.first + args.seeds)):
        sched = draw(seed)
        if args.real_time:
            sched["rate"] = args.rate
        r = run(sched, os.path.abspath(args.out), args.domain, cache)
        results.append(r)
        ok = not r["violations"]
        failed += not ok
        print(f"[{i + 1}/{args.seeds}] seed {seed}: {describe(sched)} -> exit {r['exit']}, {r['wall_s']:.1f} s: "
              + ("ok" if ok else "VIOLATED: " + "; ".join(r["violations"])), flush=True)
        if ok and not args.keep:
            shutil.rmtree(r["out"], ignore_errors=True)
            shutil.rmtree(r["out"] + "_twin", ignore_errors=True)
            for suffix in (".out", "_twin.out"):
                if os.path.exists(r["out"] + suffix):
                    os.remove(r["out"] + suffix)
    report = {"seeds": [args.first, args.first + args.seeds - 1], "schedules": len(results), "violated": failed,
              "wall_s": round(time.monotonic() - t0, 1), "results": results}
    with open(os.path.join(args.out, "campaign.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(f"{len(results)} schedules, {failed} with invariant violations, {report['wall_s']} s; "
          f"report: {os.path.join(args.out, 'campaign.json')}")
    print(f"{len(results) - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
