import os

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(autouse=True)
def _raise_on_float_errors():
    """Overflow, invalid operations and division by zero fail tests (py-pde's rule)."""
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
