"""Momentum-device design (paper IV, eqs. 12-15): formulas, sizing and vectorized screening.

Five layers:

1. **Formulas** of paper IV, eqs. (12)-(15): :func:`bang_bang_torque`, :func:`wheel_speed`,
   :func:`tail_mass`, :func:`tail_speed`. They assume (ERRATA item 7) the appendage hinged at the
   body's CoM (``r = 0``), zero angular momentum (``h0 = 0``) and, for the tail, a point mass
   (``I1 = 0``). At ``r = 0`` the reduced model (:mod:`drake_tail.model.dynamics`) decouples into

       (I0 + M22) thetaddot + M22 qddot = 0,      M22 (thetaddot + qddot) = tau,

   with ``M22 = I1 + mu l^2``, hence ``I0 thetaddot = -tau`` and
   ``qddot = tau (1/M22 + 1/I0)``.

2. **Sizing**, :func:`size_appendage`: the candidate designs that meet a maneuver under a torque
   limit, a hinge-speed limit and a mass budget, the lightest of them, or the constraint that makes
   the request infeasible.

3. **Screening**, :func:`screen_designs`: the "ideal-tracking maneuver" of many designs at once
   (numpy, vectorized over designs, any ``r``): the body follows the rest-to-rest quintic
   ``theta(t) = theta0 + dtheta s(t/T)``, ``s(u) = 10u^3 - 15u^4 + 6u^5``, at ``h0 = 0``; the hinge
   follows from the momentum constraint (eq. 3) and the torque from eq. (2), second line.
   :func:`random_designs` draws seeded design sets for sweeps. Eq. (8) comes from
   :func:`drake_tail.symbolic.holonomy.body_angle_zero_momentum` / :func:`~drake_tail.symbolic.holonomy.
   eq8_coefficients` (vectorized over designs), the quintic from
   :func:`drake_tail.model.trajectories.rest_to_rest_profile` (the Newton inner loop writes both out
   for speed; see the comments there).

4. **Formulas vs simulation**, :func:`formula_vs_simulation`: for one design, the r = 0 formulas
   against closed-loop Drake simulations (:func:`drake_tail.drake.simulation.simulate`, bang-bang and
   body-angle control) over a range of hinge offsets r; :func:`plot_formula_vs_simulation`.

5. **Sweeps**, :func:`design_sweep`: tails and wheels sampled or on a grid
   (:func:`sweep_designs`), screened (:func:`screen_table`), a subset verified by closed-loop
   simulation (:func:`verify_design_task`, a picklable task for
   :func:`drake_tail.analysis.studies.run_tasks` on a process pool or Dask), CSV tables and plots
   (:func:`plot_sweep`).

Sign convention (the one of :mod:`drake_tail.model.dynamics`): ``tau`` is the hinge motor's torque on
the appendage, positive in the +q (= +theta, nose-up) sense; the body receives ``-tau``. So a
nose-up maneuver (``dtheta > 0``) starts with a *negative* torque (eq. 12) and the hinge swings the
appendage the other way (``q`` decreases). Angles in rad, SI units throughout. Hinge angle ``q`` is
relative to the body, ``q = 0`` straight back, ``q = +pi/2`` straight down.
"""

import dataclasses
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from drake_tail.model.trajectories import rest_to_rest_profile
from drake_tail.symbolic import holonomy

__all__ = [
    "DesignError", "bang_bang_torque", "wheel_speed", "tail_mass", "tail_speed",
    "body_angle_change", "Design", "SizingResult", "size_appendage", "ScreeningResult",
    "screen_designs", "random_designs", "QUINTIC_TORQUE_FACTOR", "QUINTIC_SPEED_FACTOR",
    "formula_requirements", "formula_vs_simulation", "plot_formula_vs_simulation",
    "SWEEP_RANGES", "SWEEP_DEFAULTS", "sweep_designs", "screen_table", "verify_design_task",
    "select_for_verification", "SweepResult", "design_sweep", "plot_sweep",
]


class DesignError(ValueError):
    """A design formula has no physical solution, or a design input is out of range
    (the message says which quantity and why)."""


# =================================================================== helpers
def _positive(name, value, unit, *, zero_ok=False, inf_ok=False):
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
        raise DesignError(f"{name}{where} = {v:g}: accepted range {accepted}")
    return arr if arr.ndim else float(arr)


def _finite(name, value, unit="", *, nonzero=False):
    arr = np.asarray(value, dtype=float)
    bad = ~np.isfinite(arr)
    if nonzero:
        bad |= arr == 0
    if np.any(bad):
        where = "" if arr.ndim == 0 else f"[{np.flatnonzero(bad.ravel())[0]}]"
        v = float(arr.ravel()[np.flatnonzero(bad.ravel())[0]]) if arr.ndim else float(arr)
        need = "a finite nonzero number" if nonzero else "a finite number"
        raise DesignError(f"{name}{where} = {v:g}: must be {need} {unit}".rstrip())
    return arr if arr.ndim else float(arr)


def _effective_mass(m0, m1):
    """mu = m0 m1 / (m0 + m1) [kg] (ERRATA item 1)."""
    return m0 * m1 / (m0 + m1)


# =================================================================== 1. formulas, eqs. (12)-(15)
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

    Assumptions (ERRATA item 7): r = 0 (hinge at the body CoM), h0 = 0; independent of the
    appendage (wheel or tail) and of its mass, because at r = 0 the body sees only ``-tau``.
    """
    I0 = _positive("I0", I0, "kg m^2")
    duration = _positive("duration", duration, "s")
    dtheta = _finite("dtheta", dtheta, "rad")
    return -4.0 * I0 * dtheta / duration ** 2


def _hinge_speed(tau, duration, I0, M22):
    # qddot = tau (1/M22 + 1/I0) for t/2 from rest (decoupled r = 0 equations)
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
        The peak speed magnitude [rad/s] of the wheel relative to the body (the motor speed);
        the signed peak has the sign of ``tau``.

    Assumptions (ERRATA item 7): r = 0, h0 = 0, the wheel's CoM on its axis (l = 0).
    """
    tau = _finite("tau", tau, "N m")
    duration = _positive("duration", duration, "s")
    I0 = _positive("I0", I0, "kg m^2")
    I1 = _positive("I1", I1, "kg m^2")
    return _hinge_speed(tau, duration, I0, I1)


def _tail_mass_array(dtheta, dq, l, I0, m0):
    """Vectorized eq. (14); NaN where there is no positive finite solution."""
    dtheta, dq, l, I0, m0 = np.broadcast_arrays(*(np.asarray(x, float) for x in
                                                  (dtheta, dq, l, I0, m0)))
    den = (dtheta + dq) * l ** 2 * m0 + dtheta * I0
    with np.errstate(divide="ignore", invalid="ignore"):
        m1 = -dtheta * I0 * m0 / den
    ok = (dtheta != 0) & (dtheta * dq < 0) & (np.abs(dq) > np.abs(dtheta)) & (l > 0) \
        & np.isfinite(m1) & (m1 > 0)
    return np.where(ok, m1, np.nan)


def _min_tail_length(dtheta, q_sweep, I0, m0):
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

    Example (ERRATA item 8): ``tail_mass(radians(10), -pi, 0.5, 2.0, 40.0) = 0.476 kg``.
    """
    dtheta = _finite("dtheta", dtheta, "rad")
    dq = _finite("dq", dq, "rad")
    l = _positive("l", l, "m")
    I0 = _positive("I0", I0, "kg m^2")
    m0 = _positive("m0", m0, "kg")
    m1 = _tail_mass_array(dtheta, dq, l, I0, m0)
    if np.all(np.isfinite(m1)):
        return m1 if m1.ndim else float(m1)
    b = np.broadcast_arrays(*(np.asarray(x, float) for x in (dtheta, dq, l, I0, m0)))
    i = int(np.flatnonzero(~np.isfinite(m1.ravel()))[0])
    dt, dqq, ll, i0, mm0 = (float(x.ravel()[i]) for x in b)
    where = f" (element {i})" if m1.ndim else ""
    if dt == 0:
        why = "dtheta = 0: no rotation requested, eq. (14) gives m1 = 0 (no tail needed)"
    elif dt * dqq >= 0:
        why = (f"dq = {dqq:g} rad has the same sense as dtheta = {dt:g} rad (or is 0): at h0 = 0 "
               "the tail must swing opposite to the body")
    elif abs(dqq) <= abs(dt):
        why = (f"|dq| = {abs(dqq):g} rad <= |dtheta| = {abs(dt):g} rad: at r = 0 the tail must "
               "sweep more than the body turns (dq = -(1 + I0 / (mu l^2)) dtheta)")
    else:
        lmin = _min_tail_length(dt, dqq, i0, mm0)
        why = (f"tail too short: l = {ll:g} m <= {lmin:.4g} m = sqrt(|dtheta| I0 / ((|dq| - "
               f"|dtheta|) m0)); the effective mass mu = -I0 dtheta / ((dtheta + dq) l^2) = "
               f"{-i0 * dt / ((dt + dqq) * ll ** 2):.4g} kg would have to be >= m0 = {mm0:g} kg")
    raise DesignError(f"eq. (14) has no positive finite tail mass{where}: {why}")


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

    Assumptions (ERRATA item 7): r = 0, h0 = 0, I1 = 0.
    """
    tau = _finite("tau", tau, "N m")
    duration = _positive("duration", duration, "s")
    I0 = _positive("I0", I0, "kg m^2")
    m0 = _positive("m0", m0, "kg")
    m1 = _positive("m1", m1, "kg")
    l = _positive("l", l, "m")
    return _hinge_speed(tau, duration, I0, _effective_mass(m0, m1) * l ** 2)


# =================================================================== eq. (8), continuous form
def _eq8_params(m0, I0, m1, I1, r, l):
    """The attributes :func:`drake_tail.symbolic.holonomy.eq8_coefficients` reads (``mu, I0, I1, r, l``)
    for numpy arrays of designs (broadcast)."""
    m0, I0, m1, I1, r, l = (np.asarray(x, dtype=float) for x in (m0, I0, m1, I1, r, l))
    return SimpleNamespace(mu=_effective_mass(m0, m1), I0=I0, I1=I1, r=r, l=l)


def body_angle_change(q0, q, *, m0, I0, m1, I1, r, l):
    """theta - theta0 [rad] after the hinge moves from ``q0`` to ``q`` at h0 = 0, eq. (8).

    A thin wrapper of :func:`drake_tail.symbolic.holonomy.body_angle_zero_momentum` (the continuous form of
    eq. 8, valid for any geometry and any number of turns: the integral of
    ``dtheta/dq = -M12(q)/M11(q)`` along the path) for numpy arrays of designs given by their
    parameters; arrays broadcast.
    """
    return holonomy.body_angle_zero_momentum(_eq8_params(m0, I0, m1, I1, r, l), q, q0=q0)


# =================================================================== 2. sizing
@dataclass(frozen=True)
class Design:
    """One sized appendage (the r = 0 design formulas).

    Attributes:
        appendage: ``"tail"`` or ``"wheel"``.
        length: tail CoM distance ``l`` or wheel radius ``rho`` [m].
        m1: appendage mass [kg].
        I1: appendage inertia about its own CoM [kg m^2] (0 for the point-mass tail,
            ``m1 rho^2`` for the rim wheel).
        M22: inertia about the hinge, ``I1 + mu l^2`` [kg m^2].
        torque: bang-bang torque magnitude [N m] (eq. 12).
        speed: peak hinge speed [rad/s] (eq. 13 or 15).
        power: peak motor power ``torque * speed`` [W] (at t/2, where the speed peaks).
        sweep: hinge sweep magnitude |dq| [rad] over the maneuver,
            ``|dq| = (1 + I0/M22) |dtheta|``.
    """

    appendage: str
    length: float
    m1: float
    I1: float
    M22: float
    torque: float
    speed: float
    power: float
    sweep: float

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


