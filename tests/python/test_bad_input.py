"""The Python module on input it cannot answer truly: a clear exception naming the argument and
what is allowed, never a silent default nor a file looked for under a wrong name."""

import fcntl
import os
import shutil
import subprocess
import sys

import pytest

import drumbeat

from conftest import ROOT, run_cli


def test_a_run_file_being_written_is_refused_saying_what_to_do(tiny_run, tmp_path):
    live = tmp_path / "live.h5"
    shutil.copy(tiny_run, live)
    with open(live, "rb") as f:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a live drumbeat-sim holds it
        with pytest.raises(OSError) as e:
            drumbeat.open(live)
        message = str(e.value)
        assert str(live) in message and "is open for writing in another process" in message
        assert "HDF5_USE_FILE_LOCKING=FALSE" in message and "errno" not in message
        # The plot scripts (h5py, tools/plots/plotlib.py) say the same, exit 2.
        r = subprocess.run([sys.executable, str(ROOT / "tools/plots/ledger.py"), str(live),
                            "--out", str(tmp_path / "l.png")], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 2, r.stderr
        assert "is open for writing in another process" in r.stderr
        assert r.stderr.count("\n") == 1
    assert drumbeat.open(live).info()["events"] > 0  # the lock gone, it opens


def test_paths_that_are_not_paths_are_a_type_error(tiny_run):
    for bad in (None, 123, 1.5):
        with pytest.raises(TypeError, match="is not a file path"):
            drumbeat.open(bad)
    # bytes and os.PathLike are paths (bytes used to be looked for as "b'...'")
    assert drumbeat.open(os.fsencode(str(tiny_run))).info()["events"] > 0
    assert drumbeat.open(tiny_run).info()["events"] > 0


def test_empty_selections_are_refused_not_taken_as_the_default(tiny_run):
    run = drumbeat.open(tiny_run)
    for pairs in ([], ""):
        with pytest.raises(ValueError, match="pairs: empty"):
            run.rrte(pairs=pairs)
        with pytest.raises(ValueError, match="pairs: empty"):
            run.spectrum(pairs=pairs)
    with pytest.raises(ValueError, match="windows: empty"):
        run.rrte(windows=[])
    with pytest.raises(ValueError, match="windows: empty"):
        run.events(windows=[])


def test_one_column_by_name_and_seeds_in_range(tiny_run):
    run = drumbeat.open(tiny_run)
    time_only = run.events(columns="time")
    assert "time" in time_only and "position" not in time_only
    assert len(time_only["time"]) == run.info()["events"]
    for seed in (-1, 2**64, 1.5, "7"):
        with pytest.raises(ValueError, match="--seed"):
            run.si(seed=seed)
    # The largest seed is taken, and gives what the CLI gives for it.
    top = run.si(seed=2**64 - 1, repeats=1)
    cli, _ = run_cli("si", tiny_run, "--seed", str(2**64 - 1), "--repeats", "1")
    assert list(top["si"]) == pytest.approx([f["si"] for f in cli["frames"]], nan_ok=True)


def test_client_and_live_check_their_arguments_at_once():
    # ZeroMQ said "Invalid argument" at the first request, or float('nan') failed in int().
    for endpoint in ("bogus", "", None, "udp://127.0.0.1:1"):
        with pytest.raises(ValueError, match="endpoint: .*allowed: tcp://HOST:PORT or ipc://PATH"):
            drumbeat.Client(endpoint)
    for timeout in (0, -1, float("nan"), float("inf"), "x"):
        with pytest.raises(ValueError, match="timeout: .*allowed: a finite number of seconds > 0"):
            drumbeat.Client("tcp://127.0.0.1:1", timeout=timeout)
    with pytest.raises(ValueError, match="timeout: nan"):
        drumbeat.live("ipc:///nonexistent-dir/x.sock", timeout=float("nan"))
    with pytest.raises(ValueError, match="pairs: empty"):
        drumbeat.live("ipc:///nonexistent-dir/x.sock", pairs=[])
