"""Material models: barotropic EOS with compaction memory, shear strength, presets.

``spec`` (the schema: one member per kind of the three families eos, unloading, strength),
``kinds`` (what a kind declares), ``eos/`` (one module per loading curve, and the kernels),
``unloading``, ``strength``, ``model`` (the built material), ``presets``, ``layout`` (the
parameter vector).
"""

from .model import Material, MaterialSpec, build_material, material_table
from .presets import PRESETS, preset, preset_names, preset_spec

__all__ = ["Material", "MaterialSpec", "build_material", "material_table",
           "PRESETS", "preset", "preset_names", "preset_spec"]
