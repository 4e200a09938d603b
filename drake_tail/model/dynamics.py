"""The reduced model in the CoM frame (paper III.A-B, V; docs/errata.md items 1-4).

Coordinates: body pitch theta and hinge angle q (the CoM translation is eliminated). With
M11(q) = I0 + I1 + mu (l^2 + r^2 + 2 r l cos q), M12(q) = I1 + mu (l^2 + r l cos q),
M22 = I1 + mu l^2 + Jr (Jr: the motor's reflected rotor inertia, 0 in the paper), the corrected
eq. (2) reads

    M11 thetaddot + M12 qddot - mu r l sin q (qdot^2 + 2 qdot thetadot) = 0
    M12 thetaddot + M22 qddot + mu r l sin q thetadot^2                  = tau

and eq. (3) is h = M11 thetadot + M12 qdot. Every function accepts numpy arrays (broadcast) so
the design sweeps can evaluate many designs at once; ``params`` is a
:class:`~drake_tail.model.params.TemplateParams` (or any object with ``mu, I0, I1, r, l, Jr``).
"""

from typing import NamedTuple

import numpy as np

__all__ = ["ReducedCoefficients", "effective_mass", "coefficients", "m11", "m12", "mass_matrix",
           "bias", "angular_momentum", "body_rate_from_momentum", "accelerations",
           "kinetic_energy", "routh_D", "routh_D_prime", "routh_C", "routh_G", "body_D_star",
           "body_C_star", "body_angle_inverse_dynamics", "hinge_angle_inverse_dynamics"]


class ReducedCoefficients(NamedTuple):
    """The constants of eq. (3): ``M11(q) = a + 2 b cos q``, ``M12(q) = c + b cos q``,
    ``M22 = m22 = c + Jr``.

    ``a = I0 + I1 + mu (l^2 + r^2)`` [kg m^2], ``b = mu r l`` [kg m^2] (the coupling that makes
    M depend on q, and the whole of eq. (6)'s integrability condition), ``c = I1 + mu l^2``
    [kg m^2], the appendage's inertia about the hinge. ``Jr`` is the motor's reflected rotor
    inertia at the hinge (gear_ratio^2 x rotor inertia, :mod:`drake_tail.model.actuator`; 0 for
    the paper's ideal actuator): like Drake's ``drake:rotor_inertia`` it adds to the hinge's own
    diagonal entry only. Arrays broadcast (one entry per design).
    """

    a: object
    b: object
    c: object
    m22: object


def effective_mass(m0, m1):
    """mu = m0 m1 / (m0 + m1) [kg] (docs/errata.md item 1)."""
    return m0 * m1 / (m0 + m1)


def coefficients(params) -> ReducedCoefficients:
    """Eq. (3)'s coefficients for ``params`` (anything with ``mu, I0, I1, r, l, Jr``; arrays
    broadcast).

    This is the one place the reduced model's inertias are formed; every other function, the
    controllers, the screening, the closed forms and the trajectory optimizer build on it.
    ``params`` may also be these coefficients themselves (returned as they are): a caller that
    evaluates many states of the same designs, as the batch engine, forms them once.
    """
    if isinstance(params, ReducedCoefficients):
        return params
    mu, I0, I1, r, l = params.mu, params.I0, params.I1, params.r, params.l
    c = I1 + mu * l ** 2
    return ReducedCoefficients(a=I0 + I1 + mu * (l ** 2 + r ** 2), b=mu * r * l, c=c,
                               m22=c + params.Jr)


def m11(params, q):
    """M11(q) = I0 + I1 + mu (l^2 + r^2 + 2 r l cos q) [kg m^2] (eq. 3)."""
    k = coefficients(params)
    return k.a + 2.0 * k.b * np.cos(q)


def m12(params, q):
    """M12(q) = I1 + mu (l^2 + r l cos q) [kg m^2] (eq. 3)."""
    k = coefficients(params)
    return k.c + k.b * np.cos(q)


def mass_matrix(params, q):
    """The 2x2 mass matrix in (theta, q) of eq. (1)-(2) [kg m^2]; shape (..., 2, 2)."""
    k = coefficients(params)
    c = np.cos(q)
    m_11 = k.a + 2.0 * k.b * c
    m_12 = k.c + k.b * c
    m_22 = k.m22 + 0.0 * c
    return np.stack([np.stack([m_11, m_12], -1), np.stack([m_12, m_22], -1)], -2)


def bias(params, q, thetadot, qdot):
    """Velocity-product terms of eq. (2) (docs/errata.md item 2), shape (..., 2):
    ``[-mu r l sin q (qdot^2 + 2 qdot thetadot), mu r l sin q thetadot^2]``; then
    ``M @ [thetaddot, qddot] + bias = [0, tau]``."""
    return np.stack(_bias_terms(coefficients(params), q, thetadot, qdot), -1)


