"""MPI (soilshock/parallel): tiles, the redistribution across tiles, and runs on two ranks against serial ones.

The runs launch ``mpiexec -n 2`` (the mpich wheel of the [mpi] extra, which [test] includes) in a
subprocess with a timeout, so that a hang fails the test instead of holding CI.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from soilshock.parallel.redistribute import line_anchors, nearest, redistribute_owned
from soilshock.parallel.tiling import TilingError, make_tiling, parse_tiles
from soilshock.solver import godunov2d as G2
from soilshock.solver.godunov2d.motion import _redistribute

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
ROD = ROOT / "examples" / "rod_impact" / "fig4.toml"


# ---------------------------------------------------------------------------------------------- the tiles
def test_tiles_cut_the_grid_evenly_and_every_value_has_one_owner():
    t = make_tiling(62, 81, 4)
    assert (t.tx, t.ty) == (2, 2)
    for kind, shape in (("cells", (62, 81)), ("nodes", (63, 82)), ("iface", (63, 81)), ("jface", (62, 82))):
        count = np.zeros(shape, dtype=int)
        for r in range(t.size):
            i0, i1, j0, j1 = t.owned_of(r, kind)
            count[i0:i1, j0:j1] += 1
            b = t.box_of(r, kind)
            assert b[0] <= i0 and i1 <= b[1] and b[2] <= j0 and j1 <= b[3]
        assert (count == 1).all(), kind
    assert make_tiling(10, 400, 2).tx == 1 and make_tiling(400, 10, 2).ty == 1  # the shorter cut


@pytest.mark.parametrize("js", [5, 10, 11, 12, 20])
def test_no_tile_owns_a_row_beside_a_slide_line_without_its_band(js):
    for n in (2, 3, 4):
        t = make_tiling(30, 41, n, slide_j=js)
        assert t.tx == 1
        for cut in t.ycuts[1:-1]:
            assert cut not in (js, js + 1)
        for r in range(t.size):
            _, _, j0, j1 = t.owned(r)
            if j0 <= js + 1 and js - 1 < j1:
                assert t.computes_slide(r)


@pytest.mark.parametrize("nx, ny, ranks, kw, words", [
    (30, 20, 2, {"tiles": (2, 1), "slide_j": 10}, "whole rows only"),
    (30, 20, 2, {"tiles": (3, 1)}, "makes 3 tiles"),
    (10, 3, 8, {}, "use fewer ranks"),
    (3, 20, 2, {"tiles": (2, 1)}, "fewer than 2 of the 3 cells"),
])
def test_tilings_that_cannot_be_are_refused_by_name(nx, ny, ranks, kw, words):
    with pytest.raises(TilingError, match=words):
        make_tiling(nx, ny, ranks, **kw)


@pytest.mark.parametrize("text, words", [("2", "TXxTY"), ("0x2", ">= 1"), ("ax2", "TXxTY")])
def test_bad_tiles_text_is_refused(text, words):
    with pytest.raises(TilingError, match=words):
        parse_tiles(text)
    assert parse_tiles("1x2") == (1, 2)


# ------------------------------------------------------------------ the redistribution along whole lines
@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("tiles", [2, 3, 5])
def test_the_redistribution_of_cut_lines_is_the_serial_one_bit_for_bit(seed, tiles):
    """Lines cut into tiles, each tile's owned nodes from the nearest anchors (the allgathered table):
    motion._redistribute of the whole line to the last bit, with anchors anywhere (none in a tile, at
    its ends, a zero span)."""
    rng = np.random.default_rng(seed)
    n_lines, n = 4, 23
    pos = np.cumsum(rng.uniform(0.1, 1.0, (n_lines, n)), axis=1)
    pos[1, 7:10] = pos[1, 7]  # a zero span between anchors
    vel0 = rng.normal(size=(n_lines, n))
    anch = (rng.uniform(size=(n_lines, n)) < [[0.0], [0.3], [0.1], [0.6]]).astype(float)
    anch[1, 7] = anch[1, 9] = 1.0
    serial = vel0.copy()
    for l in range(n_lines):
        _redistribute(pos[l], serial[l], anch[l])
    cuts = [round(n * k / tiles) for k in range(tiles + 1)]
    tables = np.empty((tiles, n_lines, 6))
    for t in range(tiles):
        line_anchors(pos, vel0, anch, True, (0, n_lines, cuts[t], cuts[t + 1], cuts[t], n - 1), tables[t])
    got = vel0.copy()
    for t in range(tiles):
        before, after = nearest(tables, t)
        mine = vel0.copy()
        redistribute_owned(pos, mine, anch, True, (0, n_lines, cuts[t], cuts[t + 1], cuts[t], n - 1), before, after)
        got[:, cuts[t]:cuts[t + 1]] = mine[:, cuts[t]:cuts[t + 1]]
    assert np.array_equal(got, serial)
    # along the other axis (rows of a transposed array) alike
    gotT = vel0.T.copy()
    posT, anchT = np.ascontiguousarray(pos.T), np.ascontiguousarray(anch.T)
    for t in range(tiles):
        line_anchors(posT, vel0.T.copy(), anchT, False, (0, n_lines, cuts[t], cuts[t + 1], cuts[t], n - 1), tables[t])
    for t in range(tiles):
        before, after = nearest(tables, t)
        mine = np.ascontiguousarray(vel0.T)
        redistribute_owned(posT, mine, anchT, False, (0, n_lines, cuts[t], cuts[t + 1], cuts[t], n - 1), before,
                           after)
        gotT[cuts[t]:cuts[t + 1]] = mine[cuts[t]:cuts[t + 1]]
    assert np.array_equal(gotT.T, serial)


# -------------------------------------------------------------------------------- runs on two ranks
def _mpiexec() -> str | None:
    return shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or shutil.which("mpiexec")


def _have_mpi() -> bool:
    try:
        import mpi4py  # noqa: F401
    except ImportError:
        return False
    return _mpiexec() is not None


needs_mpi = pytest.mark.skipif(not _have_mpi() and not os.environ.get("CI"),
                               reason="mpi4py and mpiexec (pip install -e '.[mpi]') are not installed")

SOILSHOCK = [sys.executable, "-m", "soilshock.cli"]


def _soilshock(args, ranks: int = 1, timeout: float = 600, env=None) -> subprocess.CompletedProcess:
    cmd = ([_mpiexec(), "-n", str(ranks)] if ranks > 1 else []) + SOILSHOCK + [str(a) for a in args]
    full_env = dict(os.environ, **(env or {}))
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=full_env, cwd=ROOT,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as exc:  # a hang is a failure, never a stuck CI
        pytest.fail(f"{' '.join(cmd)} did not end within {timeout} s:\n{exc.stdout}\n{exc.stderr}")


def _same_outputs(a: Path, b: Path) -> list[str]:
    """Every dataset of every fields file and every number of the CSV files, bit for bit: what differs."""
    bad = []
    names = sorted(p.name for p in a.iterdir() if p.suffix in (".h5", ".csv") and p.name != "checkpoint.h5")
    assert names == sorted(p.name for p in b.iterdir() if p.suffix in (".h5", ".csv") and p.name != "checkpoint.h5")
    for name in names:
        if name.endswith(".h5"):
            with h5py.File(a / name, "r") as fa, h5py.File(b / name, "r") as fb:
                def visit(key, obj):
                    if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiu":
                        if not np.array_equal(obj[()], fb[key][()], equal_nan=True):
                            bad.append(f"{name}:{key}")
                fa.visititems(visit)
                for key in ("time", "step"):
                    if fa.attrs.get(key) != fb.attrs.get(key):
                        bad.append(f"{name}@{key}")
        else:
            rows = [[ln for ln in (p / name).read_text().splitlines() if ln and not ln.startswith("#")]
                    for p in (a, b)]
            if rows[0] != rows[1]:
                bad.append(name)
    return bad


ROD_CASE = ["--set", 'problem.cell="2 mm"', "--set", 'problem.rod_length="60 mm"', "--set",
            'problem.section="30 mm"', "--set", 'problem.soil_depth="30 mm"', "--set", 'problem.time="8 us"',
            "--set", 'output.times=["4 us"]', "--set",
            'output.gauges=[{name="mid", position="6 mm", y="3 mm"}, {name="tr", position="2 mm", y="14 mm", '
            'lagrangian=true}]']
PLATE_CASE = ["--set", "problem.cells=[31, 40]", "--set", 'problem.time="8 us"', "--set",
              'output.times=["4 us"]']


def _plate_without_slide_line(folder: Path) -> Path:
    path = folder / "plate.toml"
    path.write_text("\n".join(ln for ln in PLATE.read_text().splitlines() if not ln.startswith("slide_y")))
    return path


@needs_mpi
@pytest.mark.parametrize("case, sets, tiles", [
    (ROD, ROD_CASE, None),                 # a slide line: whole rows, 1 x 2 (the y redistribution across tiles)
    ("plate", PLATE_CASE, "2x1"),          # columns: the x redistribution across tiles
    (ROD, ROD_CASE + ["--set", "solver.order=2", "--set", "problem.slide_friction=0.3", "--set",
                      'solver.tension_cutoff="principal"'], None),   # the face states, friction, the cut-off
])
def test_two_ranks_give_the_serial_run_bit_for_bit(tmp_path, case, sets, tiles):
    """fields_NNNN.h5 (every node and cell), the history (forces: the serial sums of the gathered faces;
    totals), the gauges and tracers of mpiexec -n 2 are the serial run's to the last bit."""
    if case == "plate":
        case = _plate_without_slide_line(tmp_path)
    serial, mpi = tmp_path / "serial", tmp_path / "mpi"
    r1 = _soilshock(["run", case, "--out", serial, "--quiet", "--threads", "1"] + sets)
    assert r1.returncode == 0, r1.stderr
    r2 = _soilshock(["run", case, "--out", mpi, "--quiet", "--threads", "1"] + sets
                    + (["--tiles", tiles] if tiles else []), ranks=2)
    assert r2.returncode == 0, r2.stderr
    assert _same_outputs(serial, mpi) == []
    assert len(list(mpi.glob("fields_*.h5"))) == 3 and (mpi / "gauges.csv").is_file()


