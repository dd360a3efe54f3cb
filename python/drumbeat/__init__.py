"""drumbeat: re-analyse drumbeat runs from Python (docs/PYTHON.md).

    import drumbeat
    run = drumbeat.open("run.h5")
    maps = run.rrte(grids=[10, 20], window=(1, 2))   # one pass over the events
    maps[0].radial                                   # numpy array, NaN where undefined

The analyses are those of ``drumbeat-analyze`` (the same compiled analyzer library, so the same
numbers as the CLI's JSON for the same arguments); results are numpy arrays. Bad arguments raise
ValueError, unreadable or corrupt files OSError, each with the CLI's one-line message.
"""

import math as _math
import os as _os
import warnings as _warnings

from . import _core
from ._client import Client, ServiceError, live
from ._export import export_csv

__all__ = ["open", "Run", "RrteMap", "Client", "ServiceError", "live", "export_csv"]



def _window_text(window):
    """(t0, t1) or "T0:T1" -> the CLI's "T0:T1" (floats by repr: exact round trip)."""
    if isinstance(window, str):
        return window
    try:
        t0, t1 = window
    except (TypeError, ValueError):
        raise ValueError(f"--window: bad window {window!r}; allowed: (t0, t1) in seconds or "
                         f"'T0:T1'") from None
    return f"{float(t0)!r}:{float(t1)!r}"


def _windows(window, windows):
    if window is not None and windows is not None:
        raise ValueError("give window= or windows=, not both")
    if windows is not None:
        if isinstance(windows, str):
            windows = [windows]
        texts = [_window_text(w) for w in windows]
        if not texts:
            # An empty list used to mean the whole run, as windows=None does.
            raise ValueError("windows: empty; allowed: a list of (t0, t1) in seconds or 'T0:T1'; "
                             "windows=None (and window=None) for the whole run")
        return texts
    return [] if window is None else [_window_text(window)]


def _grid_text(grid):
    if isinstance(grid, bool) or not isinstance(grid, (int, str)):
        raise ValueError(f"--grid: bad grid {grid!r}; allowed: an integer N or 'NxNxN''")
    return str(grid)


def _seed(seed):
    """A seed as the CLI takes it: an integer from 0 to 2^64 - 1 (ValueError otherwise, instead
    of the binding's TypeError)."""
    try:
        value = int(seed)
    except (TypeError, ValueError, OverflowError):
        value = None
    if isinstance(seed, bool) or value is None or value != seed or not 0 <= value < 2**64:
        raise ValueError(f"--seed: {seed!r}; allowed: an integer from 0 to {2**64 - 1}")
    return value


def _path_text(path):
    """A run file path: str, bytes or os.PathLike (TypeError for anything else: None or 123
    used to be looked for as the files 'None' and '123')."""
    if isinstance(path, (str, bytes, _os.PathLike)):
        return _os.fsdecode(path)
    raise TypeError(f"path: {path!r} is not a file path; allowed: str, bytes or os.PathLike")


def _pairs_text(pairs):
    """None -> "" (the run's media-abrasive pair); an empty selection is refused (it used to mean
    the default pair too)."""
    if pairs is None:
        return ""
    text = pairs if isinstance(pairs, str) else ",".join(pairs)
    if not text:
        raise ValueError(f"pairs: empty ({pairs!r}); allowed: pair names (a list or a comma "
                         f"string, e.g. 'abrasive-media') or 'all'; pairs=None for the run's "
                         f"media-abrasive pair")
    return text


class RrteMap:
    """One RRTE result: one grid and one window (docs/ANALYSIS.md).

    Attributes (numpy arrays unless said otherwise):
      radial            (N, N_j) radial section R_ij (i along x or r, j along y or theta);
                        NaN where undefined
      radial_undefined  (N, N_j) bool mask of the undefined radial cells
      axial             (N, N') axial section A_iz; NaN where undefined
      axial_undefined   (N, N') bool mask
      total             float, total RRTE of the window (NaN if undefined)
      i_edges, j_edges, z_edges  cell edges: x, y, z in m (Cartesian) or r in m, theta in rad,
                        z in m (cylindrical)
      kind              "cartesian" or "cylindrical"; grid: the grid label ("20", "20x20x8")
      window            (t0, t1) in s; events, energy (J), frames: what the window held
      json              dict: the result exactly as ``drumbeat-analyze rrte`` prints it
    """

    def __init__(self, d):
        self.__dict__.update(d)

    def __repr__(self):
        return (f"<RrteMap grid {self.grid} window [{self.window[0]}, {self.window[1]}) "
                f"radial {self.radial.shape} axial {self.axial.shape} total {self.total:.4g}>")


