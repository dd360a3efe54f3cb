"""drumbeat-analyze import (docs/IMPORT.md): the round trip of a real run through the CSV, the
files it writes, and bad rows (exit 2, one line naming file, line and column, nothing written)."""

import json
import subprocess

import h5py
import numpy as np
import pytest

import drumbeat
from conftest import ROOT, program, run_cli

SCENE = ROOT / "tests/scenes/tiny-drum.json"
SAMPLE = ROOT / "tests/import"


@pytest.fixture(scope="module")
def exported(tiny_run, tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    drumbeat.export_csv(drumbeat.open(tiny_run), d / "events.csv", d / "frames.csv")
    return d


def strip_run(results):
    for r in results:
        r.pop("run")
    return results


def test_round_trip_gives_the_same_rrte_maps(tiny_run, exported, tmp_path):
    original = drumbeat.open(tiny_run)
    out = tmp_path / "imported.h5"
    run_cli("import", exported / "events.csv", "--frames", exported / "frames.csv", "--scene",
            SCENE, "--end-time", repr(original.span[1]), "--out", out)
    imported = drumbeat.open(out)
    assert imported.span == original.span
    for normalize in ("region", "run", "none"):
        kw = dict(grids=[8, "10x10x5"], windows=[(0, 0.1), (0.05, 0.2)], pairs="all",
                  normalize=normalize)
        a = strip_run([m.json for m in original.rrte(**kw)])
        b = strip_run([m.json for m in imported.rrte(**kw)])
        assert a == b
    assert np.array_equal(original.si()["si"], imported.si()["si"], equal_nan=True)
    ev_a, ev_b = original.events(), imported.events()
    for name in ("time", "position", "pair", "energy", "energy_normal", "kind"):
        assert np.array_equal(ev_a[name], ev_b[name]), name


def test_imported_file_is_a_valid_run_marked_imported(tiny_run, exported, tmp_path):
    out = tmp_path / "imported.h5"
    summary, _ = run_cli("import", exported / "events.csv", "--frames", exported / "frames.csv",
                         "--scene", SCENE, "--out", out)
    assert summary["events"] == drumbeat.open(tiny_run).info()["events"]
    info, _ = run_cli("info", out)
    assert info["complete"] is True and info["scene"] == "tiny-drum"
    check = subprocess.run([program("drumbeat_check_run_file"), str(out), "--no-generator"],
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr
    with h5py.File(out, "r") as f:
        provenance = json.loads(f["/meta"].attrs["imported_from"])
    assert provenance["tool"] == "drumbeat-analyze import"
    assert provenance["events"] == str(exported / "events.csv")
    # Default end: just past the latest time, so the whole run holds every event.
    m = drumbeat.open(out).rrte(normalize="none", pairs="all")
    assert m.events + m.json["outside"]["events"] == summary["events"]


def test_sample_in_tests_imports_with_drum_and_species(tmp_path):
    out = tmp_path / "sample.h5"
    rows = (SAMPLE / "sample-events.csv").read_text().count("\n") - 1
    summary, _ = run_cli("import", SAMPLE / "sample-events.csv", "--frames",
                         SAMPLE / "sample-frames.csv", "--drum", "0.1:0.04:60", "--species",
                         "abrasive:abrasive:0.006:2500", "--species", "media:media:0.012:2500",
                         "--out", out)
    assert summary["events"] == rows > 0 and summary["frames"] == 2
    run = drumbeat.open(out)
    assert run.pairs[:3] == ["abrasive-abrasive", "abrasive-media", "media-media"]
    assert run.particles == 188 and run.drum["diameter"] == 0.1
    # With normalize none the maps hold the energy: with the events outside the grid's box, the
    # total of the imported rows.
    m = run.rrte(grid=10, normalize="none", pairs="all", time_norm="frames")
    total = float(np.sum(run.events()["energy"].astype(np.float64)))
    assert np.nansum(m.radial) * m.json["time_divisor"] == pytest.approx(m.energy, rel=1e-12)
    assert m.energy + m.json["outside"]["energy"] == pytest.approx(total, rel=1e-12)
    assert m.events + m.json["outside"]["events"] == rows


def test_renamed_columns_and_semicolons(tmp_path):
    src = (SAMPLE / "sample-events.csv").read_text().splitlines()
    header = src[0].replace("time", "Time [s]").replace("pair", "Contact type")
    (tmp_path / "e.csv").write_text("\n".join([header.replace(",", ";")] +
                                              [r.replace(",", ";") for r in src[1:]]) + "\n")
    summary, err = run_cli("import", tmp_path / "e.csv", "--scene", SCENE, "--delimiter",
                           "semicolon", "--column", "time=Time [s]", "--column",
                           "pair=Contact type", "--out", tmp_path / "r.h5")
    assert summary["events"] == len(src) - 1


def bad_events(tmp_path, line, column, value):
    """The sample with one cell replaced (line is 1-based, the header is line 1)."""
    rows = (SAMPLE / "sample-events.csv").read_text().splitlines()
    header = rows[0].split(",")
    cells = rows[line - 1].split(",")
    cells[header.index(column)] = value
    rows[line - 1] = ",".join(cells)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize("line,column,value,allowed", [
    (2, "energy_normal", "abc", "a finite energy in J"),
    (7, "time", "nan", "a finite time in s"),
    (5, "pair", "media-rock", "a pair of the run"),
    (9, "x", "", "a finite number"),
    (3, "kind", "open", "closed (0) or segment (1)"),
])
def test_bad_row_exits_2_naming_line_and_column(tmp_path, line, column, value, allowed):
    path = bad_events(tmp_path, line, column, value)
    out = tmp_path / "never.h5"
    _, err = run_cli("import", path, "--scene", SCENE, "--out", out, expect=2)
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"drumbeat-analyze: error: {path}:{line}: column '{column}': "
                               f"bad value '{value}'; allowed: {allowed}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]  # nothing written


def test_bad_frames_exit_2(tmp_path):
    rows = (SAMPLE / "sample-frames.csv").read_text().splitlines()
    del rows[5]  # a particle missing from the first frame
    (tmp_path / "f.csv").write_text("\n".join(rows) + "\n")
    _, err = run_cli("import", SAMPLE / "sample-events.csv", "--frames", tmp_path / "f.csv",
                     "--scene", SCENE, "--out", tmp_path / "r.h5", expect=2)
    assert f"{tmp_path / 'f.csv'}:2: column 'time'" in err
    assert "a frame holding all 188 particles" in err
    assert not (tmp_path / "r.h5").exists()
    _, err = run_cli("import", SAMPLE / "sample-events.csv", "--out", tmp_path / "r.h5",
                     expect=2)
    assert "--scene" in err and len(err.strip().splitlines()) == 1


def test_blank_separated_columns_and_bad_options(tmp_path):
    src = (SAMPLE / "sample-events.csv").read_text().splitlines()
    (tmp_path / "e.txt").write_text("\n".join("  ".join(r.split(",")) for r in src) + "\n")
    summary, _ = run_cli("import", tmp_path / "e.txt", "--scene", SCENE, "--delimiter", "blanks",
                         "--out", tmp_path / "r.h5")
    assert summary["events"] == len(src) - 1
    for args, option in ((["--delimiter", "tabs"], "--delimiter"),
                         (["--column", "energy"], "--column"),
                         (["--column", "heat=Q"], "--column"),
                         (["--end-time", "0.001"], "--end-time")):
        _, err = run_cli("import", SAMPLE / "sample-events.csv", "--scene", SCENE, *args,
                         "--out", tmp_path / "x.h5", expect=2)
        assert err.startswith(f"drumbeat-analyze: error: {option}: ") and err.count("\n") == 1
    assert not (tmp_path / "x.h5").exists()