TABLE_COLUMNS = ("length", "m1", "I1", "M22", "torque", "speed", "power", "sweep", "feasible",
                 "violates")


@dataclass
class SizingResult:
    """Result of :func:`size_appendage`.

    Attributes:
        appendage: ``"tail"`` or ``"wheel"``.
        request: the inputs (maneuver, geometry bounds, limits).
        torque_signed: the signed first-half bang-bang torque [N m] (eq. 12; the body gets
            minus it).
        torque_required: its magnitude [N m]; the same for every appendage at r = 0.
        candidates: the candidate table, a dict of equal-length numpy columns
            ``length, m1, I1, M22, torque, speed, power, sweep, feasible`` (bool) and
            ``violates`` (str: ``""`` or the failing constraints, e.g. ``"mass budget"``).
            Tail: one row per length in (0, max_length]; wheel: a radius x mass grid.
        best: the lightest feasible design (exact, not a grid point: the tail at ``max_length``
            from eq. 14; the wheel at ``max_length`` with the minimum inertia allowed by the speed
            limit), or None.
        feasible: whether any design meets every constraint.
        reasons: why the request is infeasible (one sentence per violated constraint), else empty.
        notes: remarks (assumptions, grid-limited answers, how to relax a binding limit).
    """

    appendage: str
    request: dict
    torque_signed: float
    torque_required: float
    candidates: dict
    best: "Design | None"
    feasible: bool
    reasons: tuple = ()
    notes: tuple = ()

    @property
    def feasible_designs(self) -> dict:
        """The rows of :attr:`candidates` that meet every constraint (same columns)."""
        mask = self.candidates["feasible"]
        return {k: v[mask] for k, v in self.candidates.items()}

    def summary(self) -> str:
        """A few human-readable lines: the verdict, the best design or the reasons."""
        req = self.request
        lines = [f"{self.appendage} sizing: dtheta = {math.degrees(req['dtheta']):.4g} deg in "
                 f"{req['duration']:g} s, I0 = {req['I0']:g} kg m^2, m0 = {req['m0']:g} kg "
                 f"(r = 0, h0 = 0); required torque {self.torque_required:.4g} N m (eq. 12)"]
        if self.feasible and self.best is not None:
            b = self.best
            name = "l" if self.appendage == "tail" else "rho"
            lines.append(f"  lightest: {name} = {b.length:.4g} m, m1 = {b.m1:.4g} kg, "
                         f"M22 = {b.M22:.4g} kg m^2, torque {b.torque:.4g} N m, speed "
                         f"{b.speed:.4g} rad/s, peak power {b.power:.4g} W, sweep "
                         f"{math.degrees(b.sweep):.4g} deg")
            n = int(np.count_nonzero(self.candidates["feasible"]))
            lines.append(f"  {n} of {len(self.candidates['m1'])} candidates feasible")
        elif self.feasible:
            lines.append("  feasible (see notes)")
        else:
            lines.append("  INFEASIBLE:")
            lines.extend(f"    - {r}" for r in self.reasons)
        lines.extend(f"  note: {n}" for n in self.notes)
        return "\n".join(lines)

    def table_rows(self, *, feasible_only=True, limit=None):
        """Rows ``[dict(column -> value), ...]`` of the (feasible) candidate table."""
        cols = self.feasible_designs if feasible_only else self.candidates
        n = len(cols["m1"])
        idx = range(n) if limit is None else range(min(n, limit))
        return [{k: (v[i].item() if hasattr(v[i], "item") else v[i]) for k, v in cols.items()}
                for i in idx]


def _constraint_checks(torque, speed, m1, torque_limit, speed_limit, mass_budget, solvable):
    """Per-row feasibility and the names of the violated constraints."""
    viol = []
    n = len(m1)
    for i in range(n):
        v = []
        if not solvable[i]:
            v.append("no solution (eq. 14)")
        else:
            if torque > torque_limit:
                v.append("torque limit")
            if speed[i] > speed_limit:
                v.append("speed limit")
            if m1[i] > mass_budget:
                v.append("mass budget")
        viol.append(", ".join(v))
    viol = np.array(viol, dtype=object)
    return viol == "", viol


def size_appendage(appendage, *, m0, I0, dtheta, duration, max_length, q_range=None,
                   torque_limit=math.inf, speed_limit=math.inf, mass_budget=math.inf,
                   n_candidates=50) -> SizingResult:
    """Size a tail or a reaction wheel for a rest-to-rest body rotation (paper IV, eqs. 12-15).

    Assumptions (ERRATA item 7): hinge at the body CoM (r = 0), h0 = 0, point-mass tail
    (I1 = 0) or rim wheel (I1 = m1 rho^2), bang-bang torque. With these the torque (eq. 12) is
    the same for every appendage; check a chosen design at r > 0 with :func:`screen_designs`.

    Tail: for lengths ``l`` in (0, max_length] (``n_candidates`` values) the mass follows from
    eq. (14) with ``dq = -q_range sign(dtheta)`` (the full allowed sweep, which gives the lightest
    tail), the speed from eq. (15). Because ``mu l^2 = I0 |dtheta| / (q_range - |dtheta|)`` is
    fixed by the sweep, the speed is ``2 q_range / t`` for every length and the mass falls with
    length: the lightest tail is at ``max_length``.

    Wheel: on a radius x mass grid (``n_candidates`` each, radius up to ``max_length``, mass up to
    ``mass_budget``) the speed follows from eq. (13) with ``I1 = m1 rho^2``. The lightest wheel has
    the smallest inertia the speed limit allows, ``I1 = 1 / (2 S / (|tau| t) - 1/I0)``, at the
    largest radius: ``m1 = I1 / max_length^2``.

    Args:
        appendage: ``"tail"`` or ``"wheel"``.
        m0: body mass [kg]. I0: body pitch inertia [kg m^2].
        dtheta: body rotation [rad], nonzero (> 0 nose-up). duration: maneuver time [s].
        max_length: the largest tail length l or wheel radius rho [m].
        q_range: tail only: the allowed hinge sweep magnitude [rad] (e.g. pi for a half turn).
        torque_limit: motor torque limit [N m] (default unlimited).
        speed_limit: motor (hinge) speed limit [rad/s] (default unlimited).
        mass_budget: largest appendage mass [kg] (default unlimited).
        n_candidates: grid size (tail: lengths; wheel: radii and masses), >= 2.

    Returns:
        :class:`SizingResult` with the candidate table, the lightest design and, when infeasible,
        one sentence per violated constraint naming the limit and the required value.
    """
    if appendage not in ("tail", "wheel"):
        raise DesignError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail' or "
                          "'wheel'")
    m0 = _positive("m0", m0, "kg")
    I0 = _positive("I0", I0, "kg m^2")
    dtheta = _finite("dtheta", dtheta, "rad", nonzero=True)
    duration = _positive("duration", duration, "s")
    max_length = _positive("max_length", max_length, "m")
    torque_limit = _positive("torque_limit", torque_limit, "N m", inf_ok=True)
    speed_limit = _positive("speed_limit", speed_limit, "rad/s", inf_ok=True)
    mass_budget = _positive("mass_budget", mass_budget, "kg", inf_ok=True)
    n_candidates = int(n_candidates)
    if n_candidates < 2:
        raise DesignError(f"n_candidates = {n_candidates}: accepted range >= 2")
    if appendage == "tail":
        if q_range is None:
            raise DesignError("q_range: a tail needs its allowed sweep magnitude [rad] "
                              "(e.g. pi for a half turn)")
        q_range = _positive("q_range", q_range, "rad")
    elif q_range is not None:
        raise DesignError("q_range: only for a tail (a wheel turns freely)")
    for name, value in (("m0", m0), ("I0", I0), ("dtheta", dtheta), ("duration", duration),
                        ("max_length", max_length)):
        if np.ndim(value):
            raise DesignError(f"{name}: size_appendage takes scalars (use screen_designs for "
                              "arrays)")

    request = dict(m0=m0, I0=I0, dtheta=dtheta, duration=duration, max_length=max_length,
                   q_range=q_range, torque_limit=torque_limit, speed_limit=speed_limit,
                   mass_budget=mass_budget, n_candidates=n_candidates)
    tau = float(bang_bang_torque(I0, dtheta, duration))
    torque = abs(tau)
    reasons, notes = [], ["r = 0, h0 = 0, bang-bang torque (ERRATA item 7); a hinge behind the "
                          "body CoM changes torque and speed: check with screen_designs"]
    if torque > torque_limit:
        reasons.append(f"torque limit {torque_limit:.4g} N m < required {torque:.4g} N m "
                       "(eq. 12): no appendage can meet it at r = 0 (the bang-bang torque "
                       "4 I0 |dtheta| / t^2 does not depend on the appendage)")
    if appendage == "tail":
        sized = _size_tail(m0, I0, dtheta, duration, max_length, q_range, torque, torque_limit,
                           speed_limit, mass_budget, n_candidates, reasons, notes)
    else:
        sized = _size_wheel(m0, I0, dtheta, duration, max_length, torque, torque_limit,
                            speed_limit, mass_budget, n_candidates, reasons, notes)
    candidates, best = sized
    feasible = not reasons
    if not feasible:
        best = None
    return SizingResult(appendage=appendage, request=request, torque_signed=tau,
                        torque_required=torque, candidates=candidates, best=best,
                        feasible=feasible, reasons=tuple(reasons), notes=tuple(notes))


def _size_tail(m0, I0, dtheta, duration, lmax, q_range, torque, torque_limit, speed_limit,
               mass_budget, n, reasons, notes):
    adt = abs(dtheta)
    dq = -q_range * math.copysign(1.0, dtheta)
    lengths = np.linspace(lmax / n, lmax, n)
    m1 = _tail_mass_array(dtheta, dq, lengths, I0, m0)
    solvable = np.isfinite(m1)
    mu = np.where(solvable, _effective_mass(m0, np.where(solvable, m1, 1.0)), np.nan)
    M22 = mu * lengths ** 2
    speed = np.where(solvable, _hinge_speed(torque, duration, I0, M22), np.nan)
    feasible, violates = _constraint_checks(torque, speed, m1, torque_limit, speed_limit,
                                            mass_budget, solvable)
    candidates = dict(length=lengths, m1=m1, I1=np.zeros(n), M22=M22, torque=np.full(n, torque),
                      speed=speed, power=torque * speed, sweep=np.full(n, q_range),
                      feasible=feasible, violates=violates)
    best = None
    if q_range <= adt:
        reasons.append(f"tail sweep: q_range = {q_range:.4g} rad <= |dtheta| = {adt:.4g} rad: at "
                       "r = 0 the tail must sweep more than the body turns, so eq. (14) has no "
                       "positive mass for any length")
        return candidates, best
    lmin = _min_tail_length(dtheta, q_range, I0, m0)
    if lmax <= lmin:
        reasons.append(f"tail sweep: max_length = {lmax:.4g} m is too short: eq. (14) needs "
                       f"l > {lmin:.4g} m (the effective mass would reach m0 = {m0:g} kg)")
        return candidates, best
    m1_best = float(tail_mass(dtheta, dq, lmax, I0, m0))
    M22_best = _effective_mass(m0, m1_best) * lmax ** 2
    speed_best = float(_hinge_speed(torque, duration, I0, M22_best))   # = 2 q_range / t
    if m1_best > mass_budget:
        reasons.append(f"tail sweep: m1 needed = {m1_best:.4g} kg at l = max_length = {lmax:.4g} m "
                       f"for a sweep of {math.degrees(q_range):.4g} deg (eq. 14) > mass budget "
                       f"{mass_budget:.4g} kg")
    elif math.isfinite(mass_budget):
        mu_b = _effective_mass(m0, mass_budget)
        l_budget = math.sqrt(I0 * adt / (mu_b * (q_range - adt)))
        notes.append(f"mass budget allows lengths l >= {l_budget:.4g} m")
    if speed_best > speed_limit:
        msg = (f"speed limit {speed_limit:.4g} rad/s < required {speed_best:.4g} rad/s (eq. 15, "
               f"= 2 q_range / t for a sweep of {math.degrees(q_range):.4g} deg in {duration:g} s)")
        q_slow = speed_limit * duration / 2.0
        if q_slow > adt and lmax > _min_tail_length(dtheta, q_slow, I0, m0):
            m1_slow = float(tail_mass(dtheta, -q_slow * math.copysign(1.0, dtheta), lmax, I0, m0))
            msg += (f"; a smaller sweep of {math.degrees(q_slow):.4g} deg would meet it with "
                    f"m1 = {m1_slow:.4g} kg at l = {lmax:.4g} m")
        else:
            msg += f"; no tail sweep > |dtheta| meets it (needs speed > {2 * adt / duration:.4g} " \
                   "rad/s)"
        reasons.append(msg)
    best = Design(appendage="tail", length=float(lmax), m1=m1_best, I1=0.0, M22=M22_best,
                  torque=torque, speed=speed_best, power=torque * speed_best, sweep=float(q_range))
    return candidates, best


