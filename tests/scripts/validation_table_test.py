"""tools/validation-table on a hand-written log: the table it writes, --check before and after,
a check reported twice (the last value wins) and bad input (exit 2, one line naming the file)."""
import json
import os
import subprocess
import sys
import tempfile

root = sys.argv[1]
tool = os.path.join(root, "tools", "validation-table")


def run(*args):
    return subprocess.run([sys.executable, tool, *args], capture_output=True, text=True)


def record(check, measured, test="b test", unit="m"):
    return json.dumps({"check": check, "reference": "1 | 2", "tolerance": "1 %",
                       "measured": measured, "unit": unit, "test": test})


with tempfile.TemporaryDirectory() as d:
    doc = os.path.join(d, "V.md")
    log = os.path.join(d, "v.jsonl")
    with open(doc, "w") as f:
        f.write("# V\n\n<!-- validation-table: begin -->\nstale\n<!-- validation-table: end -->\n\ntail\n")
    with open(log, "w") as f:
        f.write(record("second", 2.5) + "\n")
        f.write("VALIDATION " + record("first", 7.0, test="a test", unit="") + "\n")
        f.write(record("second", 0.125) + "\n")  # reported again: this value counts
    r = run("--log", log, "--doc", doc, "--check")
    assert r.returncode == 1, r
    assert run("--log", log, "--doc", doc).returncode == 0
    text = open(doc).read()
    expected = ("# V\n\n<!-- validation-table: begin -->\n"
                "| check | reference | tolerance | measured | test |\n|---|---|---|---|---|\n"
                "| first | 1 \\| 2 | 1 % | 7 | `a test` |\n"
                "| second | 1 \\| 2 | 1 % | 0.125 m | `b test` |\n"
                "<!-- validation-table: end -->\n\ntail\n")
    assert text == expected, text
    r = run("--log", log, "--doc", doc, "--check")
    assert r.returncode == 0, r
    with open(log, "a") as f:
        f.write("{not json\n")
    r = run("--log", log, "--doc", doc)
    assert r.returncode == 2 and "v.jsonl:4" in r.stderr and len(r.stderr.splitlines()) == 1, r
    r = run("--log", os.path.join(d, "missing.jsonl"), "--doc", doc)
    assert r.returncode == 2 and "missing.jsonl" in r.stderr, r
    assert open(doc).read() == expected  # nothing written on bad input
print("validation-table: ok")
