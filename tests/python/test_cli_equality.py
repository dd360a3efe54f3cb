"""The Python module gives the numbers of drumbeat-analyze's JSON for the same arguments, exactly
(every comparison is ==, NaN in the arrays where the JSON has null)."""

import numpy as np
import pytest

import drumbeat
from conftest import run_cli


def nan_array(rows):
    return np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)


def col(values):
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def same(a, b):
    assert np.asarray(a).shape == np.asarray(b).shape
    assert np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)


def test_info(tiny_run):
    cli, _ = run_cli("info", tiny_run)
    run = drumbeat.open(tiny_run)
    assert run.info() == cli
    assert run.pairs == [p["name"] for p in cli["pairs"]]
    assert [s["name"] for s in run.species] == [s["name"] for s in cli["species"]]
    assert run.duration == cli["time_span"][1] - cli["time_span"][0]
    assert run.complete is True


@pytest.mark.parametrize("normalize,pairs", [("region", None), ("run", "all"),
                                             ("none", "abrasive-media,media-media")])
def test_rrte_grids_and_windows_in_one_pass(tiny_run, normalize, pairs):
    args = ["rrte", tiny_run, "--grid", "8", "--grid", "10x10x5", "--window", "0:0.1",
            "--window", "0.05:0.2", "--normalize", normalize]
    if pairs:
        args += ["--pairs", pairs]
    cli, _ = run_cli(*args)
    maps = drumbeat.open(tiny_run).rrte(grids=[8, "10x10x5"], windows=[(0, 0.1), (0.05, 0.2)],
                                        normalize=normalize, pairs=pairs)
    assert len(maps) == len(cli) == 4
    for m, c in zip(maps, cli):
        assert m.json == c
        same(m.radial, nan_array(c["radial"]))
        same(m.axial, nan_array(c["axial"]))
        assert np.array_equal(m.radial_undefined, np.isnan(nan_array(c["radial"])))
        same(m.total, np.nan if c["total_rrte"] is None else c["total_rrte"])
        assert list(m.window) == c["window"]
        assert m.events == c["events"] and m.energy == c["energy"]


def test_rrte_threads_equal_the_serial_replay(tiny_run):
    # threads= reaches the parallel replay: every map is the serial one (threads=1) exactly,
    # and the serial one is the CLI's --threads 1.
    cli, _ = run_cli("rrte", tiny_run, "--grid", "8", "--grid", "12", "--window", "0:0.1",
                     "--window", "0.05:0.2", "--threads", "1")
    run = drumbeat.open(tiny_run)
    serial = run.rrte(grids=[8, 12], windows=[(0, 0.1), (0.05, 0.2)], threads=1)
    assert [m.json for m in serial] == cli
    for threads in (0, 2, 3):
        maps = run.rrte(grids=[8, 12], windows=[(0, 0.1), (0.05, 0.2)], threads=threads)
        assert [m.json for m in maps] == [m.json for m in serial]
        for m, s in zip(maps, serial):
            same(m.radial, s.radial)
            assert m.energy == s.energy and m.events == s.events
    with pytest.raises(ValueError, match="threads"):
        run.rrte(threads=-1)


def test_rrte_single_and_cylindrical(tiny_run):
    cli, _ = run_cli("rrte", tiny_run, "--grid", "6x24x4", "--cylindrical", "--time-norm",
                     "frames")
    m = drumbeat.open(tiny_run).rrte(grid="6x24x4", cylindrical=True, time_norm="frames")
    assert isinstance(m, drumbeat.RrteMap)
    assert m.json == cli
    same(m.radial, nan_array(cli["radial"]))
    assert m.kind == "cylindrical" and m.radial.shape == (6, 24) and m.axial.shape == (6, 4)
    assert m.j_edges[-1] == pytest.approx(2 * np.pi)


def test_si(tiny_run):
    cli, _ = run_cli("si", tiny_run, "--window", "0.05:0.2", "--grid", "10", "--repeats", "5")
    py = drumbeat.open(tiny_run).si(window=(0.05, 0.2), grid=10, repeats=5)
    frames = cli["frames"]
    assert len(frames) == len(py["time"]) > 0
    for key in ("time", "si", "l_now", "l_seg", "l_mix"):
        same(py[key], col([f[key] for f in frames]))
    same(py["media_fraction"], nan_array([f["media_fraction"] for f in frames]))


