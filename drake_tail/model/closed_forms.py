"""Closed forms of the momentum constraint (paper III.C, V.C): eqs. (8)-(11), (20)-(21).

Plain numpy/scipy on the coefficients of eq. (3) (:func:`drake_tail.model.dynamics.coefficients`:
M11(q) = a + 2 b cos q, M12(q) = c + b cos q, M22 = c):

* eq. (8), the body angle for h0 = 0, in a branch-free, continuous form valid over any sweep
  (:func:`body_angle_zero_momentum`; the printed principal-branch form is
  :func:`body_angle_eq8_principal`, docs/errata.md item 9);
* eqs. (9)-(11), the body angle for h0 != 0 when r l = 0 (:func:`body_angle_rheonomic`);
* eqs. (20)-(21), the hinge drift while the body is held at rest (:func:`drift_rate`,
  :func:`drift_hinge_angle`; finite validity when I1 + mu l^2 < mu r l, docs/errata.md item 10).

Units are SI: angles [rad], times [s], inertias [kg m^2], angular momentum h0 [kg m^2/s].
``params`` is a :class:`~drake_tail.model.params.TemplateParams` or any object with
``mu, I0, I1, r, l``.
"""

import math

import numpy as np
from scipy.optimize import brentq

from drake_tail.model import dynamics
from drake_tail.model.errors import DrakeTailError

__all__ = [
    "NonholonomicError", "eq8_coefficients", "body_angle_zero_momentum",
    "body_angle_eq8_principal", "body_angle_rheonomic", "body_angle", "drift_rate",
    "drift_is_monotone", "drift_interval", "drift_singular_time", "drift_hinge_angle",
]


class NonholonomicError(DrakeTailError):
    """No closed form: h0, r and l are all nonzero (eq. 7), the body angle is path dependent."""


# ==================================================================================== closed forms
def eq8_coefficients(params):
    """``(A, B, C)`` of eq. (8) [kg m^2]: A = I1 + mu l^2 - I0 - mu r^2 = 2 c - a,
    B = I0 + I1 + mu (l - r)^2 = a - 2 b, C = sqrt((I0 + I1 + mu l^2 + mu r^2)^2 - (2 mu r l)^2)
    = sqrt(B (a + 2 b)), with a, b, c of :func:`drake_tail.model.dynamics.coefficients`.
    C >= B > 0 with C = B exactly when r l = 0 (then eq. 8 is linear in q).

    ``params`` is any object with attributes ``mu, I0, I1, r, l`` (a
    :class:`~drake_tail.model.params.TemplateParams`,
    or numpy arrays of many designs, which broadcast: e.g. a ``types.SimpleNamespace``)."""
    k = dynamics.coefficients(params)
    A = 2 * k.c - k.a
    B = k.a - 2 * k.b
    C = np.sqrt(B * (k.a + 2 * k.b))  # = sqrt(a^2 - (2 b)^2)
    return A, B, C


def _eq8_periodic_part(params, q):
    """G(q) = atan2((C - B) sin q, (C + B) + (C - B) cos q), smooth and 2 pi periodic."""
    _, B, C = eq8_coefficients(params)
    c_minus_b = 4 * dynamics.coefficients(params).b * B / (C + B)  # C^2 - B^2 = 4 b B
    q = np.asarray(q, dtype=float)
    return np.arctan2(c_minus_b * np.sin(q), (C + B) + c_minus_b * np.cos(q))


def body_angle_zero_momentum(params, q, q0=0.0, theta0=0.0):
    """Body angle theta(q) [rad] for h0 = 0, eq. (8), continuous over any sweep (any geometry).

    Eq. (8) integrates dtheta/dq = -M12/M11 = -1/2 - (A/2)/(a + 2 b cos q). Its
    ``atan((B/C) tan(q/2))`` jumps by pi at every q = pi (mod 2 pi), so the printed form is only
    right while the sweep stays inside (-pi, pi) (docs/errata.md item 9). With k = B/C,
    ``atan(k tan(q/2)) = q/2 - G(q)``, ``G(q) = atan2((1 - k) sin q, (1 + k) + (1 - k) cos q)``
    (the second argument is > 0, so G is smooth and periodic), which gives the continuous form

        theta = theta0 - (1 + A/C) (q - q0) / 2 + (A/C) (G(q) - G(q0)).

    For r = 0 or l = 0 (C = B, G = 0) it is the linear relation theta - theta0 =
    -(M12/M11) (q - q0) of eqs. (9)-(11) with h0 = 0.

    Args:
        params: the design: any object with attributes ``mu, I0, I1, r, l`` (see
            :func:`eq8_coefficients`); numpy arrays of many designs broadcast against ``q``.
        q: hinge angle(s) [rad] (array allowed, unwrapped: 4 pi is two turns).
        q0, theta0: the initial hinge and body angles [rad] (arrays broadcast).
    """
    A, _, C = eq8_coefficients(params)
    q = np.asarray(q, dtype=float)
    theta = (theta0 - 0.5 * (1 + A / C) * (q - q0)
             + (A / C) * (_eq8_periodic_part(params, q) - _eq8_periodic_part(params, q0)))
    return theta if theta.ndim else float(theta)


