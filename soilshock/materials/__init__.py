"""Material models: barotropic EOS with compaction memory, shear strength, presets."""

from .model import Material, MaterialSpec, build_material, material_table
from .presets import PRESETS, preset, preset_names, preset_spec

__all__ = ["Material", "MaterialSpec", "build_material", "material_table",
           "PRESETS", "preset", "preset_names", "preset_spec"]
