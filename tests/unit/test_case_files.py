"""Case files: loading, units, validation messages, overrides, docs, fuzzing."""

from __future__ import annotations

import copy
import re
import tomllib
from pathlib import Path
from typing import get_args

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from soilshock.io import schema_doc
from soilshock.io.case import (Case, CaseError, SolverName, case_to_dict, expand_preset, load_case,
                               validate_case)
from soilshock.materials.model import MaterialSpec
from soilshock.materials.presets import PRESETS
from soilshock.problems.table1 import default_case, default_case_path
from soilshock.riemann import SOLVERS, SideState

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "riemann" / "table1.toml"
BASE = tomllib.loads(EXAMPLE.read_text())


def raw():
    return copy.deepcopy(BASE)


def errors_of(source, overrides=()) -> CaseError:
    with pytest.raises(CaseError) as info:
        load_case(source, overrides)
    return info.value


def paths(err: CaseError) -> list[str]:
    return [i.path for i in err.issues]


# --------------------------------------------------------------------------
# the example and the embedded default
# --------------------------------------------------------------------------
def test_example_gives_si_numbers():
    case = load_case(EXAMPLE)
    pr = case.problem
    assert pr.type == "riemann"
    assert pr.interface == 0.0 and pr.domain == (-1.0, 1.0)
    assert pr.time == pytest.approx(1e-3, rel=1e-12)
    left, mat = case.side_state("left")
    assert isinstance(left, SideState)
    assert left.rho == pytest.approx(1360.0, rel=1e-12)
    assert pr.left.stress == pytest.approx(-100e6, rel=1e-12)
    assert left.s == pytest.approx(-10e6, rel=1e-9)
    assert left.u == 0.0 and left.v == 0.0 and left.tau == 0.0
    assert mat.pressure(left.rho) == pytest.approx(90e6, rel=1e-9)
    right, mat_r = case.side_state("right")
    assert right.rho == pytest.approx(1000.0, rel=1e-12)
    assert right.s == pytest.approx(0.0, abs=1e-3)
    assert mat_r is mat  # one material, built once
    assert mat.spec == MaterialSpec(**PRESETS["table1"])
    assert case.riemann.solver == "exact" and case.riemann.points == 2001


def test_default_case_is_the_example():
    assert default_case_path().read_bytes() == EXAMPLE.read_bytes()
    assert case_to_dict(default_case()) == case_to_dict(load_case(EXAMPLE))


def test_sources_path_text_dict_are_equivalent():
    ref = case_to_dict(load_case(EXAMPLE))
    assert case_to_dict(load_case(str(EXAMPLE))) == ref
    assert case_to_dict(load_case(EXAMPLE.read_text())) == ref
    d = raw()
    assert case_to_dict(load_case(d)) == ref
    assert d == BASE  # the caller's dict is not modified


def test_case_to_dict_is_resolved_and_reloads():
    d = raw()
    d["problem"]["right"]["material"] = {"preset": "table1", "yield_stress": "20 MPa"}
    d["problem"]["left"]["material"] = "table1"  # a preset by name
    out = case_to_dict(load_case(d))
    assert out["materials"]["table1"] == MaterialSpec(**PRESETS["table1"]).model_dump(exclude_none=True)
    assert out["problem"]["right"]["material"]["yield_stress"] == 20e6
    assert out["problem"]["right"]["material"]["bulk_modulus"] == 250e6
    assert out["problem"]["left"]["density"] == pytest.approx(1360.0)
    assert case_to_dict(load_case(out)) == out


def test_solver_names_match_the_riemann_layer():
    assert set(get_args(SolverName)) == set(SOLVERS)


# --------------------------------------------------------------------------
# units
# --------------------------------------------------------------------------
@pytest.mark.parametrize("text, value", [
    ("1.36 g/cm^3", 1360.0), ("1360 kg/m^3", 1360.0), ("1360", 1360.0), (1360, 1360.0), (1360.0, 1360.0),
    ("1.36 t/m^3", 1360.0),
])
def test_density_units(text, value):
    d = raw()
    d["problem"]["left"]["density"] = text
    assert load_case(d).problem.left.density == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("key, text, value", [
    ("time", "1 ms", 1e-3), ("time", "1000 us", 1e-3), ("time", 0.002, 2e-3),
    ("interface", "10 cm", 0.1), ("interface", "-0.5", -0.5),
])
def test_problem_units(key, text, value):
    d = raw()
    d["problem"][key] = text
    assert getattr(load_case(d).problem, key) == pytest.approx(value, rel=1e-12)


