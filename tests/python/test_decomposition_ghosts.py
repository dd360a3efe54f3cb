"""tools/bench/decomposition_ghosts.py: its pair list and its slab ghosts against an independent
O(N^2) count on a real frame, its bisection on a cloud of known shape, and its slab ghost
fraction against the one drumbeat-sim reports on 2 ranks from the same state."""

import importlib.util
import os
import re
import shutil
import subprocess

import h5py
import numpy as np
import pytest

from conftest import ROOT, program

_spec = importlib.util.spec_from_file_location(
    "decomposition_ghosts", ROOT / "tools/bench/decomposition_ghosts.py")
dg = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(dg)


def brute_pairs(x, radius, skin):
    n = len(x)
    out = set()
    for i in range(n):
        d = np.sqrt(((x[i + 1:] - x[i]) ** 2).sum(axis=1))
        for k in np.nonzero(d < radius[i] + radius[i + 1:] + skin)[0]:
            out.add((i, i + 1 + int(k)))
    return out


def brute_slab_ghosts(x, radius, skin, ranks):
    """Ghosts of axial slabs by the engine's rules, written out plainly: the slab of a particle
    is the number of bounds (the k N / R-th smallest z) at or below its z; a pair (i < j) across
    two slabs is evaluated by i's slab, which then holds j as a ghost."""
    n = len(x)
    zs = sorted(x[:, 2])
    bounds = [zs[min(n - 1, k * n // ranks)] for k in range(1, ranks)]
    slab = [sum(1 for b in bounds if b <= z) for z in x[:, 2]]
    ghosts = set()
    for i in range(n):
        for j in range(i + 1, n):
            if slab[i] != slab[j] and np.linalg.norm(x[i] - x[j]) < radius[i] + radius[j] + skin:
                ghosts.add((slab[i], j))
    return len(ghosts)


def test_pairs_and_slab_ghosts_equal_a_brute_force_count(tiny_run):
    t, x, radius, skin, _ = dg.load_frame(str(tiny_run), -1)
    pairs = dg.neighbour_pairs(x, radius, skin, chunk=50)  # several chunks
    got = {(int(i), int(j)) for i, j in pairs}
    assert len(got) == len(pairs)  # each pair once
    assert got == brute_pairs(x, radius, skin)
    assert len(got) > 100
    for ranks in (2, 3):
        m = dg.measure(pairs, dg.slab_owner(x, ranks), ranks)
        expected = brute_slab_ghosts(x, radius, skin, ranks)
        assert expected > 5
        assert m["ghosts_total"] == expected
        assert m["bytes_per_step"] == 120 * expected
        assert m["owned_max"] - len(x) // ranks <= 1


def test_bisection_cuts_the_longest_extent_and_balances_counts():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1, (6000, 3)) * [4.0, 1.0, 2.0]  # longest x, then z
    owner = dg.rcb_owner(x, 2)
    assert (np.bincount(owner) == 3000).all()
    assert x[owner == 0, 0].max() < x[owner == 1, 0].min()  # cut along x
    owner = dg.rcb_owner(x, 4)  # then each half (2 x 1 x 2) along x or z
    assert (np.bincount(owner) == 1500).all()
    owner = dg.rcb_owner(x, 3)  # 1/3 : 2/3 along x
    assert list(np.bincount(owner)) == [2000, 2000, 2000]
    assert x[owner == 0, 0].max() < x[owner > 0, 0].min()
    cyc = dg.rcb_owner(x, 2, "cycle")  # the first cut along z, whatever the shape
    assert x[cyc == 0, 2].max() < x[cyc == 1, 2].min()


def test_slab_ghost_fraction_equals_the_engines_on_two_ranks(tmp_path):
    mpirun = shutil.which("mpirun")
    sim = program("drumbeat-sim")
    if mpirun is None:
        pytest.skip("no mpirun")
    scene = str(ROOT / "tests/scenes/tiny-drum.json")
    parent = tmp_path / "parent.h5"
    subprocess.run([sim, scene, "--threads", "1", "--set", "output.checkpoint_interval=0.1",
                    "--out", str(parent)], check=True, capture_output=True, timeout=300)
    branch = tmp_path / "branch.h5"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    # two steps: one neighbour build, at the checkpoint's state (frame 0 of the branch)
    r = subprocess.run([mpirun, "--oversubscribe", "-n", "2", sim, scene, "--from", str(parent),
                        "--duration", "1e-5", "--threads", "1", "--out", str(branch)],
                       capture_output=True, text=True, timeout=300, env=env)
    if r.returncode != 0 and "MPI" in r.stderr and "ranks" not in r.stdout + r.stderr:
        pytest.skip(f"drumbeat-sim did not run on ranks: {r.stderr[-300:]}")
    assert r.returncode == 0, r.stderr
    text = r.stdout + r.stderr
    found = re.search(r"(\d+) rebuilds", text)
    assert found and int(found.group(1)) == 1, text
    engine = float(re.search(r"ghost fraction ([0-9.e+-]+)", text).group(1))
    t, x, radius, skin, _ = dg.load_frame(str(branch), 0)
    m = dg.measure(dg.neighbour_pairs(x, radius, skin), dg.slab_owner(x, 2), 2)
    assert skin == pytest.approx(0.3 * 0.003)  # the engine's default: 0.3 x the smallest radius
    assert engine > 0.05
    # The summary prints 3 significant digits; the frame's positions are float32 and the build
    # may come after the first step's drift (a pair at its cutoff may flip): one ghost either way.
    n = len(x)
    assert abs(m["ghosts_total"] - engine * n) <= max(1.0, 5e-3 * engine * n)
