"""What the plotting tools share before they import matplotlib.

usage_or_help(doc, nargs): --help / -h prints the tool's docstring and exits 0; a wrong number
of arguments prints it to stderr and exits 2 (argparse's convention).

require_matplotlib(soft=False): the `python3` first on PATH may not be Debian's (a pyenv or venv one
without matplotlib). Then the tool runs itself again under /usr/bin/python3 when that one has
matplotlib (deploy/install_deps.sh installs python3-matplotlib there), and otherwise exits 1
naming the interpreter and the fix.
"""
import os
import subprocess
import sys

SYSTEM_PYTHON = "/usr/bin/python3"


def usage_or_help(doc, nargs):
    args = sys.argv[1:]
    if any(a in ("-h", "--help") for a in args):
        print(doc.strip())
        raise SystemExit(0)
    if len(args) != nargs:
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