def _bias_terms(k: ReducedCoefficients, q, thetadot, qdot) -> tuple:
    """The two entries of :func:`bias` (a tuple: no stacked array)."""
    s = k.b * np.sin(q)
    return -s * (qdot ** 2 + 2 * qdot * thetadot), s * thetadot ** 2


def angular_momentum(params, q, thetadot, qdot):
    """h = M11(q) thetadot + M12(q) qdot about the system CoM [kg m^2/s] (eq. 3)."""
    return m11(params, q) * thetadot + m12(params, q) * qdot


def body_rate_from_momentum(params, q, qdot, h0=0.0):
    """thetadot = (h0 - M12(q) qdot) / M11(q) [rad/s], the momentum constraint (eq. 3) solved."""
    return (h0 - m12(params, q) * qdot) / m11(params, q)


def accelerations(params, q, thetadot, qdot, tau):
    """``(thetaddot, qddot)`` [rad/s^2] for hinge torque ``tau`` [N m] (eq. 2 solved)."""
    k = coefficients(params)
    c = np.cos(q)
    m_11, m_12, m_22 = k.a + 2.0 * k.b * c, k.c + k.b * c, k.m22 + 0.0 * c  # mass_matrix's
    b_1, b_2 = _bias_terms(k, q, thetadot, qdot)
    rhs_1, rhs_2 = np.broadcast_arrays(-b_1, tau - b_2)
    det = m_11 * m_22 - m_12 ** 2
    thetaddot = (m_22 * rhs_1 - m_12 * rhs_2) / det
    qddot = (m_11 * rhs_2 - m_12 * rhs_1) / det
    return thetaddot, qddot


def kinetic_energy(params, q, thetadot, qdot):
    """The Lagrangian of eq. (1) (kinetic energy in the CoM frame) [J]."""
    M = mass_matrix(params, q)
    return 0.5 * (M[..., 0, 0] * thetadot ** 2 + 2 * M[..., 0, 1] * thetadot * qdot
                  + M[..., 1, 1] * qdot ** 2)


# ----------------------------------------------------------------------- eq. (16): Routhian
def routh_D(params, q):
    """D(q) = M22 - M12^2 / M11 > 0 [kg m^2] of eq. (16) (docs/errata.md item 3)."""
    return coefficients(params).m22 - m12(params, q) ** 2 / m11(params, q)


def routh_D_prime(params, q):
    """dD/dq [kg m^2/rad] (analytic)."""
    s = np.sin(q)
    b = coefficients(params).b
    m_11, m_12 = m11(params, q), m12(params, q)
    dm11 = -2 * b * s
    dm12 = -b * s
    return -(2 * m_12 * dm12 * m_11 - m_12 ** 2 * dm11) / m_11 ** 2


def routh_C(params, q, qdot):
    """C(q, qdot) = D'(q) qdot / 2 [kg m^2/s] of eq. (16), multiplying qdot."""
    return 0.5 * routh_D_prime(params, q) * qdot


def routh_G(params, q, h0):
    """G(q, h0^2) = h0^2 mu r l sin q / M11(q)^2 [N m] of eq. (16)."""
    return h0 ** 2 * coefficients(params).b * np.sin(q) / m11(params, q) ** 2


# ----------------------------------------------------------------------- eq. (18): body angle
def body_D_star(params, q):
    """D*(q) = M12 - M11 M22 / M12 = -det M / M12 [kg m^2] of eq. (18) (docs/errata.md item 4).

    Infinite where M12(q) = 0 (the body-angle controller's singularity)."""
    m_11, m_12 = m11(params, q), m12(params, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        return m_12 - m_11 * coefficients(params).m22 / m_12


def body_C_star(params, q, thetadot, qdot):
    """C*(q, qdot, thetadot) = b2 - M22 b1 / M12 [N m] of eq. (18), with b the bias of eq. (2)."""
    k = coefficients(params)
    b_1, b_2 = _bias_terms(k, q, thetadot, qdot)
    with np.errstate(divide="ignore", invalid="ignore"):
        return b_2 - k.m22 * b_1 / m12(k, q)


def body_angle_inverse_dynamics(params, q, thetadot, qdot, thetaddot):
    """The hinge torque [N m] that gives body acceleration ``thetaddot`` (eq. 18)."""
    return body_D_star(params, q) * thetaddot + body_C_star(params, q, thetadot, qdot)


def hinge_angle_inverse_dynamics(params, q, qdot, qddot, h0):
    """The hinge torque [N m] that gives hinge acceleration ``qddot`` at momentum h0 (eq. 16)."""
    return routh_D(params, q) * qddot + routh_C(params, q, qdot) * qdot + routh_G(params, q, h0)
