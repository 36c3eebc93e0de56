"""soilshock: shock, blast and impact loading of soft soils by Godunov's method.

The Python API (:mod:`soilshock.api`), imported on first use so that ``import soilshock``
stays fast:

* :func:`run` -- run a case into an output folder, returns a :class:`~soilshock.api.Result`;
* :func:`load_case` -- read, override and validate a case;
* :func:`open` -- the results of any run as an :class:`xarray.DataTree`;
* :func:`sweep` -- many runs over lists and products of values, in parallel;
* :func:`report` -- the ground-shock table of an explosion run.
"""

from ._version import __version__

#: the API names, each from soilshock.api (``open`` is left out of ``__all__`` so that
#: ``from soilshock import *`` does not hide the built-in ``open``)
_API = ("run", "load_case", "open", "sweep", "report", "Result")
__all__ = ["run", "load_case", "sweep", "report", "Result", "__version__"]


def __getattr__(name: str):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'soilshock' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_API))
