"""Every example runs (small grids, Agg backend)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from soilshock.io.case import load_case

ROOT = Path(__file__).resolve().parents[2]


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_case_file_validates():
    cases = sorted((ROOT / "examples").rglob("*.toml"))
    assert cases
    for path in cases:
        load_case(path)


def test_fig2_example_draws_the_four_methods(tmp_path, capsys):
    fig2 = _module(ROOT / "examples" / "riemann" / "fig2.py")
    assert fig2.main(["--cells", "100", "--out", str(tmp_path)]) == 0
    for q in ("p", "sigma", "u"):
        assert (tmp_path / f"fig2_{q}.png").stat().st_size > 10_000
    res = fig2.compute(100)
    assert set(res["profiles"]) == {"exact", "linearized", "nonlinear", "cross"}
    # the two predictors agree closely: the paper's point about the first-order scheme
    e = res["errors"]
    assert abs(e["linearized"]["u"] - e["nonlinear"]["u"]) < 0.05 * e["nonlinear"]["u"]
    assert all(np.isfinite(v) for m in e.values() for v in m.values())
