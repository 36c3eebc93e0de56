"""Faults: runs killed at chosen moments, signals, corrupted checkpoints, full disks, two runs in a folder.

What must hold whatever happens (issue 12): every file written before stays readable, a restart
from a checkpoint is the uninterrupted run bit for bit, a checkpoint that is not what was
written is refused, and an input refused never touches the run in its folder.

The kills are real (``SIGKILL`` sent by a run to itself from inside the write it interrupts, in
a subprocess), the moments chosen at random from a seeded generator; the full disk is a small
tmpfs where this machine lets us mount one (root), else skipped, and everywhere a disk whose free
space is faked.  ``-m slow`` runs the long version (more kills, more corruptions).
"""

from __future__ import annotations

import errno
import json
import os
import random
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

from soilshock.cli import main
from soilshock.io import space
from soilshock.io.case import load_case
from soilshock.io.checkpoint import CheckpointError, read_checkpoint
from soilshock.io.gauges import read_gauges_csv
from soilshock.io.hdf5 import read_meta, read_snapshot, snapshot_index
from soilshock.io.history import read_history
from soilshock.problems.table1 import default_case_path
from soilshock.runner import FolderInUse, restart, run_case
from soilshock.runner.folder import LOCK_NAME, RunFolder

ROOT = Path(__file__).resolve().parents[2]
PLATE = ROOT / "examples" / "plate" / "plate_on_sand.toml"
TABLE1 = default_case_path()

#: a 1D run with snapshots, gauges (a tracer among them) and checkpoints: 39 steps
RUN1D = ["solver.cells=60", "output.snapshots=6", "output.checkpoint_every_steps=7", "output.gauge_every=2"]
#: a small plate (2D): fields at t = 0, 4 us and the end, the history and two gauges
RUN2D = ["problem.cells=[31, 40]", "problem.time='8 us'", "output.times=['4 us']", "output.checkpoint_every_steps=9"]


def readable(out: Path) -> dict:
    """Read every output of a run folder the way the readers do; returns what was found."""
    found = {}
    if (out / "results.h5").is_file():
        meta = read_meta(out)
        found["status"] = meta["status"]
        found["snapshots"] = [read_snapshot(out, n).step for n, _, _ in snapshot_index(out)]
    if (out / "gauges.csv").is_file():
        found["gauges"] = len(read_gauges_csv(out / "gauges.csv")["t"])
    for name in ("history.csv", "forces.csv"):
        if (out / name).is_file():
            found["history"] = len(read_history(out / name)["t [s]"])
    fields = sorted(out.glob("fields_*.h5"))
    for p in fields:
        with h5py.File(p, "r") as h:
            assert h["cells/density"].shape
    found["fields"] = len(fields)
    return found


