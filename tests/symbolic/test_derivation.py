"""drake_tail.symbolic.derivation: the symbolic derivation of eqs. (1)-(6) proves the printed
(errata-corrected) formulas exactly and agrees with the numpy reduced model."""

import numpy as np
import pydrake.symbolic as sym

from drake_tail.model import dynamics
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.symbolic.derivation import derive, printed_eom, verify_derivation


def test_derivation_proves_printed_formulas_exactly():
    # Each entry is (derived - printed).Expand().EqualTo(0): exact, no tolerance.
    checks = verify_derivation()
    assert checks == {name: True for name in ("effective_mass", "lagrangian_eq1", "eom_eq2",
                                              "momentum_eq3", "pfaffian_eq4", "integrability_eq6")}
    dv = derive()
    s = dv.symbols
    # The Lagrangian came from the kinematics and no longer contains theta (theta is cyclic).
    assert not dv.lagrangian.GetVariables().include(s.theta)
    # The same exact test rejects the paper's typos: eq. (2) as printed ("sin q qdot qdot^2") and
    # eq. (7) without the factor 2 mu.
    k = s.mu * s.r * s.l * sym.sin(s.q)
    typo = printed_eom(s)[0] + k * s.qdot ** 2 - k * s.qdot * s.qdot ** 2
    assert not (dv.eom[0] - typo).Expand().EqualTo(0.0)
    assert not (dv.integrability - s.h0 * s.r * s.l * sym.sin(s.q)).Expand().EqualTo(0.0)


def test_mass_matrix_of_derivation_matches_dynamics_module():
    # Cross-check with the numpy reduced model at a few points (float evaluation: 1e-13 relative).
    dv = derive()
    s = dv.symbols
    for p in (paper_tail(), paper_wheel(), TemplateParams.tail(I1=0.3, r=0.7, l=0.2)):
        for q in (-2.0, 0.3, 4.0):
            env = {s.mu: p.mu, s.I0: p.I0, s.I1: p.I1, s.r: p.r, s.l: p.l, s.q: q}
            M = sym.Evaluate(dv.mass_matrix, env)
            np.testing.assert_allclose(M, dynamics.mass_matrix(p, q), rtol=1e-13, atol=1e-15)
