"""Material kinds as schema members: registry, dispatch, the two forms, errors, round trips.

Truths used here that are not taken from the code under test:

* the files of ``soilshock/materials/eos/`` (the registry must find each one);
* each curve module's own kernel (the dispatch must give exactly its values);
* the parameter vectors of the flat form, which the existing tests check against the paper
  (the nested form must give them bit for bit), and nested materials written out by hand.
"""

from __future__ import annotations

import copy
import tomllib
import types
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from soilshock.io.case import CaseError, case_to_dict, load_case
from soilshock.materials import MaterialSpec, build_material, eos, preset_spec
from soilshock.materials import layout as L
from soilshock.materials import spec as S
from soilshock.materials.presets import PRESETS

ROOT = Path(__file__).resolve().parents[2]
EOS_DIR = ROOT / "soilshock" / "materials" / "eos"
BASE = tomllib.loads((ROOT / "examples" / "riemann" / "table1.toml").read_text())

#: a valid material for each unloading and strength kind (on top of an EOS example)
UNLOADING_EXAMPLES = {
    "reversible": {},
    "linear": {"unloading_sound_speed": 400.0, "tension_cutoff": 0.0},
    "murnaghan": {"unloading_sound_speed": 350.0, "unloading_exponent": 4.0, "tension_cutoff": 0.0},
}
STRENGTH_EXAMPLES = {
    "none": {},
    "elastic": {"shear_modulus": 50e6},
    "mises": {"shear_modulus": 150e6, "yield_stress": 15e6},
    "grigoryan": {"shear_modulus": 100e6, "yield_cohesion": 0.5e6, "yield_slope": 1.25, "yield_cap": 200e6},
}
SAND = eos.KINDS["sand"].EXAMPLE   # with an elastic strength: its loading curve has no slope at rest
SAND_EOS = {k: v for k, v in SAND.items() if k not in ("strength", "shear_modulus")}


def example(family: str, kind: str) -> dict:
    """A valid flat material whose ``family`` is ``kind``."""
    if family == "eos":
        return dict(eos.KINDS[kind].EXAMPLE)
    if family == "unloading":
        return {**SAND, family: kind, **UNLOADING_EXAMPLES[kind]}
    if kind == "none":  # a fluid needs an EOS with a sound speed at rest (the sand's has none)
        return {**eos.KINDS["linear"].EXAMPLE, family: kind}
    return {**SAND_EOS, family: kind, **STRENGTH_EXAMPLES[kind]}


def nested(flat: dict) -> dict:
    """The nested form of a flat material, written out here key by key."""
    out: dict = {}
    for key, value in flat.items():
        if key in ("description", "reference_density", "tension_cutoff"):
            out[key] = value
        elif key in S.FAMILIES:
            out.setdefault(key, {})["kind"] = value
    for key, value in flat.items():
        fam = next((f for f, fm in S.FAMILIES.items()
                    if any(key in m.model_fields for m in fm.members.values())), None)
        if fam is not None and key != "kind":
            out.setdefault(fam, {"kind": S.FAMILIES[fam].default})[key] = value
    return out


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


ALL_KINDS = [(fam, kind) for fam, f in S.FAMILIES.items() for kind in f.members]


# --------------------------------------------------------------------------
# the registry and the dispatch
# --------------------------------------------------------------------------
def test_registry_finds_every_eos_module():
    files = sorted(p.stem for p in EOS_DIR.glob("*.py") if not p.name.startswith("_"))
    assert sorted(m.__name__.rpartition(".")[2] for m in eos.KINDS.values()) == files
    assert set(eos.KINDS) == {"linear", "power", "hugoniot", "polytropic", "table", "sand", "jwl"}
    assert set(S.FAMILIES["eos"].members) == set(eos.KINDS)
    codes = [m.CODE for m in eos.KINDS.values()]
    assert codes == sorted(set(codes))
    assert eos.KINDS["linear"].CODE == 0  # taken first in eos.loading


