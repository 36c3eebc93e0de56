import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(autouse=True)
def _raise_on_float_errors():
    """Overflow, underflow, invalid operations and division by zero fail tests (py-pde's rule)."""
    with np.errstate(all="raise"):
        yield


@pytest.fixture(scope="module")
def table1():
    """The paper's linear elastoplastic test medium (Table 1)."""
    from soilshock.materials import preset

    return preset("table1")