def test_state_units():
    d = raw()
    d["problem"]["left"].update(velocity="36 km/h", stress="-0.1 GPa", tangential_velocity="1 cm/s")
    st = load_case(d).problem.left
    assert st.velocity == pytest.approx(10.0)
    assert st.stress == pytest.approx(-1e8)
    assert st.tangential_velocity == pytest.approx(0.01)


def test_domain_units():
    d = raw()
    d["problem"]["domain"] = ["-50 cm", 2]
    assert load_case(d).problem.domain == pytest.approx((-0.5, 2.0))


def test_density_in_mpa_is_an_error_naming_the_field():
    d = raw()
    d["problem"]["left"]["density"] = "3 MPa"
    err = errors_of(d)
    assert paths(err) == ["problem.left.density"]
    msg = str(err)
    assert "problem.left.density:" in msg and "'3 MPa'" in msg and "kg/m^3" in msg


@pytest.mark.parametrize("value", ["abc", "1 parsec/furlong", True, [1], {"a": 1}, "nan", "inf kg/m^3",
                                   "-1 g/cm^3", 0, "10^400 kg/m^3", 10 ** 400])
def test_bad_density_values(value):
    d = raw()
    d["problem"]["left"]["density"] = value
    err = errors_of(d)
    assert paths(err) == ["problem.left.density"]
    assert "(got " in str(err)


def test_material_units_and_bad_material_units():
    d = raw()
    d["materials"]["medium"]["shear_modulus"] = "0.08 GPa"
    assert load_case(d).materials["medium"].shear_modulus == pytest.approx(80e6)
    d["materials"]["medium"]["shear_modulus"] = "80 m/s"
    assert paths(errors_of(d)) == ["materials.medium.shear_modulus"]
    d["materials"]["medium"]["shear_modulus"] = True
    assert paths(errors_of(d)) == ["materials.medium.shear_modulus"]


# --------------------------------------------------------------------------
# unknown keys, at every level
# --------------------------------------------------------------------------
@pytest.mark.parametrize("where", [(), ("materials", "medium"), ("problem",), ("problem", "left"),
                                   ("problem", "right"), ("riemann",)])
def test_unknown_keys_are_errors(where):
    d = raw()
    node = d
    for k in where:
        node = node[k]
    node["colour"] = "blue"
    err = errors_of(d)
    path = ".".join(where + ("colour",))
    assert paths(err) == [path]
    assert "unknown key" in str(err) and "allowed here:" in str(err)


def test_unknown_key_in_inline_material_and_typo_hint():
    d = raw()
    d["problem"]["left"]["material"] = {"preset": "table1", "shear_modulas": "80 MPa"}
    err = errors_of(d)
    assert paths(err) == ["problem.left.material.shear_modulas"]
    assert "did you mean 'shear_modulus'" in str(err)
    d = raw()
    d["problem"]["left"]["densty"] = 1
    assert "did you mean 'density'" in str(errors_of(d))


def test_all_problems_reported_at_once():
    d = raw()
    d["titel"] = "x"
    d["problem"]["left"]["density"] = "3 MPa"
    d["problem"]["right"]["velocity"] = "fast"
    d["riemann"]["points"] = 1
    assert sorted(paths(errors_of(d))) == sorted(
        ["titel", "problem.left.density", "problem.right.velocity", "riemann.points"])


def test_missing_keys():
    d = raw()
    del d["title"], d["problem"]["time"], d["problem"]["left"]["density"]
    assert sorted(paths(errors_of(d))) == ["problem.left.density", "problem.time", "title"]
    d = raw()
    del d["problem"]["type"]
    assert paths(errors_of(d)) == ["problem.type"]
    d["problem"]["type"] = "blast"
    err = errors_of(d)
    assert paths(err) == ["problem.type"] and "riemann" in str(err)


# --------------------------------------------------------------------------
# materials: presets, overrides, inline
# --------------------------------------------------------------------------
def test_preset_override():
    d = raw()
    d["materials"]["medium"]["shear_modulus"] = "80 MPa"
    case = load_case(d)
    spec = case.materials["medium"]
    assert spec.shear_modulus == pytest.approx(80e6)
    assert spec.bulk_modulus == 250e6 and spec.yield_stress == 15e6
    assert case.material("medium").shear_modulus == pytest.approx(80e6)