@needs_mpi
def test_a_checkpoint_restarts_on_another_number_of_ranks(tmp_path):
    """Stopped on two ranks, restarted on one; stopped on one, restarted on two: both are the
    uninterrupted serial run bit for bit (a checkpoint holds the global arrays)."""
    sets = PLATE_CASE
    whole, a, b = tmp_path / "whole", tmp_path / "a", tmp_path / "b"
    assert _soilshock(["run", PLATE, "--out", whole, "--quiet"] + sets).returncode == 0
    r = _soilshock(["run", PLATE, "--out", a, "--quiet", "--stop-after", "20"] + sets, ranks=2)
    assert r.returncode == 0, r.stderr
    with h5py.File(a / "checkpoint.h5", "r") as h:
        assert h.attrs["simulation"] == "Simulation2D" and h.attrs["step"] == 20
    r = _soilshock(["restart", a, "--quiet"])
    assert r.returncode == 0, r.stderr
    assert _soilshock(["run", PLATE, "--out", b, "--quiet", "--stop-after", "20"] + sets).returncode == 0
    r = _soilshock(["restart", b, "--quiet"], ranks=2)
    assert r.returncode == 0, r.stderr
    assert _same_outputs(whole, a) == [] and _same_outputs(whole, b) == []


@needs_mpi
def test_what_cannot_be_split_is_a_clear_error_not_a_hang(tmp_path):
    r = _soilshock(["run", ROD, "--out", tmp_path / "x", "--quiet", "--tiles", "2x1"] + ROD_CASE, ranks=2,
                   timeout=300)
    assert r.returncode == 2 and "whole rows only" in r.stderr, r.stderr
    r = _soilshock(["run", "--out", tmp_path / "y", "--quiet"], ranks=2, timeout=300)   # Table 1: a 1D case
    assert r.returncode == 2 and "only 2D problems" in r.stderr, r.stderr


