import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

# the shared seeded random design of the tests (one TemplateParams per call)
from drake_tail.model.sampling import random_params  # noqa: E402, F401


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