@pytest.fixture(scope="module")
def whole1d(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole1d")
    return out, run_case(load_case(TABLE1, RUN1D), out, progress=False, figure=False)


@pytest.fixture(scope="module")
def whole2d(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole2d")
    return out, run_case(load_case(PLATE, RUN2D), out, progress=False, figure=False)


def same_1d(a: Path, b: Path) -> None:
    ia, ib = snapshot_index(a), snapshot_index(b)
    assert [(n, t, s) for n, t, s in ia] == [(n, t, s) for n, t, s in ib]
    for name, _, _ in ia:
        sa, sb = read_snapshot(a, name), read_snapshot(b, name)
        for k in sa.profile:
            assert np.array_equal(sa.profile[k], sb.profile[k]), (name, k)
        for k in sa.arrays:
            assert np.array_equal(sa.arrays[k], sb.arrays[k]), (name, k)
    assert (a / "gauges.csv").read_bytes() == (b / "gauges.csv").read_bytes()


def same_2d(a: Path, b: Path) -> None:
    fa, fb = sorted(p.name for p in a.glob("fields_*.h5")), sorted(p.name for p in b.glob("fields_*.h5"))
    assert fa == fb
    for name in fa:
        with h5py.File(a / name, "r") as ha, h5py.File(b / name, "r") as hb:
            for k in ha["cells"]:
                assert np.array_equal(ha["cells"][k][()], hb["cells"][k][()], equal_nan=True), (name, k)
    ha, hb = read_history(a / "history.csv"), read_history(b / "history.csv")
    assert ha == hb
    assert (a / "gauges.csv").read_bytes() == (b / "gauges.csv").read_bytes()


# --------------------------------------------------------------------------
# kills at chosen moments (subprocesses that SIGKILL themselves inside a write)
# --------------------------------------------------------------------------
DRIVER = textwrap.dedent('''
    import json, os, signal, sys
    phase, n, out, source, sets, how = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], json.loads(sys.argv[5]), sys.argv[6]
    count = [0]

    def hit():
        count[0] += 1
        if count[0] == n:
            os.kill(os.getpid(), getattr(signal, how))

    def wrap(module, name, before=True):
        f = getattr(module, name)
        def g(*a, **k):
            if before:
                hit()
            r = f(*a, **k)
            if not before:
                hit()
            return r
        setattr(module, name, g)

    import soilshock.io.hdf5 as H, soilshock.io.checkpoint as C, soilshock.io.history as Hi, soilshock.io.fields2d as F
    import soilshock.io.gauges as G, soilshock.runner.trackers as T
    if phase == "snapshot":       # between two datasets of a snapshot group of results.h5
        wrap(H, "_put")
    elif phase == "checkpoint":   # between two arrays of the temporary checkpoint
        wrap(C, "_array_digest")
    elif phase == "rename":       # the checkpoint written, not yet renamed over the old one
        wrap(C, "atomic_replace")
    elif phase == "history":      # half a history row written
        f = Hi.append_rows
        def half(fh, rows, a, b):
            if count[0] + 1 == n:
                fh.write("0.000123,4.5"); fh.flush()
            hit(); f(fh, rows, a, b)
        Hi.append_rows = half
    elif phase == "gauges":       # a gauge row half written and flushed
        f = G.GaugeRecorder.record
        def half(self, sim):
            if count[0] + 1 == n and self._file is not None:
                self._file.write("1.5e-05,3,1000.0,"); self._file.flush()
            hit(); f(self, sim)
        G.GaugeRecorder.record = half
    elif phase == "fields":       # a fields file written, its xmf not yet
        wrap(F, "_write_xmf")
    elif phase == "step":         # after a step, before the next
        wrap(T.Progress, "step")
    from soilshock.cli import main
    if source == "-restart":
        sys.exit(main(["restart", out, "--quiet"]))
    argv = ["run"] + ([source] if source != "-" else []) + ["--out", out, "--quiet"]
    for s in sets:
        argv += ["--set", s]
    sys.exit(main(argv))
''')


def drive(tmp_path: Path, phase: str, n: int, out: Path, source, sets, how="SIGKILL") -> int:
    script = tmp_path / "driver.py"
    script.write_text(DRIVER)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, str(script), phase, str(n), str(out), str(source or "-"), json.dumps(sets),
                           how], env=env, capture_output=True, text=True, timeout=600)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc.returncode


def kills(seed: int, count: int, phases, top: dict) -> list:
    rnd = random.Random(seed)
    return [(ph, rnd.randint(1, top[ph])) for ph in (rnd.choice(phases) for _ in range(count))]


def slow(params) -> list:
    return [pytest.param(*p, marks=pytest.mark.slow) for p in params]


PHASES_1D = (["snapshot", "checkpoint", "rename", "gauges", "step"],
             {"snapshot": 60, "checkpoint": 40, "rename": 5, "gauges": 20, "step": 38})
PHASES_2D = (["history", "fields", "checkpoint", "step"], {"history": 30, "fields": 2, "checkpoint": 30, "step": 30})
#: a few kills in every test run, many more with -m slow
KILLS_1D = kills(12, 3, *PHASES_1D) + slow(kills(112, 30, *PHASES_1D))
KILLS_2D = kills(13, 2, *PHASES_2D) + slow(kills(113, 12, *PHASES_2D))


@pytest.mark.parametrize("phase,n", KILLS_1D)
def test_a_1d_run_killed_anywhere_keeps_its_files_and_restarts_bit_for_bit(phase, n, whole1d, tmp_path):
    whole, full = whole1d
    out = tmp_path / "run"
    code = drive(tmp_path, phase, n, out, TABLE1, RUN1D)
    assert code in (-9, 0), code  # killed (or the moment never came)
    readable(out)
    if not (out / "checkpoint.h5").is_file():
        assert main(["restart", str(out), "--quiet"]) == 2  # no checkpoint yet: said, nothing touched
        return
    res = restart(out, progress=False, figure=False)
    assert res.completed and res.step == full.step
    same_1d(whole, out)
    assert not list(out.glob(".*.tmp")) and not list(out.glob("*.tmp"))  # the killed run's temporaries went


