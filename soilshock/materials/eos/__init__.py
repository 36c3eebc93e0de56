"""Barotropic equations of state p(rho; rho*) with compaction memory: the kernels.

Every function here is a numba kernel of scalars and a parameter vector
``mat`` (layout in :mod:`soilshock.materials.layout`); the same functions are
called from Python with scalars for tests and plots.

Model (paper, section 1: "barotropic equation p = f(rho)"; Grigoryan soil):

* ``rho >= rho*`` (rho* = largest density reached): the *loading* curve
  p = p_L(rho), sound speed c^2 = dp_L/drho -- one module per kind in this
  package (linear, power, hugoniot, polytropic, table, sand, jwl);
* ``rho < rho*``: the *unloading* branch through (rho*, p_L(rho*)), stiffer
  than loading, with sound speed C_u(rho*) (the kinds' parameters:
  :mod:`soilshock.materials.unloading`):

  - reversible:  p = p_L(rho)                             (no memory)
  - linear:      p = p* + C_u^2 (rho - rho*)
  - murnaghan:   p = p* + rho* C_u^2/g ((rho/rho*)^g - 1)

  with C_u(rho*)^2 = C0^2 + c_L(rho*)^2 (C0 the unloading speed at the
  initial state, seed-notes "the sand"), or C_u from a table of (rho*, C_u)
  (linear in between, never below c_L(rho*)).
* tension cut-off: p is never below ``p_cut`` (soil separates, c^2 = 0).

The registry
------------
Every module of this package whose name does not start with ``_`` is a
loading curve; it is found and imported when the package is (:data:`KINDS`,
kind name -> module, ordered by code).  A curve module declares

* ``Spec``: its schema member (a :class:`~soilshock.materials.kinds.EOSKind`
  with ``kind: Literal["name"]`` and only its own parameters) -- it packs
  itself into the vector and carries the kind's checks and hooks;
* ``CODE``: the value of the ``EOS_KIND`` slot (unique; never reuse one);
* ``loading(mat, rho) -> (p_L, c_L^2)``: its kernel, ``@unmanaged_inline``
  (:mod:`soilshock.kernel`: numba inlines it into the dispatch, which then
  compiles and runs as if every curve were written in it);
* ``EXAMPLE``: a material of the kind in the flat form (the tests build it, compare its
  kernel with the dispatch and check that it refuses the parameters of the other kinds);
* optionally ``PACKED``: the slots it fills with values computed from its parameters when
  it packs (not parameters themselves; :func:`without_packed` -- a checkpoint written
  before a kind packed them still matches its case).

numba compiles calls it can see, so :func:`_loading_curve` holds one line per
kind (``if kind == NAME.CODE: return NAME.loading(mat, rho)``; the module name
is bound here by its import).  That line is the only registration; a module
without it is refused when the package is imported.  The linear curve is taken
first, in :func:`loading`, so that it inlines (``soilshock/kernel.py``).
"""

from __future__ import annotations

import importlib
import math
import pkgutil
from types import ModuleType

from ...kernel import unmanaged, unmanaged_entry
from .. import layout as L
from ..kinds import EOSKind

__all__ = ["KINDS", "SPECS", "loading", "pressure_c2", "pressure", "sound_speed2", "unloading_speed2",
           "separation_density", "without_packed"]


def _discover() -> dict[str, ModuleType]:
    """Import every curve module of the package; kind name -> module, ordered by CODE."""
    found: dict[str, ModuleType] = {}
    codes: dict[int, str] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        missing = [a for a in ("Spec", "CODE", "loading") if not hasattr(mod, a)]
        if missing:
            raise ImportError(f"EOS module {mod.__file__} does not declare {', '.join(missing)} "
                              "(see soilshock/materials/eos/__init__.py)")
        if not (isinstance(mod.Spec, type) and issubclass(mod.Spec, EOSKind)):
            raise ImportError(f"{mod.__name__}.Spec must be a subclass of soilshock.materials.kinds.EOSKind")
        kind = mod.Spec.kind_name()
        if kind in found:
            raise ImportError(f"EOS kind {kind!r} is declared by {found[kind].__name__} and {mod.__name__}")
        if not isinstance(mod.CODE, int) or mod.CODE in codes:
            raise ImportError(f"{mod.__name__}.CODE = {mod.CODE!r} must be an integer no other kind uses "
                              f"(taken: {codes})")
        codes[mod.CODE] = kind
        found[kind] = mod
    return dict(sorted(found.items(), key=lambda kv: kv[1].CODE))


