"""The declared fields of a simulation: what a checkpoint stores, and how it comes back.

Each simulation class lists its fields (:class:`FieldSpec`) in ``FIELDS``,
with a version ``FIELDS_VERSION`` that changes whenever the list or a
field's meaning changes.  A field is a public array attribute of the
simulation (the interior view: ghost cells are not stored, they are filled
again from the boundaries after a restore), with a role:

* ``state``    -- restored into the simulation;
* ``constant`` -- built again from the case; compared on restore, and a
  checkpoint whose constants differ (another grid, other materials, other
  boundaries) is refused;
* ``derived``  -- stored for the reader, recomputed from the state on restore
  (``refresh``), and compared: a difference means the checkpoint is not of
  this code.

Adding an array to a simulation changes nothing in its checkpoints unless
it is declared here; renaming one is a new ``FIELDS_VERSION``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

ROLES = ("state", "constant", "derived")


@dataclass(frozen=True)
class FieldSpec:
    """One declared field: its name (the simulation's attribute), role, units and meaning."""

    name: str
    role: str
    units: str
    description: str

    def __post_init__(self):
        if self.role not in ROLES:
            raise ValueError(f"field {self.name}: role must be one of {ROLES}, got {self.role!r}")


class DeclaredFields:
    """Mixin of a simulation whose checkpoint is its declared fields."""

    FIELDS: ClassVar[tuple[FieldSpec, ...]] = ()
    FIELDS_VERSION: ClassVar[int] = 1

    def field_array(self, name: str) -> np.ndarray:
        """The array of field ``name`` (a writable view into the simulation)."""
        return getattr(self, name)

    def saved_field(self, name: str, saved: np.ndarray, fields_version: int) -> np.ndarray:
        """A field as a checkpoint of ``fields_version`` stored it, in this version's layout (a scheme
        whose layout changed overrides this; as stored by default)."""
        return saved

    def declared_fields(self) -> dict[str, np.ndarray]:
        """Every declared field by name (views, not copies)."""
        return {f.name: self.field_array(f.name) for f in self.FIELDS}

    def memory_bytes(self) -> int:
        """Bytes of every array the simulation holds (containers and work arrays; views counted once)."""
        seen: dict[int, int] = {}

        def add(a):
            if isinstance(a, np.ndarray):
                base = a
                while isinstance(base.base, np.ndarray):
                    base = base.base
                seen[id(base)] = base.nbytes
            elif isinstance(a, tuple):
                for x in a:
                    add(x)

        for v in vars(self).values():
            add(v)
        return sum(seen.values())
