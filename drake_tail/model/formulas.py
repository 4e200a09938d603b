"""Section IV's design formulas, eqs. (12)-(15), and the h0 = 0 body angle of eq. (8).

:func:`bang_bang_torque`, :func:`wheel_speed`, :func:`tail_mass` and :func:`tail_speed` assume
(docs/errata.md item 7) the appendage hinged at the body's CoM (``r = 0``), zero angular momentum
(``h0 = 0``) and, for the tail, a point mass (``I1 = 0``). At ``r = 0`` the reduced model
(:mod:`drake_tail.model.dynamics`) decouples into

    (I0 + M22) thetaddot + M22 qddot = 0,      M22 (thetaddot + qddot) = tau,

with ``M22 = I1 + mu l^2``, hence ``I0 thetaddot = -tau`` and ``qddot = tau (1/M22 + 1/I0)``.

Sign convention (the one of :mod:`drake_tail.model.dynamics`): ``tau`` is the hinge motor's torque
on the appendage, positive in the +q (= +theta, nose-up) sense; the body receives ``-tau``. So a
nose-up maneuver (``dtheta > 0``) starts with a *negative* torque (eq. 12) and the hinge swings
the appendage the other way (``q`` decreases). Angles in rad, SI units throughout.

:class:`DesignError` is the error of every design input out of range (formulas, sizing,
screening, sweeps); its ``field`` names the input.
"""

import math
from types import SimpleNamespace

import numpy as np

from drake_tail.model import dynamics
from drake_tail.model.closed_forms import body_angle_zero_momentum
from drake_tail.model.errors import DrakeTailError

__all__ = [
    "DesignError", "check_positive", "check_finite", "bang_bang_torque", "peak_hinge_speed",
    "wheel_speed", "tail_mass_or_nan", "min_tail_length", "tail_mass", "tail_speed",
    "design_view", "body_angle_change", "QUINTIC_TORQUE_FACTOR", "QUINTIC_SPEED_FACTOR",
    "formula_requirements", "PAPER_DTHETA", "PAPER_DURATION",
]

# The paper's example maneuver (IV, VI.A): a 10 deg nose-up rotation in 0.2 s.
PAPER_DTHETA = math.radians(10.0)
PAPER_DURATION = 0.2


class DesignError(DrakeTailError):
    """A design formula has no physical solution, or a design input is out of range
    (the message says which quantity and why; ``field`` names it)."""


def check_positive(name, value, unit, *, zero_ok=False, inf_ok=False):
    """Check a scalar or array input: finite (unless ``inf_ok``) and > 0 (>= 0 if ``zero_ok``)."""
    arr = np.asarray(value, dtype=float)
    bad_finite = np.isnan(arr) | (np.isinf(arr) & ~inf_ok)
    bad_sign = (arr < 0) | ((arr == 0) & (not zero_ok))
    bad = bad_finite | bad_sign
    if np.any(bad):
        where = "" if arr.ndim == 0 else f"[{np.flatnonzero(bad.ravel())[0]}]"
        v = float(arr.ravel()[np.flatnonzero(bad.ravel())[0]]) if arr.ndim else float(arr)
        accepted = (">= 0" if zero_ok else "> 0") + f" {unit}".rstrip()
        if inf_ok:
            accepted += " (inf allowed)"
        raise DesignError(f"{name}{where} = {v:g}: accepted range {accepted}", field=name)
    return arr if arr.ndim else float(arr)


def check_finite(name, value, unit="", *, nonzero=False):
    """Check a scalar or array input: finite (and nonzero if ``nonzero``)."""
    arr = np.asarray(value, dtype=float)
    bad = ~np.isfinite(arr)
    if nonzero:
        bad |= arr == 0
    if np.any(bad):
        where = "" if arr.ndim == 0 else f"[{np.flatnonzero(bad.ravel())[0]}]"
        v = float(arr.ravel()[np.flatnonzero(bad.ravel())[0]]) if arr.ndim else float(arr)
        need = "a finite nonzero number" if nonzero else "a finite number"
        raise DesignError(f"{name}{where} = {v:g}: must be {need} {unit}".rstrip(), field=name)
    return arr if arr.ndim else float(arr)


