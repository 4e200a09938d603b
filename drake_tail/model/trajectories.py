"""Maneuver plans on Drake's PiecewisePolynomial (paper V and IV.A).

* :func:`quintic` - the fifth-degree rest-to-rest plan of V.A/V.B (ERRATA item 5), optionally
  starting from a non-zero rate, followed by a hold at the target.
* :func:`bang_bang_torque_profile` - the open-loop +tau / -tau profile of eq. (12).
"""

import math

import numpy as np
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial


def quintic_coefficients(start: float, end: float, duration: float, *, start_rate: float = 0.0,
                         start_acceleration: float = 0.0, end_rate: float = 0.0,
                         end_acceleration: float = 0.0) -> np.ndarray:
    """Coefficients ``c[0..5]`` of p(s) = sum c_k s^k, s = t - t0 in [0, duration], matching
    position, rate and acceleration at both ends (units of ``start`` per s^k)."""
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration}: accepted range > 0 s")
    T = float(duration)
    c0, c1, c2 = start, start_rate, start_acceleration / 2.0
    # Remaining three coefficients from the end conditions (a 3x3 linear solve).
    A = np.array([[T ** 3, T ** 4, T ** 5],
                  [3 * T ** 2, 4 * T ** 3, 5 * T ** 4],
                  [6 * T, 12 * T ** 2, 20 * T ** 3]])
    b = np.array([end - (c0 + c1 * T + c2 * T ** 2),
                  end_rate - (c1 + 2 * c2 * T),
                  end_acceleration - 2 * c2])
    c3, c4, c5 = np.linalg.solve(A, b)
    return np.array([c0, c1, c2, c3, c4, c5], dtype=float)


def quintic(start: float, end: float, duration: float, *, start_rate: float = 0.0,
            start_time: float = 0.0, hold: float = 0.0) -> PiecewisePolynomial:
    """A scalar quintic from ``start`` (at rate ``start_rate``, zero acceleration) to ``end`` at
    rest (zero rate and acceleration) in ``duration`` seconds, from ``start_time``.

    With ``hold > 0`` a constant segment at ``end`` follows for ``hold`` seconds. Outside its
    time span a PiecewisePolynomial is evaluated at the nearest end, so the plan also holds there.

    Args:
        start, end: angles [rad] (or any unit).
        duration: maneuver time T [s], > 0.
        start_rate: initial rate [unit/s] (non-zero when the maneuver starts from motion).
        start_time: t0 [s].
        hold: length of the constant segment after the maneuver [s], >= 0.

    Returns:
        A 1x1 PiecewisePolynomial; ``.EvalDerivative(t, k)`` gives rates and accelerations.
    """
    c = quintic_coefficients(start, end, duration, start_rate=start_rate)
    polynomials = [Polynomial(c)]
    breaks = [start_time, start_time + duration]
    if hold < 0:
        raise ValueError(f"hold = {hold}: accepted range >= 0 s")
    if hold > 0:
        polynomials.append(Polynomial(np.array([float(end)])))
        breaks.append(start_time + duration + hold)
    return PiecewisePolynomial(polynomials, breaks)


def rest_to_rest_profile(u):
    """The normalized rest-to-rest quintic s(u) = 10u^3 - 15u^4 + 6u^5 and its first two
    derivatives with respect to u, for u in [0, 1] (arrays broadcast)."""
    u = np.clip(u, 0.0, 1.0)
    s = u ** 3 * (10 - 15 * u + 6 * u ** 2)
    ds = 30 * u ** 2 * (1 - u) ** 2
    dds = 60 * u * (1 - u) * (1 - 2 * u)
    return s, ds, dds


def bang_bang_torque_profile(torque: float, duration: float, *, start_time: float = 0.0
                             ) -> PiecewisePolynomial:
    """Open-loop torque of eq. (12): ``+torque`` for T/2, ``-torque`` for T/2, then zero.

    Args:
        torque: hinge torque of the first half [N m] (signed; a nose-up body rotation at r = 0
            needs a negative torque on the appendage, eq. 12).
        duration: T [s], > 0.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration}: accepted range > 0 s")
    t0 = start_time
    return PiecewisePolynomial.ZeroOrderHold(
        [t0, t0 + duration / 2, t0 + duration, t0 + duration + 1.0],
        np.array([[torque, -torque, 0.0, 0.0]]))