#: kind name -> curve module, ordered by CODE
KINDS: dict[str, ModuleType] = _discover()
#: the schema members, one per kind (the union of ``MaterialSpec.eos``)
SPECS: tuple[type[EOSKind], ...] = tuple(m.Spec for m in KINDS.values())


# --------------------------------------------------------------------------
# loading curves: the one place that knows every kind
# --------------------------------------------------------------------------
@unmanaged
def loading(mat, rho):
    """Loading (virgin compression) curve: returns (p_L, c_L^2) at density rho."""
    # The linear curve is taken here, the others in a separate function: a
    # small function is inlined into the kernels that call it, and a numba
    # call that is not inlined costs more than the linear EOS itself.
    if mat[L.EOS_KIND] == linear.CODE:  # noqa: F821 (bound by _discover)
        return linear.loading(mat, rho)  # noqa: F821
    return _loading_curve(mat, rho)


@unmanaged
def _loading_curve(mat, rho):
    kind = int(mat[L.EOS_KIND])
    if kind == power.CODE: return power.loading(mat, rho)  # noqa: E701, F821
    if kind == hugoniot.CODE: return hugoniot.loading(mat, rho)  # noqa: E701, F821
    if kind == polytropic.CODE: return polytropic.loading(mat, rho)  # noqa: E701, F821
    if kind == table.CODE: return table.loading(mat, rho)  # noqa: E701, F821
    if kind == jwl.CODE: return jwl.loading(mat, rho)  # noqa: E701, F821
    if kind == sand.CODE: return sand.loading(mat, rho)  # noqa: E701, F821
    return math.nan, math.nan  # no such kind: build_material packs registered codes only


def _check_dispatch() -> None:
    """Refuse a curve module that has no line in the dispatch (it would give NaN)."""
    named = set(loading.py_func.__code__.co_names) | set(_loading_curve.py_func.__code__.co_names)
    absent = [m.__name__ for m in KINDS.values() if m.__name__.rpartition(".")[2] not in named]
    if absent:
        raise ImportError(f"EOS module(s) {', '.join(absent)} have no line in "
                          "soilshock.materials.eos._loading_curve: add "
                          "`if kind == NAME.CODE: return NAME.loading(mat, rho)`")


_check_dispatch()


# --------------------------------------------------------------------------
# a material point with memory: unloading branches and the cut-off
# --------------------------------------------------------------------------
@unmanaged
def unloading_speed2(mat, rho_star):
    """C_u(rho*)^2, the sound speed squared at the top of an unloading branch."""
    return _unloading_speed2(mat, rho_star, loading(mat, rho_star)[1])


@unmanaged
def _unloading_speed2(mat, rho_star, cl2):
    """C_u(rho*)^2 given c_L(rho*)^2 = cl2 (the loading curve's, evaluated once by the caller)."""
    n = int(mat[L.TAB_UNLOAD_N])
    if n > 0:
        off = int(mat[L.TAB_UNLOAD_OFF])
        if rho_star <= mat[off]:
            c = mat[off + n]
        elif rho_star >= mat[off + n - 1]:
            c = mat[off + 2 * n - 1]
        else:
            i = 0
            while mat[off + i + 1] < rho_star:
                i += 1
            w = (rho_star - mat[off + i]) / (mat[off + i + 1] - mat[off + i])
            c = (1.0 - w) * mat[off + n + i] + w * mat[off + n + i + 1]
        # beyond the table the loading curve may stiffen past it: unloading is
        # never softer than loading (inside the table this is checked at build)
        return max(c * c, cl2)
    C0 = mat[L.UNLOAD_C0]
    return C0 * C0 + cl2