@pytest.mark.parametrize("kind", sorted(eos.KINDS))
def test_dispatch_gives_the_kernel_of_every_kind(kind):
    module = eos.KINDS[kind]
    mat = build_material(MaterialSpec(**module.EXAMPLE), kind)
    assert mat.params[L.EOS_KIND] == module.CODE
    rho0 = mat.reference_density
    for rho in np.linspace(0.6 * rho0, 1.5 * rho0, 37):
        if rho >= mat.max_density:
            continue
        got = eos.loading(mat.params, rho)
        want = module.loading(mat.params, rho)
        assert got == want and np.isfinite(got[0]), (kind, rho)


def test_dispatch_of_an_unknown_code_is_nan():
    mat = build_material(MaterialSpec(**eos.KINDS["power"].EXAMPLE)).params.copy()
    mat[L.EOS_KIND] = 99.0
    assert all(np.isnan(eos.loading(mat, 1000.0)))


def test_a_module_without_a_dispatch_line_is_refused(monkeypatch):
    fake = types.ModuleType("soilshock.materials.eos.clay")
    monkeypatch.setitem(eos.KINDS, "clay", fake)
    with pytest.raises(ImportError, match="clay.*no line"):
        eos._check_dispatch()
    monkeypatch.delitem(eos.KINDS, "clay")
    eos._check_dispatch()  # the real modules all have their line


def test_parameter_names_are_unique_across_families(monkeypatch):
    class Clash(S.FAMILIES["strength"].members["elastic"]):
        """A strength kind that reuses an eos parameter name."""

        bulk_modulus: float | None = None

    fam = S.Family("strength", {**S.FAMILIES["strength"].members, "clash": Clash}, "none")
    monkeypatch.setitem(S.FAMILIES, "strength", fam)
    with pytest.raises(ImportError, match="bulk_modulus.*unique"):
        S._parameter_index()


# --------------------------------------------------------------------------
# every kind takes only its own parameters
# --------------------------------------------------------------------------
def _foreign_parameters(family: str, kind: str) -> list[tuple[str, object]]:
    """(name, a valid value) of the parameters other kinds of the family take and this one does not."""
    own = set(S.FAMILIES[family].members[kind].parameters())
    out = {}
    for other in S.FAMILIES[family].members:
        if other == kind:
            continue
        for name, value in example(family, other).items():
            if S.PARAMETER_FAMILY.get(name) == family and name not in own:
                out[name] = value
    return sorted(out.items())


@pytest.mark.parametrize("family, kind", ALL_KINDS)
def test_example_of_every_kind_builds(family, kind):
    spec = MaterialSpec(**example(family, kind))
    assert getattr(spec, family).kind == kind
    build_material(spec)


@pytest.mark.parametrize("family, kind", ALL_KINDS)
def test_each_kind_refuses_the_parameters_of_other_kinds(family, kind):
    foreign = _foreign_parameters(family, kind)
    if family != "unloading" or kind != "murnaghan":
        assert foreign, (family, kind)  # every kind lacks some parameter of its family
    for name, value in foreign:
        flat = {**example(family, kind), name: value}
        with pytest.raises(ValidationError) as info:
            MaterialSpec(**flat)
        errs = [e for e in info.value.errors() if e["loc"] == (name,)]
        assert errs and f"not a parameter of {family} kind {kind!r}" in errs[0]["msg"], (name, info.value)
        nest = nested(example(family, kind))
        nest[family] = {**nest.get(family, {"kind": kind}), name: value}
        with pytest.raises(ValidationError) as info:
            MaterialSpec(**nest)
        errs = [e for e in info.value.errors() if e["loc"] == (family, name)]
        assert errs and f"not a parameter of {family} kind {kind!r}" in errs[0]["msg"], (name, info.value)


