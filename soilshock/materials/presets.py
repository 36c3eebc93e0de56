"""Named materials of the paper.

Each preset is a plain dict of :class:`~soilshock.materials.spec.MaterialSpec`
parameters in the flat form (SI).  A case file names a preset and may override any
parameter: ``material = { preset = "sand", shear_modulus = "80 MPa" }`` (the rules:
:func:`soilshock.materials.spec.expand_preset`).
"""

from __future__ import annotations

from typing import Any

from .model import Material, build_material
from .preset_data import PRESETS, preset_names  # noqa: F401 (re-exported)
from .spec import FAMILIES, PARAMETER_FAMILY, MaterialSpec

def preset_spec(name: str, **overrides: Any) -> MaterialSpec:
    """The spec of preset ``name`` with ``overrides`` applied (validated).

    Overrides replace values key by key (None removes a parameter); a family given as a table
    or a kind's model (``strength={"kind": "mises", ...}``) replaces the preset's family
    whole.  (Case files follow the rules of ``expand_preset`` instead.)
    """
    if name not in PRESETS:
        raise KeyError(f"unknown material preset {name!r}; known: {', '.join(preset_names())}")
    base = dict(PRESETS[name])
    for fam in FAMILIES:
        if fam in overrides and not isinstance(overrides[fam], str):
            base = {k: v for k, v in base.items() if k != fam and PARAMETER_FAMILY.get(k) != fam}
    return MaterialSpec(**{**base, **overrides})


def preset(name: str, **overrides: Any) -> Material:
    """Build preset ``name`` (with overrides) into a :class:`Material`."""
    return build_material(preset_spec(name, **overrides), name=name)