@pytest.mark.parametrize("phase,n", KILLS_2D)
def test_a_2d_run_killed_anywhere_keeps_its_history_gauges_and_fields(phase, n, whole2d, tmp_path):
    whole, full = whole2d
    out = tmp_path / "run"
    code = drive(tmp_path, phase, n, out, PLATE, RUN2D)
    assert code in (-9, 0), code
    found = readable(out)
    if phase in ("history", "step") and code == -9:  # what was computed before the kill is there
        assert found.get("history", 0) >= 1 and found.get("gauges", 0) >= 1
    if not (out / "checkpoint.h5").is_file():
        return
    res = restart(out, progress=False, figure=False)
    assert res.completed
    same_2d(whole, out)


def test_a_2d_run_killed_without_checkpoints_keeps_its_history_and_gauges(tmp_path):
    """Issue 12 item 3: kill -9 of a 2D run without checkpoints lost history.csv and gauges.csv."""
    out = tmp_path / "run"
    sets = RUN2D[:3] + ["output.gauges=[{name = 'g', position = '5 mm', y = '10 mm'}]"]
    assert drive(tmp_path, "step", 25, out, PLATE, sets) == -9
    h = read_history(out / "history.csv")
    g = read_gauges_csv(out / "gauges.csv")
    assert len(h["t [s]"]) >= 1 and len(g["t"]) >= 1
    assert "# status: running" in (out / "history.csv").read_text()


def test_sigterm_stops_at_the_end_of_a_step_with_a_checkpoint(whole1d, tmp_path):
    """Issue 12 item 4: SIGTERM was not handled (exit 143, no histories, status left running)."""
    whole, full = whole1d
    out = tmp_path / "run"
    sets = [s for s in RUN1D if "checkpoint_every" not in s]  # no checkpoints of its own
    assert drive(tmp_path, "step", 17, out, TABLE1, sets, how="SIGTERM") == 143
    assert read_meta(out)["status"] == "interrupted"
    ckpt = read_checkpoint(out)
    assert ckpt.step == 17
    res = restart(out, progress=False, figure=False)
    assert res.completed
    for (n, t, s), (n2, t2, s2) in zip(snapshot_index(whole), snapshot_index(out)):
        assert (t, s) == (t2, s2)
        assert np.array_equal(read_snapshot(whole, n).arrays["W"], read_snapshot(out, n2).arrays["W"])


def test_sigterm_on_a_2d_run_writes_its_history(tmp_path):
    out = tmp_path / "run"
    assert drive(tmp_path, "step", 12, out, PLATE, RUN2D[:3], how="SIGTERM") == 143
    text = (out / "history.csv").read_text()
    assert "# status: interrupted" in text and len(read_history(out / "history.csv")["t [s]"]) == 12
    assert read_checkpoint(out).step == 12


def test_ctrl_c_stops_at_the_end_of_the_step_and_restarts_bit_for_bit(whole1d, tmp_path):
    whole, full = whole1d
    out = tmp_path / "run"
    assert drive(tmp_path, "step", 9, out, TABLE1, RUN1D, how="SIGINT") == 130
    assert read_checkpoint(out).step == 9
    assert restart(out, progress=False, figure=False).completed
    same_1d(whole, out)


def test_restarts_are_counted_even_when_each_is_killed(tmp_path):
    """Issue 12 item 7: 'restarts' stayed 1 after 9 restarts killed before their first checkpoint."""
    out = tmp_path / "run"
    sets = ["solver.cells=60", "output.checkpoint_every_steps=1000"]
    assert main(["run", "--out", str(out), "--quiet", "--stop-after", "5"] + [a for s in sets for a in ("--set", s)]) == 0
    for _ in range(2):
        assert drive(tmp_path, "step", 2, out, "-restart", []) == -9
    assert read_checkpoint(out).bookkeeping["restarts"] == 2
    assert restart(out, progress=False, figure=False).completed
    assert read_meta(out)["restarts"] == 3
    # the lock the killed runs held did not block the folder


