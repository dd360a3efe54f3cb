"""Shared helpers of the drumbeat plot scripts (tools/plots/*.py).

Every script: argparse with --help; a missing, unreadable or wrong input file prints one line
`<script>: error: <file>: <what>; expected <what is allowed>` on stderr and exits 2.
Matplotlib runs with the Agg backend (no display needed).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after use("Agg"))

PROG = os.path.basename(sys.argv[0])


def fail(message):
    """Print one error line and exit 2 (bad input)."""
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(2)


# Fields that must be JSON arrays wherever a script requires them.
LISTS = {"frames", "points", "histograms", "edges", "radial", "axial", "window"}


def load_json(path, subcommand, required):
    """Load the JSON that `drumbeat-analyze <subcommand>` printed; check the top-level fields.

    An array (several grids/windows) is returned as a list of objects, each checked."""
    expected = f"expected the JSON of 'drumbeat-analyze {subcommand}'"
    if not os.path.isfile(path):
        fail(f"{path}: no such file; {expected}")
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        fail(f"{path}: not readable JSON ({e}); {expected}")
    items = data if isinstance(data, list) else [data]
    if not items:
        fail(f"{path}: empty array; {expected}")
    for item in items:
        if not isinstance(item, dict):
            fail(f"{path}: not a JSON object; {expected}")
        missing = [k for k in required if k not in item]
        if missing:
            fail(f"{path}: no field {', '.join(repr(m) for m in missing)}; {expected}")
        for k in LISTS.intersection(required):
            if not isinstance(item[k], list):
                fail(f"{path}: field '{k}' is not an array; {expected}")
    return items


def being_written(path):
    """True when another process holds the exclusive file lock HDF5 takes while it writes a file
    (a run in progress); HDF5 then refuses to open it ("unable to lock file, errno = 11")."""
    import fcntl

    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        os.close(fd)  # releases the lock just taken, if it was


def fail_being_written(path):
    fail(f"the run file {path} is open for writing in another process (a run in progress; "
         "HDF5's file lock is held): wait until it is closed, follow the run on its live stream "
         "(drumbeat-analyze live), or read it now with HDF5_USE_FILE_LOCKING=FALSE in the "
         "environment at your own risk (a file being written may read inconsistent)")


def open_run(path):
    """Open a drumbeat run file (HDF5) read-only; exit 2 if it is missing or not a run file, or
    another process is writing it."""
    import h5py

    if not os.path.isfile(path):
        fail(f"{path}: no such file; expected a drumbeat run file (HDF5, docs/HDF5_LAYOUT.md)")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        if being_written(path):
            fail_being_written(path)
        fail(f"{path}: not an HDF5 file ({e}); expected a drumbeat run file")
    if "meta" not in f or "schema_version" not in f["meta"].attrs:
        fail(f"{path}: no /meta schema_version; expected a drumbeat run file (docs/HDF5_LAYOUT.md)")
    return f


def open_module_run(path):
    """Open a run file with the Python module drumbeat (docs/PYTHON.md; from build/python when it
    is not on PYTHONPATH); exit 2 as open_run does if the file is missing or not a run file."""
    if not os.path.isfile(path):
        fail(f"{path}: no such file; expected a drumbeat run file (HDF5, docs/HDF5_LAYOUT.md)")
    try:
        import drumbeat
    except ImportError:
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        sys.path.insert(0, os.path.join(os.environ.get("BUILD_DIR", os.path.join(root, "build")),
                                        "python"))
        try:
            import drumbeat
        except ImportError as e:
            print(f"{PROG}: error: the Python module drumbeat is not built ({e}); run tools/test",
                  file=sys.stderr)
            sys.exit(1)
    try:
        return drumbeat.open(path)
    except OSError as e:
        if being_written(path):
            fail(str(e))  # the module's own line names the file and what to do
        fail(f"{path}: {e}; expected a drumbeat run file (docs/HDF5_LAYOUT.md)")


def short_run(run_id):
    """First 8 hex digits of a run id (titles)."""
    if isinstance(run_id, bytes):
        run_id = run_id.decode()
    return str(run_id)[:8] if run_id else "?"


def fmt_window(window):
    return f"[{window[0]:.3g}, {window[1]:.3g}) s"


def save(fig, out):
    """Write the figure as PNG; exit 1 if the file cannot be written."""
    try:
        fig.savefig(out, dpi=120, bbox_inches="tight")
    except OSError as e:
        print(f"{PROG}: error: cannot write {out}: {e}", file=sys.stderr)
        sys.exit(1)
    plt.close(fig)
    print(out)