@unmanaged_entry
def pressure_c2(mat, rho, rho_star):
    """Pressure and sound speed squared c^2 = dp/drho on the branch in use.

    ``rho_star`` is the largest density the material point has reached; for
    rho >= rho_star the loading curve is in use (and on that branch the point
    will raise rho_star), otherwise the unloading branch from rho_star.
    """
    ukind = int(mat[L.UNLOAD_KIND])
    if ukind == L.UNLOAD_REVERSIBLE or rho >= rho_star:
        p, c2 = loading(mat, rho)
        pc = mat[L.P_CUT]
        if p < pc:
            return pc, 0.0
        return p, c2
    return _unloading(mat, rho, rho_star, ukind)


@unmanaged
def _unloading(mat, rho, rho_star, ukind):
    """The unloading branch below rho* (with the cut-off)."""
    ps, cl2 = loading(mat, rho_star)  # once: p_L(rho*) and, for C_u, c_L(rho*)^2
    cu2 = _unloading_speed2(mat, rho_star, cl2)
    if ukind == L.UNLOAD_LINEAR:
        p = ps + cu2 * (rho - rho_star)
        c2 = cu2
    else:
        g = mat[L.UNLOAD_GAMMA]
        x = rho / rho_star
        xg1 = x ** (g - 1.0)  # one power: x^g = x * x^(g-1)
        p = ps + rho_star * cu2 / g * (x * xg1 - 1.0)
        c2 = cu2 * xg1
    pc = mat[L.P_CUT]
    if p < pc:
        return pc, 0.0
    return p, c2


@unmanaged
def pressure(mat, rho, rho_star):
    return pressure_c2(mat, rho, rho_star)[0]


@unmanaged
def sound_speed2(mat, rho, rho_star):
    return pressure_c2(mat, rho, rho_star)[1]


@unmanaged
def separation_density(mat, rho_star):
    """Density at which the branch from rho_star reaches the tension cut-off.

    Below it the material has separated (p = p_cut, c = 0).  Returns 0.0 when
    the cut-off is not reached for rho > 0, rho_star when it is reached there.
    Closed form on the linear and Murnaghan unloading branches; bisection on
    a reversible loading curve.
    """
    pc = mat[L.P_CUT]
    if pc <= -L.NO_BOUND:
        return 0.0
    ps = pressure_c2(mat, rho_star, rho_star)[0]
    if ps <= pc:
        return rho_star
    ukind = int(mat[L.UNLOAD_KIND])
    if ukind == L.UNLOAD_LINEAR:
        r = rho_star + (pc - ps) / unloading_speed2(mat, rho_star)
        return r if r > 0.0 else 0.0
    if ukind == L.UNLOAD_MURNAGHAN:
        g = mat[L.UNLOAD_GAMMA]
        x = 1.0 + g * (pc - ps) / (rho_star * unloading_speed2(mat, rho_star))
        return rho_star * x ** (1.0 / g) if x > 0.0 else 0.0
    lo = 1e-12 * rho_star
    if pressure_c2(mat, lo, rho_star)[0] > pc:
        return 0.0
    hi = rho_star
    for _ in range(100):  # p is monotone on the branch: bisection cannot fail
        mid = 0.5 * (lo + hi)
        if pressure_c2(mat, mid, rho_star)[0] > pc:
            hi = mid
        else:
            lo = mid
    return hi


def without_packed(mats):
    """A copy of the material table ``mats`` (rows of materials/layout.py) with each row's ``PACKED``
    slots (values its EOS kind computes from its parameters) set to zero."""
    import numpy as np

    out = np.array(mats, dtype=np.float64, copy=True)
    for mod in KINDS.values():
        slots = getattr(mod, "PACKED", ())
        if slots and out.ndim == 2:
            rows = out[:, L.EOS_KIND] == mod.CODE
            for k in slots:
                out[rows, k] = 0.0
    return out
