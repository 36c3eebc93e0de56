"""A step kernel called once a step with the same containers: numba's type dispatch done once.

numba's dispatcher finds the compiled version of a kernel from the types of
its arguments at every call.  For the named containers of a step (tuples of
arrays: the faces, the cells, the work arrays) that look-up goes through
numba's Python-level ``typeof`` and costs about 4 µs a call -- as long as
the whole update of a 1000-cell 1D grid takes 50 µs, so a small grid ran
8 % slower than with the positional arrays of before the redesign (measured
with benchmarks/bench_godunov1d.py; docs/verification.md).

:class:`StepCall` resolves the compiled version once and calls it directly
while the arguments are what they were: the containers the very same
objects (a container is an immutable tuple; its arrays are changed in
place, never replaced, so its numba type cannot change), and the step's
parameters (a tuple rebuilt each step) of the same field types, its array
fields the same objects.  Anything else -- a restored simulation's new
containers, another numba without the compiled versions' ``entry_point`` --
goes through the dispatcher as before, which also compiles what is new.
The results are the same: the entry point is the function the dispatcher
itself calls.

A step's parameters differ from the last step's in the step length only;
:meth:`StepCall.step` takes them as that length and the rest (a tuple the
simulation keeps while its settings stay), so that the check of a step is
one identity test of the rest instead of a type test of every field
(0.65 -> 0.2 µs a step; 1D, verification.md section 7).
"""

from __future__ import annotations

from operator import is_

import numpy as np

_tuple_new = tuple.__new__   # a NamedTuple from a tuple without its Python-level __new__


class StepCall:
    """``StepCall(kernel)(params, *containers)``: the kernel's result, its type look-up made once."""

    __slots__ = ("kernel", "_entry", "_containers", "_param_types", "_param_arrays", "_resolutions", "_rest")

    #: look-ups after which arguments that keep changing are left to the dispatcher (a look-up costs
    #: about 200 µs: arguments of other types every step would make this slower than the dispatcher)
    MAX_RESOLUTIONS = 8

    def __init__(self, kernel):
        self.kernel = kernel
        self._resolutions = 0
        self._entry = None
        self._containers: tuple = ()
        self._param_types: list = []
        self._param_arrays: tuple = ()
        self._rest: tuple | None = None   # the rest of the parameters the last step() resolved for

    def __reduce__(self):   # a copy (pickled to another process) resolves anew
        return (StepCall, (self.kernel,))

    def __call__(self, params, *containers):
        entry = self._entry
        if entry is not None and self._same(params, containers):
            return entry(params, *containers)
        result = self.kernel(params, *containers)   # compiles what is new
        if self._resolutions < self.MAX_RESOLUTIONS:
            self._resolutions += 1
            self._resolve(params, containers)
        else:
            self._entry = None
        return result

    def step(self, params_type, dt: float, rest: tuple, containers: tuple):
        """The kernel on ``(params_type(dt, *rest), *containers)``.

        ``rest`` is a tuple the caller keeps as long as the parameters other
        than ``dt`` stay (a new tuple for new values); while it is the tuple
        of the last call, ``dt`` a float and the containers the same objects,
        the compiled version is called without any other check.
        """
        params = _tuple_new(params_type, (dt, *rest))
        entry = self._entry
        if (entry is not None and rest is self._rest and type(dt) is float
                and all(map(is_, containers, self._containers)) and len(containers) == len(self._containers)):
            return entry(params, *containers)
        result = self(params, *containers)   # checks every field, resolves (or leaves it to the dispatcher)
        if self._entry is not None and type(dt) is float:   # (resolved for these: _resolve forgets them)
            self._rest = rest
        return result

    def _same(self, params, containers) -> bool:
        # (map over C functions: this check is most of the cost of a small grid's step call,
        # 1.6 -> 0.8 µs against the generator expressions of before)
        if len(containers) != len(self._containers) or not all(map(is_, containers, self._containers)):
            return False
        if list(map(type, params)) != self._param_types:
            return False
        for i, a in self._param_arrays:
            if params[i] is not a:
                return False
        return True

    def _resolve(self, params, containers) -> None:
        self._entry = None
        self._rest = None
        try:
            types = tuple(self.kernel.typeof_pyval(a) for a in (params, *containers))
            entry = self.kernel.overloads[types].entry_point
        except (AttributeError, KeyError, TypeError):   # not a numba dispatcher as known: dispatch each call
            return
        self._containers = containers
        self._param_types = list(map(type, params))
        self._param_arrays = tuple((i, a) for i, a in enumerate(params) if isinstance(a, np.ndarray))
        self._entry = entry
