"""drake_tail.symbolic.classification: eq. (6) and the classification of the momentum
constraint (paper III.C-E) by exact symbolic zero tests."""

import math

import numpy as np
import pydrake.symbolic as sym
import pytest

from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.symbolic.classification import (
    classify,
    integrability_condition,
    is_identically_zero,
)
from drake_tail.symbolic.derivation import derive
from tests.random_tails import random_designs


def test_condition_is_2_mu_h0_r_l_sin_q_symbolic_and_numeric():
    dv = derive()
    s = dv.symbols
    expected = 2 * s.mu * s.h0 * s.r * s.l * sym.sin(s.q)
    # Symbolic parameters: exact identity.
    assert (integrability_condition() - expected).Expand().EqualTo(0.0)
    # Numeric parameters: the substituted condition equals the substituted 2 mu h0 r l sin q
    # exactly (same symbolic substitution) and its coefficient is the float 2 mu h0 r l (1e-15).
    rng = np.random.default_rng(5)
    for p in random_designs(11, 8):
        h0 = float(rng.uniform(-3, 3))
        env = {s.mu: p.mu, s.h0: h0, s.r: p.r, s.l: p.l}
        cond = integrability_condition(p, h0)
        assert (cond - expected.Substitute(env)).Expand().EqualTo(0.0)
        assert cond.GetVariables().size() <= 1  # only q is left
        for q in (0.4, 2.2):
            value = cond.Evaluate({s.q: q})
            assert value == pytest.approx(2 * p.mu * h0 * p.r * p.l * math.sin(q),
                                          rel=1e-14, abs=1e-300)
    # h0 left symbolic, design numeric.
    cond = integrability_condition(paper_tail(), None)
    assert cond.GetVariables().include(s.h0)
    assert (cond - expected.Substitute({s.mu: paper_tail().mu, s.r: 0.4, s.l: 0.5})
            ).Expand().EqualTo(0.0)


# The paper's III.C table (and III.E): (design, h0) -> (holonomic, time_invariant, closed form).
TABLE = [
    ("tail, h0 = 0", paper_tail(), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("wheel, h0 = 0", paper_wheel(), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("tail at CoM, h0 = 0", paper_tail(r=0.0), 0.0, True, True, "eq. (8)", "zero_momentum"),
    ("heavy tail, h0 = 0", TemplateParams.tail(m1=5, l=1.2, I1=0.2, r=0.9), 0.0, True, True,
     "eq. (8)", "zero_momentum"),
    ("tail at CoM, h0 != 0", paper_tail(r=0.0), 1.3, True, False, "eq. (9)", "hinge_at_body_com"),
    ("wheel off CoM, h0 != 0", paper_wheel(), -0.7, True, False, "eq. (10)", "com_on_hinge"),
    ("wheel at CoM, h0 != 0", paper_wheel(r=0.0), 2.0, True, False, "eq. (11)", "both_at_com"),
    ("tail off CoM, h0 != 0", paper_tail(), 1.3, False, None, None, "nonholonomic"),
    ("tail off CoM, h0 < 0", paper_tail(), -0.01, False, None, None, "nonholonomic"),
    # 2 mu h0 r l underflows to 0.0 in floats; the factor-wise exact test still says nonzero.
    ("tiny h0 and r", TemplateParams.tail(r=1e-200), 1e-200, False, None, None, "nonholonomic"),
]


@pytest.mark.parametrize("name, params, h0, holonomic, time_invariant, closed_form, case", TABLE,
                         ids=[row[0] for row in TABLE])
def test_classification_matches_paper_table(name, params, h0, holonomic, time_invariant,
                                            closed_form, case):
    cls = classify(params, h0)
    assert cls.holonomic is holonomic
    assert cls.time_invariant is time_invariant
    assert cls.closed_form == closed_form
    assert cls.case == case
    assert "sin(q)" in cls.condition
    assert (cls.condition_value == "0") == holonomic
    if not holonomic:
        assert "nonholonomic" in cls.reason and "path" in cls.reason
    elif time_invariant:
        assert "h0 = 0" in cls.reason and "scleronomic" in cls.reason
    else:
        assert "rheonomic" in cls.reason and closed_form in cls.reason


def test_is_identically_zero():
    q, a = sym.Variable("q"), sym.Variable("a")
    assert is_identically_zero(a * sym.sin(q), {a: 0.0})
    assert not is_identically_zero(a * sym.sin(q), {a: 1e-300})
    assert is_identically_zero(sym.sin(q) - sym.sin(q) + 0 * a)
    assert not is_identically_zero(sym.sin(q) ** 2 + a, {a: -1.0})
