"""What the plotting tools share before they import matplotlib.

usage_or_help(doc, nargs, most=None): --help / -h prints the tool's docstring and exits 0; a
wrong number of arguments (nargs, or nargs..most) prints it to stderr and exits 2 (argparse's
convention).

require_matplotlib(soft=False): the `python3` first on PATH may not be Debian's (a pyenv or venv one
without matplotlib). Then the tool runs itself again under /usr/bin/python3 when that one has
matplotlib (deploy/install_deps.sh installs python3-matplotlib there), and otherwise exits 1
naming the interpreter and the fix.

paths_by_time(ax, run, steps): every drone's path, coloured by `steps` (time or iteration), its
start (dot) and end (triangle) marked and numbered; returns what a colour bar needs.

run_dir_and_formats(argv, tool): RUN_DIR [--formats png,pdf,svg] of a plotting tool (exit 2 naming a
bad argument); save(fig, run_dir, stem, formats) writes one figure in each format and closes it.

reserved_domains(): the first of DOMAIN_BLOCK (4) DDS domain ids that no other process using it (the
suite's Python tests, a campaign with --domain auto) holds while this one runs: block k of 4..99
is held by an flock on $TMPDIR/vantage-test-domains-4-4-K.lock for the life of the process (the C++
tests' blocks are 100..223: tests/test_domains.hpp). With every block held, the pid's block is
shared, and it says so on stderr.
"""
import os
import subprocess
import sys

SYSTEM_PYTHON = "/usr/bin/python3"
DOMAIN_FIRST, DOMAIN_BLOCK, DOMAIN_BLOCKS = 4, 4, 24
_held = {}


def reserved_domains():
    if "block" in _held:
        return _held["block"]
    import fcntl
    import tempfile
    start = os.getpid() % DOMAIN_BLOCKS
    for i in range(DOMAIN_BLOCKS):
        k = (start + i) % DOMAIN_BLOCKS
        path = os.path.join(tempfile.gettempdir(), f"vantage-test-domains-{DOMAIN_FIRST}-{DOMAIN_BLOCK}-{k}.lock")
        f = open(path, "a")  # not inherited by the programs it starts (PEP 446)
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _held["file"], _held["block"] = f, DOMAIN_FIRST + k * DOMAIN_BLOCK
        return _held["block"]
    print(f"test domains: all {DOMAIN_BLOCKS} blocks of {DOMAIN_BLOCK} from {DOMAIN_FIRST} are held; "
          f"sharing block {start}", file=sys.stderr)
    _held["block"] = DOMAIN_FIRST + start * DOMAIN_BLOCK
    return _held["block"]


def usage_or_help(doc, nargs, most=None):
    args = sys.argv[1:]
    if any(a in ("-h", "--help") for a in args):
        print(doc.strip())
        raise SystemExit(0)
    if not nargs <= len(args) <= (nargs if most is None else most):
        print(doc.strip(), file=sys.stderr)
        raise SystemExit(2)
    return args


def require_matplotlib(soft=False):
    """soft: return False (instead of exiting) when no interpreter here has matplotlib."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
        return True
    except ImportError as e:
        missing = e.name
    me = os.path.realpath(sys.executable)
    if (os.path.exists(SYSTEM_PYTHON) and os.path.realpath(SYSTEM_PYTHON) != me and
            subprocess.run([SYSTEM_PYTHON, "-c", "import matplotlib, numpy"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON, os.path.abspath(sys.argv[0])] + sys.argv[1:])
    if soft:
        return False
    raise SystemExit(f"{os.path.basename(sys.argv[0])}: {sys.executable} has no {missing}; "
                     f"install it (apt-get install python3-matplotlib python3-numpy, as "
                     f"deploy/install_deps.sh does) or run the tool with a python3 that has it")


FORMATS = ("png", "pdf", "svg")


def run_dir_and_formats(argv, tool):
    """RUN_DIR and the plot formats (default png) from argv; exits 2 naming a bad argument."""
    run_dir, formats, i = None, ["png"], 0
    while i < len(argv):
        a = argv[i]
        if a == "--formats" or a.startswith("--formats="):
            value = a.split("=", 1)[1] if "=" in a else (argv[i + 1] if i + 1 < len(argv) else "")
            i += 1 if "=" in a else 2
            formats = [f.strip() for f in value.split(",") if f.strip()]
            if not formats or any(f not in FORMATS for f in formats):
                print(f"{tool}: --formats {value}: each must be one of {', '.join(FORMATS)}", file=sys.stderr)
                raise SystemExit(2)
            continue
        if a.startswith("-") or run_dir is not None:
            print(f"{tool}: {a}: " + ("unknown option" if a.startswith("-") else "one run directory only") +
                  " (--help)", file=sys.stderr)
            raise SystemExit(2)
        run_dir, i = a, i + 1
    if run_dir is None:
        print(f"{tool}: a run directory is required (--help)", file=sys.stderr)
        raise SystemExit(2)
    return run_dir, formats


def save(fig, run_dir, stem, formats):
    """The figure as RUN_DIR/STEM.FORMAT for each format (PNG at 150 dpi; PDF and SVG keep text as
    text), then closed."""
    import matplotlib.pyplot as plt
    for f in formats:
        fig.savefig(os.path.join(run_dir, f"{stem}.{f}"), dpi=150 if f == "png" else None)
    plt.close(fig)


def publication_style(matplotlib):
    """Text as text in vector files, and one font size for labels, titles and legends."""
    matplotlib.rcParams.update({"pdf.fonttype": 42, "svg.fonttype": "none", "font.size": 9,
                                "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8})


def paths_by_time(ax, run, steps, lw=1.2):
    """Each drone's path on `ax`, coloured by `steps` with one norm for all; returns the last
    LineCollection (for fig.colorbar)."""
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize
    norm = Normalize(vmin=float(steps[0]), vmax=float(max(steps[-1], steps[0] + 1)))
    lc = None
    for i in range(1, run.drones + 1):
        x, y = run.metrics[f"x_{i}"], run.metrics[f"y_{i}"]
        pts = np.column_stack([x, y]).reshape(-1, 1, 2)
        lc = LineCollection(np.concatenate([pts[:-1], pts[1:]], axis=1), cmap="plasma", norm=norm, lw=lw)
        lc.set_array(steps[:-1])
        ax.add_collection(lc)
        ax.plot(x[0], y[0], "ko", ms=4, label="start" if i == 1 else None)
        ax.plot(x[-1], y[-1], "k^", ms=5, label="end" if i == 1 else None)
        for at in (0, -1):
            ax.annotate(str(i), (x[at], y[at]), xytext=(3, 3), textcoords="offset points", fontsize=7)
    return lc
