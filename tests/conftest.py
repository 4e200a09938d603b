import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from drake_tail.model.params import TemplateParams  # noqa: E402


def random_params(rng: np.random.Generator) -> TemplateParams:
    """A random tail or wheel design, with r = 0 / r > 0 and I1 = 0 / I1 > 0 all represented."""
    kind = rng.integers(4)
    m0, I0 = rng.uniform(5, 60), rng.uniform(0.2, 4.0)
    m1 = rng.uniform(0.2, 5.0)
    r = 0.0 if rng.random() < 0.3 else rng.uniform(0.05, 0.6)
    if kind < 2:  # tail
        I1 = 0.0 if kind == 0 else rng.uniform(0.001, 0.2)
        return TemplateParams.tail(m1=m1, l=rng.uniform(0.1, 0.8), I1=I1, r=r, m0=m0, I0=I0)
    return TemplateParams.wheel(m1=m1, rho=rng.uniform(0.05, 0.4), r=r, m0=m0, I0=I0)


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