def test_case_error_names_the_key_the_kind_and_what_it_takes():
    d = copy.deepcopy(BASE)
    d["materials"]["medium"] = {"preset": "sand", "jwl_a": "371 GPa"}
    with pytest.raises(CaseError) as info:
        load_case(d)
    (issue,) = info.value.issues
    assert issue.path == "materials.medium.jwl_a" and issue.value == "371 GPa"
    assert "not a parameter of eos kind 'sand'" in issue.message and "'jwl'" in issue.message
    assert "it takes: hugoniot_c0, hugoniot_slope, power_modulus" in issue.message


@pytest.mark.parametrize("material, path, words", [
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": "250 MPa", "exponent": 2}},
     "materials.medium.eos.exponent", "not a parameter of eos kind 'linear'"),
    ({"reference_density": 1000, "eos": {"bulk_modulus": "250 MPa"}}, "materials.medium.eos", "needs kind"),
    ({"reference_density": 1000, "eos": {"kind": "granite"}}, "materials.medium.eos", "unknown eos kind"),
    ({"reference_density": 1000, "eos": {"kind": "power", "bulk_modulus": "250 MPa"}},
     "materials.medium.eos.exponent", "required"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": "-1 MPa"}},
     "materials.medium.eos.bulk_modulus", "greater than 0"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": "1 g/cm^3"}},
     "materials.medium.eos.bulk_modulus", "not a pressure"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": float("inf")}},
     "materials.medium.eos.bulk_modulus", "finite"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": 1e9}, "strength": {"kind": "mises",
      "yield_stress": 1e6, "shear_modulus": True}}, "materials.medium.strength.shear_modulus", "boolean"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": 1e9}, "exponent": 2},
     "materials.medium.exponent", "given as a table"),
    ({"reference_density": 1000, "eos": "linear", "bulk_modulus": 1e9, "unloading_sound_speed": 300},
     "materials.medium.unloading_sound_speed", "not a parameter of unloading kind 'reversible'"),
    ({"reference_density": 1000, "eos": {"kind": "linear", "bulk_modulus": 1e9}, "unloading": 3},
     "materials.medium.unloading", "expected an unloading kind"),
])
def test_nested_errors_name_the_key_as_written(material, path, words):
    d = copy.deepcopy(BASE)
    d["materials"]["medium"] = material
    with pytest.raises(CaseError) as info:
        load_case(d)
    assert [i.path for i in info.value.issues] == [path], str(info.value)
    assert words in info.value.issues[0].message


def test_a_kind_compares_with_its_name_and_flat_names_read_through():
    sp = preset_spec("sand")
    assert sp.eos == "sand" and sp.eos != "linear" and sp.strength == "grigoryan"
    assert sp.power_modulus == 2.1e9 and sp.yield_cohesion == 0.5e6
    assert sp.yield_stress is None and sp.bulk_modulus is None  # not parameters of its kinds
    assert sp.eos.power_modulus == 2.1e9


# --------------------------------------------------------------------------
# the two forms give the same material; presets round-trip
# --------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_flat_and_nested_give_identical_vectors(name):
    flat = MaterialSpec(**PRESETS[name])
    nest = MaterialSpec(**nested(PRESETS[name]))
    assert nest == flat
    assert same_bits(build_material(nest).params, build_material(flat).params)
    dumped = MaterialSpec.model_validate(flat.model_dump(context={"material_form": "nested"}))
    assert same_bits(build_material(dumped).params, build_material(flat).params)