@pytest.mark.parametrize("key, value", [("shear_modulus", "-80 MPa"), ("shear_modulus", "fast"),
                                        ("yield_stress", 0), ("eos", "granite"), ("exponent", 2.0)])
def test_bad_preset_override_names_its_path(key, value):
    d = raw()
    d["materials"]["medium"][key] = value
    err = errors_of(d)
    assert all(p.startswith("materials.medium") for p in paths(err)), str(err)
    if key != "exponent":  # exponent is a cross-field error (not used with eos linear)
        assert paths(err) == [f"materials.medium.{key}"]
    else:
        assert "exponent" in str(err)


def test_unknown_preset():
    d = raw()
    d["materials"]["medium"]["preset"] = "sandy"
    err = errors_of(d)
    assert paths(err) == ["materials.medium.preset"]
    assert "did you mean 'sand'" in str(err)


def test_state_may_name_a_preset_or_give_an_inline_table():
    d = raw()
    d["problem"]["left"]["material"] = "table1"
    d["problem"]["right"]["material"] = {"preset": "table1", "yield_stress": "20 MPa"}
    case = load_case(d)
    assert case.state_material("left").spec == MaterialSpec(**PRESETS["table1"])
    assert case.state_material("right").spec.yield_stress == pytest.approx(20e6)
    st, mat = case.side_state("right")
    assert mat.spec.yield_stress == pytest.approx(20e6)
    full = {k: v for k, v in PRESETS["table1"].items()}
    d["problem"]["right"]["material"] = full
    assert load_case(d).state_material("right").spec == MaterialSpec(**full)


def test_unknown_material_name():
    d = raw()
    d["problem"]["left"]["material"] = "mediun"
    err = errors_of(d)
    assert paths(err) == ["problem.left.material"]
    assert "did you mean 'medium'" in str(err)


def test_inline_material_errors_have_full_paths():
    d = raw()
    d["problem"]["left"]["material"] = {"eos": "linear", "bulk_modulus": "-1 MPa"}
    assert sorted(paths(errors_of(d))) == ["problem.left.material.bulk_modulus",
                                           "problem.left.material.reference_density"]
    d = raw()
    d["materials"]["medium"] = {"reference_density": 1000, "eos": "power", "bulk_modulus": 1e8}
    err = errors_of(d)
    assert paths(err) == ["materials.medium"] and "exponent" in str(err)


def test_kind_override_drops_unused_preset_parameters():
    spec = MaterialSpec(**expand_preset("sand", {"strength": "mises", "yield_stress": 1e6}))
    assert spec.strength == "mises" and spec.yield_cohesion is None and spec.shear_modulus == 100e6
    steel = MaterialSpec(**expand_preset("steel", {"shear_modulus": 70e9}))
    assert steel.youngs_modulus is None and steel.shear_modulus == 70e9
    assert steel.bulk_modulus == pytest.approx(200e9 / (3 * (1 - 0.6)))
    d = raw()
    d["materials"]["medium"].update(strength="elastic")
    assert load_case(d).materials["medium"].yield_stress is None


def test_materials_all_presets_load():
    for name in PRESETS:
        d = raw()
        d["materials"]["m"] = {"preset": name}
        assert load_case(d).material("m").spec == MaterialSpec(**PRESETS[name])


# --------------------------------------------------------------------------
# states and problem checks
# --------------------------------------------------------------------------
def test_deviator_instead_of_stress():
    d = raw()
    del d["problem"]["left"]["stress"]
    d["problem"]["left"]["deviator"] = "-10 MPa"
    st, _ = load_case(d).side_state("left")
    assert st.s == pytest.approx(-10e6)
    del d["problem"]["left"]["deviator"]
    assert load_case(d).side_state("left")[0].s == 0.0


def test_stress_and_deviator_together_is_an_error():
    d = raw()
    d["problem"]["left"]["deviator"] = "-10 MPa"
    assert paths(errors_of(d)) == ["problem.left.deviator"]


@pytest.mark.parametrize("key, value", [("stress", "-120 MPa"), ("stress", "-70 MPa")])
def test_yield_limit_of_a_state(key, value):
    d = raw()
    d["problem"]["left"][key] = value  # s = sigma + 90 MPa: -30 or +20 MPa, beyond 10 MPa
    err = errors_of(d)
    assert paths(err) == [f"problem.left.{key}"]
    assert "yield" in str(err)