def bang_bang_torque(I0, dtheta, duration):
    """Hinge torque of the rest-to-rest bang-bang maneuver, eq. (12): ``tau = -4 I0 dtheta / t^2``.

    The motor applies ``tau`` for the first half ``t/2`` and ``-tau`` for the second half. With
    ``I0 thetaddot = -tau`` (the decoupled r = 0 body equation) and ``thetadot(0) = 0`` the body
    turns by ``-tau t^2 / (4 I0) = dtheta`` and ends at rest.

    Args:
        I0: body pitch inertia about its CoM [kg m^2], > 0.
        dtheta: requested body rotation [rad] (> 0 nose-up).
        duration: maneuver time t [s], > 0.

    Returns:
        The signed first-half torque [N m] (scalar or array, numpy broadcasting): the torque of the
        motor on the appendage, positive in the +q sense; the body receives ``-tau``. A nose-up
        maneuver (``dtheta > 0``) needs ``tau < 0``. Use ``abs()`` for the motor's torque rating.

    Assumptions (docs/errata.md item 7): r = 0 (hinge at the body CoM), h0 = 0; independent of the
    appendage (wheel or tail) and of its mass, because at r = 0 the body sees only ``-tau``.
    """
    I0 = check_positive("I0", I0, "kg m^2")
    duration = check_positive("duration", duration, "s")
    dtheta = check_finite("dtheta", dtheta, "rad")
    return -4.0 * I0 * dtheta / duration ** 2


def peak_hinge_speed(tau, duration, I0, M22):
    """``|tau| t/2 (1/M22 + 1/I0)`` [rad/s]: the common form of eqs. (13) and (15), the hinge
    speed after ``t/2`` of ``qddot = tau (1/M22 + 1/I0)`` from rest (decoupled r = 0 equations);
    no input checks (arrays broadcast)."""
    return np.abs(tau) * duration / 2.0 * (1.0 / M22 + 1.0 / I0)


def wheel_speed(tau, duration, I0, I1):
    """Peak hinge (motor) speed of a reaction wheel under bang-bang torque, eq. (13).

    ``qdot_peak = |tau| t/2 (1/I1 + 1/I0)``: from ``I0 I1 / (I0 + I1) qddot = tau`` integrated over
    the first half ``t/2`` from rest; reached at ``t/2`` where the torque reverses.

    Args:
        tau: bang-bang torque [N m] (sign ignored), e.g. :func:`bang_bang_torque`.
        duration: maneuver time t [s], > 0.
        I0: body pitch inertia [kg m^2], > 0.
        I1: wheel inertia about its axis [kg m^2], > 0 (``m1 rho^2`` for a rim wheel).

    Returns:
        The peak speed magnitude [rad/s] of the wheel relative to the body (the hinge rate,
        the paper's "motor speed"); the signed peak has the sign of ``tau``.

    Assumptions (docs/errata.md item 7): r = 0, h0 = 0, the wheel's CoM on its axis (l = 0).
    """
    tau = check_finite("tau", tau, "N m")
    duration = check_positive("duration", duration, "s")
    I0 = check_positive("I0", I0, "kg m^2")
    I1 = check_positive("I1", I1, "kg m^2")
    return peak_hinge_speed(tau, duration, I0, I1)


def tail_mass_or_nan(dtheta, dq, l, I0, m0):
    """Eq. (14) without input checks (arrays broadcast); NaN where there is no positive finite
    solution."""
    dtheta, dq, l, I0, m0 = np.broadcast_arrays(*(np.asarray(x, float) for x in
                                                  (dtheta, dq, l, I0, m0)))
    den = (dtheta + dq) * l ** 2 * m0 + dtheta * I0
    with np.errstate(divide="ignore", invalid="ignore"):
        m1 = -dtheta * I0 * m0 / den
    ok = (dtheta != 0) & (dtheta * dq < 0) & (np.abs(dq) > np.abs(dtheta)) & (l > 0) \
        & np.isfinite(m1) & (m1 > 0)
    return np.where(ok, m1, np.nan)


def min_tail_length(dtheta, q_sweep, I0, m0):
    """The length at which eq. (14)'s mass diverges (mu -> m0): ``sqrt(|dtheta| I0 / ((|dq| -
    |dtheta|) m0))`` [m]; eq. (14) has a positive finite solution only for longer tails."""
    return math.sqrt(abs(dtheta) * I0 / ((abs(q_sweep) - abs(dtheta)) * m0))


