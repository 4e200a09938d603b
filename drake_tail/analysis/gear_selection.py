"""Gear-ratio selection: the gearbox that gives the fastest maneuver under the motor's line.

A gearbox of ratio N multiplies the motor's torque by N, divides its speed by N and adds the
reflected rotor inertia N^2 J_m to the hinge (:mod:`drake_tail.model.actuator`). Too small a
ratio leaves the motor's torque too weak, too large a ratio spends it on spinning the rotor
(Libby et al., T-RO 2016: for a geared motor N^2 J_m is often larger than the appendage's own
inertia). :func:`select_gear_ratio` solves the minimum-time maneuver of
:func:`drake_tail.drake.trajopt.optimize_maneuver` under the motor's limits at each ratio of a
geometric grid (:meth:`~drake_tail.model.limits.ActuatorLimits.from_motor`, with ``Jr = N^2 J_m``
in the model) and refines the best one with a bounded scalar search in log N.

Reference value: for a pure inertia load (torque-limited, the speed limit not binding) the
hinge's acceleration N T_s / (I_load + N^2 J_m) is largest at the inertia match
N* = sqrt(I_load / J_m) (:func:`inertia_match_ratio`); ``I_load`` is the inertia the hinge moves
with the body free, M22 - M12^2 / M11 at the start (eq. 16's D(q0) without the rotor; a wheel at
r = 0: I0 I1 / (I0 + I1)).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from drake_tail.drake.trajopt import optimize_maneuver
from drake_tail.drake.trajopt_result import OptimalManeuver
from drake_tail.model import bounds, dynamics
from drake_tail.model.actuator import Motor
from drake_tail.model.constants import DEFAULT_GEAR_MARGIN
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.limits import ActuatorLimits
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["GearSelection", "inertia_match_ratio", "select_gear_ratio", "GEAR_UNITS",
           "DEFAULT_MARGIN", "DISTINCT_RATIO"]

#: Default time margin of the lowest sufficient ratio (see the constant's module).
DEFAULT_MARGIN = DEFAULT_GEAR_MARGIN
#: Table rows closer than this relative gear-ratio difference are one row (the refinement's
#: last steps); the search for the lowest sufficient ratio stops at this resolution.
DISTINCT_RATIO = 0.01
#: Halvings tried below the grid when its lowest ratio already meets a required time.
_BELOW_GRID_STEPS = 10

#: Units of :meth:`GearSelection.summary`'s fields and table columns.
GEAR_UNITS = {"best_gear_ratio": "1", "best_time": "s", "inertia_match_ratio": "1",
              "load_inertia": "kg m^2", "gear_ratio": "1", "reflected_inertia": "kg m^2",
              "min_time": "s", "peak_torque": "N m", "peak_shaft_torque": "N m",
              "peak_hinge_rate": "rad/s", "peak_rotor_speed": "rad/s", "dtheta": "rad",
              "q0": "rad", "required_time": "s", "margin": "1 (fraction of required_time)",
              "time_target": "s", "lowest_gear_ratio": "1", "lowest_time": "s"}


def _load_inertia(params: TemplateParams, q0: float) -> float:
    p = params.replace(Jr=0.0)
    return float(dynamics.routh_D(p, q0))


def inertia_match_ratio(params: TemplateParams, motor: Motor, *, q0: float = math.pi / 2
                        ) -> float:
    """N* = sqrt(I_load / J_m) (see the module docstring); ``inf`` for a rotor without inertia."""
    if motor.rotor_inertia == 0.0:
        return math.inf
    return math.sqrt(_load_inertia(params, q0) / motor.rotor_inertia)


@dataclass
class GearSelection:
    """The result of :func:`select_gear_ratio` (SI units).

    Attributes:
        best_gear_ratio: the ratio of the shortest maneuver found.
        best_time: its maneuver time [s].
        inertia_match_ratio: N* = sqrt(I_load / J_m) (the pure-inertia optimum).
        load_inertia: I_load [kg m^2].
        table: one row per ratio tried (grid and refinement), sorted by ratio: ``gear_ratio``,
            ``reflected_inertia``, ``feasible``, ``min_time``, ``peak_torque`` (hinge),
            ``peak_shaft_torque`` (shaft), ``peak_hinge_rate``, ``peak_rotor_speed``,
            ``active_limits``, ``stage`` (``"grid"``, ``"refine"`` or ``"target"``: the
            search for the lowest ratio that meets a required time); ratios closer than
            :data:`DISTINCT_RATIO` are one row.
        best: the :class:`~drake_tail.drake.trajopt_result.OptimalManeuver` at the best ratio.
        motor: the motor at the best ratio.
        requirement: with a ``required_time``: ``required_time`` [s], ``margin``,
            ``time_target`` = (1 - margin) required_time [s], ``lowest_gear_ratio`` (the lowest
            ratio found whose minimum time meets the target, to :data:`DISTINCT_RATIO`; NaN when
            none does), ``lowest_time`` [s] and ``met`` (bool); else empty.
    """

    best_gear_ratio: float
    best_time: float
    inertia_match_ratio: float
    load_inertia: float
    table: list
    best: "OptimalManeuver | None" = None
    motor: "Motor | None" = None
    request: dict = field(default_factory=dict)
    requirement: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """JSON-ready: ``best_gear_ratio``, ``best_time`` [s], ``requirement``, ``gear_table``
        and ``units``."""
        return {"best_gear_ratio": self.best_gear_ratio, "best_time": self.best_time,
                "inertia_match_ratio": self.inertia_match_ratio,
                "load_inertia": self.load_inertia, "request": dict(self.request),
                "requirement": dict(self.requirement),
                "gear_table": [dict(row) for row in self.table], "units": dict(GEAR_UNITS)}


def _distinct(rows, keep) -> list:
    """``rows`` without near-duplicates, sorted by ratio: no two kept ratios closer than
    :data:`DISTINCT_RATIO` (relative); the ratios in ``keep`` are kept first, then the grid's,
    then the others in order of ratio."""
    order = sorted(rows, key=lambda r: (r["gear_ratio"] not in keep, r["stage"] != "grid",
                                        r["gear_ratio"]))
    kept = []
    for row in order:
        N = row["gear_ratio"]
        if all(abs(N - k["gear_ratio"]) > DISTINCT_RATIO * min(N, k["gear_ratio"])
               for k in kept):
            kept.append(row)
    return sorted(kept, key=lambda r: r["gear_ratio"])


def _row(N, motor, opt, stage):
    row = {"gear_ratio": float(N), "reflected_inertia": N * N * motor.rotor_inertia,
           "feasible": bool(opt.feasible), "min_time": None, "peak_torque": None,
           "peak_shaft_torque": None, "peak_hinge_rate": None, "peak_rotor_speed": None,
           "active_limits": ",".join(opt.active_limits), "stage": stage}
    if opt.feasible:
        row.update(min_time=float(opt.duration), peak_torque=float(opt.peak_torque),
                   peak_shaft_torque=float(opt.peak_torque) / N,
                   peak_hinge_rate=float(opt.peak_hinge_rate),
                   peak_rotor_speed=N * float(opt.peak_hinge_rate))
    return row


def select_gear_ratio(params: TemplateParams, motor: Motor, *, dtheta: float = math.radians(10),
                      q0: float = math.pi / 2, theta0: float = 0.0, body_rate: float = 0.0,
                      hinge: "HingeRange | None" = None, gear_ratios=None,
                      refine: bool = True, xatol: float = 1e-4, num_knots: int = 21,
                      refine_knots: "int | None" = None,
                      solver: "str | None" = None, required_time: "float | None" = None,
                      margin: float = DEFAULT_MARGIN) -> GearSelection:
    """The gear ratio that minimizes the maneuver time under ``motor``'s line.

    Args:
        params: the design (its ``Jr`` is replaced by N^2 J_m at each ratio).
        motor: the motor (its own ``gear_ratio`` is ignored).
        dtheta: body rotation [rad]; q0: initial hinge angle [rad]; theta0 [rad];
            body_rate: initial pitch rate [rad/s] (see
            :func:`~drake_tail.drake.trajopt.optimize_maneuver`).
        hinge: the hinge range imposed on the plans (default unlimited).
        gear_ratios: the grid (> 0); default 17 ratios geometrically from N*/16 to 16 N* (1 to
            256 when the rotor has no inertia).
        refine: refine the best grid ratio by a bounded scalar search (Brent) in log N between
            its neighbours, to ``xatol`` in log N.
        num_knots, refine_knots, solver: of :func:`optimize_maneuver`. The default 21 knots
            without refinement: the collocation's relative time error (~1.7e-3 on a bang-bang
            plan) is nearly the same at every ratio (the problems are time-scaled copies of one
            another for a pure inertia load), so the best ratio is resolved far more finely than
            the time itself.
        required_time: a required maneuver time [s]: also find the lowest ratio whose minimum
            time is at most ``(1 - margin) required_time`` (the first such grid ratio, then a
            bisection in log N against the grid ratio below it, to :data:`DISTINCT_RATIO`; when
            the grid's lowest ratio meets it, halvings of it until one fails, at most 10;
            ``bracketed`` is False when none failed).
        margin: the time margin, a fraction in [0, 1) of ``required_time``.

    Returns:
        :class:`GearSelection`.

    Raises:
        DrakeTailError: a bad grid (``field="gear_ratios"``); no ratio gives a feasible plan is
            not an error (``best_gear_ratio`` is NaN).
    """
    params.validate()
    hinge = hinge or HingeRange()
    n_star = inertia_match_ratio(params, motor, q0=q0)
    given = gear_ratios is not None
    if gear_ratios is None:
        center = n_star if math.isfinite(n_star) else 16.0
        gear_ratios = center * np.geomspace(1 / 16, 16, 17)
    try:
        gear_ratios = np.unique(np.asarray(gear_ratios, dtype=float).reshape(-1))
    except (TypeError, ValueError):
        raise DrakeTailError(f"gear_ratios = {gear_ratios!r}: accepted finite values > 0",
                             field="gear_ratios") from None
    if gear_ratios.size == 0 or not np.all(np.isfinite(gear_ratios) & (gear_ratios > 0)):
        raise DrakeTailError(f"gear_ratios = {gear_ratios!r}: accepted finite values > 0",
                             field="gear_ratios")

    def plausible(N):  # the plausibility bounds of the motor at ratio N (model.bounds)
        try:
            bounds.check_motor(motor.replace(gear_ratio=float(N)), name=lambda f: "gear_ratios")
        except DrakeTailError as err:
            if given:
                raise DrakeTailError(f"gear_ratios: N = {N:g}: {err}",
                                     field="gear_ratios") from None
            return False
        return True
    gear_ratios = np.array([N for N in gear_ratios if plausible(N)])
    if gear_ratios.size == 0:
        raise DrakeTailError("gear_ratios: no ratio of the grid around the inertia match "
                             f"N* = {n_star:.3g} is within the motor's plausibility bounds",
                             field="gear_ratios")
    cache = {}

    def solve(N, stage):
        key = float(N)
        if key not in cache:
            m = motor.replace(gear_ratio=key)
            limits = ActuatorLimits.from_motor(m, q_min=hinge.q_min, q_max=hinge.q_max)
            opt = optimize_maneuver(params.replace(Jr=m.reflected_inertia), objective="min-time",
                                    dtheta=dtheta, q0=q0, theta0=theta0, body_rate=body_rate,
                                    limits=limits, num_knots=num_knots,
                                    refine_knots=refine_knots, solver=solver)
            cache[key] = (opt, _row(key, motor, opt, stage))
        return cache[key][0]

    def time_of(N, stage="refine"):
        opt = solve(N, stage)
        return opt.duration if opt.feasible else math.inf

    times = []
    for N in gear_ratios:
        opt = solve(N, "grid")
        times.append(opt.duration if opt.feasible else math.inf)
    k = int(np.argmin(times))
    if refine and math.isfinite(times[k]):
        lo = math.log(gear_ratios[max(k - 1, 0)])
        hi = math.log(gear_ratios[min(k + 1, len(gear_ratios) - 1)])
        if hi > lo:
            minimize_scalar(lambda x: time_of(math.exp(x)), bounds=(lo, hi), method="bounded",
                            options={"xatol": xatol})
    requirement = {}
    if required_time is not None:
        if not (math.isfinite(required_time) and required_time > 0):
            raise DrakeTailError(f"required_time = {required_time}: accepted range > 0 s",
                                 field="duration")
        if not (math.isfinite(margin) and 0 <= margin < 1):
            raise DrakeTailError(f"margin = {margin}: accepted range 0 <= margin < 1",
                                 field="gear_margin")
        requirement = _lowest_ratio(gear_ratios, times, lambda N: time_of(N, "target"),
                                    (1 - margin) * required_time)
        requirement.update(required_time=float(required_time), margin=float(margin))
    rows = sorted((row for _, row in cache.values()), key=lambda r: r["gear_ratio"])
    feasible = [r for r in rows if r["feasible"]]
    request = {"dtheta": dtheta, "q0": q0, "theta0": theta0, "body_rate": body_rate,
               "stall_torque": motor.stall_torque, "free_speed": motor.free_speed,
               "rotor_inertia": motor.rotor_inertia}
    load = _load_inertia(params, q0)
    if not feasible:
        return GearSelection(best_gear_ratio=math.nan, best_time=math.nan,
                             inertia_match_ratio=n_star, load_inertia=load,
                             table=_distinct(rows, ()), request=request,
                             requirement=requirement)
    best_row = min(feasible, key=lambda r: r["min_time"])
    N = best_row["gear_ratio"]
    keep = {N, requirement.get("lowest_gear_ratio")}
    return GearSelection(best_gear_ratio=N, best_time=best_row["min_time"],
                         inertia_match_ratio=n_star, load_inertia=load,
                         table=_distinct(rows, keep), best=cache[N][0],
                         motor=motor.replace(gear_ratio=N), request=request,
                         requirement=requirement)


def _lowest_ratio(ratios, times, time_of, target) -> dict:
    """The lowest ratio whose time ``time_of(N)`` [s] is at most ``target``: the first grid
    ratio (``ratios`` sorted, ``times`` theirs) that meets it, refined by bisection in log N
    against the grid ratio below it."""
    meets = [k for k, t in enumerate(times) if t <= target]
    if not meets:
        return {"time_target": target, "lowest_gear_ratio": math.nan, "lowest_time": math.nan,
                "met": False}
    k = meets[0]
    hi, hi_time = float(ratios[k]), float(times[k])
    lo = float(ratios[k - 1]) if k > 0 else None
    for _ in range(_BELOW_GRID_STEPS if k == 0 else 0):  # the grid's lowest ratio meets it
        t = time_of(hi / 2)
        if t > target:
            lo = hi / 2
            break
        hi, hi_time = hi / 2, t
    if lo is not None:
        while hi > lo * (1 + DISTINCT_RATIO):
            mid = math.sqrt(lo * hi)
            t = time_of(mid)
            if t <= target:
                hi, hi_time = mid, t
            else:
                lo = mid
    return {"time_target": target, "lowest_gear_ratio": hi, "lowest_time": hi_time,
            "met": True, "bracketed": lo is not None}