def test_nested_toml_by_hand():
    text = '''
    [materials.medium]
    reference_density = "1 g/cm^3"
    eos = { kind = "linear", bulk_modulus = "250 MPa" }
    strength = { kind = "mises", shear_modulus = "150 MPa", yield_stress = "15 MPa" }

    [materials.soil]
    reference_density = "1.76 g/cm^3"
    tension_cutoff = 0
    [materials.soil.eos]
    kind = "sand"
    power_modulus = "2.1 GPa"
    power_exponent = 1.8
    hugoniot_c0 = "500 m/s"
    hugoniot_slope = 2.41
    compaction_density = "1.86 g/cm^3"
    hugoniot_density = "2.15 g/cm^3"
    [materials.soil.unloading]
    kind = "murnaghan"
    unloading_sound_speed = "350 m/s"
    unloading_exponent = 4
    [materials.soil.strength]
    kind = "grigoryan"
    shear_modulus = "100 MPa"
    yield_cohesion = "0.5 MPa"
    yield_slope = 1.25
    '''
    d = copy.deepcopy(BASE)
    d["materials"] = tomllib.loads(text)["materials"]
    case = load_case(d)
    for name, ref in (("medium", "table1"), ("soil", "sand")):
        want = build_material(preset_spec(ref)).params
        assert same_bits(case.material(name).params, want), name


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_round_trips_through_case_to_dict(name):
    d = copy.deepcopy(BASE)
    d["materials"].update(m={"preset": name}, n=nested(PRESETS[name]))
    case = load_case(d)
    out = case_to_dict(case)
    assert out["materials"]["m"] == out["materials"]["n"] == MaterialSpec(**PRESETS[name]).model_dump(exclude_none=True)
    again = load_case(out)
    assert again == case and case_to_dict(again) == out
    assert same_bits(again.material("m").params, case.material("m").params)


def test_inline_nested_material_round_trips():
    d = copy.deepcopy(BASE)
    d["problem"]["right"]["material"] = {"preset": "table1", "strength": {"yield_stress": "20 MPa"}}
    case = load_case(d)
    assert case.state_material("right").spec.yield_stress == pytest.approx(20e6)
    out = case_to_dict(case)
    assert out["problem"]["right"]["material"]["yield_stress"] == pytest.approx(20e6)
    assert load_case(out) == case


# --------------------------------------------------------------------------
# presets with nested overrides
# --------------------------------------------------------------------------
def test_nested_override_without_kind_keeps_the_preset_kind():
    spec = MaterialSpec(**S.expand_preset("sand", {"strength": {"yield_slope": 1.0}}))
    assert spec.strength == "grigoryan" and spec.yield_slope == 1.0 and spec.yield_cohesion == 0.5e6


def test_nested_kind_override_drops_what_the_new_kind_does_not_take():
    spec = MaterialSpec(**S.expand_preset("sand", {"strength": {"kind": "mises", "yield_stress": 1e6}}))
    assert spec.strength == "mises" and spec.shear_modulus == 100e6 and spec.yield_cohesion is None
    spec = MaterialSpec(**S.expand_preset("sand", {"eos": {"kind": "hugoniot"}}))
    assert spec.eos == "hugoniot" and spec.hugoniot_c0 == 500.0 and spec.power_modulus is None
    steel = MaterialSpec(**S.expand_preset("steel", {"strength": {"shear_modulus": 70e9}}))
    assert steel.youngs_modulus is None and steel.shear_modulus == 70e9
    assert steel.bulk_modulus == pytest.approx(200e9 / (3 * (1 - 0.6)))


def test_preset_spec_takes_a_family_table_whole():
    sp = preset_spec("sand", strength={"kind": "mises", "yield_stress": 1e6, "shear_modulus": 1e8})
    assert sp.strength == "mises" and sp.yield_cohesion is None and sp.power_modulus == 2.1e9


# --------------------------------------------------------------------------
# soilshock material NAME: the report reads the kinds
# --------------------------------------------------------------------------
def test_material_report_lists_the_flat_parameters_with_units():
    from soilshock.material_report import density_range, describe
    from soilshock.materials import preset

    text = describe(preset("sand"))
    lines = {ln.split()[0]: ln.split()[1:] for ln in text.splitlines()[2:] if ln.startswith("  ") and ln.split()}
    assert lines["eos"] == ["sand"] and lines["unloading"] == ["murnaghan"]
    assert lines["power_modulus"] == ["2100000000.0", "Pa"] and lines["compaction_density"][-1] == "kg/m^3"
    assert density_range(preset("tnt-products-jwl")) == (0.05 * 1600.0, 1600.0)
    assert density_range(preset("sand"))[0] == 1760.0