def test_yield_limit_with_deviator_and_shear():
    d = raw()
    del d["problem"]["left"]["stress"]
    d["problem"]["left"]["deviator"] = "10.5 MPa"
    assert paths(errors_of(d)) == ["problem.left.deviator"]
    d["problem"]["left"]["deviator"] = "10 MPa"  # exactly on the limit
    load_case(d)
    d["problem"]["left"]["shear_stress"] = "1 MPa"  # on the limit already: any shear is too much
    assert paths(errors_of(d)) == ["problem.left.shear_stress"]


def test_no_strength_needs_zero_deviator():
    d = raw()
    d["problem"]["left"]["material"] = {"preset": "table1", "strength": "none"}
    err = errors_of(d)
    assert paths(err) == ["problem.left.stress"] and "no shear strength" in str(err)
    d["problem"]["left"]["stress"] = "-90 MPa"
    st, _ = load_case(d).side_state("left")
    assert st.s == pytest.approx(0.0, abs=1e-3)


def test_density_limit_of_the_material():
    d = raw()
    d["materials"]["hug"] = {"reference_density": 1000, "eos": "hugoniot", "hugoniot_c0": 1500,
                             "hugoniot_slope": 2.0}  # limit 2000 kg/m^3
    for side in ("left", "right"):
        d["problem"][side].update(material="hug", stress=0, density=1000)
    d["problem"]["left"]["density"] = "2.5 g/cm^3"
    err = errors_of(d)
    assert paths(err) == ["problem.left.density"] and "limit density" in str(err)


def test_max_density():
    d = raw()
    for side in ("left", "right"):
        del d["problem"][side]["stress"]
        d["problem"][side].update(material="sand", deviator=0, density="1.8 g/cm^3")
    d["problem"]["left"]["max_density"] = "1.9 g/cm^3"
    st, mat = load_case(d).side_state("left")
    assert st.rho_star == pytest.approx(1900.0)
    assert mat.pressure(1800.0, 1900.0) < mat.pressure(1800.0)  # unloaded from rho* = 1.9
    d["problem"]["left"]["max_density"] = "1.7 g/cm^3"
    assert paths(errors_of(d)) == ["problem.left.max_density"]


@pytest.mark.parametrize("key, value, path", [
    ("time", 0, "problem.time"), ("time", "-1 ms", "problem.time"), ("time", "1 m", "problem.time"),
    ("domain", ["1 m", "-1 m"], "problem.domain"), ("domain", ["1 m"], "problem.domain[1]"), ("domain", [0, 1, 2], "problem.domain"),
    ("domain", ["-1 m", "1 s"], "problem.domain[1]"), ("interface", "2 m", "problem.interface"),
    ("domain", "1 m", "problem.domain"),
])
def test_problem_checks(key, value, path):
    d = raw()
    d["problem"][key] = value
    assert paths(errors_of(d)) == [path]


@pytest.mark.parametrize("key, value", [("solver", "exakt"), ("solver", 1), ("points", 1), ("points", 2.5),
                                        ("points", True), ("points", "100")])
def test_riemann_options(key, value):
    d = raw()
    d["riemann"][key] = value
    err = errors_of(d)
    assert paths(err) == [f"riemann.{key}"]
    if key == "solver":
        assert "'exact', 'nonlinear' or 'linearized'" in str(err)


def test_riemann_section_optional():
    d = raw()
    del d["riemann"]
    case = load_case(d)
    assert case.riemann.solver == "exact" and case.riemann.points >= 2


# --------------------------------------------------------------------------
# --set overrides
# --------------------------------------------------------------------------
def test_overrides():
    case = load_case(EXAMPLE, ["problem.time=2ms", 'materials.medium.shear_modulus="80 MPa"',
                               "problem.left.density=1400", "problem.left.stress=-110 MPa",
                               "riemann.solver=nonlinear", "riemann.points=11",
                               'problem.domain=["-2 m", "2 m"]'])
    assert case.problem.time == pytest.approx(2e-3)
    assert case.materials["medium"].shear_modulus == pytest.approx(80e6)
    assert case.problem.left.density == 1400.0
    assert case.side_state("left")[0].s == pytest.approx(-10e6)
    assert case.riemann.solver == "nonlinear" and case.riemann.points == 11
    assert case.problem.domain == (-2.0, 2.0)