def body_angle_eq8_principal(params, q, q0=0.0, theta0=0.0):
    """Eq. (8) literally as printed (principal ``arctan``), right only while q and q0 stay in
    (-pi, pi); the reference that shows why :func:`body_angle_zero_momentum` unwraps it."""
    A, B, C = eq8_coefficients(params)
    q = np.asarray(q, dtype=float)
    theta = (theta0 - 0.5 * (q - q0) - (A / C) * np.arctan((B / C) * np.tan(q / 2))
             + (A / C) * np.arctan((B / C) * np.tan(q0 / 2)))
    return theta if theta.ndim else float(theta)


def body_angle_rheonomic(params, q, t, h0, q0=0.0, theta0=0.0, t0=0.0):
    """Body angle theta(t) [rad] given the hinge angle q(t) [rad] at time t [s] for the integrable
    geometries r l = 0, any h0 [kg m^2/s]: eqs. (9) (r = 0), (10) (l = 0), (11) (r = l = 0), all

        M11 (theta - theta0) + M12 (q - q0) = h0 (t - t0)

    with the constants M11 = a = I0 + I1 + mu (l^2 + r^2), M12 = c = I1 + mu l^2.

    Raises:
        NonholonomicError: r and l are both nonzero (M11, M12 depend on q: use eq. 8 when
            h0 = 0; there is no closed form when h0 != 0).
    """
    if params.r != 0.0 and params.l != 0.0:
        raise NonholonomicError(
            f"eqs. (9)-(11) need r = 0 or l = 0 (r = {params.r:g} m, l = {params.l:g} m)",
            field="r")
    k = dynamics.coefficients(params)
    q, t = np.asarray(q, dtype=float), np.asarray(t, dtype=float)
    theta = theta0 + (h0 * (t - t0) - k.c * (q - q0)) / k.a
    return theta if theta.ndim else float(theta)


def body_angle(params, q, *, h0=0.0, t=None, q0=0.0, theta0=0.0, t0=0.0):
    """The closed-form body angle [rad] wherever the constraint is holonomic (III.C):
    eq. (8) for h0 = 0 (``t`` unused), eqs. (9)-(11) for h0 != 0 and r l = 0 (``t`` [s] needed).

    Raises:
        NonholonomicError: h0, r, l all nonzero (path dependent, no closed form).
        DrakeTailError: h0 != 0 without ``t`` (``field="t"``).
    """
    if h0 == 0.0:
        return body_angle_zero_momentum(params, q, q0=q0, theta0=theta0)
    if params.r != 0.0 and params.l != 0.0:
        raise NonholonomicError(
            f"h0 = {h0:g}, r = {params.r:g}, l = {params.l:g} are all nonzero: the constraint is "
            "nonholonomic and the body angle depends on the path q(t) (use "
            "drake_tail.drake.drive.drive_hinge)", field="h0")
    if t is None:
        raise DrakeTailError(
            "h0 != 0: the constraint is rheonomic, the body angle needs the time t", field="t")
    return body_angle_rheonomic(params, q, t, h0, q0=q0, theta0=theta0, t0=t0)


# =========================================================================================== drift
def drift_rate(params, q, h0):
    """Hinge rate [rad/s] that keeps the body at rest, eq. (20): qdot = h0 / (I1 + mu l^2 +
    mu r l cos q) = h0 / M12(q); +-inf where M12(q) = 0 (only when I1 + mu l^2 < mu r l)."""
    with np.errstate(divide="ignore"):
        return h0 / dynamics.m12(params, np.asarray(q, dtype=float))