def test_lacey(tiny_run):
    cli, _ = run_cli("lacey", tiny_run, "--grid", "10", "--min-particles", "3")
    py = drumbeat.open(tiny_run).lacey(grid=10, min_particles=3)
    frames = cli["frames"]
    same(py["time"], col([f["time"] for f in frames]))
    same(py["drum"], col([f["drum"]["index"] for f in frames]))
    same(py["sections"], nan_array([[s["index"] for s in f["sections"]] for f in frames]))


def test_spectrum(tiny_run):
    cli, _ = run_cli("spectrum", tiny_run, "--pairs", "all", "--bins", "30", "--window",
                     "0:0.1", "--window", "0.1:0.2")
    py = drumbeat.open(tiny_run).spectrum(pairs="all", bins=30, windows=[(0, 0.1), (0.1, 0.2)])
    assert len(py) == len(cli) == 2
    for p, c in zip(py, cli):
        assert list(p["window"]) == c["window"]
        for h in c["histograms"]:
            assert list(p["counts"][h["pair"]]) == h["counts"]
            assert list(p["energy"][h["pair"]]) == h["energy"]
        for key, value in p["json"].items():
            assert c[key] == value


def test_timeseries(tiny_run):
    cli, _ = run_cli("timeseries", tiny_run, "--width", "0.05", "--step", "0.025")
    py = drumbeat.open(tiny_run).timeseries(0.05, 0.025)
    points = cli["points"]
    assert len(points) == len(py["t0"]) > 3
    same(py["t0"], col([p["window"][0] for p in points]))
    same(py["t1"], col([p["window"][1] for p in points]))
    for key in ("events", "energy", "total_rrte", "si", "si_time"):
        same(py[key], col([p[key] for p in points]))
    assert py["pairs"] == cli["pairs"]


def test_repose(tiny_run):
    cli, _ = run_cli("repose", tiny_run, "--window", "0.1:0.2", "--column-width", "0.01")
    py = drumbeat.open(tiny_run).repose(window=(0.1, 0.2), column_width=0.01)
    frames = cli["frames"]
    assert len(frames) == len(py["time"]) > 0
    for key, cli_key in (("time", "t"), ("particles", "particles"), ("centroid", "centroid_deg"),
                         ("surface", "surface_deg"), ("surface_columns", "surface_columns")):
        same(py[key], col([f[cli_key] for f in frames]))


@pytest.mark.parametrize("args,call", [
    (["rrte", "--grid", "20x"], lambda r: r.rrte(grid="20x")),
    (["rrte", "--window", "0:5"], lambda r: r.rrte(window=(0, 5))),
    (["rrte", "--pairs", "media-nothing"], lambda r: r.rrte(pairs="media-nothing")),
    (["rrte", "--normalize", "cells"], lambda r: r.rrte(normalize="cells")),
    (["si", "--method", "r3"], lambda r: r.si(method="r3")),
    (["lacey", "--min-particles", "0"], lambda r: r.lacey(min_particles=0)),
])
def test_bad_input_is_value_error_with_the_cli_message(tiny_run, args, call):
    _, err = run_cli(args[0], tiny_run, *args[1:], expect=2)
    cli_message = err.strip().splitlines()[-1].removeprefix("drumbeat-analyze: error: ")
    with pytest.raises(ValueError) as e:
        call(drumbeat.open(tiny_run))
    assert str(e.value) == cli_message


def test_bad_file_is_os_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "not-a-run.h5"
    bad.write_text("hello")
    for path in (bad, tmp_path / "missing.h5"):
        _, err = run_cli("info", path, expect=2)
        with pytest.raises(OSError) as e:
            drumbeat.open(path)
        assert str(e.value) == err.strip().removeprefix("drumbeat-analyze: error: ")


def test_incomplete_run_warns_and_says_so(tiny_run, tmp_path):
    import shutil

    import h5py

    cut = tmp_path / "cut.h5"
    shutil.copy(tiny_run, cut)
    with h5py.File(cut, "r+") as f:  # what a killed writer leaves: /meta complete = 0
        attr = f["/meta"].attrs
        attr.modify("complete", np.zeros((), dtype=attr["complete"].dtype))
    cli, err = run_cli("rrte", cut, "--grid", "10")
    assert "incomplete" in err and cli["complete"] is False
    with pytest.warns(RuntimeWarning, match="incomplete"):
        run = drumbeat.open(cut)
    assert run.complete is False
    assert run.rrte(grid=10).json == cli
