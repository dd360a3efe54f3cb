"""run.events() and run.frames() against the file read independently with h5py, and the
module's help texts."""

import h5py
import numpy as np

import drumbeat


def test_events_are_the_file_rows_of_the_window(tiny_run):
    run = drumbeat.open(tiny_run)
    ev = run.events(window=(0.05, 0.15))
    with h5py.File(tiny_run, "r") as f:
        t = f["/events/time"][:]
        rows = (t >= 0.05) & (t < 0.15)
        assert rows.sum() == len(ev["time"]) > 0
        assert np.array_equal(ev["time"], t[rows])
        for name in ("energy", "energy_normal", "energy_tangential", "energy_rolling",
                     "impact_speed", "pair", "kind"):
            assert np.array_equal(ev[name], f["/events/" + name][:][rows]), name
        assert np.array_equal(ev["position"], f["/events/position"][:][rows])
        assert np.array_equal(ev["ids"], f["/events/ids"][:][rows])
    assert ev["position"].dtype == np.float32 and ev["time"].dtype == np.float64
    only = run.events(columns=["energy"])
    assert set(only) == {"time", "energy"} and len(only["time"]) == run.info()["events"]


def test_frames_are_the_file_frames_of_the_window(tiny_run):
    run = drumbeat.open(tiny_run)
    fr = run.frames(window=(0.05, 0.15), velocities=True)
    with h5py.File(tiny_run, "r") as f:
        t = f["/frames/time"][:]
        rows = (t >= 0.05) & (t < 0.15)
        assert np.array_equal(fr["time"], t[rows])
        assert np.array_equal(fr["position"], f["/frames/position"][:][rows])
        assert np.array_equal(fr["velocity"], f["/frames/velocity"][:][rows])
        assert np.array_equal(fr["species"], f["/particles/species"][:])
    assert fr["position"].shape == (rows.sum(), run.particles, 3)


def test_help_explains_itself():
    for thing in (drumbeat.open, drumbeat.Run.rrte, drumbeat.Run.events, drumbeat.live,
                  drumbeat.Client):
        assert thing.__doc__ and len(thing.__doc__.splitlines()) >= 3
    assert "rrte" in drumbeat.open.__doc__