@needs_mpi
def test_a_failing_rank_ends_the_job_with_its_error(tmp_path):
    """A rank that raises in a step aborts every rank (MPI_Abort) with its traceback: no rank waits."""
    r = _soilshock(["run", PLATE, "--out", tmp_path / "x", "--quiet"] + PLATE_CASE, ranks=2, timeout=300,
                   env={"SOILSHOCK_MPI_FAULT": "1:3"})
    assert r.returncode != 0
    assert "a fault injected by SOILSHOCK_MPI_FAULT at step 3" in r.stderr and "aborting every rank" in r.stderr


# ------------------------------------------------------------------ rank 0's gathered arrays (no MPI)
class _FakeLeader:
    """Stands for the ranks: a gather copies the asked box from ``truth`` (the tiles' values)."""

    def __init__(self, truth):
        self.truth = truth
        self.gathers = []

    def call(self, code, a=0.0, b=0.0, payload=None, store=None):
        from soilshock.parallel.distributed import GATHER, TOTALS
        from soilshock.solver.core.exactsum import partial_sums, rounded

        self.commands = getattr(self, "commands", 0) + 1
        if code == TOTALS:   # each tile's own cells summed exactly, the limbs added (the reduce)
            self.totals = getattr(self, "totals", 0) + 1
            parts = [partial_sums(self.truth["cons"][i0:i1, j0:j1], 3)
                     for i0, i1, j0, j1 in (self.tiling.owned_of(r, "cells") for r in range(self.tiling.size))]
            return tuple(rounded(sum(parts)))
        assert code == GATHER
        for name, kind, (i0, i1, j0, j1, c0, c1) in payload:
            self.gathers.append((name, kind, (i0, i1, j0, j1, c0, c1)))
            dst = store[name][i0:i1, j0:j1]
            src = self.truth[name][i0:i1, j0:j1]
            if dst.ndim > 2:
                dst, src = dst[:, :, c0:c1], src[:, :, c0:c1]
            dst[...] = src