def _size_wheel(m0, I0, dtheta, duration, rmax, torque, torque_limit, speed_limit, mass_budget,
                n, reasons, notes):
    adt = abs(dtheta)
    body_rate = 2.0 * adt / duration            # |tau| t / (2 I0): peak body rate
    I1_min = None
    m1_min = None
    if math.isfinite(speed_limit):
        if speed_limit <= body_rate:
            reasons.append(f"speed limit {speed_limit:.4g} rad/s <= {body_rate:.4g} rad/s = "
                           "2 |dtheta| / t (eq. 13 as I1 -> inf: the wheel turns at least as fast "
                           "as the body): no wheel can meet it")
        else:
            I1_min = 1.0 / (2.0 * speed_limit / (torque * duration) - 1.0 / I0)
            m1_min = I1_min / rmax ** 2
            if m1_min > mass_budget:
                reasons.append(f"speed limit / mass budget: the speed limit {speed_limit:.4g} "
                               f"rad/s needs I1 >= {I1_min:.4g} kg m^2 (eq. 13), i.e. m1 needed "
                               f"= {m1_min:.4g} kg at rho = max_length = {rmax:.4g} m > mass "
                               f"budget {mass_budget:.4g} kg")
    # candidate grid: radii x masses
    if math.isfinite(mass_budget):
        m_top = mass_budget
    elif m1_min is not None:
        m_top = 2.0 * m1_min
    else:
        m_top = None
    if m_top is None:
        if not reasons:
            raise DesignError("wheel sizing needs a finite speed_limit or mass_budget: without a "
                              "speed limit any wheel mass > 0 works (eq. 13 speed -> inf as "
                              "m1 -> 0)")
        m_top = 1.0  # the request is already infeasible; a nominal grid for the table
        notes.append("mass grid up to a nominal 1 kg (no mass budget given)")
    radii = np.linspace(rmax / n, rmax, n)
    masses = np.linspace(m_top / n, m_top, n)
    R, Mg = (x.ravel() for x in np.meshgrid(radii, masses, indexing="ij"))
    I1 = Mg * R ** 2
    speed = _hinge_speed(torque, duration, I0, I1)
    feasible, violates = _constraint_checks(torque, speed, Mg, torque_limit, speed_limit,
                                            mass_budget, np.ones(R.size, bool))
    sweep = (1.0 + I0 / I1) * adt
    candidates = dict(length=R, m1=Mg, I1=I1, M22=I1, torque=np.full(R.size, torque),
                      speed=speed, power=torque * speed, sweep=sweep, feasible=feasible,
                      violates=violates)
    best = None
    if reasons:
        return candidates, best
    if m1_min is not None:
        I1b, m1b = I1_min, m1_min
    else:
        i = int(np.flatnonzero(feasible)[np.argmin(Mg[feasible])])   # smallest grid mass, rmax
        I1b, m1b = float(I1[i]), float(Mg[i])
        notes.append("no speed limit: the wheel mass is unbounded below (speed -> inf as "
                     "m1 -> 0); the lightest grid candidate is reported")
    speed_b = float(_hinge_speed(torque, duration, I0, I1b))
    best = Design(appendage="wheel", length=float(rmax), m1=float(m1b), I1=float(I1b),
                  M22=float(I1b), torque=torque, speed=speed_b, power=torque * speed_b,
                  sweep=float((1.0 + I0 / I1b) * adt))
    return candidates, best


# =================================================================== 3. vectorized screening
@dataclass
class ScreeningResult:
    """Per-design results of :func:`screen_designs` (numpy arrays of the broadcast input shape).

    Attributes:
        peak_torque: max |tau| [N m] over the maneuver.
        peak_speed: max |qdot| [rad/s] (hinge speed relative to the body = motor speed).
        peak_power: max |tau qdot| [W] (motor mechanical power).
        sweep: q(T) - q(0) [rad] (signed).
        singular: True where the path needs M12(q) = 0 (ERRATA item 4): the requested rotation is
            beyond the extremum of theta(q) of eq. (8), which ideal tracking cannot pass (qdot ->
            inf); the other fields are NaN there.
        reach: the largest rotation |theta - theta0| [rad] reachable in the direction of
            ``dtheta`` before M12 = 0 (inf for designs without that singularity).
        constraint_residual: |theta(q) - theta0 - dtheta s(t/T)| [rad] of eq. (8) at the end and
            at the samples around the peaks: a check of the Newton solves.
        peak_resolution: max over the three peaks of the last relative parabola correction
            (grid parabola, or the last zoom round for refined peaks): an indicator of the peak
            sampling error, which is much smaller than this number.
        m12_min: min over the path of M12(q) / M22 (1 - r l mu / M22 at worst); small values mean
            the design passes close to the M12 = 0 singularity (large, sharp qdot and tau peaks).
        resolved: False where M12 changes by more than ``resolve_tol`` between samples even on
            the finest grid (peaks may then be underestimated), and for singular designs.
        grid: number of grid intervals used per design (``n_steps`` or a refinement).
    """

    peak_torque: np.ndarray
    peak_speed: np.ndarray
    peak_power: np.ndarray
    sweep: np.ndarray
    singular: np.ndarray
    reach: np.ndarray
    constraint_residual: np.ndarray
    peak_resolution: np.ndarray
    m12_min: np.ndarray
    resolved: np.ndarray
    grid: np.ndarray

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


def _reach(mu, I0, I1, r, l, q0, m12_0, dtheta):
    """The rotation reachable before M12 = 0 in the direction of dtheta (inf if M12 never
    vanishes), the hinge angle where that happens (nan if never) and the direction of the
    hinge motion sigma = sign(dq) (dq/dtheta = -M11/M12, M11 > 0)."""
    M22 = I1 + mu * l ** 2
    f = mu * r * l
    sigma = -np.sign(m12_0) * np.sign(dtheta)
    sigma = np.where(sigma == 0, 1.0, sigma)
    reach = np.full(mu.shape, np.inf)
    q_hit = np.full(mu.shape, np.nan)
    has = M22 <= f
    if not np.any(has):
        return reach, q_hit, sigma
    with np.errstate(divide="ignore", invalid="ignore"):
        qs = np.arccos(np.clip(-M22 / np.where(has, f, 1.0), -1.0, 1.0))  # in [pi/2, pi]
    two_pi = 2.0 * np.pi
    hits = []
    for base in (qs, -qs):
        up = base + two_pi * np.ceil((q0 - base) / two_pi)         # first >= q0
        down = base - two_pi * np.ceil((base - q0) / two_pi)       # last <= q0
        hits.append(np.where(sigma > 0, up, down))
    q_hit = np.where(sigma > 0, np.minimum(*hits), np.maximum(*hits))
    dth = holonomy.body_angle_zero_momentum(SimpleNamespace(mu=mu, I0=I0, I1=I1, r=r, l=l),
                                            q_hit, q0=q0)
    return np.where(has, np.abs(dth), np.inf), np.where(has, q_hit, np.nan), sigma


def _cos_sin(q):
    """cos q, sin q through t = tan(q/2) (numpy's tan is SIMD-vectorized, several times faster
    than cos + sin; accurate to a few ulp, also near q = pi)."""
    t = np.tan(0.5 * q)
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    return (1.0 - t2) * inv, 2.0 * t * inv


