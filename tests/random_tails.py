"""Seeded random tails for the closed-form, classification and URDF tests, with exact r = 0 and
l = 0 geometries mixed in."""

import numpy as np

from drake_tail.model.sampling import random_params


def random_designs(seed, n):
    """``n`` seeded random tails (with some exact r = 0 / l = 0 geometries mixed in), drawn by
    :func:`drake_tail.model.sampling.random_params`."""
    rng = np.random.default_rng(seed)
    return [random_params(rng, appendage="tail", ranges={
        "r": 0.0 if i % 7 == 3 else (0.0, 1.5), "l": 0.0 if i % 7 == 5 else (0.0, 1.5),
        "I1": (0.01, 1.0) if i % 7 == 5 else (0.0, 1.0), "m0": (1, 100), "m1": (0.1, 20),
        "I0": (0.05, 5)}) for i in range(n)]