def test_override_creates_tables_and_inline_tables():
    d = raw()
    del d["riemann"]
    case = load_case(d, ["riemann.solver=linearized", 'problem.right.material={ preset = "table1" }',
                         'materials."my medium".preset=table1', 'problem.left.material="my medium"'])
    assert case.riemann.solver == "linearized"
    assert isinstance(case.problem.right.material, MaterialSpec)
    assert case.material("my medium").spec == MaterialSpec(**PRESETS["table1"])


@pytest.mark.parametrize("override, path", [
    ("problem.tme=2ms", "problem.tme"), ("problem.time=2 kg", "problem.time"),
    ("problem.left.density=3 MPa", "problem.left.density"), ("solver.cfl=1.5", "solver.cfl"), ("solver.cells=2.5", "solver.cells"),
    ("problem.left.density.value=1", "problem.left.density"),
])
def test_bad_overrides_name_the_path(override, path):
    err = errors_of(EXAMPLE, [override])
    assert paths(err) == [path], str(err)


@pytest.mark.parametrize("override", ["noequals", "=1", "a..b=1", "problem.[x=1"])
def test_malformed_overrides(override):
    err = errors_of(EXAMPLE, [override])
    assert "--set" in str(err)


# --------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------
def test_toml_syntax_error(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('title = "x"\n[problem\ntype = "riemann"\n')
    err = errors_of(f)
    assert "TOML syntax error" in str(err) and "line 2" in str(err) and "bad.toml:2:" in str(err)
    err = errors_of('title = "x"\ntime = = 1\n')
    assert "TOML syntax error" in str(err) and "line 2" in str(err)


def test_missing_file_and_bad_bytes(tmp_path):
    err = errors_of(tmp_path / "nope.toml")
    assert "not found" in str(err)
    f = tmp_path / "bin.toml"
    f.write_bytes(b"\xff\xfe\x00")
    assert "cannot read" in str(errors_of(f))
    assert "cannot read" in str(errors_of(tmp_path))


def test_case_error_lists_issues():
    d = raw()
    d["problem"]["left"]["density"] = "3 MPa"
    d["problem"]["time"] = -1
    text = str(errors_of(d))
    lines = text.splitlines()
    assert lines[0].startswith("invalid case") and "2 problems" in lines[0]
    assert any(re.match(r"\s+problem\.left\.density: .* \(got '3 MPa'\)$", ln) for ln in lines)
    assert any(re.match(r"\s+problem\.time: .*\(got -1\)$", ln) for ln in lines)


def test_validate_case_directly():
    assert isinstance(validate_case(raw()), Case)
    with pytest.raises(CaseError):
        validate_case({})


# --------------------------------------------------------------------------
# the generated documentation
# --------------------------------------------------------------------------
def test_docs_are_generated_from_the_schema():
    doc = ROOT / "docs" / "case-files.md"
    assert doc.read_text() == schema_doc.render(), (
        "docs/case-files.md is stale: run `python -m soilshock.io.schema_doc > docs/case-files.md`")


def test_docs_cover_every_key_and_preset():
    text = schema_doc.render()
    from soilshock.io.case import RiemannOptions, StateSpec
    from soilshock.problems.riemann import RiemannProblem
    for model in (Case, RiemannProblem, StateSpec, RiemannOptions, MaterialSpec):
        for name in model.model_fields:
            assert f"| `{name}` |" in text, name
    for name in PRESETS:
        assert f"#### `{name}`" in text


def test_docs_complete_example_loads():
    text = schema_doc.render()
    section = text.split("## A complete case", 1)[1]
    block = re.search(r"```toml\n(.*?)```", section, re.S).group(1)
    case = load_case(block)
    assert case_to_dict(case)["problem"] == case_to_dict(load_case(EXAMPLE))["problem"]


# --------------------------------------------------------------------------
# fuzzing: any mutation gives a Case or a CaseError naming field paths
# --------------------------------------------------------------------------
UNIT_STRINGS = ["1 MPa", "-3 GPa", "1.36 g/cm^3", "2 kg/m^3", "1 ms", "-1 m", "5 m/s", "3 km/h", "2 J/kg",
                "0.3", "nan", "inf", "-inf Pa", "1e400 Pa", "10^400 Pa", "", " ", "MPa", "1 degC", "50 %",
                "1 parsec", "(", "1 m/s/s", "exact", "table1", "sand", "medium", "riemann"]

scalars = st.one_of(
    st.none(), st.booleans(),
    st.integers(min_value=-10 ** 6, max_value=10 ** 6), st.integers(min_value=-10 ** 400, max_value=10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(UNIT_STRINGS),
    st.builds(lambda x, u: f"{x} {u}", st.floats(-1e4, 1e4, allow_nan=False),
              st.sampled_from(["Pa", "MPa", "kg/m^3", "g/cm^3", "m/s", "m", "cm", "s", "us", ""])),
    st.text(alphabet="abcdefgmsPa0123456789 ./-e", max_size=12),  # no ^ or *: see the report on pint powers
    st.dates(), st.datetimes(),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(["preset", "type", "x", "density", "eos"]),
                                                 inner, max_size=3)), max_leaves=6)