class _Maneuver:
    """The ideal-tracking maneuver of a set of (non-singular, moving) designs, 1-D arrays.

    Path parameter: ``p = (u + x) / 2`` in [0, 1] with ``u = t/T`` and the normalized hinge
    travel ``x = (q - q0) / (qT - q0)``; both grow monotonically along the path, so a grid uniform
    in p is dense in time where the hinge moves slowly and dense in q where it moves fast (the
    sharp torque and speed peaks of designs whose M12 gets small)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def subset(self, idx):
        return _Maneuver(**{k: v[idx] for k, v in self.__dict__.items()})

    def theta(self, q, c, s):
        """theta(q) - theta0 of eq. (8), c = cos q, s = sin q: the continuous form of
        :func:`drake_tail.symbolic.holonomy.body_angle_zero_momentum`,
        ``-(1 + A/C)(q - q0)/2 + (A/C)(G(q) - G(q0))``, ``G = atan((C - B) s / ((C + B) +
        (C - B) c))`` (the denominator is > 0), with (A, B, C) from
        :func:`~drake_tail.symbolic.holonomy.eq8_coefficients`.

        Evaluated here rather than by calling ``body_angle_zero_momentum`` because this is the
        inner loop of the screening (two Newton steps per grid point): reusing the cos/sin of the
        caller (from tan(q/2)), G(q0) and the coefficients, ``benchmarks/bench_screening.py`` takes
        1.1-1.5 s for 10,000 designs; with the call it took 4.1 s (measured on the 2-core
        development machine), over the 2 s target. The tests check the screening's end point
        against ``body_angle_zero_momentum`` (tests/test_design_studies.py)."""
        g = np.arctan(self.cmb * s / (self.cpb + self.cmb * c))
        return self.lin * (q - self.q0) + self.AC * (g - self.g0)

    def slope(self, c):
        """dtheta/dq = -M12(q)/M11(q) along the h0 = 0 constraint."""
        return -(self.e + self.f * c) / (self.a + self.b * c)

    def newton(self, p, x):
        """One Newton step on G(x) = theta(q)/dtheta - s(u) = 0, u = 2p - x, q = q0 + x dq.

        G increases with x (dG/dx = theta'(q) dq / dtheta + s'(u) > 0 away from singular
        designs). Returns the new x, the step, and cos/sin at the old q."""
        q = self.q0 + x * self.dq
        c, s = _cos_sin(q)
        u = 2.0 * p - x
        # s(u), s'(u) of trajectories.rest_to_rest_profile written out: calling it here (it also
        # computes s'' and clips u) made bench_screening.py ~10 % slower (10,000 designs, best of
        # 7, three runs each: 1.17-1.19 s vs 1.03-1.12 s); elsewhere the screening calls it.
        u2 = u * u
        v = 1.0 - u
        su = u2 * u * (10.0 + u * (6.0 * u - 15.0))
        dsu = 30.0 * u2 * v * v
        G = self.theta(q, c, s) * self.inv_dth - su
        dG = self.slope(c) * self.dq * self.inv_dth + dsu
        step = G / dG
        return x - step, step, c, s

    def point(self, p, x, c, s, step):
        """(u, q, cos q, sin q) after the last Newton step (cos/sin rotated by the tiny step)."""
        dq = -step * self.dq
        return 2.0 * p - x, self.q0 + x * self.dq, c - s * dq, s + c * dq

    def signals(self, u, c, s, out=None):
        """|tau|, |qdot|, |tau qdot| at u = t/T for cos q = c, sin q = s, stacked on axis 0;
        also returns M12(q)."""
        _, ds, dds = rest_to_rest_profile(u)
        thd = ds * self.dth / self.T
        thdd = dds * self.dth / self.T ** 2
        m11 = self.a + self.b * c
        m12 = self.e + self.f * c
        ratio = m11 / m12
        qd = -ratio * thd
        # d(M11/M12)/dq with M11' = -b sin q and M12' = -f sin q
        dratio = s * (m11 * self.f - self.b * m12) / (m12 * m12)
        qdd = -ratio * thdd - dratio * qd * thd
        tau = m12 * thdd + self.M22 * qdd + self.f * s * thd * thd    # eq. (2), second line
        if out is None:
            out = np.empty((3,) + np.shape(tau))
        np.abs(tau, out=out[0])
        np.abs(qd, out=out[1])
        np.multiply(out[0], out[1], out=out[2])
        return out, m12

    def solve(self, p, pa, pb, xa, xb, iterations=30, tol=1e-12):
        """x at path parameter p, knowing x(pa) = xa and x(pb) = xb (G(xa) <= 0 <= G(xb)):
        Newton steps from the linear interpolation, bisection whenever a step leaves the
        bracket."""
        xa, xb = np.broadcast_arrays(xa, xb)
        x = xa + (xb - xa) * np.clip((p - pa) / (pb - pa), 0.0, 1.0)
        for _ in range(iterations):
            xn, step, _, _ = self.newton(p, x)
            G_pos = step > 0                        # G(x) > 0 (dG > 0)
            xb = np.where(G_pos, x, xb)
            xa = np.where(G_pos, xa, x)
            inside = (xn >= xa) & (xn <= xb)
            done = np.abs(step) <= tol              # converged (to round-off of G)
            x = np.where(inside, xn, np.where(done, x, 0.5 * (xa + xb)))
            if np.all(done):
                break
        return x


def _solve_final_angle(model, q_hit, sigma, rho_min):
    """qT with theta(qT) = dtheta (eq. 8), bracketed between q0 and the first M12 = 0 angle or
    q0 + sigma |dtheta| / min(M12/M11); Newton with bisection safeguard."""
    span = np.where(np.isfinite(q_hit), np.abs(q_hit - model.q0),
                    np.abs(model.dth) / np.where(rho_min > 0, rho_min, np.inf))
    span = np.where(np.isfinite(span), span, 0.0)
    lo, hi = np.zeros_like(span), span              # distance travelled from q0 along sigma
    d = np.minimum(np.abs(model.dth) * (model.a + model.b * np.cos(model.q0))
                   / np.abs(model.e + model.f * np.cos(model.q0)), span)
    adth = np.abs(model.dth)
    for _ in range(200):
        q = model.q0 + sigma * d
        c, s = _cos_sin(q)
        F = np.abs(model.theta(q, c, s)) - adth     # increasing in d on [0, span]
        dF = np.abs(model.slope(c))
        lo = np.where(F < 0, d, lo)
        hi = np.where(F < 0, hi, d)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = F / dF
        dn = d - step
        inside = (dn >= lo) & (dn <= hi)
        done = np.abs(step) <= 1e-14 * (1.0 + d)
        d = np.where(inside, dn, np.where(done, d, 0.5 * (lo + hi)))
        if np.all(done):
            break
    return model.q0 + sigma * d


def _parabola_peak(ym, y0, yp):
    """Vertex value of the parabola through three equally spaced samples around a maximum y0."""
    den = ym - 2.0 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = -(yp - ym) ** 2 / (8.0 * den)
    ok = (den < 0) & np.isfinite(corr)
    return np.where(ok, y0 + np.where(ok, corr, 0.0), y0)


def _zoom_peaks(model, sig, pa, pb, xa, xb, ya, yc, yb, points=7, max_rounds=20, rtol=1e-11):
    """Refine bracketed peaks in the path parameter p: evaluate ``points`` (odd) equally spaced
    interior samples, keep the best one and its neighbours, repeat (each round shrinks the bracket
    by (points + 1)/2). Returns the refined peaks and their last relative parabola correction."""
    frac = np.linspace(0.0, 1.0, points + 2)[:, None]
    cols = np.arange(pa.size)
    best = _parabola_peak(ya, yc, yb)
    for _ in range(max_rounds):
        pp = pa + (pb - pa) * frac                                  # (points + 2, m)
        xx = np.empty_like(pp)
        xx[0], xx[-1] = xa, xb
        xx[1:-1] = model.solve(pp[1:-1], pa, pb, xa, xb)
        yy = np.empty_like(pp)
        yy[0], yy[-1] = ya, yb
        q = model.q0 + xx[1:-1] * model.dq
        inner, _ = model.signals(2.0 * pp[1:-1] - xx[1:-1], *_cos_sin(q))
        yy[1:-1] = np.take_along_axis(inner, sig[None, None, :], axis=0)[0]
        j = np.clip(np.argmax(yy, axis=0), 1, points)
        pa, pb = pp[j - 1, cols], pp[j + 1, cols]
        xa, xb = xx[j - 1, cols], xx[j + 1, cols]
        ya, yc, yb = yy[j - 1, cols], yy[j, cols], yy[j + 1, cols]
        new = _parabola_peak(ya, yc, yb)
        converged = np.abs(new - best) <= rtol * np.abs(new)
        best = new
        if np.all(converged):
            break
    return best, np.abs(best - yc) / np.where(best > 0, best, 1.0)


def screen_designs(*, m0, I0, m1, I1, r, l, dtheta, duration, q0=np.pi / 2, n_steps=500,
                   rho=None, refine_tol=1e-7, resolve_tol=0.05, max_refine=32,
                   chunk=8192) -> ScreeningResult:
    """Screen many designs on the ideal-tracking quintic maneuver (numpy, vectorized over designs).

    The maneuver (h0 = 0, any hinge offset r): the body follows
    ``theta(t) = theta0 + dtheta s(t/T)``, ``s(u) = 10u^3 - 15u^4 + 6u^5`` (rest to rest). The
    momentum constraint (eq. 3, h0 = 0) is holonomic, so q(t) follows from the closed form
    eq. (8), ``theta(q) - theta0 = dtheta s(t/T)``, solved by Newton's method (no time
    integration, no accumulated error). Then, analytically,

        qdot  = -(M11/M12) thetadot,
        qddot = -(M11/M12) thetaddot - d(M11/M12)/dq qdot thetadot,
        tau   = M12 thetaddot + M22 qddot + mu r l sin q thetadot^2       (eq. 2, second line).

    Sampling: ``n_steps + 1`` points uniform in the path parameter ``p = (t/T + x) / 2``, where
    ``x = (q - q0)/(qT - q0)`` is the normalized hinge travel: a time grid that is also dense where
    the hinge moves fast (the sharp peaks of tails whose M12 gets small). Every local maximum of
    the samples of |tau|, |qdot|, |tau qdot| is rated by the parabola through it and its
    neighbours and the best rating wins (the right lobe when a signal has several); peaks whose
    parabola correction exceeds ``refine_tol`` are zoomed into until they converge. Designs whose
    M12 changes by more than ``resolve_tol`` (relative) between samples are re-sampled on a finer
    grid (up to ``max_refine`` times more points); ``resolved`` is False where that is not enough.

    Args:
        m0, I0, m1, I1, r, l: design arrays (numpy broadcasting; SI; the conventions of
            :class:`~drake_tail.model.params.TemplateParams`: wheel l = 0 and I1 = m1 rho^2).
        dtheta: body rotation [rad] (broadcast). duration: maneuver time T [s] (broadcast).
        q0: initial hinge angle [rad] (default pi/2, tail straight down; broadcast).
        n_steps: grid intervals (>= 50).
        rho: ignored (accepted so a :func:`random_designs` dict can be passed with ``**``).
        refine_tol: relative parabola correction above which a peak is zoom-refined (the error
            of an unrefined peak is about 100 refine_tol^2 or less).
        resolve_tol: largest relative change of M12 between samples of a resolved design.
        max_refine: largest grid refinement factor for unresolved designs.
        chunk: designs processed at once (memory ~ 8 (n_steps + 1) chunk bytes).

    Returns:
        :class:`ScreeningResult`, arrays in the broadcast shape of the inputs.
    """
    del rho
    n_steps = int(n_steps)
    if n_steps < 50:
        raise DesignError(f"n_steps = {n_steps}: accepted range >= 50")
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in
                                   (m0, I0, m1, I1, r, l, dtheta, duration, q0)))
    shape = arrays[0].shape
    m0, I0, m1, I1, r, l, dtheta, T, q0 = (np.array(x.ravel()) for x in arrays)
    _positive("m0", m0, "kg")
    _positive("I0", I0, "kg m^2")
    _positive("m1", m1, "kg")
    _positive("I1", I1, "kg m^2", zero_ok=True)
    _positive("r", r, "m", zero_ok=True)
    _positive("l", l, "m", zero_ok=True)
    _positive("duration", T, "s")
    _finite("dtheta", dtheta, "rad")
    _finite("q0", q0, "rad")
    mu = _effective_mass(m0, m1)
    M22 = I1 + mu * l ** 2
    if np.any(M22 <= 0):
        i = int(np.flatnonzero(M22 <= 0)[0])
        raise DesignError(f"I1 + mu l^2 [{i}] = 0: the appendage has no inertia about its hinge; "
                          "accepted: I1 > 0 or l > 0")
    n = m0.size
    a, b = I0 + I1 + mu * (l ** 2 + r ** 2), 2.0 * mu * r * l    # M11 = a + b cos q
    e, f = M22, mu * r * l                                       # M12 = e + f cos q
    m12_0 = e + f * np.cos(q0)
    reach, q_hit, sigma = _reach(mu, I0, I1, r, l, q0, m12_0, dtheta)
    singular = (m12_0 == 0) | (np.abs(dtheta) >= reach)
    rho_min = np.minimum((e + f) / (a + b), (e - f) / (a - b))  # min over q of M12/M11
    A, B, C = holonomy.eq8_coefficients(SimpleNamespace(mu=mu, I0=I0, I1=I1, r=r, l=l))
    cmb = 2.0 * b * B / (C + B)                   # C - B without cancellation (C^2 - B^2 = 2bB)
    cpb = C + B
    full = _Maneuver(a=a, b=b, e=e, f=f, M22=M22, AC=A / C, lin=-0.5 * (1.0 + A / C), cmb=cmb,
                     cpb=cpb, g0=np.arctan(cmb * np.sin(q0) / (cpb + cmb * np.cos(q0))), q0=q0,
                     dth=dtheta, T=T)

    names = ("peak_torque", "peak_speed", "peak_power", "sweep", "constraint_residual",
             "peak_resolution", "m12_min")
    out = {name: np.full(n, np.nan) for name in names}
    out["resolved"] = np.zeros(n, dtype=bool)
    out["grid"] = np.zeros(n, dtype=np.int64)
    rest = ~singular & (dtheta == 0)                 # nothing moves
    for name in names[:-1]:
        out[name][rest] = 0.0
    out["m12_min"][rest] = m12_0[rest] / M22[rest]
    out["resolved"][rest] = True
    out["grid"][rest] = n_steps
    active = np.flatnonzero(~singular & (dtheta != 0))
    chunk = max(1, int(chunk))

    def store(idx, part, steps):
        jump = part.pop("m12_jump")
        for key, v in part.items():
            out[key][idx] = v
        out["grid"][idx] = steps
        out["resolved"][idx] = jump <= resolve_tol
        return jump

    with np.errstate(all="ignore"):
        for j0 in range(0, active.size, chunk):
            idx = active[j0:j0 + chunk]
            model = full.subset(idx)
            qT = _solve_final_angle(model, q_hit[idx], sigma[idx], rho_min[idx])
            model.dq = qT - model.q0
            model.inv_dth = 1.0 / model.dth
            part, x_hist = _screen_chunk(model, n_steps, refine_tol)
            jump = store(idx, part, n_steps)
            bad = np.flatnonzero(jump > resolve_tol)
            if bad.size and max_refine >= 2:
                # re-sample the unresolved designs on finer grids, bracketed by the coarse one
                need = np.ceil(jump[bad] / resolve_tol)
                factor = np.minimum(2 ** np.ceil(np.log2(need)), max_refine).astype(int)
                for F in np.unique(factor):
                    sel = bad[factor == F]
                    per = max(1, 2_000_000 // (n_steps * F + 1))
                    for s0 in range(0, sel.size, per):
                        s = sel[s0:s0 + per]
                        part = _resample(model.subset(s), x_hist[:, s], int(F), refine_tol)
                        store(idx[s], part, n_steps * int(F))
    for name in names:
        out[name][singular] = np.nan
    out["singular"] = singular
    out["reach"] = reach
    return ScreeningResult(**{key: v.reshape(shape) for key, v in out.items()})


def _screen_chunk(model, n_steps, refine_tol):
    """Sample one chunk of designs on the p grid, streaming (memory O(designs) apart from the
    stored x), with the peaks tracked on the fly; then refine them."""
    n = model.q0.size
    p_grid = np.linspace(0.0, 1.0, n_steps + 1)
    x_hist = np.empty((n_steps + 1, n))
    x_hist[0] = 0.0
    x_prev = np.zeros(n)
    x = np.zeros(n)
    m12_prev = model.e + model.f * np.cos(model.q0)
    m12_min = m12_prev.copy()
    jump = np.zeros(n)
    y = np.zeros((3, n))                     # signals at the current sample (0 at rest)
    y_prev = np.zeros((3, n))
    y_new = np.empty((3, n))
    best = np.zeros((3, n))                  # best parabola rating of a local maximum
    best2 = np.zeros((3, n))                 # the second best (another lobe)
    best_i = np.zeros((3, n), dtype=np.int64)
    best2_i = np.zeros((3, n), dtype=np.int64)
    for j in range(1, n_steps + 1):
        p = p_grid[j]
        hi = min(1.0, 2.0 * p)
        lo = np.maximum(x, 2.0 * p - 1.0)    # x grows along the path
        xg = np.minimum(np.maximum(2.0 * x - x_prev, lo), hi)    # extrapolated guess
        x_prev = x
        x1, _, _, _ = model.newton(p, xg)
        x1 = np.minimum(np.maximum(x1, lo), hi)
        x, step, c, s = model.newton(p, x1)
        x = np.minimum(np.maximum(x, lo), hi)
        u, q, c, s = model.point(p, x, c, s, step)
        x_hist[j] = x
        _, m12 = model.signals(u, c, s, out=y_new)
        np.minimum(m12_min, m12, out=m12_min)
        np.maximum(jump, np.abs(m12 - m12_prev) / np.minimum(np.abs(m12), np.abs(m12_prev)),
                   out=jump)
        m12_prev = m12
        # sample j - 1 is a local maximum: rate it by its parabola
        den = y_prev - 2.0 * y + y_new
        rating = y - (y_new - y_prev) ** 2 / (8.0 * den)
        is_max = (y >= y_prev) & (y > y_new)
        better = is_max & (rating > best)
        second = is_max & ~better & (rating > best2)
        np.copyto(best2, best, where=better)
        np.copyto(best2_i, best_i, where=better)
        np.copyto(best2, rating, where=second)
        np.copyto(best2_i, j - 1, where=second)
        np.copyto(best, rating, where=better)
        np.copyto(best_i, j - 1, where=better)
        y_prev, y, y_new = y, y_new, y_prev
    peaks, resolution, residual = _finish_peaks(model, p_grid, x_hist, best, best_i, refine_tol)
    # a second lobe rated within LOBE_TOL of the best: refine it too and keep the higher
    tie = (best2 >= best * (1.0 - LOBE_TOL)) & (best2 > 0)
    if np.any(tie):
        cand = np.where(tie, best2, 0.0)
        pk2, res2, _ = _finish_peaks(model, p_grid, x_hist, cand, np.where(tie, best2_i, best_i),
                                     refine_tol)
        take = tie & (pk2 > peaks)
        peaks, resolution = np.where(take, pk2, peaks), np.where(take, res2, resolution)
    return _part(model, peaks, resolution, residual, m12_min, jump), x_hist


LOBE_TOL = 1e-2     # relative rating gap below which the second lobe of a signal is refined too


def _part(model, peaks, resolution, residual, m12_min, jump):
    return dict(peak_torque=peaks[0], peak_speed=peaks[1], peak_power=peaks[2],
                sweep=model.dq.copy(), constraint_residual=residual,
                peak_resolution=resolution.max(axis=0), m12_min=m12_min / model.M22,
                m12_jump=jump)


def _resample(model, x_coarse, factor, refine_tol, lobes=3):
    """Sample designs on a grid ``factor`` times finer than ``x_coarse`` (all points at once,
    each bracketed by its coarse neighbours), then refine the ``lobes`` best-rated local maxima
    of each signal and keep the highest."""
    n_coarse = x_coarse.shape[0] - 1
    n_fine = n_coarse * factor
    p_grid = np.linspace(0.0, 1.0, n_fine + 1)
    jc = np.minimum(np.arange(n_fine + 1) // factor, n_coarse - 1)
    pa, pb = (jc / n_coarse)[:, None], ((jc + 1) / n_coarse)[:, None]
    x = model.solve(p_grid[:, None], pa, pb, x_coarse[jc], x_coarse[jc + 1])
    x[0], x[-1] = 0.0, 1.0
    u = 2.0 * p_grid[:, None] - x
    y, m12 = model.signals(u, *_cos_sin(model.q0 + x * model.dq))
    jump = np.max(np.abs(np.diff(m12, axis=0)) / np.minimum(np.abs(m12[1:]), np.abs(m12[:-1])),
                  axis=0)
    ym, y0, yp = y[:, :-2], y[:, 1:-1], y[:, 2:]
    rating = np.where((y0 >= ym) & (y0 > yp),
                      y0 - (yp - ym) ** 2 / (8.0 * (ym - 2.0 * y0 + yp)), -np.inf)
    # refine the `lobes` best-rated local maxima of each signal and keep the highest
    lobes = min(lobes, rating.shape[1])
    top = np.argpartition(-rating, lobes - 1, axis=1)[:, :lobes]           # (3, lobes, m)
    peaks = resolution = None
    for kk in range(lobes):
        best_i = top[:, kk] + 1
        best = np.take_along_axis(rating, top[:, kk][:, None], axis=1)[:, 0]
        best = np.where(np.isfinite(best), best, 0.0)
        pk, res, residual = _finish_peaks(model, p_grid, x, best, best_i, refine_tol)
        if peaks is None:
            peaks, resolution = pk, res
        else:
            take = pk > peaks
            peaks, resolution = np.where(take, pk, peaks), np.where(take, res, resolution)
    return _part(model, peaks, resolution, residual, m12.min(axis=0), jump)


def _finish_peaks(model, p_grid, x_hist, best, best_i, refine_tol):
    """Parabola through the samples around each chosen peak (recomputed from the stored x) and
    zoom refinement where its correction exceeds ``refine_tol``; residual of eq. (8)."""
    n_steps = p_grid.size - 1
    n = model.q0.size
    q_end = model.q0 + x_hist[-1] * model.dq
    residual = np.abs(model.theta(q_end, *_cos_sin(q_end)) - model.dth)
    cols = np.broadcast_to(np.arange(n), (3, n))
    i = np.clip(best_i, 1, n_steps - 1)
    sig = np.broadcast_to(np.arange(3)[:, None], (3, n))
    samples = []
    for off in (-1, 0, 1):
        xs = x_hist[i + off, cols]
        us = 2.0 * p_grid[i + off] - xs
        qs = model.q0 + xs * model.dq
        cs, ss = _cos_sin(qs)
        ys, _ = model.signals(us, cs, ss)
        samples.append(np.take_along_axis(ys, sig[None], axis=0)[0])
        miss = np.abs(model.theta(qs, cs, ss)
                      - model.dth * rest_to_rest_profile(us)[0]).max(axis=0)
        np.maximum(residual, miss, out=residual)
    ym, y0, yp = samples
    peaks = np.where(best > 0, _parabola_peak(ym, y0, yp), 0.0)
    resolution = np.abs(peaks - y0) / np.where(peaks > 0, peaks, 1.0)
    need = (best > 0) & (resolution > refine_tol)
    if np.any(need):
        sg, ds = np.nonzero(need)
        ii = i[sg, ds]
        ref, res = _zoom_peaks(model.subset(ds), sg, p_grid[ii - 1], p_grid[ii + 1],
                               x_hist[ii - 1, ds], x_hist[ii + 1, ds], ym[sg, ds], y0[sg, ds],
                               yp[sg, ds])
        peaks[sg, ds] = ref
        resolution[sg, ds] = res
    return peaks, resolution, residual


def random_designs(n, seed=0, appendage="tail") -> dict:
    """``n`` seeded random designs for sweeps: a dict of arrays ``m0, I0, m1, I1, r, l, rho``.

    Distributions (uniform; numpy ``default_rng(seed)``):

    * body: ``m0`` in [10, 80] kg, radius of gyration ``k`` in [0.15, 0.30] m, ``I0 = m0 k^2``
      (the paper's body, 40 kg and 2 kg m^2, has k = 0.224 m);
    * hinge offset ``r`` in [0, 0.6] m;
    * ``"tail"``: ``m1 = m0 x`` [0.005, 0.08], ``l`` in [0.1, 1.0] m,
      ``I1 = m1 l^2 x`` [0, 1/3] (point mass ... uniform rod of length 2 l), ``rho = 0``;
      tails with ``l < r`` (roughly) can hit the M12 = 0 singularity;
    * ``"wheel"``: ``m1 = m0 x`` [0.01, 0.1], ``rho`` in [0.05, 0.4] m, ``I1 = m1 rho^2`` (rim),
      ``l = 0``;
    * ``"mixed"``: the first ``n // 2`` tails, the rest wheels (each drawn as above).

    Pass the dict to :func:`screen_designs` with ``**`` (``rho`` is accepted there and ignored).
    """
    n = int(n)
    if n < 1:
        raise DesignError(f"n = {n}: accepted range >= 1")
    if appendage == "mixed":
        rng_seeds = np.random.SeedSequence(seed).spawn(2)
        t = random_designs(n // 2, int(rng_seeds[0].generate_state(1)[0]), "tail") \
            if n // 2 else None
        w = random_designs(n - n // 2, int(rng_seeds[1].generate_state(1)[0]), "wheel")
        if t is None:
            return w
        return {key: np.concatenate([t[key], w[key]]) for key in w}
    if appendage not in ("tail", "wheel"):
        raise DesignError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail', "
                          "'wheel' or 'mixed'")
    rng = np.random.default_rng(seed)
    m0 = rng.uniform(10.0, 80.0, n)
    I0 = m0 * rng.uniform(0.15, 0.30, n) ** 2
    r = rng.uniform(0.0, 0.6, n)
    if appendage == "tail":
        m1 = m0 * rng.uniform(0.005, 0.08, n)
        l = rng.uniform(0.1, 1.0, n)
        I1 = m1 * l ** 2 * rng.uniform(0.0, 1.0 / 3.0, n)
        rho = np.zeros(n)
    else:
        m1 = m0 * rng.uniform(0.01, 0.1, n)
        rho = rng.uniform(0.05, 0.4, n)
        I1 = m1 * rho ** 2
        l = np.zeros(n)
    return dict(m0=m0, I0=I0, m1=m1, I1=I1, r=r, l=l, rho=rho)


# =================================================================== 4. formulas vs simulation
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
    dtheta = _finite("dtheta", dtheta, "rad", nonzero=True)
    tau = float(bang_bang_torque(params.I0, dtheta, duration))
    M22 = params.I1 + params.mu * params.l ** 2
    speed = float(_hinge_speed(tau, duration, params.I0, M22))
    return dict(torque=abs(tau), torque_signed=tau, speed=speed,
                sweep=(1.0 + params.I0 / M22) * abs(dtheta), M22=M22,
                quintic_torque=abs(tau) * QUINTIC_TORQUE_FACTOR,
                quintic_speed=speed * QUINTIC_SPEED_FACTOR)


def _maneuver_summary(params, controller, *, dtheta, duration, q0, log_period, simulator_config,
                      torque=None):
    """simulate() one maneuver up to T (no settling time) and return its summary dict."""
    from drake_tail.drake.simulation import simulate
    result = simulate(params=params, controller=controller, dtheta=dtheta, duration=duration,
                      q0=q0, settle_time=0.0, log_period=log_period,
                      simulator_config=simulator_config, bang_bang_torque=torque)
    return result.summary()


def _calibrate_bang_bang(params, tau0, first, *, dtheta, tol, max_iter, **kw):
    """Secant iteration on the bang-bang torque scale k (torque k tau0) until the body rotation at
    T equals dtheta (relative ``tol``); ``first`` is the summary at k = 1. Returns (k, summary,
    simulations, converged)."""
    k_prev, f_prev = 1.0, first["body_rotation"] / dtheta - 1.0
    if abs(f_prev) <= tol:
        return 1.0, first, 0, True
    ratio = first["body_rotation"] / dtheta
    k = 1.0 / ratio if ratio > 0.05 else 2.0            # exact for linear (wheel) designs
    summary = first
    for iteration in range(1, max_iter + 1):
        summary = _maneuver_summary(params, "bang-bang", dtheta=dtheta, torque=k * tau0, **kw)
        f = summary["body_rotation"] / dtheta - 1.0
        if abs(f) <= tol:
            return k, summary, iteration, True
        if f == f_prev:
            break
        k, k_prev, f_prev = k - f * (k - k_prev) / (f - f_prev), k, f
        if not (math.isfinite(k) and k > 0):
            break
    return k, summary, iteration, False


def formula_vs_simulation(appendage, r_values, *, dtheta=math.radians(10.0), duration=0.2,
                          q0=math.pi / 2, calibrate=True, calibrate_tol=1e-9, max_iter=12,
                          log_period=None, simulator_config=None) -> list:
    """Measure how far the r = 0 formulas (eqs. 12-15) are from the closed-loop Drake simulation
    of the same design hinged at ``r`` behind the body CoM (paper IV: "without bringing important
    deviations").

    For each ``r`` the design ``appendage.replace(r=r)`` is simulated with
    :func:`drake_tail.drake.simulation.simulate` (the URDF MultibodyPlant in closed loop, logged every
    ``log_period``, up to T with no settling time):

    * ``controller="bang-bang"`` with the eq. (12) torque (``bb_*``): the torque is the formula's
      by construction; at r != 0 the body does not turn by exactly dtheta (``bb_rotation``) and is
      not at rest at T (``bb_final_body_rate``);
    * with ``calibrate``, the bang-bang torque rescaled (secant iteration, relative tolerance
      ``calibrate_tol`` on the rotation) until the body turns by dtheta at T (``bbc_*``): the
      torque a bang-bang maneuver needs at this r;
    * ``controller="body-angle"`` (eq. 19 tracking the quintic, ``ba_*``): its peaks against
      eqs. (12)-(15) (``ba_torque_dev``, ``ba_speed_dev``, which include the quintic's own factors
      1.443 and 15/16) and against the quintic's r = 0 closed forms (``ba_torque_dev_r0``,
      ``ba_speed_dev_r0``: the effect of r alone).

    Deviations are relative and signed, ``simulated / formula - 1``.

    Args:
        appendage: a :class:`~drake_tail.model.params.TemplateParams` (its ``r`` is replaced), or
            ``"tail"`` / ``"wheel"`` for the paper's designs (the tail with its eq. 14 mass for
            a half-turn sweep, 0.476 kg; the wheel 2 kg, rho = 0.25 m).
        r_values: hinge offsets [m] (>= 0).
        dtheta: body rotation [rad] (default 10 deg). duration: T [s] (default 0.2).
        q0: initial hinge angle [rad] (default pi/2, straight down).
        calibrate: also run the calibrated bang-bang (a few more simulations per r).
        log_period: logging period [s] (default T/2000; the peaks are the sampled maxima).
        simulator_config: Drake SimulatorConfig (default simulation's RK5 at 1e-10).

    Returns:
        One dict per r (SI: N m, rad/s, rad; ``*_dev`` relative):

        * the design and maneuver: ``appendage, m0, I0, m1, I1, l, rho, r, dtheta, duration,
          q0, log_period``;
        * the formulas: ``formula_torque`` (|eq. 12|), ``formula_speed`` (eq. 13/15),
          ``formula_sweep`` (|dq|), ``quintic_torque``, ``quintic_speed`` (the quintic at r = 0);
        * bang-bang, eq. (12) torque: ``bb_peak_torque, bb_peak_speed, bb_rotation, bb_sweep,
          bb_final_body_rate, bb_rotation_dev, bb_speed_dev``;
        * calibrated bang-bang (with ``calibrate``): ``bbc_torque, bbc_peak_speed, bbc_rotation,
          bbc_sweep, bbc_final_body_rate, bbc_torque_dev, bbc_speed_dev, bbc_simulations,
          bbc_converged``;
        * body-angle: ``ba_peak_torque, ba_peak_speed, ba_rotation, ba_sweep, ba_tracking_error,
          ba_torque_dev, ba_speed_dev, ba_torque_dev_r0, ba_speed_dev_r0`` and ``ba_error``
          (``""``, or the message when the controller refuses the maneuver because its path
          crosses M12 = 0; the peaks are NaN then).
    """
    from drake_tail.drake.controllers import ControllerConfigurationError
    from drake_tail.model.params import TemplateParams, paper_preset
    if isinstance(appendage, str) and appendage in ("tail", "wheel"):
        base = paper_preset(appendage)
        if appendage == "tail":
            base = base.replace(m1=tail_mass(dtheta, -math.pi * math.copysign(1.0, dtheta),
                                             base.l, base.I0, base.m0))
    elif isinstance(appendage, TemplateParams):
        base = appendage
    else:
        raise DesignError(f"appendage: {appendage!r}; accepted: a TemplateParams, 'tail' or "
                          "'wheel'")
    r_values = [float(_positive("r", r, "m", zero_ok=True)) for r in np.atleast_1d(r_values)]
    duration = _positive("duration", duration, "s")
    formula = formula_requirements(base, dtheta=dtheta, duration=duration)
    log_period = duration / 2000.0 if log_period is None else float(log_period)
    kw = dict(duration=duration, q0=q0, log_period=log_period, simulator_config=simulator_config)
    rows = []
    for r in r_values:
        params = base.replace(r=r)
        row = dict(appendage=params.appendage, m0=params.m0, I0=params.I0, m1=params.m1,
                   I1=params.I1, l=params.l, rho=params.rho, r=r, dtheta=float(dtheta),
                   duration=duration, q0=float(q0), log_period=log_period,
                   formula_torque=formula["torque"], formula_speed=formula["speed"],
                   formula_sweep=formula["sweep"], quintic_torque=formula["quintic_torque"],
                   quintic_speed=formula["quintic_speed"])
        bb = _maneuver_summary(params, "bang-bang", dtheta=dtheta,
                               torque=formula["torque_signed"], **kw)
        row.update(bb_peak_torque=bb["peak_torque"], bb_peak_speed=bb["peak_motor_speed"],
                   bb_rotation=bb["body_rotation"], bb_sweep=bb["tail_sweep"],
                   bb_final_body_rate=bb["final_body_rate"],
                   bb_rotation_dev=bb["body_rotation"] / dtheta - 1.0,
                   bb_speed_dev=bb["peak_motor_speed"] / formula["speed"] - 1.0)
        if calibrate:
            k, bbc, sims, ok = _calibrate_bang_bang(params, formula["torque_signed"], bb,
                                                    dtheta=dtheta, tol=calibrate_tol,
                                                    max_iter=max_iter, **kw)
            row.update(bbc_torque=bbc["peak_torque"], bbc_peak_speed=bbc["peak_motor_speed"],
                       bbc_rotation=bbc["body_rotation"], bbc_sweep=bbc["tail_sweep"],
                       bbc_final_body_rate=bbc["final_body_rate"],
                       bbc_torque_dev=bbc["peak_torque"] / formula["torque"] - 1.0,
                       bbc_speed_dev=bbc["peak_motor_speed"] / formula["speed"] - 1.0,
                       bbc_simulations=sims, bbc_converged=ok)
        try:
            ba = _maneuver_summary(params, "body-angle", dtheta=dtheta, **kw)
        except ControllerConfigurationError as err:
            nan = math.nan
            row.update(ba_peak_torque=nan, ba_peak_speed=nan, ba_rotation=nan, ba_sweep=nan,
                       ba_tracking_error=nan, ba_torque_dev=nan, ba_speed_dev=nan,
                       ba_torque_dev_r0=nan, ba_speed_dev_r0=nan, ba_error=str(err))
        else:
            row.update(ba_peak_torque=ba["peak_torque"], ba_peak_speed=ba["peak_motor_speed"],
                       ba_rotation=ba["body_rotation"], ba_sweep=ba["tail_sweep"],
                       ba_tracking_error=ba["tracking_error"],
                       ba_torque_dev=ba["peak_torque"] / formula["torque"] - 1.0,
                       ba_speed_dev=ba["peak_motor_speed"] / formula["speed"] - 1.0,
                       ba_torque_dev_r0=ba["peak_torque"] / formula["quintic_torque"] - 1.0,
                       ba_speed_dev_r0=ba["peak_motor_speed"] / formula["quintic_speed"] - 1.0,
                       ba_error="")
        rows.append(row)
    return rows


def _figure(**kw):
    from matplotlib.figure import Figure  # no pyplot: no backend or global state
    return Figure(**kw)


def plot_formula_vs_simulation(rows, path=None):
    """Relative deviation [%] of the simulated requirements from the r = 0 formulas against the
    hinge offset r: torque (calibrated bang-bang, body-angle quintic vs its r = 0 value), peak
    hinge speed (bang-bang with the eq. 12 torque, calibrated bang-bang, quintic) and the body
    rotation reached by the eq. (12) torque.

    Args:
        rows: :func:`formula_vs_simulation` rows, or ``{label: rows}`` for several designs
            (e.g. tail and wheel).
        path: write the figure there (:func:`drake_tail.io.files.save_figure`; format from the
            suffix).

    Returns:
        The :class:`matplotlib.figure.Figure`.
    """
    from drake_tail.io.files import save_figure
    groups = rows if isinstance(rows, dict) else {rows[0]["appendage"] if rows else "": rows}
    figure = _figure(figsize=(12, 4))
    axes = figure.subplots(1, 3)
    colors = ("k", "tab:red", "tab:blue", "tab:green", "tab:purple")
    series = (
        (0, "bbc_torque_dev", "-", "bang-bang, torque to reach dtheta"),
        (0, "ba_torque_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (1, "bb_speed_dev", ":", "bang-bang, eq. (12) torque"),
        (1, "bbc_speed_dev", "-", "bang-bang, torque to reach dtheta"),
        (1, "ba_speed_dev_r0", "--", "body-angle quintic vs its r = 0 value"),
        (2, "bb_rotation_dev", ":", "bang-bang, eq. (12) torque"),
    )
    for color, (label, group) in zip(colors * 4, groups.items()):
        r = np.array([row["r"] for row in group])
        for ax_index, key, style, what in series:
            values = np.array([row.get(key, math.nan) for row in group], dtype=float)
            if np.all(np.isnan(values)):
                continue
            axes[ax_index].plot(r, 100.0 * values, style, color=color, marker="o", ms=3,
                                label=f"{label}: {what}")
    titles = ("torque vs eq. (12)", "peak hinge speed vs eq. (13)/(15)",
              "body rotation with the eq. (12) torque")
    ylabels = ("torque deviation [%]", "speed deviation [%]", "rotation / dtheta - 1 [%]")
    for ax, title, ylabel in zip(axes, titles, ylabels):
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("hinge offset r [m]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    figure.suptitle("r = 0 design formulas vs closed-loop Drake simulation", fontsize=11)
    figure.tight_layout()
    if path is not None:
        save_figure(figure, path, dpi=120)
    return figure


# =================================================================== 5. verification and sweeps
SWEEP_RANGES = {
    "m1": (0.1, 4.0),              # appendage mass [kg]
    "tail_length": (0.1, 1.0),     # tail CoM distance l [m]
    "wheel_radius": (0.05, 0.4),   # wheel radius rho [m]
    "r": (0.0, 0.6),               # hinge offset [m]
    "duration": (0.1, 0.4),        # maneuver time T [s]
}
SWEEP_DEFAULTS = {"tail": {"m1": 0.5, "size": 0.5}, "wheel": {"m1": 2.0, "size": 0.25},
                  "r": 0.4, "duration": 0.2}
SWEEP_APPENDAGES = ("tail", "wheel")
SWEEP_LOG_FRACTION = 1.0 / 2000.0    # verification log period, as a fraction of T


def sweep_designs(samples=None, *, grid=None, seed=0, appendages=SWEEP_APPENDAGES, m0=40.0,
                  I0=2.0, dtheta=math.radians(10.0), q0=math.pi / 2, ranges=None) -> dict:
    """The designs of a sweep: point-mass tails (``I1 = 0``, size ``l``) and rim wheels
    (``I1 = m1 rho^2``, size ``rho``) on one body, each with its own maneuver time.

    Either ``samples`` random designs per appendage (uniform in ``ranges``, default
    :data:`SWEEP_RANGES`; appendage ``a`` draws from its own generator, child ``a`` of
    ``numpy.random.SeedSequence(seed)``, so its designs do not depend on the other appendage), or
    a ``grid``: ``{"m1": [...], "size": [...], "r": [...], "duration": [...]}`` whose Cartesian
    product is taken per appendage (a missing key takes :data:`SWEEP_DEFAULTS`; ``size`` is l for
    tails and rho for wheels).

    Returns:
        A dict of equal-length columns: ``design`` (index), ``appendage`` (str array), ``m0, I0,
        m1, I1, r, l, rho, size, duration, dtheta, q0``.
    """
    appendages = tuple(appendages)
    if not appendages or any(a not in SWEEP_APPENDAGES for a in appendages):
        raise DesignError(f"appendages = {appendages!r}: accepted 'tail' and/or 'wheel'")
    if (samples is None) == (grid is None):
        raise DesignError("samples / grid: give exactly one (random samples or a grid)")
    ranges = {**SWEEP_RANGES, **(ranges or {})}
    m0 = float(_positive("m0", m0, "kg"))
    I0 = float(_positive("I0", I0, "kg m^2"))
    dtheta = float(_finite("dtheta", dtheta, "rad", nonzero=True))
    q0 = float(_finite("q0", q0, "rad"))
    parts = []
    if samples is not None:
        samples = int(samples)
        if samples < 1:
            raise DesignError(f"samples = {samples}: accepted range >= 1")
        children = np.random.SeedSequence(int(seed)).spawn(len(SWEEP_APPENDAGES))
        for appendage in appendages:
            rng = np.random.default_rng(children[SWEEP_APPENDAGES.index(appendage)])
            size_key = "tail_length" if appendage == "tail" else "wheel_radius"
            cols = {}
            for key, name in (("m1", "m1"), ("size", size_key), ("r", "r"),
                              ("duration", "duration")):
                lo, hi = ranges[name]
                cols[key] = rng.uniform(lo, hi, samples)
            parts.append((appendage, cols))
    else:
        unknown = set(grid) - {"m1", "size", "r", "duration"}
        if unknown:
            raise DesignError(f"grid: unknown keys {sorted(unknown)}; accepted: m1, size, r, "
                              "duration")
        for appendage in appendages:
            values = {key: np.atleast_1d(np.asarray(
                grid.get(key, SWEEP_DEFAULTS[appendage].get(key, SWEEP_DEFAULTS.get(key))),
                dtype=float)) for key in ("m1", "size", "r", "duration")}
            for key, v in values.items():
                if v.size == 0:
                    raise DesignError(f"grid[{key!r}]: no values")
            mesh = np.meshgrid(*(values[k] for k in ("m1", "size", "r", "duration")),
                               indexing="ij")
            parts.append((appendage, {k: x.ravel() for k, x in
                                      zip(("m1", "size", "r", "duration"), mesh)}))
    out = {key: [] for key in ("appendage", "m1", "I1", "r", "l", "rho", "size", "duration")}
    for appendage, cols in parts:
        n = cols["m1"].size
        _positive("m1", cols["m1"], "kg")
        _positive("size", cols["size"], "m")
        _positive("r", cols["r"], "m", zero_ok=True)
        _positive("duration", cols["duration"], "s")
        tail = appendage == "tail"
        out["appendage"].append(np.full(n, appendage, dtype=object))
        out["m1"].append(cols["m1"])
        out["I1"].append(np.zeros(n) if tail else cols["m1"] * cols["size"] ** 2)
        out["r"].append(cols["r"])
        out["l"].append(cols["size"] if tail else np.zeros(n))
        out["rho"].append(np.zeros(n) if tail else cols["size"])
        out["size"].append(cols["size"])
        out["duration"].append(cols["duration"])
    out = {key: np.concatenate(v) for key, v in out.items()}
    n = out["m1"].size
    return dict(design=np.arange(n), appendage=out["appendage"], m0=np.full(n, m0),
                I0=np.full(n, I0), m1=out["m1"], I1=out["I1"], r=out["r"], l=out["l"],
                rho=out["rho"], size=out["size"], duration=out["duration"],
                dtheta=np.full(n, dtheta), q0=np.full(n, q0))


def screen_table(designs, *, torque_limit=math.inf, speed_limit=math.inf, q_range=None,
                 n_steps=500) -> list:
    """Screen every design of :func:`sweep_designs` (:func:`screen_designs`, the quintic
    body-angle maneuver at the design's r, ideal tracking) and tabulate it.

    Each row holds every input, the r = 0 formulas (``formula_torque`` eq. 12,
    ``formula_speed`` eq. 13/15, ``formula_sweep``), the screening (``screen_peak_torque``,
    ``screen_peak_speed``, ``screen_peak_power``, ``screen_sweep``, ``singular``, ``resolved``,
    ``reach``, ``m12_min``) and ``feasible`` / ``violates`` against ``torque_limit`` [N m],
    ``speed_limit`` [rad/s] and, for tails, ``q_range`` [rad] (largest |sweep|; None: no limit)
    on the screened (r != 0) peaks.
    """
    torque_limit = _positive("torque_limit", torque_limit, "N m", inf_ok=True)
    speed_limit = _positive("speed_limit", speed_limit, "rad/s", inf_ok=True)
    if q_range is not None:
        q_range = _positive("q_range", q_range, "rad", inf_ok=True)
    d = designs
    res = screen_designs(m0=d["m0"], I0=d["I0"], m1=d["m1"], I1=d["I1"], r=d["r"], l=d["l"],
                         dtheta=d["dtheta"], duration=d["duration"], q0=d["q0"], n_steps=n_steps)
    tau = bang_bang_torque(d["I0"], d["dtheta"], d["duration"])
    M22 = d["I1"] + _effective_mass(d["m0"], d["m1"]) * d["l"] ** 2
    f_speed = _hinge_speed(tau, d["duration"], d["I0"], M22)
    f_sweep = (1.0 + d["I0"] / M22) * np.abs(d["dtheta"])
    rows = []
    for i in range(d["m1"].size):
        violates = []
        if res.singular[i]:
            violates.append("singular")
        else:
            if res.peak_torque[i] > torque_limit:
                violates.append("torque limit")
            if res.peak_speed[i] > speed_limit:
                violates.append("speed limit")
            if (q_range is not None and d["appendage"][i] == "tail"
                    and abs(res.sweep[i]) > q_range):
                violates.append("hinge range")
        row = {key: (d[key][i].item() if hasattr(d[key][i], "item") else d[key][i])
               for key in ("design", "appendage", "m0", "I0", "m1", "I1", "r", "l", "rho",
                           "size", "duration", "dtheta", "q0")}
        row.update(formula_torque=float(abs(tau[i])), formula_speed=float(f_speed[i]),
                   formula_sweep=float(f_sweep[i]),
                   screen_peak_torque=float(res.peak_torque[i]),
                   screen_peak_speed=float(res.peak_speed[i]),
                   screen_peak_power=float(res.peak_power[i]), screen_sweep=float(res.sweep[i]),
                   singular=bool(res.singular[i]), resolved=bool(res.resolved[i]),
                   reach=float(res.reach[i]), m12_min=float(res.m12_min[i]),
                   torque_limit=float(torque_limit), speed_limit=float(speed_limit),
                   q_range=None if q_range is None else float(q_range),
                   feasible=not violates, violates=", ".join(violates))
        rows.append(row)
    return rows


_TASK_DESIGN_KEYS = ("appendage", "m0", "I0", "m1", "I1", "r", "l", "rho")


def verify_design_task(task: dict) -> dict:
    """Verify one design with a full closed-loop Drake simulation (picklable, module level: for
    :func:`drake_tail.analysis.studies.run_tasks` on a ``spawn`` pool or Dask).

    Args:
        task: a dict with the design (``appendage, m0, I0, m1, I1, r, l, rho``), the maneuver
            (``dtheta`` [rad], ``duration`` [s], ``q0`` [rad]) and optionally ``controller``
            (default ``"body-angle"``) and ``log_period`` [s] (default T/2000). Any other keys
            (e.g. a :func:`screen_table` row) are copied to the result; when the screening's
            ``screen_peak_torque``, ``screen_peak_speed``, ``screen_peak_power`` and
            ``screen_sweep`` are present their relative differences are added.

    Returns:
        The task's keys plus ``sim_peak_torque`` [N m], ``sim_peak_speed`` [rad/s],
        ``sim_peak_power`` [W], ``sim_sweep``, ``sim_rotation``, ``sim_final_error`` [rad],
        ``sim_tracking_error`` [rad], ``sim_momentum_drift`` [kg m^2/s], ``sim_singular``,
        ``sim_error`` (``""`` or why the simulation could not run), and ``err_peak_torque``,
        ``err_peak_speed``, ``err_peak_power``, ``err_sweep`` (``sim / screen - 1``). No wall
        times, so a study's table is identical on any scheduler.
    """
    from drake_tail.drake.controllers import ControllerConfigurationError
    from drake_tail.drake.plant import ModelError
    from drake_tail.drake.simulation import simulate
    from drake_tail.model.params import ParameterError, TemplateParams
    row = dict(task)
    controller = task.get("controller", "body-angle")
    duration = float(task["duration"])
    log_period = float(task.get("log_period") or duration * SWEEP_LOG_FRACTION)
    row.update(controller=controller, log_period=log_period)
    names = ("peak_torque", "peak_speed", "peak_power", "sweep", "rotation", "final_error",
             "tracking_error", "momentum_drift")
    try:
        params = TemplateParams(**{key: task[key] for key in _TASK_DESIGN_KEYS})
        result = simulate(params=params, controller=controller, dtheta=float(task["dtheta"]),
                          duration=duration, q0=float(task["q0"]), settle_time=0.0,
                          log_period=log_period)
    except (ControllerConfigurationError, ParameterError, ModelError, RuntimeError) as err:
        row.update({f"sim_{name}": math.nan for name in names})
        row.update(sim_singular=None, sim_error=f"{type(err).__name__}: {err}")
        s = None
    else:
        s = result.summary()
        row.update(sim_peak_torque=s["peak_torque"], sim_peak_speed=s["peak_motor_speed"],
                   sim_peak_power=s["peak_power"], sim_sweep=s["tail_sweep"],
                   sim_rotation=s["body_rotation"], sim_final_error=s["final_body_angle_error"],
                   sim_tracking_error=s["tracking_error"], sim_momentum_drift=s["momentum_drift"],
                   sim_singular=s["singular"], sim_error="")
    for name in ("peak_torque", "peak_speed", "peak_power", "sweep"):
        screen = task.get(f"screen_{name}")
        if screen is not None:
            sim = row[f"sim_{name}"]
            row[f"err_{name}"] = (sim / screen - 1.0) if screen != 0 else sim - screen
    return row


def select_for_verification(rows, n) -> list:
    """``n`` rows of a :func:`screen_table` spread evenly over the eligible (non-singular,
    resolved) designs in table order (all of them when fewer)."""
    n = int(n)
    if n < 0:
        raise DesignError(f"verify = {n}: accepted range >= 0")
    eligible = [row for row in rows if not row["singular"] and row["resolved"]]
    if n == 0 or not eligible:
        return []
    if n >= len(eligible):
        return list(eligible)
    idx = np.unique(np.round(np.linspace(0, len(eligible) - 1, n)).astype(int))
    return [eligible[i] for i in idx]


@dataclass
class SweepResult:
    """Result of :func:`design_sweep`: the screening table (one row per design), the verification
    table (one row per simulated design), the files written and the timing [s]."""

    screening: list
    verification: list
    timing: dict
    files: dict = dataclasses.field(default_factory=dict)

    def summary(self) -> dict:
        """Counts, the worst screening-vs-simulation difference and the timing."""
        def count(rows, appendage, key=None):
            return sum(1 for r in rows if r["appendage"] == appendage and (key is None or r[key]))
        out = {"designs": len(self.screening), "verified": len(self.verification),
               "timing": dict(self.timing), "appendages": {}}
        for appendage in sorted({r["appendage"] for r in self.screening}):
            out["appendages"][appendage] = {
                "designs": count(self.screening, appendage),
                "singular": count(self.screening, appendage, "singular"),
                "feasible": count(self.screening, appendage, "feasible")}
        worst = {}
        for name in ("peak_torque", "peak_speed", "peak_power", "sweep"):
            errs = [abs(r[f"err_{name}"]) for r in self.verification
                    if r.get(f"err_{name}") is not None and math.isfinite(r[f"err_{name}"])]
            worst[name] = max(errs) if errs else None
        out["worst_relative_difference"] = worst
        out["failed_simulations"] = sum(1 for r in self.verification if r.get("sim_error"))
        out["files"] = {key: str(value) for key, value in self.files.items()}
        return out


def design_sweep(*, samples=None, grid=None, seed=0, appendages=SWEEP_APPENDAGES, m0=40.0,
                 I0=2.0, dtheta=math.radians(10.0), q0=math.pi / 2, ranges=None,
                 torque_limit=math.inf, speed_limit=math.inf, q_range=None, verify=0,
                 scheduler=None, processes=None, progress=True, out=None,
                 n_steps=500) -> SweepResult:
    """A design sweep: screening of every design, closed-loop verification of a subset, tables
    and plots.

    1. Designs from :func:`sweep_designs` (``samples`` random per appendage, default 100, or a
       ``grid``); 2. :func:`screen_table` for all of them (vectorized, seconds for 10^4);
    3. ``verify`` of them (:func:`select_for_verification`) simulated on the Drake diagram by
       :func:`verify_design_task` through :func:`drake_tail.analysis.studies.run_tasks` (a local
       ``spawn`` pool, ``processes`` workers, or the Dask cluster ``scheduler``; progress bar on
       stderr with ``progress``); 4. with ``out`` (a folder): ``screening.csv`` and
       ``verification.csv`` (:func:`drake_tail.analysis.studies.write_table`, every input and output,
       floats exact), ``sweep_torque_speed.png`` and ``sweep_feasible.png``
       (:func:`plot_sweep`), ``sweep_verification.png`` when verified, and ``summary.json``.

    Returns:
        :class:`SweepResult`.
    """
    import time

    from drake_tail.analysis.studies import run_tasks, write_table
    if samples is None and grid is None:
        samples = 100
    start = time.perf_counter()
    designs = sweep_designs(samples, grid=grid, seed=seed, appendages=appendages, m0=m0, I0=I0,
                            dtheta=dtheta, q0=q0, ranges=ranges)
    rows = screen_table(designs, torque_limit=torque_limit, speed_limit=speed_limit,
                        q_range=q_range, n_steps=n_steps)
    t_screen = time.perf_counter() - start
    chosen = select_for_verification(rows, verify)
    start = time.perf_counter()
    verified = run_tasks(verify_design_task, chosen, scheduler=scheduler, processes=processes,
                         progress=progress, label="verify") if chosen else []
    t_verify = time.perf_counter() - start
    result = SweepResult(screening=rows, verification=verified,
                         timing={"screening": t_screen, "verification": t_verify,
                                 "designs_per_second": len(rows) / t_screen if t_screen else None})
    if out is not None:
        from pathlib import Path

        from drake_tail.io.files import write_json
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        result.files["screening"] = write_table(rows, out / "screening.csv")
        if verified:
            result.files["verification"] = write_table(verified, out / "verification.csv")
        result.files.update(plot_sweep(rows, out, torque_limit=torque_limit,
                                       speed_limit=speed_limit, verification=verified))
        result.files["summary"] = out / "summary.json"
        write_json(out / "summary.json", result.summary())
    return result


_COLORS = {"tail": "k", "wheel": "tab:red"}


def _shade_below(ax, limit, label):
    """Shade [bottom, limit] (the feasible side of an upper limit) on a log axis."""
    if limit is None or not math.isfinite(limit):
        return
    bottom, top = ax.get_ylim()
    ax.axhspan(min(bottom, limit) * 1e-3, limit, color="tab:green", alpha=0.12, lw=0,
               label=label)
    ax.axhline(limit, color="tab:green", lw=1.0)
    ax.set_ylim(bottom, max(top, limit * 1.5))


def plot_sweep(rows, out_dir=None, *, torque_limit=math.inf, speed_limit=math.inf,
               verification=None) -> dict:
    """Sweep plots (``matplotlib.figure.Figure``, saved with :func:`drake_tail.io.files.save_figure`
    into ``out_dir`` when given):

    * ``sweep_torque_speed.png``: screened peak torque and peak hinge speed (quintic maneuver at
      the design's r) against appendage mass and size (tail l, wheel rho), tail (black) vs wheel
      (red); feasible designs filled, others hollow; the side of each limit that meets it shaded;
    * ``sweep_feasible.png``: peak speed against peak torque with the feasible rectangle shaded;
    * ``sweep_verification.png`` (with ``verification`` rows): simulated / screened - 1 per
      verified design.

    Returns:
        ``{"plot_torque_speed": path, "plot_feasible": path, ...}`` when saved, else
        ``{"torque_speed": Figure, "feasible": Figure, ...}``.
    """
    from pathlib import Path

    from drake_tail.io.files import save_figure
    ok = [r for r in rows if not r["singular"]]
    size, alpha = (10, 1.0) if len(ok) <= 500 else (2, 0.4)    # large sweeps: small, faint dots
    figures = {}
    fig = _figure(figsize=(10, 7.5))
    axes = fig.subplots(2, 2)
    for row_i, (key, ylabel, limit) in enumerate((
            ("screen_peak_torque", "peak torque [N m]", torque_limit),
            ("screen_peak_speed", "peak hinge speed [rad/s]", speed_limit))):
        for col_i, (xkey, xlabel) in enumerate((("m1", "appendage mass m1 [kg]"),
                                                ("size", "size: tail l / wheel rho [m]"))):
            ax = axes[row_i, col_i]
            for appendage in ("tail", "wheel"):
                sel = [r for r in ok if r["appendage"] == appendage]
                if not sel:
                    continue
                x = np.array([r[xkey] for r in sel])
                y = np.array([r[key] for r in sel])
                feas = np.array([r["feasible"] for r in sel])
                ax.scatter(x[feas], y[feas], s=size, color=_COLORS[appendage], alpha=alpha,
                           label=f"{appendage} (feasible)")
                ax.scatter(x[~feas], y[~feas], s=size, facecolors="none", alpha=alpha,
                           edgecolors=_COLORS[appendage], linewidths=0.6,
                           label=f"{appendage} (infeasible)")
            ax.set_yscale("log")
            _shade_below(ax, limit, "meets the limit")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.tick_params(which="minor", labelsize=6)
            ax.grid(alpha=0.3, which="both")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if handles:
        axes[0, 0].legend(fontsize=7, loc="best")
    n_sing = len(rows) - len(ok)
    fig.suptitle(f"screened quintic maneuver ({len(ok)} designs, {n_sing} singular not shown); "
                 f"torque limit {torque_limit:g} N m, speed limit {speed_limit:g} rad/s",
                 fontsize=10)
    fig.tight_layout()
    figures["torque_speed"] = fig

    fig = _figure(figsize=(6, 5))
    ax = fig.subplots()
    for appendage in ("tail", "wheel"):
        sel = [r for r in ok if r["appendage"] == appendage]
        if sel:
            ax.scatter([r["screen_peak_torque"] for r in sel],
                       [r["screen_peak_speed"] for r in sel], s=size, alpha=alpha,
                       color=_COLORS[appendage], label=appendage)
    ax.set_xscale("log")
    ax.set_yscale("log")
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    tl = torque_limit if math.isfinite(torque_limit) else x1 * 10
    sl = speed_limit if math.isfinite(speed_limit) else y1 * 10
    ax.fill_between([x0 * 1e-3, tl], y0 * 1e-3, sl, color="tab:green", alpha=0.12, lw=0,
                    label="feasible (torque and speed limits)")
    ax.set_xlim(x0, max(x1, tl * 1.5) if math.isfinite(torque_limit) else x1)
    ax.set_ylim(y0, max(y1, sl * 1.5) if math.isfinite(speed_limit) else y1)
    ax.set_xlabel("peak torque [N m]")
    ax.set_ylabel("peak hinge speed [rad/s]")
    ax.tick_params(which="minor", labelsize=6)
    ax.grid(alpha=0.3, which="both")
    if ok:
        ax.legend(fontsize=8, loc="best")
    ax.set_title("tail vs wheel: screened requirements", fontsize=10)
    fig.tight_layout()
    figures["feasible"] = fig

    if verification:
        fig = _figure(figsize=(7, 4))
        ax = fig.subplots()
        for k, (name, marker) in enumerate((("peak_torque", "o"), ("peak_speed", "s"),
                                            ("peak_power", "^"), ("sweep", "x"))):
            x = [i + 0.15 * (k - 1.5) for i, r in enumerate(verification)]
            y = [100.0 * (r.get(f"err_{name}") if r.get(f"err_{name}") is not None else math.nan)
                 for r in verification]
            ax.plot(x, y, marker, ls="none", label=name)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xticks(range(len(verification)))
        ax.set_xticklabels([f"{r['appendage'][0]}{r['design']}" for r in verification],
                           rotation=90, fontsize=7)
        ax.set_ylabel("simulated / screened - 1 [%]")
        ax.set_title("closed-loop Drake simulation vs screening", fontsize=10)
        ax.legend(fontsize=7, loc="best")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        figures["verification"] = fig
    if out_dir is None:
        return figures
    out_dir = Path(out_dir)
    return {f"plot_{name}": save_figure(fig, out_dir / f"sweep_{name}.png", dpi=110)
            for name, fig in figures.items()}
