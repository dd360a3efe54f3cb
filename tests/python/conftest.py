"""Fixtures of the Python module's tests: the build folder's programs and one small real run.

Run by tools/test after ctest: PYTHONPATH=build/python /usr/bin/python3 -m pytest -q tests/python
(DRUMBEAT_BUILD_DIR names another build folder)."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

import drumbeat

ROOT = pathlib.Path(__file__).resolve().parents[2]


def build_dir():
    if os.environ.get("DRUMBEAT_BUILD_DIR"):
        return pathlib.Path(os.environ["DRUMBEAT_BUILD_DIR"]).resolve()
    # build/python/drumbeat/__init__.py -> build
    return pathlib.Path(drumbeat.__file__).resolve().parents[2]


BIN = build_dir() / "bin"


def program(name):
    p = BIN / name
    if not p.exists():
        pytest.skip(f"{p} is not built")
    return str(p)


def run_cli(*args, expect=0):
    """drumbeat-analyze ARGS; returns (parsed stdout JSON or text, stderr)."""
    r = subprocess.run([program("drumbeat-analyze"), *map(str, args)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == expect, f"exit {r.returncode}: {r.stderr}"
    if expect != 0:
        return None, r.stderr
    try:
        return json.loads(r.stdout), r.stderr
    except json.JSONDecodeError:
        return r.stdout, r.stderr


@pytest.fixture(scope="session", autouse=True)
def remove_scratch_when_passed(request, tmp_path_factory):
    """The scratch folders (tmp_path) of a session whose tests all passed are removed at its end,
    as the C++ tests' are; a failure keeps them (pytest names the folder in its report), and so
    does DRUMBEAT_KEEP_TEST_FILES=1."""
    yield
    keep = os.environ.get("DRUMBEAT_KEEP_TEST_FILES", "") not in ("", "0")
    if request.session.testsfailed == 0 and not keep:
        shutil.rmtree(tmp_path_factory.getbasetemp(), ignore_errors=True)


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A real run of tests/scenes/tiny-drum.json (0.2 s, 188 particles, ~22,000 events)."""
    out = tmp_path_factory.mktemp("run") / "tiny.h5"
    subprocess.run([program("drumbeat-sim"), str(ROOT / "tests/scenes/tiny-drum.json"),
                    "--threads", "1", "--out", str(out)], check=True, capture_output=True,
                   timeout=300)
    return out