class Run:
    """An open run file. Make one with ``drumbeat.open(path)``.

    Properties: path, run_id, pairs (pair names, table order), species (list of dicts: name,
    role, material, diameter, density), span ((start, end) in s), duration (s), complete (False
    for a killed or stopped run), particles, frame_times (numpy), drum (dict: diameter, length
    in m, speed in rad/s).
    """

    def __init__(self, path):
        self._core = _core.CoreRun(_path_text(path))
        self._meta = self._core.meta()
        if not self._meta["complete"]:
            _warnings.warn(f"run {path} is incomplete (/meta complete = 0: its writer was killed "
                           f"or stopped before the end); results cover it up to "
                           f"t = {self._meta['span'][1]} s", RuntimeWarning, stacklevel=3)

    path = property(lambda self: self._meta["path"])
    run_id = property(lambda self: self._meta["run_id"])
    pairs = property(lambda self: list(self._meta["pairs"]))
    species = property(lambda self: [dict(s) for s in self._meta["species"]])
    span = property(lambda self: self._meta["span"])
    duration = property(lambda self: self._meta["span"][1] - self._meta["span"][0])
    complete = property(lambda self: self._meta["complete"])
    particles = property(lambda self: self._meta["particles"])
    frame_times = property(lambda self: self._meta["frame_times"].copy())
    drum = property(lambda self: {"diameter": self._meta["drum_diameter"],
                                  "length": self._meta["drum_length"],
                                  "speed": self._meta["drum_speed"]})

    def __repr__(self):
        return (f"<drumbeat.Run {self.path}: {self._meta['events']} events, "
                f"{len(self._meta['frame_times'])} frames, span {self.span}>")

    def info(self):
        """What ``drumbeat-analyze info`` prints, as a dict (pairs with event counts, species with
        particle counts, time span, frames, completeness)."""
        return self._core.info()

    def rrte(self, grid=20, window=None, pairs=None, normalize="region", time_norm="duration",
             min_particles=1.0, cylindrical=False, grids=None, windows=None, threads=0):
        """RRTE maps (``drumbeat-analyze rrte``): radial and axial sections of the regional
        relative total energy, every grid and window from one pass over the events.

        grid      N (int) or "NxNxN'" (str); cylindrical=True: "rings x sectors x layers"
        window    (t0, t1) in s (half-open) or "T0:T1"; None = the whole run
        grids, windows   lists of the above: all combinations, in one pass
        pairs     "abrasive-media", "a-b,c-d", "all" or a list of names; None = the pairs of
                  media with abrasive
        normalize "region" | "run" | "none";  time_norm "duration" | "frames"
        min_particles   region normalisation: cells with fewer particles are undefined
        threads   threads reading and binning the events (``--threads``); 0 = every core. The
                  maps are bit for bit the same for any value.

        Returns one RrteMap when neither grids nor windows is given, else a list of RrteMap in
        grid-major order (all windows of the first grid, then the next grid).
        """
        if grids is not None and grid != 20:
            raise ValueError("give grid= or grids=, not both")
        grid_list = [_grid_text(g) for g in (grids if grids is not None else [grid])]
        window_list = _windows(window, windows)
        if not isinstance(threads, int) or isinstance(threads, bool) or not 0 <= threads <= 1024:
            raise ValueError(f"threads={threads!r}; allowed: an int 0..1024 (0 = every core)")
        results = self._core.rrte(grid_list, window_list, _pairs_text(pairs), normalize,
                                  time_norm, float(min_particles), bool(cylindrical), threads)
        maps = [RrteMap(r) for r in results]
        if grids is None and windows is None:
            return maps[0]
        return maps

    def si(self, window=None, grid=20, method="r1", slabs=None, repeats=20, seed=20210716,
           windows=None):
        """ACNN segregation index per frame (``drumbeat-analyze si``; 1 = segregated, 0 = mixed).

        Returns a dict of numpy arrays: time, si, l_now, l_seg, l_mix (m), media_fraction
        (frames x slabs, NaN for empty slabs); and slabs (int)."""
        return self._core.si(_grid_text(grid), method, slabs, int(repeats), _seed(seed),
                             _windows(window, windows))

    def lacey(self, grid=20, window=None, cylindrical=False, min_particles=5, windows=None):
        """Lacey mixing index per frame (``drumbeat-analyze lacey``): dict of numpy arrays time,
        drum (whole drum) and sections (frames x z layers); NaN where undefined."""
        return self._core.lacey(_grid_text(grid), bool(cylindrical), int(min_particles),
                                _windows(window, windows))

    def spectrum(self, pairs=None, window=None, bins=60, emin=1e-12, emax=1.0, windows=None):
        """Event-energy histograms with log bins (``drumbeat-analyze spectrum``).

        Returns a dict (a list of dicts with windows=): window, edges (bins + 1 edges in J),
        counts and energy (dicts pair name -> numpy array per bin), underflow and overflow
        (pair -> (count, energy)), json (the CLI's histogram fields)."""
        out = self._core.spectrum(_windows(window, windows), _pairs_text(pairs), int(bins),
                                  float(emin), float(emax))
        return out if windows is not None else out[0]

    def timeseries(self, width, step, pairs=None, time_norm="duration", grid=20, method="r1",
                   slabs=None, repeats=20, seed=20210716):
        """Total RRTE per sliding window of `width` s every `step` s, and SI at the frame
        nearest each window's centre (``drumbeat-analyze timeseries``).

        Returns a dict of numpy arrays t0, t1, events, energy (J), total_rrte, si, si_time;
        and pairs (names)."""
        return self._core.timeseries(float(width), float(step), _pairs_text(pairs), time_norm,
                                     _grid_text(grid), method, slabs, int(repeats), _seed(seed))

    def repose(self, window=None, z_lo=0.1, z_hi=0.9, column_width=0.0, wall_margin=0.0,
               windows=None):
        """Dynamic angle of repose per frame (``drumbeat-analyze repose``), degrees: dict of
        numpy arrays time, particles, centroid, surface (NaN where undefined), surface_columns.
        column_width and wall_margin in m (0 = 2 x the largest particle diameter)."""
        return self._core.repose(_windows(window, windows), float(z_lo), float(z_hi),
                                 float(column_width), float(wall_margin))

    def events(self, window=None, columns=None, windows=None):
        """The collision events of the window(s) (default: every row of the file), read straight
        from the file, as a dict of
        numpy columns: time (s), position (E x 3, m), pair (index into run.pairs), energy (J),
        energy_normal, energy_tangential, energy_rolling (J), impact_speed (m/s), kind
        (0 closed, 1 segment), ids (E x 2, when the run recorded them).

        columns: a subset of "time", "position", "pair", "energy", "energy_parts",
        "impact_speed", "kind", "ids" (default all)."""
        if columns is None:
            columns = ["position", "pair", "energy", "energy_parts", "impact_speed", "kind",
                       "ids"]
        elif isinstance(columns, str):
            columns = [columns]  # one column (it used to be read letter by letter)
        return self._core.events(_windows(window, windows), list(columns))

    def frames(self, window=None, velocities=False, windows=None):
        """The particle frames of the window(s): dict of numpy arrays time (F), position
        (F x N x 3, m), velocity (F x N x 3, m/s, with velocities=True), species (N, index into
        run.species) and radius (N, m)."""
        return self._core.frames(_windows(window, windows), bool(velocities))


def open(path):  # noqa: A001 - the module's entry point, as in the CLI's words
    """Open a drumbeat run file (HDF5, docs/HDF5_LAYOUT.md) for analysis.

        run = drumbeat.open("run.h5")
        run.info(); run.pairs; run.species; run.duration; run.complete
        run.rrte(grid=20, window=(1, 2)); run.si(); run.lacey(grid=10)
        run.spectrum(pairs="all"); run.timeseries(0.5, 0.25); run.repose((1, 2))
        run.events((1, 2)); run.frames((1, 2))

    Raises OSError for a missing, unreadable or corrupt file or one of another schema version.
    An incomplete run (killed or stopped) opens with a RuntimeWarning."""
    return Run(path)
