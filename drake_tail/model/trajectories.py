"""Maneuver plans on Drake's PiecewisePolynomial (paper V and IV.A).

* :func:`quintic_coefficients` - the one quintic: the fifth-degree polynomial that matches
  position, rate and acceleration at both ends, in closed form (rest to rest it is
  ``start + (end - start) (10 u^3 - 15 u^4 + 6 u^5)``, u = t / T, the plan of V.A/V.B,
  docs/errata.md item 5).
* :func:`quintic` - that quintic as a PiecewisePolynomial, optionally starting from a non-zero
  rate, followed by a hold at the target; :func:`quintic_through` - rest-to-rest quintics
  through waypoints (a hinge history with a detour); :func:`rest_to_rest_profile` - the
  normalized rest-to-rest quintic and its derivatives.
* :func:`bang_bang_torque_profile` - the open-loop +tau / -tau profile of eq. (12).
"""

import math

import numpy as np
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.model.errors import DrakeTailError

__all__ = ["quintic_coefficients", "quintic", "quintic_through", "rest_to_rest_profile",
           "bang_bang_torque_profile"]


def _check_duration(duration, field="duration"):
    if not (math.isfinite(duration) and duration > 0):
        raise DrakeTailError(f"{field} = {duration}: accepted range > 0 s", field=field)


def quintic_coefficients(start: float, end: float, duration: float, *, start_rate: float = 0.0,
                         start_acceleration: float = 0.0, end_rate: float = 0.0,
                         end_acceleration: float = 0.0) -> np.ndarray:
    """Coefficients ``c[0..5]`` of p(s) = sum c_k s^k, s = t - t0 in [0, duration], matching
    position, rate and acceleration at both ends (units of ``start`` per s^k).

    With h = end - start, v0, v1 the rates and a0, a1 the accelerations, the quintic Hermite
    solution is ``c0 = start``, ``c1 = v0``, ``c2 = a0 / 2`` and

        c3 = (20 h - (8 v1 + 12 v0) T - (3 a0 - a1) T^2) / (2 T^3)
        c4 = (-30 h + (14 v1 + 16 v0) T + (3 a0 - 2 a1) T^2) / (2 T^4)
        c5 = (12 h - 6 (v1 + v0) T + (a1 - a0) T^2) / (2 T^5)

    (rest to rest: 10 h / T^3, -15 h / T^4, 6 h / T^5).

    Raises:
        DrakeTailError: ``duration`` is not a finite number > 0 (``field="duration"``).
    """
    _check_duration(duration)
    T = float(duration)
    h = float(end) - float(start)
    v0, v1, a0, a1 = (float(v) for v in (start_rate, end_rate, start_acceleration,
                                         end_acceleration))
    c3 = (20 * h - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T ** 2) / (2 * T ** 3)
    c4 = (-30 * h + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T ** 2) / (2 * T ** 4)
    c5 = (12 * h - 6 * (v1 + v0) * T + (a1 - a0) * T ** 2) / (2 * T ** 5)
    return np.array([float(start), v0, a0 / 2.0, c3, c4, c5], dtype=float)


def quintic(start: float, end: float, duration: float, *, start_rate: float = 0.0,
            start_time: float = 0.0, hold: float = 0.0) -> PiecewisePolynomial:
    """A scalar quintic (:func:`quintic_coefficients`) from ``start`` (at rate ``start_rate``,
    zero acceleration) to ``end`` at rest (zero rate and acceleration) in ``duration`` seconds,
    from ``start_time``.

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

    Raises:
        DrakeTailError: ``duration`` <= 0 or ``hold`` < 0 (``field`` names it).
    """
    c = quintic_coefficients(start, end, duration, start_rate=start_rate)
    polynomials = [Polynomial(c)]
    breaks = [start_time, start_time + duration]
    if hold < 0:
        raise DrakeTailError(f"hold = {hold}: accepted range >= 0 s", field="hold")
    if hold > 0:
        polynomials.append(Polynomial(np.array([float(end)])))
        breaks.append(start_time + duration + hold)
    return PiecewisePolynomial(polynomials, breaks)


def quintic_through(waypoints, duration: float) -> PiecewisePolynomial:
    """Rest-to-rest quintics (:func:`quintic_coefficients`) through ``waypoints``, each
    ``duration / (len(waypoints) - 1)`` seconds, on [0, duration]: e.g. ``[q_start, q_via,
    q_end]`` has the same end points and duration as ``quintic(q_start, q_end, duration)`` but
    another history (a detour that overshoots when q_via lies beyond q_end).

    Raises:
        DrakeTailError: ``duration`` <= 0 or fewer than two waypoints (``field`` names it).
    """
    _check_duration(duration)
    points = [float(w) for w in waypoints]
    if len(points) < 2:
        raise DrakeTailError(f"waypoints: {len(points)} given, accepted two or more",
                             field="waypoints")
    step = duration / (len(points) - 1)
    polynomials = [Polynomial(quintic_coefficients(a, b, step))
                   for a, b in zip(points[:-1], points[1:])]
    breaks = [0.0] + [step * k for k in range(1, len(points) - 1)] + [float(duration)]
    return PiecewisePolynomial(polynomials, breaks)


_PROFILE = np.polynomial.polynomial
_REST_TO_REST = quintic_coefficients(0.0, 1.0, 1.0)  # [0, 0, 0, 10, -15, 6]
_REST_TO_REST_RATE = _PROFILE.polyder(_REST_TO_REST)
_REST_TO_REST_ACCELERATION = _PROFILE.polyder(_REST_TO_REST, 2)


def rest_to_rest_profile(u):
    """The normalized rest-to-rest quintic s(u) = 10u^3 - 15u^4 + 6u^5 (``quintic_coefficients(0,
    1, 1)``) and its first two derivatives with respect to u, for u in [0, 1] (clipped; arrays
    broadcast)."""
    u = np.clip(u, 0.0, 1.0)
    return (_PROFILE.polyval(u, _REST_TO_REST), _PROFILE.polyval(u, _REST_TO_REST_RATE),
            _PROFILE.polyval(u, _REST_TO_REST_ACCELERATION))


def bang_bang_torque_profile(torque: float, duration: float, *, start_time: float = 0.0
                             ) -> PiecewisePolynomial:
    """Open-loop torque of eq. (12): ``+torque`` for T/2, ``-torque`` for T/2, then zero.

    Args:
        torque: hinge torque of the first half [N m] (signed; a nose-up body rotation at r = 0
            needs a negative torque on the appendage, eq. 12).
        duration: T [s], > 0.

    Raises:
        DrakeTailError: ``duration`` <= 0 (``field="duration"``).
    """
    _check_duration(duration)
    t0 = start_time
    return PiecewisePolynomial.ZeroOrderHold(
        [t0, t0 + duration / 2, t0 + duration, t0 + duration + 1.0],
        np.array([[torque, -torque, 0.0, 0.0]]))