def tail_mass(dtheta, dq, l, I0, m0):
    """Tail mass that couples a body rotation ``dtheta`` to a hinge sweep ``dq``, eq. (14).

    From the momentum constraint (eq. 4) with h0 = 0, r = 0, I1 = 0:
    ``(I0 + mu l^2) dtheta + mu l^2 dq = 0``, so ``mu l^2 = -I0 dtheta / (dtheta + dq)`` and

        m1 = -dtheta I0 m0 / ((dtheta + dq) l^2 m0 + dtheta I0).

    The relation holds whatever the timing (the r = 0, h0 = 0 constraint is holonomic, eq. 9).

    Args:
        dtheta: body rotation [rad], nonzero.
        dq: hinge sweep q(end) - q(start) [rad]; must have the opposite sign of ``dtheta`` and a
            larger magnitude (e.g. ``-pi`` for a half-turn and a nose-up maneuver).
        l: tail CoM distance beyond the hinge [m], > 0.
        I0: body pitch inertia [kg m^2], > 0.
        m0: body mass [kg], > 0.

    Returns:
        m1 [kg] (scalar or array, broadcast).

    Raises:
        DesignError: when eq. (14) has no positive finite solution, saying why: no rotation
            requested, a sweep in the same sense as the body, a sweep not larger than the body
            rotation, or a tail too short (the effective mass mu would have to reach m0).

    Example (docs/errata.md item 8): ``tail_mass(radians(10), -pi, 0.5, 2.0, 40.0) = 0.476 kg``.
    """
    dtheta = check_finite("dtheta", dtheta, "rad")
    dq = check_finite("dq", dq, "rad")
    l = check_positive("l", l, "m")
    I0 = check_positive("I0", I0, "kg m^2")
    m0 = check_positive("m0", m0, "kg")
    m1 = tail_mass_or_nan(dtheta, dq, l, I0, m0)
    if np.all(np.isfinite(m1)):
        return m1 if m1.ndim else float(m1)
    b = np.broadcast_arrays(*(np.asarray(x, float) for x in (dtheta, dq, l, I0, m0)))
    i = int(np.flatnonzero(~np.isfinite(m1.ravel()))[0])
    dt, dqq, ll, i0, mm0 = (float(x.ravel()[i]) for x in b)
    where = f" (element {i})" if m1.ndim else ""
    if dt == 0:
        field = "dtheta"
        why = "dtheta = 0: no rotation requested, eq. (14) gives m1 = 0 (no tail needed)"
    elif dt * dqq >= 0:
        field = "dq"
        why = (f"dq = {dqq:g} rad has the same sense as dtheta = {dt:g} rad (or is 0): at h0 = 0 "
               "the tail must swing opposite to the body")
    elif abs(dqq) <= abs(dt):
        field = "dq"
        why = (f"|dq| = {abs(dqq):g} rad <= |dtheta| = {abs(dt):g} rad: at r = 0 the tail must "
               "sweep more than the body turns (dq = -(1 + I0 / (mu l^2)) dtheta)")
    else:
        lmin = min_tail_length(dt, dqq, i0, mm0)
        field = "l"
        why = (f"tail too short: l = {ll:g} m <= {lmin:.4g} m = sqrt(|dtheta| I0 / ((|dq| - "
               f"|dtheta|) m0)); the effective mass mu = -I0 dtheta / ((dtheta + dq) l^2) = "
               f"{-i0 * dt / ((dt + dqq) * ll ** 2):.4g} kg would have to be >= m0 = {mm0:g} kg")
    raise DesignError(f"eq. (14) has no positive finite tail mass{where}: {why}", field=field)