class _Arrays:
    def __init__(self, **kw):
        self.__dict__.update(kw)


def test_rank_0_gathers_what_is_read_once_per_step_and_behaves_as_the_array(tmp_path):
    from soilshock.parallel.distributed import DistributedSimulation2D
    from soilshock.parallel.tiling import make_tiling
    from soilshock.io.case import load_case
    from soilshock.problems.registry import problem_type

    case = load_case(PLATE, ["problem.cells=[12, 10]"])
    g = problem_type(case).build(case)
    truth = {n: np.asarray(getattr(g, n)) + 1.0 for n in ("X", "Y", "VX", "VY", "W", "cons", "aux", "FI", "FJ")}
    leader = _FakeLeader(truth)
    leader.tiling = make_tiling(*g.shape, 2, slide_j=g.slide_j)
    sim = DistributedSimulation2D.of(g, leader, leader.tiling)
    assert np.array_equal(sim.W, g.W) and not leader.gathers   # the start: no gather
    sim._changed()                                             # a step later
    assert sim.W[3, 4, 0] == truth["W"][3, 4, 0] and leader.gathers[-1][2] == (3, 4, 0, g.shape[1], 0, 1)
    assert sim.W[3, 7, 0] == truth["W"][3, 7, 0] and len(leader.gathers) == 1   # its column came with it
    assert np.array_equal(sim.FI[0], truth["FI"][0]) and leader.gathers[-1][2][:2] == (0, 1)
    # the sides' forces the same way: each an exact sum of the side's faces (here the serial simulation's)
    forces = g.side_forces()
    left = -g.FI[0, :, G2.F_SIGMA] * g.FI[0, :, G2.F_AREA] * (g.CI[0] >= 0)
    assert forces[0] == math.fsum(left) and len(forces) == 4
    m = sim.totals()
    # the tiles' exact sums: the serial ones (each the exactly rounded sum of every cell) to the last bit,
    # and no cell gathered for them
    assert m == g.__class__.totals(_Arrays(cons=truth["cons"], threads=1))
    assert m[0] == math.fsum(truth["cons"][:, :, 0].ravel()) and leader.totals == 1
    assert not [p for p in leader.gathers if p[0] == "cons"]
    n = len(leader.gathers)
    assert np.array_equal(sim.X - 1.0, truth["X"] - 1.0) and (sim.Y == truth["Y"]).all()
    assert float(np.sum(sim.aux)) == float(np.sum(truth["aux"])) and sim.W.shape == g.W.shape
    assert len(leader.gathers) == n + 3                        # X, Y, aux whole, once each
    sim.X[2, 2]
    assert len(leader.gathers) == n + 3
    with h5py.File(tmp_path / "a.h5", "w") as h:
        h.create_dataset("W", data=sim.W)
    with h5py.File(tmp_path / "a.h5", "r") as h:
        assert np.array_equal(h["W"][()], truth["W"])
    # two steps that read the same parts: the third gathers them all in its first command
    for _ in range(2):
        sim._changed()
        sim.FI[0], sim.FJ[:, -1], sim.totals()
    sim._changed()
    before = leader.commands
    sim.FI[0], sim.FJ[:, -1], sim.totals()
    assert leader.commands == before + 2   # one gather of the faces, one reduce of the totals


def test_the_step_travels_in_the_failure_allreduce_as_an_integer_of_the_same_order():
    from soilshock.parallel.tile import _from_order_key, _order_key

    vals = [-np.inf, -2.0, -1.0, -1e-300, -0.0, 0.0, 5e-324, 1e-300, 9.35e-10, 1.0, 1e300, np.inf]
    keys = [_order_key(v) for v in vals]
    assert keys == sorted(keys) and len(set(keys)) == len(keys)
    assert all(np.float64(_from_order_key(k)).tobytes() == np.float64(v).tobytes() for k, v in zip(keys, vals))
