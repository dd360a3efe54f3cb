"""The example of docs/PYTHON.md runs as written (on a small real run named demo.h5)."""

import os
import pathlib
import re
import subprocess
import sys

from conftest import ROOT


def example_code():
    text = (ROOT / "docs/PYTHON.md").read_text()
    section = text.split("## Example", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_example_runs_as_written(tiny_run, tmp_path):
    code = example_code()
    assert len(code.strip().splitlines()) <= 15
    (tmp_path / "demo.h5").symlink_to(tiny_run)
    (tmp_path / "example.py").write_text(code)
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    r = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    png = tmp_path / "rrte-two-grids.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
