"""Sizing a tail or a reaction wheel for a rest-to-rest body rotation (paper IV, eqs. 12-15).

:func:`size_appendage` lists the candidate designs that meet a maneuver under a torque limit, a
hinge-speed limit and a mass budget, picks the lightest of them, or names the constraint that
makes the request infeasible. It uses the r = 0 formulas of :mod:`drake_tail.model.formulas`
(docs/errata.md item 7); :func:`drake_tail.analysis.screening.screen_designs` checks a chosen design
at its real hinge offset.

With a motor (``motor=``, or :func:`size_for_robot` for a robot file) the limits are the motor's at
the hinge: the torque is capped at N x its stall torque (or its current limit), and since the
bang-bang torque is the same for every appendage at r = 0 while the hinge speed peaks at the
switch under full torque, the motor line ``tau <= stall (1 - qdot / free_speed)`` becomes the
speed limit ``free_speed (1 - tau / stall)`` there (all at the hinge).
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_tail.model import bounds, dynamics
from drake_tail.model.actuator import Motor
from drake_tail.model.formulas import (
    DesignError,
    bang_bang_torque,
    check_finite,
    check_positive,
    min_tail_length,
    peak_hinge_speed,
    tail_mass,
    tail_mass_or_nan,
)

__all__ = ["Design", "SizingResult", "size_appendage", "size_for_robot"]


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
                   n_candidates=50, motor: "Motor | None" = None) -> SizingResult:
    """Size a tail or a reaction wheel for a rest-to-rest body rotation (paper IV, eqs. 12-15).

    Assumptions (docs/errata.md item 7): hinge at the body CoM (r = 0), h0 = 0, point-mass tail
    (I1 = 0) or rim wheel (I1 = m1 rho^2), bang-bang torque. With these the torque (eq. 12) is
    the same for every appendage; check a chosen design at r > 0 with
    :func:`~drake_tail.analysis.screening.screen_designs`.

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
        motor: the hinge motor and gearbox: its hinge stall torque (or current limit) caps
            ``torque_limit`` and its line at the required torque caps ``speed_limit`` (module
            docstring). The reflected inertia N^2 J_m is not in the r = 0 formulas (it adds
            N^2 J_m (I0 + M22) / M22 to the body's inertia in the torque): check a chosen
            design with the motor on the plant (``drake-tail maneuver --robot``).

    Returns:
        :class:`SizingResult` with the candidate table, the lightest design and, when infeasible,
        one sentence per violated constraint naming the limit and the required value.
    """
    if appendage not in ("tail", "wheel"):
        raise DesignError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail' or "
                          "'wheel'", field="appendage")
    m0 = check_positive("m0", m0, "kg")
    I0 = check_positive("I0", I0, "kg m^2")
    dtheta = check_finite("dtheta", dtheta, "rad", nonzero=True)
    duration = check_positive("duration", duration, "s")
    max_length = check_positive("max_length", max_length, "m")
    torque_limit = check_positive("torque_limit", torque_limit, "N m", inf_ok=True)
    speed_limit = check_positive("speed_limit", speed_limit, "rad/s", inf_ok=True)
    mass_budget = check_positive("mass_budget", mass_budget, "kg", inf_ok=True)
    n_candidates = int(n_candidates)
    if n_candidates < 2:
        raise DesignError(f"n_candidates = {n_candidates}: accepted range >= 2",
                          field="n_candidates")
    if appendage == "tail":
        if q_range is None:
            raise DesignError("q_range: a tail needs its allowed sweep magnitude [rad] "
                              "(e.g. pi for a half turn)", field="q_range")
        q_range = check_positive("q_range", q_range, "rad")
    elif q_range is not None:
        raise DesignError("q_range: only for a tail (a wheel turns freely)", field="q_range")
    for name, value in (("m0", m0), ("I0", I0), ("dtheta", dtheta), ("duration", duration),
                        ("max_length", max_length)):
        if np.ndim(value):
            raise DesignError(f"{name}: size_appendage takes scalars (use screen_designs for "
                              "arrays)", field=name)
    # the plausibility bounds (drake_tail.model.bounds), by the field each input sets
    for name, field, value in (("m0", "m0", m0), ("I0", "I0", I0), ("dtheta", "dtheta", dtheta),
                               ("duration", "duration", duration),
                               ("max_length", "rho" if appendage == "wheel" else "l", max_length),
                               ("torque_limit", "torque_limit", torque_limit),
                               ("speed_limit", "speed_limit", speed_limit),
                               ("mass_budget", "m1", mass_budget),
                               ("q_range", "hinge_sweep", q_range)):
        if value is not None and not math.isinf(value):
            bounds.check(field, value, name=name, error=DesignError)
    if motor is not None:
        bounds.check_motor(motor, error=DesignError)

    request = dict(m0=m0, I0=I0, dtheta=dtheta, duration=duration, max_length=max_length,
                   q_range=q_range, torque_limit=torque_limit, speed_limit=speed_limit,
                   mass_budget=mass_budget, n_candidates=n_candidates)
    tau = float(bang_bang_torque(I0, dtheta, duration))
    torque = abs(tau)
    reasons, notes = [], ["r = 0, h0 = 0, bang-bang torque (docs/errata.md item 7); a hinge "
                          "behind the body CoM changes torque and speed: check with "
                          "screen_designs"]
    if motor is not None:
        stall, free = motor.gear_ratio * motor.stall_torque, motor.hinge_free_speed
        torque_limit = min(torque_limit, motor.hinge_stall_torque)
        line_speed = free * max(0.0, 1.0 - torque / stall)
        speed_limit = min(speed_limit, line_speed)
        request.update(torque_limit=torque_limit, speed_limit=speed_limit,
                       gear_ratio=motor.gear_ratio, hinge_stall_torque=stall,
                       hinge_free_speed=free)
        notes.append(f"motor at gear ratio {motor.gear_ratio:g}: hinge stall {stall:.4g} N m, "
                     f"free speed {free:.4g} rad/s; at the required {torque:.4g} N m its line "
                     f"allows {line_speed:.4g} rad/s; the reflected inertia "
                     f"{motor.reflected_inertia:.4g} kg m^2 is not in these formulas (check "
                     "the design on the plant)")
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
    m1 = tail_mass_or_nan(dtheta, dq, lengths, I0, m0)
    solvable = np.isfinite(m1)
    mu = np.where(solvable, dynamics.effective_mass(m0, np.where(solvable, m1, 1.0)), np.nan)
    M22 = mu * lengths ** 2
    speed = np.where(solvable, peak_hinge_speed(torque, duration, I0, M22), np.nan)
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
    lmin = min_tail_length(dtheta, q_range, I0, m0)
    if lmax <= lmin:
        reasons.append(f"tail sweep: max_length = {lmax:.4g} m is too short: eq. (14) needs "
                       f"l > {lmin:.4g} m (the effective mass would reach m0 = {m0:g} kg)")
        return candidates, best
    m1_best = float(tail_mass(dtheta, dq, lmax, I0, m0))
    M22_best = dynamics.effective_mass(m0, m1_best) * lmax ** 2
    speed_best = float(peak_hinge_speed(torque, duration, I0, M22_best))   # = 2 q_range / t
    if m1_best > mass_budget:
        reasons.append(f"tail sweep: m1 needed = {m1_best:.4g} kg at l = max_length = {lmax:.4g} m "
                       f"for a sweep of {math.degrees(q_range):.4g} deg (eq. 14) > mass budget "
                       f"{mass_budget:.4g} kg")
    elif math.isfinite(mass_budget):
        mu_b = dynamics.effective_mass(m0, mass_budget)
        l_budget = math.sqrt(I0 * adt / (mu_b * (q_range - adt)))
        notes.append(f"mass budget allows lengths l >= {l_budget:.4g} m")
    if speed_best > speed_limit:
        msg = (f"speed limit {speed_limit:.4g} rad/s < required {speed_best:.4g} rad/s (eq. 15, "
               f"= 2 q_range / t for a sweep of {math.degrees(q_range):.4g} deg in {duration:g} s)")
        q_slow = speed_limit * duration / 2.0
        if q_slow > adt and lmax > min_tail_length(dtheta, q_slow, I0, m0):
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
                              "m1 -> 0)", field="speed_limit")
        m_top = 1.0  # the request is already infeasible; a nominal grid for the table
        notes.append("mass grid up to a nominal 1 kg (no mass budget given)")
    radii = np.linspace(rmax / n, rmax, n)
    masses = np.linspace(m_top / n, m_top, n)
    R, Mg = (x.ravel() for x in np.meshgrid(radii, masses, indexing="ij"))
    I1 = Mg * R ** 2
    speed = peak_hinge_speed(torque, duration, I0, I1)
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
    speed_b = float(peak_hinge_speed(torque, duration, I0, I1b))
    best = Design(appendage="wheel", length=float(rmax), m1=float(m1b), I1=float(I1b),
                  M22=float(I1b), torque=torque, speed=speed_b, power=torque * speed_b,
                  sweep=float((1.0 + I0 / I1b) * adt))
    return candidates, best




def size_for_robot(robot, *, dtheta, duration, max_length, mass_budget=math.inf,
                   appendage: "str | None" = None, q_range: "float | None" = None,
                   n_candidates: int = 50) -> SizingResult:
    """:func:`size_appendage` for a robot file's body and motor (``robot``: a
    :class:`~drake_tail.model.robot.Robot`).

    Args:
        robot: gives m0, I0 and the motor (limits as in :func:`size_appendage`).
        dtheta, duration, max_length, mass_budget, n_candidates: as in :func:`size_appendage`.
        appendage: ``"tail"`` or ``"wheel"`` (default the robot's own).
        q_range: a tail's allowed sweep [rad] (default the robot's hinge range q_max - q_min,
            or pi without one).
    """
    appendage = appendage or robot.appendage.type
    if appendage == "tail" and q_range is None:
        hinge = robot.hinge_range()
        q_range = (hinge.q_max - hinge.q_min if hinge.limited and math.isfinite(hinge.q_max)
                   and math.isfinite(hinge.q_min) else math.pi)
    return size_appendage(appendage, m0=robot.body.m0, I0=robot.body.I0, dtheta=dtheta,
                          duration=duration, max_length=max_length, mass_budget=mass_budget,
                          q_range=q_range if appendage == "tail" else None,
                          n_candidates=n_candidates, motor=robot.motor_model())
