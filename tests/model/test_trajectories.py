"""drake_tail.model.trajectories: the one quintic against its boundary conditions and an
independent linear solve, the PiecewisePolynomial builders and the normalized profile derived
from it, the bang-bang torque of eq. (12)."""

import math

import numpy as np
import pytest

from drake_tail.model.errors import DrakeTailError
from drake_tail.model.trajectories import (
    bang_bang_torque_profile,
    quintic,
    quintic_coefficients,
    quintic_through,
    rest_to_rest_profile,
)

P = np.polynomial.polynomial


def test_quintic_coefficients_meet_the_boundary_conditions(rng):
    """Seeded random end conditions: position, rate and acceleration at s = 0 and s = T to 1e-11
    relative (the closed form, evaluated in floats), and the same coefficients as an
    independent 6x6 linear solve of the six conditions (1e-9 relative)."""
    for _ in range(20):
        T = rng.uniform(0.05, 3.0)
        x0, x1, v0, v1, a0, a1 = rng.uniform(-3, 3, 6)
        c = quintic_coefficients(x0, x1, T, start_rate=v0, end_rate=v1, start_acceleration=a0,
                                 end_acceleration=a1)
        scale = max(1.0, np.max(np.abs([x0, x1, v0 * T, v1 * T, a0 * T ** 2, a1 * T ** 2])))
        got = [P.polyval(0.0, c), P.polyval(0.0, P.polyder(c)), P.polyval(0.0, P.polyder(c, 2)),
               P.polyval(T, c), P.polyval(T, P.polyder(c)), P.polyval(T, P.polyder(c, 2))]
        want = [x0, v0, a0, x1, v1, a1]
        weights = [1.0, T, T ** 2, 1.0, T, T ** 2]
        for g, w, k in zip(got, want, weights):
            assert abs((g - w) * k) <= 1e-11 * scale
        rows = [[s ** k for k in range(6)] for s in (0.0, T)]
        rows += [[k * s ** (k - 1) if k else 0.0 for k in range(6)] for s in (0.0, T)]
        rows += [[k * (k - 1) * s ** (k - 2) if k > 1 else 0.0 for k in range(6)]
                 for s in (0.0, T)]
        solved = np.linalg.solve(np.array(rows), [x0, x1, v0, v1, a0, a1])
        np.testing.assert_allclose(c, solved, rtol=1e-9, atol=1e-9 * scale / T ** 5)


def test_rest_to_rest_quintic_is_the_paper_polynomial():
    """Rest to rest the coefficients are exactly 10 h / T^3, -15 h / T^4, 6 h / T^5, and the
    normalized profile is s = 10u^3 - 15u^4 + 6u^5, s' = 30 u^2 (1 - u)^2,
    s'' = 60 u (1 - u) (1 - 2u) (1e-14), clipped outside [0, 1]."""
    h, T = -0.7, 0.4
    c = quintic_coefficients(0.25, 0.25 + h, T)
    np.testing.assert_array_equal(c[:3], [0.25, 0.0, 0.0])
    assert c[3] == 10 * h / T ** 3 and c[4] == -15 * h / T ** 4 and c[5] == 6 * h / T ** 5
    u = np.linspace(0.0, 1.0, 101)
    s, ds, dds = rest_to_rest_profile(u)
    np.testing.assert_allclose(s, u ** 3 * (10 - 15 * u + 6 * u ** 2), atol=1e-14)
    np.testing.assert_allclose(ds, 30 * u ** 2 * (1 - u) ** 2, atol=1e-14)
    np.testing.assert_allclose(dds, 60 * u * (1 - u) * (1 - 2 * u), atol=1e-13)
    assert rest_to_rest_profile(0.0) == (0.0, 0.0, 0.0)
    assert rest_to_rest_profile(1.0) == (1.0, 0.0, 0.0)
    assert rest_to_rest_profile(-0.5) == (0.0, 0.0, 0.0)
    assert rest_to_rest_profile(1.5) == (1.0, 0.0, 0.0)


def test_quintic_builders():
    """``quintic`` ends at rest on its target and holds it; ``quintic_through`` is a chain of
    rest-to-rest quintics, each the same as ``quintic`` on its own span (1e-13: the time shift of
    the second span rounds)."""
    traj = quintic(0.1, 0.6, 0.5, start_rate=0.3, start_time=1.0, hold=0.2)
    assert traj.start_time() == 1.0 and traj.end_time() == pytest.approx(1.7)
    assert traj.value(1.0)[0, 0] == pytest.approx(0.1)
    assert traj.EvalDerivative(1.0, 1)[0, 0] == pytest.approx(0.3)
    for t in (1.5, 1.6, 1.7):
        assert traj.value(t)[0, 0] == pytest.approx(0.6, abs=1e-14)
        assert traj.EvalDerivative(t, 1)[0, 0] == pytest.approx(0.0, abs=1e-12)
    via = quintic_through([-0.6, 2.5, 0.8], 1.0)
    assert list(via.get_segment_times()) == [0.0, 0.5, 1.0]
    first, second = quintic(-0.6, 2.5, 0.5), quintic(2.5, 0.8, 0.5)
    for t in np.linspace(0.0, 0.5, 11):
        assert via.value(t)[0, 0] == pytest.approx(first.value(t)[0, 0], abs=1e-15)
        assert via.value(t + 0.5)[0, 0] == pytest.approx(second.value(t)[0, 0], abs=1e-13)
    assert via.EvalDerivative(0.5, 1)[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_bang_bang_torque_profile():
    traj = bang_bang_torque_profile(-2.0, 0.4, start_time=0.1)
    assert [traj.value(t)[0, 0] for t in (0.1, 0.29, 0.31, 0.49, 0.6)] == [-2.0, -2.0, 2.0, 2.0,
                                                                             0.0]


@pytest.mark.parametrize("call, field", [
    (lambda: quintic_coefficients(0.0, 1.0, 0.0), "duration"),
    (lambda: quintic_coefficients(0.0, 1.0, math.nan), "duration"),
    (lambda: quintic(0.0, 1.0, 1.0, hold=-1.0), "hold"),
    (lambda: quintic_through([0.0, 1.0], -1.0), "duration"),
    (lambda: quintic_through([0.0], 1.0), "waypoints"),
    (lambda: bang_bang_torque_profile(1.0, 0.0), "duration"),
])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(DrakeTailError) as err:
        call()
    assert err.value.field == field and field in str(err.value)
