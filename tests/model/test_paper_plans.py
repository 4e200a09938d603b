"""drake_tail.model.paper_plans: the shortest quintic and bang-bang plans under a torque limit
against their closed forms (double integrator at r = 0) and ideal tracking."""

import math

import pytest

from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.paper_plans import (
    bang_bang_min_duration,
    quintic_ideal_tracking,
    quintic_min_duration,
)
from drake_tail.model.params import paper_tail, paper_wheel

DTHETA = math.radians(10.0)
Q0 = math.pi / 2


def test_quintic_min_duration_closed_forms():
    """Torque limit at r = 0: the quintic's peak acceleration is (10 / sqrt 3) dtheta / T^2, so
    T_quintic / T_bang-bang = sqrt(10 / (4 sqrt 3)) = 1.2014 (to 1e-5 on 2001 samples). For
    r = 0.4 the ideal-tracking peak torque at the returned duration equals the limit (1e-9), and
    at h0 != 0 (bisection) the plan is within the limit there and over it 1 % earlier."""
    lim = ActuatorLimits(torque_limit=5.0)
    p0 = paper_wheel(0.0)
    ratio = (quintic_min_duration(p0, dtheta=DTHETA, q0=Q0, limits=lim)
             / bang_bang_min_duration(p0, dtheta=DTHETA, limits=lim))
    assert ratio == pytest.approx(math.sqrt(10 / (4 * math.sqrt(3))), rel=1e-5)
    p = paper_tail(0.4)
    T = quintic_min_duration(p, dtheta=DTHETA, q0=Q0, limits=lim)
    run = quintic_ideal_tracking(p, dtheta=DTHETA, duration=T, q0=Q0, samples=2001)
    assert run.peak_torque == pytest.approx(5.0, rel=1e-9)
    T = quintic_min_duration(p, dtheta=DTHETA, q0=Q0, limits=lim, body_rate=0.3)
    assert math.isfinite(T)
    at = quintic_ideal_tracking(p, dtheta=DTHETA, duration=T, q0=Q0, body_rate=0.3)
    before = quintic_ideal_tracking(p, dtheta=DTHETA, duration=0.99 * T, q0=Q0, body_rate=0.3)
    assert at.peak_torque <= 5.0 * (1 + 1e-6) < before.peak_torque