KEYS = st.one_of(st.sampled_from(["colour", "preset", "stress", "deviator", "density", "type", "eos",
                                  "shear_modulus", "max_density", "solver", "left", "medium", "0"]),
                 st.text(alphabet="abcxyz_.- ", min_size=1, max_size=8))


def _all_paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _all_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _all_paths(v, prefix + (i,))


@st.composite
def mutated_cases(draw):
    d = raw()
    for _ in range(draw(st.integers(1, 4))):
        where = draw(st.sampled_from(sorted(_all_paths(d), key=repr)))
        parent = d
        for k in where[:-1]:
            parent = parent[k]
        op = draw(st.sampled_from(["delete", "insert", "replace", "replace"]))
        if op == "insert" or not where:
            node = d if not where else parent[where[-1]]
            if isinstance(node, dict):
                node[draw(KEYS)] = draw(values)
        elif op == "delete":
            del parent[where[-1]]
        else:
            parent[where[-1]] = draw(values)
    return d


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_cases())
def test_fuzzed_cases_are_valid_or_named_errors(d):
    try:
        case = load_case(d)
    except CaseError as err:
        assert err.issues
        text = str(err)
        for issue in err.issues:
            assert issue.path, text
            assert issue.path in text
            m = re.match(r'"((?:[^"\\]|\\.)*)"|[A-Za-z0-9_-]+', issue.path)
            head = m.group(1).replace('\\"', '"').replace("\\\\", "\\") if m.group(1) is not None else m.group(0)
            assert head in d or head in Case.model_fields, text
        return
    # a valid case must also be usable and reproducible
    for side in ("left", "right"):
        state, mat = case.side_state(side)
        assert state.rho > 0
    resolved = case_to_dict(case)
    assert case_to_dict(load_case(resolved)) == resolved


def test_a_velocity_boundary_is_read_as_a_constant_or_a_history_and_bad_ones_name_the_field():
    from soilshock.io.case import CaseError, load_case
    from soilshock.problems.registry import simulation_from_case

    base = {"title": "piston", "materials": {"m": {"preset": "table1"}},
            "problem": {"type": "layers", "geometry": "planar", "inner": 0.0, "time": "1 ms",
                        "layers": [{"material": "m", "outer": 1.0, "cells": 20, "density": 1000.0}]},
            "solver": {"motion": "redistribute"}}
    case = load_case({**base, "boundaries": {"left": {"kind": "velocity", "velocities": "50 m/s"}}})
    sim = simulation_from_case(case)
    assert sim.left.velocity(0.0) == 50.0 and sim.left.velocity(1.0) == 50.0
    case = load_case({**base, "boundaries": {"left": {"kind": "velocity", "times": ["0 s", "1 ms"],
                                                      "velocities": ["0 m/s", "20 m/s"]}}})
    assert simulation_from_case(case).left.velocity(0.5e-3) == pytest.approx(10.0)
    with pytest.raises(CaseError, match="boundaries.left.velocities"):
        load_case({**base, "boundaries": {"left": {"kind": "velocity"}}})
    with pytest.raises(CaseError, match="only for kind = 'velocity'"):
        load_case({**base, "boundaries": {"left": {"kind": "wall", "velocities": [1.0]}}})
    with pytest.raises(CaseError, match="boundaries.left.velocities"):
        load_case({**base, "boundaries": {"left": {"kind": "velocity", "velocities": ["3 MPa"]}}})