# --------------------------------------------------------------------------
# checkpoints verified before they are trusted
# --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def stopped1d(tmp_path_factory, whole1d):
    out = tmp_path_factory.mktemp("stopped1d")
    run_case(load_case(TABLE1, RUN1D), out, progress=False, figure=False, stop_after_steps=20)
    return out


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns(LOCK_NAME))
    return dst


def _files(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.is_file() and p.name != LOCK_NAME}


FLIPS = random.Random(7).sample(range(0, 60000), 8) + slow([(o,) for o in random.Random(8).sample(range(60000), 60)])


@pytest.mark.parametrize("offset", FLIPS)
def test_a_flipped_byte_in_a_checkpoint_is_refused_or_harmless(offset, stopped1d, whole1d, tmp_path, capsys):
    """A flipped byte anywhere: the restart refuses (exit 2, one message, the folder untouched) or, if the
    byte was padding, gives the uninterrupted run bit for bit. Never a different result."""
    whole, _ = whole1d
    out = _copy(stopped1d, tmp_path / "run")
    path = out / "checkpoint.h5"
    data = bytearray(path.read_bytes())
    offset %= len(data)
    data[offset] ^= 0x10
    path.write_bytes(bytes(data))
    before = _files(out)
    code = main(["restart", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if code == 2:
        assert "checkpoint" in err
        assert _files(out) == before
    else:
        assert code == 0
        same_1d(whole, out)


@pytest.mark.parametrize("what", ["state/W", "state/mid", "state/rf", "bookkeeping", "case"])
def test_a_corrupted_checkpoint_field_is_named(what, stopped1d, tmp_path, capsys):
    out = _copy(stopped1d, tmp_path / "run")
    with h5py.File(out / "checkpoint.h5", "r") as f:
        offset = f[what].id.get_offset()
    with open(out / "checkpoint.h5", "r+b") as fh:
        fh.seek(offset + 3)
        fh.write(b"\x7f\x00\xff")
    before = _files(out)
    assert main(["restart", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "damaged" in err and "Traceback" not in err
    assert _files(out) == before


def test_garbage_written_into_a_checkpoint_is_refused(stopped1d, tmp_path, capsys):
    out = _copy(stopped1d, tmp_path / "run")
    path = out / "checkpoint.h5"
    data = bytearray(path.read_bytes())
    data[len(data) // 3: len(data) // 3 + 4000] = os.urandom(4000)
    path.write_bytes(bytes(data))
    assert main(["restart", str(out), "--quiet"]) == 2
    assert "checkpoint" in capsys.readouterr().err


def test_a_checkpoint_from_another_run_is_refused(stopped1d, tmp_path, capsys):
    """Issue 12 item 7: a checkpoint copied from another folder restarted and mixed two runs."""
    other = tmp_path / "other"
    run_case(load_case(TABLE1, RUN1D + ["output.gauges=[{name = 'g', position = 0.1}]"]), other, progress=False,
             figure=False, stop_after_steps=20)
    out = _copy(stopped1d, tmp_path / "run")
    shutil.copy(other / "checkpoint.h5", out / "checkpoint.h5")
    before = _files(out)
    assert main(["restart", str(out), "--quiet"]) == 2
    assert "another run" in capsys.readouterr().err
    assert _files(out) == before
    # the same case run again is another run too (its run_id)
    again = tmp_path / "again"
    run_case(load_case(TABLE1, RUN1D), again, progress=False, figure=False, stop_after_steps=20)
    shutil.copy(again / "checkpoint.h5", out / "checkpoint.h5")
    with pytest.raises(CheckpointError, match="another run"):
        restart(out, progress=False, figure=False)


def test_stale_temporaries_of_killed_runs_are_removed(stopped1d, tmp_path):
    out = _copy(stopped1d, tmp_path / "run")
    for name in (".checkpoint.h5.12345.tmp", "history.csv.tmp", ".fields_0003.h5.tmp"):
        (out / name).write_bytes(b"half")
    assert restart(out, progress=False, figure=False).completed
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*.tmp"))


# --------------------------------------------------------------------------
# a full disk
# --------------------------------------------------------------------------
def fake_disk(monkeypatch, free: int) -> dict:
    """The disk of every output folder has ``free`` bytes, less what the run writes."""
    state = {"free": free, "base": None}

    def free_bytes(folder):
        return state["free"]

    monkeypatch.setattr(space, "free_bytes", free_bytes)
    return state


def test_a_full_disk_stops_the_run_with_one_message(tmp_path, monkeypatch, capsys):
    """Issue 12 item 5: dozens of h5py tracebacks and a bus error; now one message and exit 1."""
    out = tmp_path / "run"
    budget = {"n": 0}

    def free_bytes(folder):  # room for the start and three snapshots, then none
        budget["n"] += 1
        return 10 ** 9 if budget["n"] < 12 else space.RESERVE + 1000

    monkeypatch.setattr(space, "free_bytes", free_bytes)
    code = main(["run", "--out", str(out), "--quiet"] + [a for s in RUN1D for a in ("--set", s)])
    err = capsys.readouterr().err
    assert code == 1 and err.count("disk") >= 1 and "Traceback" not in err
    assert "is full" in err and len(err.strip().splitlines()) <= 2
    found = readable(out)
    assert found["status"] == "failed" and found["snapshots"]
    before = _files(out)
    # a restart on the full disk refuses before it writes
    assert main(["restart", str(out), "--quiet"]) == 1
    assert "is full" in capsys.readouterr().err
    assert _files(out) == before
    # with room again it continues
    monkeypatch.setattr(space, "free_bytes", lambda folder: 10 ** 9)
    assert main(["restart", str(out), "--quiet"]) == 0
    assert read_meta(out)["status"] == "completed"


def test_a_write_that_meets_a_full_disk_leaves_no_broken_snapshot(tmp_path, monkeypatch, capsys):
    """ENOSPC in the middle of a snapshot (another program filled the disk after the check)."""
    import soilshock.io.hdf5 as H

    out = tmp_path / "run"
    real, calls = H._put, {"n": 0}

    def put(*a, **k):
        calls["n"] += 1
        if calls["n"] == 30:  # the third snapshot, half written
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*a, **k)

    monkeypatch.setattr(H, "_put", put)
    assert main(["run", "--out", str(out), "--quiet"] + [a for s in RUN1D for a in ("--set", s)]) == 1
    err = capsys.readouterr().err
    assert "is full" in err and "Traceback" not in err
    found = readable(out)
    assert found["status"] == "failed" and len(found["snapshots"]) == 2
    assert main(["export", str(out), "--csv", str(tmp_path / "x.csv"), "--quiet"]) == 0
    assert main(["plot", str(out), "--out", str(tmp_path / "x.png"), "--quiet"]) == 0


def test_a_full_disk_on_a_2d_run(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    budget = {"n": 0}

    def free_bytes(folder):
        budget["n"] += 1
        return 10 ** 9 if budget["n"] < 8 else 1000

    monkeypatch.setattr(space, "free_bytes", free_bytes)
    code = main(["run", str(PLATE), "--out", str(out), "--quiet"] + [a for s in RUN2D for a in ("--set", s)])
    err = capsys.readouterr().err
    assert code == 1 and "is full" in err and "Traceback" not in err
    readable(out)


def _mount_small_disk(path: Path, size: str) -> bool:
    if not sys.platform.startswith("linux") or os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    path.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True)
    return proc.returncode == 0


def test_a_real_full_disk(tmp_path, capsys):
    """A 1 MiB tmpfs (only where this process may mount one: root on Linux; skipped elsewhere)."""
    disk = tmp_path / "disk"
    if not _mount_small_disk(disk, "1m"):
        pytest.skip("no small filesystem can be mounted here (needs root on Linux)")
    try:
        out = disk / "run"
        code = main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=400", "--set", "output.snapshots=200",
                     "--set", "output.checkpoint_every_steps=5"])
        err = capsys.readouterr().err
        assert code == 1 and "is full" in err and "Traceback" not in err
        found = readable(out)
        assert found["status"] == "failed" and found["snapshots"]
        before = _files(out)
        assert main(["restart", str(out), "--quiet"]) == 1
        assert _files(out) == before
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


# --------------------------------------------------------------------------
# one run per folder, and a refused input touches nothing
# --------------------------------------------------------------------------
def test_a_second_run_into_a_busy_folder_stops(tmp_path, capsys):
    """Issue 12 item 2: two runs at once mixed their snapshots in one results.h5."""
    out = tmp_path / "run"
    with RunFolder(out) as held:
        held.lock("run")
        assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40"]) == 2
        err = capsys.readouterr().err
        assert "in use by another run" in err and f"pid {os.getpid()}" in err
        with pytest.raises(FolderInUse):
            run_case(load_case(TABLE1, ["solver.cells=40"]), out, progress=False)
        assert not (out / "results.h5").exists()
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40"]) == 0  # released


@pytest.mark.parametrize("sets", [["problem.time=20us"],                              # output times beyond the end
                                  ["problem.regions.0.x=['-10 mm', '-9.9 mm']"],       # a region of no cell
                                  ["problem.motion='euler'"],                          # fixed nodes, a slide line
                                  ["problem.regions.1.x=['-1 m', '-5 mm']"],           # a gap between regions
                                  ['title="a\\u0000b"'],
                                  ["output.gauges=[{name = 'g', position = 1.0, y = 0.01}]"]])
def test_a_refused_rerun_leaves_the_finished_2d_run_as_it_was(sets, whole2d, tmp_path, capsys):
    """Issue 12 item 1: a rerun refused for its input destroyed the finished run in its folder."""
    out = _copy(whole2d[0], tmp_path / "run")
    before = _files(out)
    assert main(["run", str(PLATE), "--out", str(out), "--quiet"] + [a for s in sets for a in ("--set", s)]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert _files(out) == before


@pytest.mark.parametrize("sets", [['output.gauges=[{name = "g\\u0000", position = 0.1}]'], ['title="\\u0000"'],
                                  ["output.times=['2 ms']"], ["output.gauges=[{name = 't', position = 0.1}]"]])
def test_a_refused_rerun_leaves_the_finished_1d_run_as_it_was(sets, whole1d, tmp_path, capsys):
    out = _copy(whole1d[0], tmp_path / "run")
    before = _files(out)
    assert main(["run", "--out", str(out), "--quiet"] + [a for s in sets for a in ("--set", s)]) == 2
    assert _files(out) == before


def test_a_start_that_fails_puts_the_old_run_back(whole1d, tmp_path, monkeypatch):
    from soilshock.runner import trackers

    out = _copy(whole1d[0], tmp_path / "run")
    before = _files(out)

    def broken(self, run):
        raise OSError("cannot write here")

    monkeypatch.setattr(trackers.Gauges, "start", broken)
    with pytest.raises(OSError, match="cannot write here"):
        run_case(load_case(TABLE1, RUN1D), out, progress=False)
    assert _files(out) == before and not (out / ".previous-run").exists()


def test_a_folder_holds_one_run(whole1d, tmp_path, capsys):
    """Issue 12 item 6: a 2D run into a 1D run's folder left results.h5, which plot and export then read."""
    out = _copy(whole1d[0], tmp_path / "run")
    assert main(["run", str(PLATE), "--out", str(out), "--quiet"] + [a for s in RUN2D[:3] for a in ("--set", s)]) == 0
    names = {p.name for p in out.iterdir()}
    assert "results.h5" not in names and "profiles.png" not in names and "checkpoint.h5" not in names
    assert main(["export", str(out), "--csv", str(tmp_path / "x.csv")]) == 2
    assert "2D run" in capsys.readouterr().err
    # and back: the 1D run leaves no fields files
    assert main(["run", "--out", str(out), "--quiet", "--set", "solver.cells=40"]) == 0
    assert not list(out.glob("fields_*")) and not (out / "history.csv").exists()


def test_setting_the_old_run_aside_cut_short_puts_it_back(whole1d, tmp_path, monkeypatch):
    """An interrupt while the old files are moved aside: the ones moved go back, none is deleted."""
    out = _copy(whole1d[0], tmp_path / "run")
    before = _files(out)
    real, moved = Path.replace, {"n": 0}

    def replace(self, target):
        if ".previous-run" in str(target):
            moved["n"] += 1
            if moved["n"] == 2:
                raise KeyboardInterrupt
        return real(self, target)

    monkeypatch.setattr(Path, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        run_case(load_case(TABLE1, RUN1D), out, progress=False)
    monkeypatch.setattr(Path, "replace", real)
    assert _files(out) == before and not (out / ".previous-run").exists()