def drift_is_monotone(params) -> bool:
    """True when the left side of eq. (21), f(q) = (I1 + mu l^2) q + mu r l sin q (f' = M12), is
    strictly increasing: I1 + mu l^2 >= mu r l. (At equality M12 touches 0 at q = pi: q passes it
    with an instantaneously infinite rate, f stays invertible.)"""
    k = dynamics.coefficients(params)
    return k.c >= k.b


def _drift_f(params, q):
    k = dynamics.coefficients(params)
    return k.c * q + k.b * np.sin(q)


def drift_interval(params, q0=0.0):
    """The hinge interval [rad] around ``q0`` on which M12 keeps its sign, i.e. that the held-body
    drift of eq. (21) can reach: ``(-inf, inf)`` when :func:`drift_is_monotone`, else bounded by
    consecutive zeros of M12 (cos q = -(I1 + mu l^2)/(mu r l), docs/errata.md items 4 and 10).

    Raises:
        DrakeTailError: M12(q0) = 0, the body cannot be held at rest there (``field="q0"``).
    """
    if drift_is_monotone(params):
        return -math.inf, math.inf
    k = dynamics.coefficients(params)
    q_star = math.acos(-k.c / k.b)  # in (pi/2, pi)
    n = round(q0 / (2 * math.pi))
    w = q0 - 2 * math.pi * n
    centre = 2 * math.pi * n
    if abs(w) < q_star:
        return centre - q_star, centre + q_star
    if abs(w) == q_star:
        raise DrakeTailError(f"q0 = {q0:g} rad: M12(q0) = 0, the drift rate h0/M12 is infinite",
                             field="q0")
    if w > 0:
        return centre + q_star, centre + 2 * math.pi - q_star
    return centre - 2 * math.pi + q_star, centre - q_star


def drift_singular_time(params, h0, q0=0.0, t0=0.0) -> float:
    """The time [s] at which the held-body drift reaches M12(q) = 0 (qdot -> infinity, the body can
    no longer be held at rest); ``inf`` when the drift is monotone or h0 = 0."""
    lo, hi = drift_interval(params, q0)
    if h0 == 0.0 or not math.isfinite(lo):
        return math.inf
    direction = np.sign(h0 / dynamics.m12(params, q0))
    q_end = hi if direction > 0 else lo
    return t0 + float(_drift_f(params, q_end) - _drift_f(params, q0)) / h0


def drift_hinge_angle(params, t, h0, q0=0.0, t0=0.0):
    """Hinge angle q(t) [rad] while the body is held at rest, the implicit eq. (21):

        (I1 + mu l^2) q + mu r l sin q = (I1 + mu l^2) q0 + mu r l sin q0 + h0 (t - t0)

    solved with scipy's ``brentq`` (xtol 1e-14) on a bracket where the left side f(q) is monotone:
    ``[(y - mu r l)/M22, (y + mu r l)/M22]`` when :func:`drift_is_monotone` (then one root for every
    t), else the :func:`drift_interval` around q0. In the non-monotone case (I1 + mu l^2 < mu r l)
    M12 vanishes at the interval's ends, the held-body drift reaches it at
    :func:`drift_singular_time` with an infinite hinge rate and cannot continue: times beyond it
    (either direction) give NaN (docs/errata.md item 10).

    Args:
        t: time(s) [s] (array allowed). h0: angular momentum [kg m^2/s]. q0, t0: start [rad], [s].
    """
    t_arr = np.asarray(t, dtype=float)
    f0 = float(_drift_f(params, q0))
    coef = dynamics.coefficients(params)
    k, m22 = coef.b, coef.c
    monotone = drift_is_monotone(params)
    if not monotone:
        lo, hi = drift_interval(params, q0)
        f_lo, f_hi = float(_drift_f(params, lo)), float(_drift_f(params, hi))
        f_min, f_max = min(f_lo, f_hi), max(f_lo, f_hi)

    def solve(ti):
        y = f0 + h0 * (ti - t0)
        if k == 0.0:
            return y / m22
        if monotone:
            a, b = (y - k) / m22, (y + k) / m22
        else:
            if not (f_min <= y <= f_max):
                return math.nan
            a, b = lo, hi
        ga, gb = float(_drift_f(params, a)) - y, float(_drift_f(params, b)) - y
        if ga == 0.0:
            return a
        if gb == 0.0:
            return b
        return brentq(lambda x: float(_drift_f(params, x)) - y, a, b, xtol=1e-14,
                      rtol=4 * np.finfo(float).eps, maxiter=200)

    out = np.vectorize(solve, otypes=[float])(t_arr)
    return out if out.ndim else float(out)