def tail_speed(tau, duration, I0, m0, m1, l):
    """Peak hinge (motor) speed of a point-mass tail under bang-bang torque, eq. (15).

    ``qdot_peak = (I0 + mu l^2) / (2 I0 mu l^2) |tau| t`` with ``mu = m0 m1 / (m0 + m1)``: the
    decoupled r = 0 hinge equation ``I0 mu l^2 / (I0 + mu l^2) qddot = tau`` integrated over the
    first half ``t/2`` from rest (the printed left side of eq. 15 omits this factor 1/2; its right
    side has it).

    Args:
        tau: bang-bang torque [N m] (sign ignored), e.g. :func:`bang_bang_torque`.
        duration: maneuver time t [s], > 0.
        I0: body pitch inertia [kg m^2], > 0.
        m0: body mass [kg], > 0.
        m1: tail mass [kg], > 0.
        l: tail CoM distance beyond the hinge [m], > 0.

    Returns:
        The peak hinge-speed magnitude [rad/s] (reached at t/2); the signed peak has the sign of
        ``tau``.

    Assumptions (docs/errata.md item 7): r = 0, h0 = 0, I1 = 0.
    """
    tau = check_finite("tau", tau, "N m")
    duration = check_positive("duration", duration, "s")
    I0 = check_positive("I0", I0, "kg m^2")
    m0 = check_positive("m0", m0, "kg")
    m1 = check_positive("m1", m1, "kg")
    l = check_positive("l", l, "m")
    M22 = dynamics.coefficients(design_view(m0, I0, m1, 0.0, 0.0, l)).c     # point mass
    return peak_hinge_speed(tau, duration, I0, M22)


def design_view(m0, I0, m1, I1, r, l):
    """Designs given by their parameters as an object with ``mu, I0, I1, r, l`` and ``Jr = 0``
    (numpy arrays, broadcast), the attributes :func:`drake_tail.model.dynamics.coefficients` and
    the eq. (8) closed forms read."""
    m0, I0, m1, I1, r, l = (np.asarray(x, dtype=float) for x in (m0, I0, m1, I1, r, l))
    return SimpleNamespace(mu=dynamics.effective_mass(m0, m1), I0=I0, I1=I1, r=r, l=l, Jr=0.0)


def body_angle_change(q0, q, *, m0, I0, m1, I1, r, l):
    """theta - theta0 [rad] after the hinge moves from ``q0`` to ``q`` at h0 = 0, eq. (8).

    A thin wrapper of :func:`body_angle_zero_momentum` (the continuous form of
    eq. 8, valid for any geometry and any number of turns: the integral of
    ``dtheta/dq = -M12(q)/M11(q)`` along the path) for numpy arrays of designs given by their
    parameters; arrays broadcast.
    """
    return body_angle_zero_momentum(design_view(m0, I0, m1, I1, r, l), q, q0=q0)


# At r = 0 the quintic body-angle maneuver needs max|s''| / 4 = 10 / (4 sqrt 3) = 1.443 times the
# bang-bang torque of eq. (12) and max s' / 2 = 15/16 of its peak hinge speed (eqs. 13, 15):
# same decoupled equations, only the body-rate profile differs (bang-bang peak rate 2 dtheta / T,
# quintic 15/8 dtheta / T).
QUINTIC_TORQUE_FACTOR = 10.0 / (4.0 * math.sqrt(3.0))
QUINTIC_SPEED_FACTOR = 15.0 / 16.0


def formula_requirements(params, *, dtheta, duration) -> dict:
    """The r = 0 design formulas for one design (its ``r`` is not used).

    Args:
        params: a :class:`~drake_tail.model.params.TemplateParams` (tail or wheel).
        dtheta: body rotation [rad], nonzero. duration: maneuver time T [s].

    Returns:
        ``torque`` |tau| [N m] and ``torque_signed`` (eq. 12), ``speed`` [rad/s] (peak hinge speed,
        eq. 13 for a wheel, eq. 15 for a point-mass tail; both are ``|tau| T/2 (1/M22 + 1/I0)``
        with ``M22 = I1 + mu l^2``, which this uses for any design), ``sweep`` |dq| [rad]
        (``(1 + I0/M22) |dtheta|``), ``M22`` [kg m^2], and the same maneuver's r = 0 values under
        the quintic body-angle plan, ``quintic_torque`` and ``quintic_speed``.
    """
    dtheta = check_finite("dtheta", dtheta, "rad", nonzero=True)
    tau = float(bang_bang_torque(params.I0, dtheta, duration))
    M22 = dynamics.coefficients(params).c
    speed = float(peak_hinge_speed(tau, duration, params.I0, M22))
    return dict(torque=abs(tau), torque_signed=tau, speed=speed,
                sweep=(1.0 + params.I0 / M22) * abs(dtheta), M22=M22,
                quintic_torque=abs(tau) * QUINTIC_TORQUE_FACTOR,
                quintic_speed=speed * QUINTIC_SPEED_FACTOR)

