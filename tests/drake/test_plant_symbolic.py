"""drake_tail.drake.plant_symbolic: the URDF plant's symbolic mass matrix against the Lagrangian
of eq. (1)."""

import numpy as np
import pydrake.symbolic as sym

from drake_tail.drake.plant_symbolic import (
    compare_urdf_mass_matrix,
    urdf_mass_matrix,
    urdf_mass_matrix_residual,
)
from drake_tail.model import dynamics
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from tests.random_tails import random_designs


def test_urdf_mass_matrix_matches_lagrangian():
    # Sampled check (Drake cannot prove trig identities, and the planar joint's axis rotation
    # carries 6e-17 residues of cos(pi/2)): max relative difference over seeded random points.
    # Measured ~4e-16; 1e-12 leaves room for rounding in large expressions yet catches any wrong
    # term (a wrong sign or a missing mu r l cos q is a relative error > 1e-3).
    assert compare_urdf_mass_matrix(None, samples=25, seed=3) < 1e-12  # symbolic parameters
    for p in (paper_tail(), paper_wheel(), paper_wheel(r=0.0), *random_designs(4, 3)):
        assert compare_urdf_mass_matrix(p, samples=10, seed=1) < 1e-12
    # All (theta, q) at once: coefficients of the difference in the sin^2 + cos^2 = 1 normal form
    # (measured ~1e-16, the float residues above).
    assert urdf_mass_matrix_residual(paper_tail()) < 1e-12
    assert urdf_mass_matrix_residual(paper_wheel()) < 1e-12
    # The URDF matrix is theta-independent only after the Schur complement; it must differ from
    # another design's matrix (the comparison can fail).
    M, var = urdf_mass_matrix(paper_tail())
    other = TemplateParams.tail(r=0.41)
    env = {var["theta"]: 0.7, var["q"]: 0.2, var["x"]: 0.0, var["z"]: 0.0}
    assert np.max(np.abs(sym.Evaluate(M, env) - dynamics.mass_matrix(other, 0.2))) > 1e-3
