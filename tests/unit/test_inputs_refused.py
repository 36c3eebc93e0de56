"""Inputs read exactly or refused naming their field, by `validate` as by `run` (issue 12, items 8-14).

Each test here failed before the fix it names: a value misread without a word, a traceback, or a
case that `validate` called valid and `run` refused (or ran into nonsense).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from soilshock.cli import main
from soilshock.io.case import CaseError, load_case
from soilshock.units import UnitError, to_si

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "examples"
TABLE1 = EX / "riemann" / "table1.toml"
PLATE = EX / "plate" / "plate_on_sand.toml"
FIG4 = EX / "rod_impact" / "fig4.toml"
SPHERE = EX / "explosion" / "sand_sphere.toml"


def refused(capsys, *args) -> str:
    """Run the command line; it must refuse (exit 2) with one message and no traceback."""
    assert main([str(a) for a in args]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    return err


def validate_and_run_refuse(capsys, tmp_path, source, sets, path, words=""):
    """`validate` and `run` refuse the same case, naming ``path``; the run leaves its folder untouched."""
    args = [a for s in sets for a in ("--set", s)]
    err = refused(capsys, "validate", source, *args)
    assert path in err and words in err, err
    out = tmp_path / "refused"
    err = refused(capsys, "run", source, "--out", out, "--quiet", *args)
    assert path in err and words in err, err
    assert not out.exists()  # a refused input touches nothing


# --------------------------------------------------------------------------
# item 8: units read exactly
# --------------------------------------------------------------------------
@pytest.mark.parametrize("text,value", [("\u221250 m/s", -50.0), ("-50 m/s", -50.0), ("5m/s", 5.0), ("1_000 m/s", 1000.0),
                                        (".5 m/s", 0.5), ("3 km/h", 3 / 3.6), ("1e-300 m/s", 1e-300)])
def test_quantities_that_read_exactly(text, value):
    assert to_si(text, "velocity") == pytest.approx(value, rel=1e-14)


@pytest.mark.parametrize("text,dimension", [("1,5 m/s", "velocity"), ("1,36 g/cm^3", "density"),
                                            ("1 000 m/s", "velocity"), ("1e-400 m/s", "velocity"),
                                            ("1e-400", "velocity"), ("1e-320 m/s", "velocity"),
                                            ("1e-300 ns", "time"), ("2*3 m/s", "velocity"), ("(1+2) m/s", "velocity"),
                                            ("MPa", "pressure"), ("\u2013 5 m/s", "velocity"), ("\u00bd m/s", "velocity")])
def test_quantities_that_would_be_misread_are_refused(text, dimension):
    with pytest.raises(UnitError, match="cannot read|too small"):
        to_si(text, dimension)


@pytest.mark.parametrize("value,words", [("1,5 m/s", "decimal point"), ("1 000 m/s", "no spaces"),
                                         ("1e-400 m/s", "too small"), ("1e-400", "too small")])
def test_misread_units_are_refused_naming_the_field(capsys, tmp_path, value, words):
    validate_and_run_refuse(capsys, tmp_path, TABLE1, [f"problem.left.velocity={value}"], "problem.left.velocity",
                            words)


def test_the_unicode_minus_is_a_minus():
    case = load_case(TABLE1, ["problem.left.velocity=\u221250 m/s"])
    assert case.problem.left.velocity == -50.0


def test_a_toml_float_that_underflows_is_refused_naming_its_key():
    text = TABLE1.read_text().replace('velocity = "0 m/s"', "velocity = 1e-400", 1)
    with pytest.raises(CaseError, match=r"problem\.left\.velocity: 1e-400 is too small"):
        load_case(text)


# --------------------------------------------------------------------------
# item 9: no tracebacks
# --------------------------------------------------------------------------
@pytest.mark.parametrize("nest", ["a = " + "[" * 5000 + "]" * 5000, "a = " + "{b = " * 3000 + "1" + "}" * 3000,
                                  "a = " + "[" * 60 + "]" * 60])
def test_deeply_nested_case_files_are_refused(capsys, tmp_path, nest):
    path = tmp_path / "deep.toml"
    path.write_text('title = "deep"\n' + nest + "\n")
    assert "nested" in refused(capsys, "validate", path)


def test_deep_tables_as_dotted_keys_are_refused(capsys, tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text('title = "deep"\n[' + ".".join(["t"] * 5000) + "]\nx = 1\n")
    assert "nested more than" in refused(capsys, "validate", path)


def test_riemann_of_a_case_without_two_states_is_refused(capsys):
    err = refused(capsys, "riemann", SPHERE)
    assert "problem.type" in err and "riemann" in err


def test_too_many_riemann_points_are_refused(capsys):
    err = refused(capsys, "riemann", TABLE1, "--points=-1:1:1000000000")
    assert "--points" in err and "10000000" in err


# --------------------------------------------------------------------------
# item 10: errors that name the field
# --------------------------------------------------------------------------
@pytest.mark.parametrize("sets,path", [(["materials.medium.bulk_modulus=1e300"], "problem.left"),
                                       (["problem.left.density=1e300"], "problem.left"),
                                       (['title="a\\u0000b"'], "title"),
                                       (["output.gauges=[{name = \"g\\u0000\", position = 0.1}]"], "output.gauges")])
def test_extreme_and_binary_values_name_their_field(capsys, tmp_path, sets, path):
    validate_and_run_refuse(capsys, tmp_path, TABLE1, sets, path)


def test_a_utf8_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + TABLE1.read_bytes())
    assert load_case(path).title == load_case(TABLE1).title
