"""Robust co-design (beyond the paper): the lightest appendage, gearbox and loop whose success
rate, at the lower end of its 95 % Wilson interval, meets a target over the robot's uncertainty.

**A candidate** (:class:`Candidate`) is the robot file's robot with a new appendage mass ``m1``
and size (a tail's ``l``, a wheel's ``rho``; the hinge offset ``r`` kept), a gear ratio on the
robot's motor (or a motor and gear ratio of a catalog, :mod:`drake_tail.io.motor_catalog`, whose
mass counts) and its loop: the controller's bandwidth ``wn T`` (dimensionless: kp = (wn T /
T)^2, kv = 2 wn T / T for the maneuver time T,
:func:`~drake_tail.drake.controllers.gains_for_duration`; searched within
:data:`BANDWIDTH_RANGE` by default, or kept at the study's gains) and the estimator's setting
(the low-pass cut-off [Hz] or the Kalman filter's process std [rad/s^2], within
:data:`ESTIMATOR_RANGES`, when the robot flies with one). Its **design mass** is the appendage's
mass plus the catalog motor's. Its robot (:func:`candidate_robot`) carries the bandwidth in its
``controller:`` section, so that ``drake-tail montecarlo --robot`` flies the same gains. While the
bandwidth is searched, the measured rates' noise is the sensor's, fixed for every candidate
(the study's ``rate_noise_scale``, else the robot's ``sensor.rate_noise_scale``, else the
nominal loop's sqrt(kp)), and written in the candidates' robots' ``sensor:`` section: left at
each candidate's own sqrt(kp), a slower loop would be credited with a better gyro.

**Its success rate** is a Monte Carlo study of ``samples`` flights on the batch engine
(the same uncertainty, verdict and engine as ``drake-tail montecarlo``), with the same seeded
draws for every candidate (common random numbers: the controller's model errors, the lift-off
rate errors and the noise sequences do not change from one candidate to the next, so two
candidates differ by their design only). A generation's candidates fly together
(:func:`~drake_tail.analysis.batch_population.fly_population`: the study resolved once, one
batch per task, one task per process), with the numbers of
:func:`~drake_tail.analysis.monte_carlo.run_batch_task` on each candidate's own tasks
(:func:`evaluate_candidate`). The interval is Wilson's
(``scipy.stats.binomtest(...).proportion_ci(method="wilson")``).

**The search** is scipy's ``differential_evolution`` (seeded, ``updating="deferred"``, no
polish) on ``(m1, size, log10 gear ratio | catalog index, log10 bandwidth, log10 estimator
setting)`` within the budget, with a penalty: a candidate meeting the target scores its design
mass over the budget (below 1), one missing it ``2 + (target - ci_low) + 0.01 d``, ``d`` the
median ratio of the torque asked for to the hinge's stall torque (at most 10: a slope where
every candidate fails). Each generation's candidates are split into one task per process of
:func:`~drake_tail.analysis.parallel.run_tasks` (local pool or Dask); the first population
holds the nominal design (clipped into the bounds). The best design is the lightest candidate
that met the target among all evaluated ones, the nominal design included; the Pareto front is
every evaluated candidate that no other beats on both design mass (lower) and success rate
(higher).

**The nominal design** (:func:`nominal_candidate`) is the paper's sizing under the same
uncertainty: eq. (14)'s tail mass for the flight's body rotation and the hinge sweep left to the
stop at the budget's length (a wheel: the robot file's own), on the robot's motor and loop (the
study's gains, its estimator setting).
"""

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import binomtest

from drake_tail.analysis.batch_population import fly_population, study_tasks, study_template
from drake_tail.analysis.monte_carlo import (
    run_batch_task,
    select_for_verification,
    verify_against_drake,
)
from drake_tail.analysis.parallel import max_processes, run_tasks
from drake_tail.drake.controllers import Gains, gains_for_duration
from drake_tail.drake.flight_scenario import FlightScenario, estimator_row
from drake_tail.model.bounds import BOUNDS
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.formulas import tail_mass_or_nan
from drake_tail.model.robot import Robot
from drake_tail.model.robot_design import ControllerSpec, EstimatorSpec, SensorSpec
from drake_tail.model.robot_hardware import MotorSpec

__all__ = ["CONFIDENCE", "BANDWIDTH_RANGE", "ESTIMATOR_RANGES", "CodesignError", "Candidate",
           "Budget", "CodesignResult", "wilson_interval", "wilson_floor_samples",
           "candidate_robot", "candidate_study", "maneuver_time", "robot_study",
           "evaluate_candidate",
           "evaluate_population",
           "evaluate", "nominal_candidate", "pareto_front", "codesign", "verify_design"]

#: The confidence level of the success-rate interval.
CONFIDENCE = 0.95

#: The estimator setting's search range: low-pass cut-off [Hz], Kalman process std [rad/s^2].
ESTIMATOR_RANGES = {"lowpass": (3.0, 300.0), "kalman": (10.0, 1e4)}

#: The controller bandwidth's search range, wn T (dimensionless; the paper's default is 10): at 2
#: a lift-off error decays by e^-2 over the maneuver, at 40 the loop's wn reaches 40 / T (160
#: rad/s for a 0.25 s flight, 500 rad/s for 0.08 s: near what a 1 kHz loop with a delay holds).
BANDWIDTH_RANGE = (2.0, 40.0)


class CodesignError(DrakeTailError):
    """A co-design input is out of range (``field`` names it)."""


def wilson_interval(successes: int, samples: int, confidence: float = CONFIDENCE) -> tuple:
    """``(low, high)``: the Wilson score interval of ``successes`` out of ``samples``."""
    ci = binomtest(int(successes), int(samples)).proportion_ci(confidence_level=confidence,
                                                               method="wilson")
    return float(ci.low), float(ci.high)


def wilson_floor_samples(target: float, confidence: float = CONFIDENCE) -> int:
    """The fewest samples whose all-success Wilson lower bound reaches ``target``."""
    n = 1
    while wilson_interval(n, n, confidence)[0] < target:
        n = int(math.ceil(n * 1.1)) + 1
    lo, hi = max(1, int(n / 1.1) - 2), n
    while lo < hi:  # the bound grows with n
        mid = (lo + hi) // 2
        if wilson_interval(mid, mid, confidence)[0] >= target:
            hi = mid
        else:
            lo = mid + 1
    return lo


@dataclass(frozen=True)
class Budget:
    """The appendage a design may have: mass ``m1_max`` [kg], size ``size_max`` [m] (a tail's
    l, a wheel's rho), and the smallest fractions of them the search tries."""

    m1_max: float
    size_max: float
    m1_min_fraction: float = 0.05
    size_min_fraction: float = 0.25

    def check(self) -> "Budget":
        for name in ("m1_max", "size_max"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise CodesignError(f"{name} = {value}: accepted range > 0", field=name)
        return self


@dataclass(frozen=True)
class Candidate:
    """One design: appendage mass ``m1`` [kg] and size [m], the motor (a
    :class:`~drake_tail.model.robot_hardware.MotorSpec` with its gear ratio) and its
    ``motor_mass`` [kg] (a catalog motor's; 0 for the robot's own), the catalog entry's
    ``motor_name``, and the estimator (``None``: none), and the controller's ``bandwidth`` wn T
    (``None``: the study's gains)."""

    m1: float
    size: float
    motor: "MotorSpec | None"
    estimator: "EstimatorSpec | None" = None
    motor_mass: float = 0.0
    motor_name: str = ""
    bandwidth: "float | None" = None

    @property
    def design_mass(self) -> float:
        return self.m1 + self.motor_mass

    @property
    def gear_ratio(self) -> float:
        return 1.0 if self.motor is None else float(self.motor.gear_ratio)

    @property
    def estimator_setting(self) -> "float | None":
        e = self.estimator
        if e is None or e.type == "none":
            return None
        return e.cutoff_hz if e.type == "lowpass" else e.process_std


def candidate_robot(robot: Robot, candidate: Candidate) -> Robot:
    """``robot`` with the candidate's appendage, motor, estimator and (with a bandwidth) its
    ``controller:`` section (validated)."""
    size_key = "rho" if robot.appendage.type == "wheel" else "l"
    appendage = dataclasses.replace(robot.appendage, m1=float(candidate.m1),
                                    **{size_key: float(candidate.size)})
    controller = robot.controller
    if candidate.bandwidth is not None:
        controller = ControllerSpec(bandwidth=float(candidate.bandwidth))
    return dataclasses.replace(robot, appendage=appendage, motor=candidate.motor,
                               estimator=candidate.estimator, controller=controller).validate()


def maneuver_time(robot: Robot, study: dict) -> float:
    """The study's maneuver time T [s] on ``robot`` (the resolved scenario's)."""
    return FlightScenario.from_robot(robot, **study.get("scenario", {})).resolved().maneuver_time


def candidate_study(study: dict, candidate: Candidate, duration: float) -> dict:
    """``study`` with the candidate's gains: with a bandwidth, ``gains_for_duration(duration,
    bandwidth)`` (``duration`` the maneuver time [s], as ``drake-tail montecarlo`` forms them
    from the robot file's bandwidth); else the study as it is."""
    if candidate.bandwidth is None:
        return study
    gains = gains_for_duration(duration, bandwidth=float(candidate.bandwidth))
    return dict(study, scenario=dict(study.get("scenario", {}), gains=gains))


def robot_study(robot: Robot, study: dict) -> dict:
    """``study`` with the gains of ``robot``'s ``controller:`` section (``kp``/``kv``, or the
    bandwidth over the study's maneuver time, as ``drake-tail montecarlo --robot`` forms them)
    when the study's scenario gives none; else the study as it is."""
    scenario = study.get("scenario", {})
    c = robot.controller
    if scenario.get("gains") is not None or c is None or (c.kp is None and c.bandwidth is None):
        return study
    if c.kp is not None:
        gains = Gains(kp=float(c.kp), kv=float(c.kv))
    else:
        gains = gains_for_duration(maneuver_time(robot, study), bandwidth=float(c.bandwidth))
    return dict(study, scenario=dict(scenario, gains=gains))


def evaluate(robot: Robot, study: dict, *, max_step: float) -> tuple:
    """``(rows, tasks)``: fly ``robot`` under ``study`` (with the robot's controller gains when
    the study gives none, :func:`robot_study`) on the batch engine (one batch)."""
    tasks = study_tasks(robot, robot_study(robot, study))
    return run_batch_task({"flights": tasks, "max_step": float(max_step)}), tasks


def _gains(study: dict, duration: float):
    return study.get("scenario", {}).get("gains") or gains_for_duration(duration)


def _summary(rows, candidate: Candidate, gains=None, duration: float = math.nan) -> dict:
    ran = [r for r in rows if not r.get("error")]
    successes = sum(bool(r["success"]) for r in rows)
    low, high = wilson_interval(successes, len(rows))

    def peak(key):
        return max((float(r[key]) for r in ran), default=math.nan)

    return {
        "appendage_mass": float(candidate.m1), "size": float(candidate.size),
        "design_mass": float(candidate.design_mass), "gear_ratio": candidate.gear_ratio,
        "motor_name": candidate.motor_name, "motor_mass": float(candidate.motor_mass),
        "estimator_type": "none" if candidate.estimator is None else candidate.estimator.type,
        "estimator_setting": candidate.estimator_setting,
        "estimator_cutoff_hz": estimator_row(candidate.estimator)["estimator_cutoff_hz"],
        "estimator_process_std": estimator_row(candidate.estimator)["estimator_process_std"],
        "bandwidth": (float(candidate.bandwidth) if candidate.bandwidth is not None
                      else None if gains is None else float(math.sqrt(gains.kp) * duration)),
        "kp": None if gains is None else float(gains.kp),
        "kv": None if gains is None else float(gains.kv),
        "samples": len(rows), "successes": successes, "success_rate": successes / len(rows),
        "ci_low": low, "ci_high": high,
        "peak_shaft_torque": peak("peak_shaft_torque"),
        "peak_rotor_speed": peak("peak_rotor_speed"),
        "peak_hinge_torque": peak("peak_torque"), "peak_hinge_rate": peak("peak_hinge_rate"),
        "motor_envelope_exceeded": sum(bool(r["motor_envelope_exceeded"]) for r in ran),
        "pitch_out_of_tolerance": sum(bool(r["pitch_out_of_tolerance"]) for r in ran),
        "rate_out_of_tolerance": sum(bool(r["rate_out_of_tolerance"]) for r in ran),
        "hinge_out_of_range": sum(bool(r["hinge_out_of_range"]) for r in ran),
        "failed_flights": len(rows) - len(ran),
        "demand_ratio": _demand_ratio(ran, candidate),
    }


def _demand_ratio(ran, candidate: Candidate) -> float:
    """The median over the flights of the largest torque asked for over the hinge's stall
    torque (>= 1: the motor clips; the search's slope where every candidate fails)."""
    if not ran or candidate.motor is None:
        return math.nan
    stall = float(candidate.motor.stall_torque) * candidate.gear_ratio
    return float(np.median([float(r["peak_commanded_torque"]) for r in ran]) / stall)


def evaluate_candidate(job: dict) -> dict:
    """The candidate's summary (success rate, Wilson interval, peaks, failure counts, its loop)
    on the per-flight path (:func:`evaluate`): ``job`` = ``{"robot", "candidate", "study",
    "max_step"}``, the study's maneuver time ``"duration"`` [s] optional."""
    candidate = job["candidate"]
    duration = job.get("duration") or maneuver_time(job["robot"], job["study"])
    robot = candidate_robot(job["robot"], candidate)
    study = robot_study(robot, candidate_study(job["study"], candidate, duration))
    rows, _ = evaluate(robot, study, max_step=job["max_step"])
    return _summary(rows, candidate, _gains(study, duration), duration)


def evaluate_population(job: dict) -> list:
    """A :func:`run_tasks` task: the summaries of ``job["candidates"]`` (as
    :func:`evaluate_candidate`'s, number for number) flown together on the study's template
    (:func:`~drake_tail.analysis.batch_population.fly_population`); ``job`` = ``{"robot",
    "candidates", "study", "max_step", "duration", "template"}``."""
    robot, study, duration = job["robot"], job["study"], job["duration"]
    candidates = job["candidates"]
    robots = [candidate_robot(robot, c) for c in candidates]
    studies = [robot_study(r, candidate_study(study, c, duration))
               for r, c in zip(robots, candidates)]
    designs = list(zip(robots, studies))
    rows = fly_population(job["template"], designs, max_step=job["max_step"])
    return [_summary(r, c, _gains(s, duration), duration)
            for r, c, s in zip(rows, candidates, studies)]


def nominal_candidate(robot: Robot, study: dict, budget: Budget) -> tuple:
    """``(candidate, note)``: the paper's sizing of ``robot`` for the study's flight (module
    docstring); ``note`` says what was assumed."""
    size = budget.size_max
    if robot.appendage.type != "tail":
        a = robot.appendage
        return (Candidate(m1=a.m1, size=a.rho, motor=robot.motor, estimator=robot.estimator),
                "a wheel: eq. (14) sizes tails; the nominal wheel is the robot file's")
    s = FlightScenario.from_robot(robot, **study.get("scenario", {})).resolved()
    dtheta = s.touchdown_pitch - s.theta0 - s.body_rate * s.flight_time
    dq = (s.q_min - s.q0) if dtheta > 0 else (s.q_max - s.q0)
    if not math.isfinite(dq):
        dq = -math.pi if dtheta > 0 else math.pi
    m1 = float(tail_mass_or_nan(dtheta, dq, size, robot.body.I0, robot.body.m0))
    note = (f"eq. (14) for dtheta = {dtheta:.4g} rad over the sweep dq = {dq:.4g} rad to the "
            f"stop at l = {size:g} m")
    if not math.isfinite(m1) or m1 > budget.m1_max:
        m1 = budget.m1_max
        note += f": no tail within the budget; the budget's {m1:g} kg"
    return Candidate(m1=m1, size=size, motor=robot.motor, estimator=robot.estimator), note


def pareto_front(records) -> list:
    """The records no other beats on both ``design_mass`` (lower) and ``success_rate``
    (higher), sorted by design mass."""
    ordered = sorted(records, key=lambda r: (r["design_mass"], -r["success_rate"]))
    front, best = [], -math.inf
    for record in ordered:
        if record["success_rate"] > best:
            front.append(record)
            best = record["success_rate"]
    return front


@dataclass
class CodesignResult:
    """The search's outcome: ``best`` (``None`` when no candidate met the target) and
    ``nominal`` summaries, the best robot, every evaluated candidate, the Pareto front, the
    verification of the best on the Drake Diagram, and the optimizer's report."""

    best: "dict | None"
    nominal: dict
    best_robot: "Robot | None"
    nominal_robot: Robot
    nominal_note: str
    candidates: list
    pareto: list
    target: float
    optimizer: dict
    verification: "dict | None" = None
    wall_time: float = 0.0
    best_candidate: "Candidate | None" = None
    files: dict = field(default_factory=dict)


def _decoder(robot: Robot, budget: Budget, *, gear_range, catalog, estimator, bandwidth_range):
    """``(bounds, integrality, decode, encode)``: the search vector's layout and its
    decoding."""
    bounds = [(budget.m1_min_fraction * budget.m1_max, budget.m1_max),
              (budget.size_min_fraction * budget.size_max, budget.size_max)]
    integrality = [False, False]
    if catalog:
        bounds.append((0, len(catalog) - 1))
        integrality.append(True)
    elif gear_range is not None:
        bounds.append((math.log10(gear_range[0]), math.log10(gear_range[1])))
        integrality.append(False)
    if bandwidth_range is not None:
        bounds.append((math.log10(bandwidth_range[0]), math.log10(bandwidth_range[1])))
        integrality.append(False)
    tuned = estimator is not None and estimator.type != "none"
    if tuned:
        lo, hi = ESTIMATOR_RANGES[estimator.type]
        bounds.append((math.log10(lo), math.log10(hi)))
        integrality.append(False)

    def decode(x) -> Candidate:
        x = list(x)
        m1, size = float(x[0]), float(x[1])
        motor, mass, name = robot.motor, 0.0, ""
        j = 2
        if catalog:
            option = catalog[int(round(x[j]))]
            base = robot.motor or MotorSpec()
            motor = dataclasses.replace(base, stall_torque=option.stall_torque,
                                        free_speed=option.free_speed,
                                        rotor_inertia=option.rotor_inertia,
                                        gear_ratio=option.gear_ratio)
            mass, name = option.mass, option.name
            j += 1
        elif gear_range is not None:
            motor = dataclasses.replace(robot.motor, gear_ratio=float(10.0 ** x[j]))
            j += 1
        bandwidth = None
        if bandwidth_range is not None:
            bandwidth = float(10.0 ** x[j])
            j += 1
        spec = estimator
        if tuned:
            setting = float(10.0 ** x[j])
            key = "cutoff_hz" if estimator.type == "lowpass" else "process_std"
            spec = dataclasses.replace(estimator, **{key: setting})
        return Candidate(m1=m1, size=size, motor=motor, estimator=spec, motor_mass=mass,
                         motor_name=name, bandwidth=bandwidth)

    def encode(candidate: Candidate, bandwidth: float):
        """The search vector of ``candidate`` (its loop's bandwidth ``bandwidth``) clipped into
        the bounds (``None`` with a catalog: the robot's own motor is no catalog option)."""
        if catalog:
            return None
        x = [candidate.m1, candidate.size]
        if gear_range is not None:
            x.append(math.log10(candidate.gear_ratio))
        if bandwidth_range is not None:
            x.append(math.log10(bandwidth))
        if tuned:
            x.append(math.log10(candidate.estimator_setting))
        return np.array([min(max(v, lo), hi) for v, (lo, hi) in zip(x, bounds)])

    return bounds, integrality, decode, encode


def codesign(robot: Robot, *, study: dict, budget: Budget, target: float = 0.99,
             gear_range: "tuple | None" = None, catalog: "list | None" = None,
             estimator: "EstimatorSpec | None" = None,
             bandwidth_range: "tuple | None" = BANDWIDTH_RANGE, include=None,
             max_candidates: int = 240,
             popsize: int = 6, seed: int = 0, max_step: float = 5e-4, verify: int = 0,
             scheduler=None, processes: "int | None" = None,
             progress: bool = False) -> CodesignResult:
    """Search the lightest design of ``robot`` meeting ``target`` (module docstring).

    Args:
        robot: the robot file's robot (body, appendage type and hinge offset, hinge range,
            motor; its estimator unless ``estimator`` is given).
        study: the uncertainty: :func:`~drake_tail.analysis.monte_carlo.monte_carlo_tasks`'s
            options (``samples``, ``seed``,
            ``noise_levels`` with one level [rad], ``model_error``, ``rate_error``,
            ``rate_error_abs`` [rad/s], ``distribution``, ``tolerance`` [rad],
            ``rate_tolerance`` [rad/s]) and ``scenario``: the flight's FlightScenario fields.
        budget: the appendage's largest mass and size.
        target: the success rate the Wilson lower bound must reach, in (0, 1).
        gear_range: ``(low, high)`` gear ratios searched on the robot's motor (``None``: keep
            its ratio); ignored with ``catalog``.
        catalog: :class:`~drake_tail.io.motor_catalog.CatalogOption` list to choose from.
        estimator: the loop's estimator whose setting is searched (default the robot's).
        bandwidth_range: ``(low, high)`` of the controller's bandwidth wn T searched
            (dimensionless, within 0.1 .. 1000; ``None``: the study's gains, ``scenario["gains"]``
            or the robot's ``controller:`` or the default bandwidth 10, for every candidate).
            While it is searched the rate noise is the sensor's, the same for every candidate:
            ``scenario["rate_noise_scale"]``, else the robot's ``sensor.rate_noise_scale``,
            else the nominal loop's sqrt(kp) [1/s] (reported as
            ``optimizer["rate_noise_scale"]``). A rate noise held at a value is written in the
            best and nominal robots' ``sensor:`` section, so that ``drake-tail montecarlo
            --robot`` re-flies a design under the same noise.
        include: :class:`Candidate` designs evaluated with the nominal one, outside the
            optimizer's count, and eligible as the best (e.g. another search's best).
        max_candidates: the most candidates evaluated (the population times the generations;
            at least scipy's smallest population, 5).
        popsize: differential evolution's population per search variable (fewer when
            ``max_candidates`` cannot hold one generation of it).
        seed: the optimizer's seed (the study's draws have their own, ``study["seed"]``).
        max_step: the batch engine's RK4 step [s].
        verify: re-fly this many of the best design's samples on the Drake Diagram.
        scheduler, processes, progress: as :func:`~drake_tail.analysis.parallel.run_tasks`.

    Raises:
        CodesignError: bad inputs (``field`` names them).
    """
    start = time.perf_counter()
    budget.check()
    if not (0 < target < 1):
        raise CodesignError(f"target = {target}: accepted range 0 < target < 1",
                            field="target_success")
    samples = int(study.get("samples", 0))
    floor = wilson_floor_samples(target)
    if samples < floor:
        raise CodesignError(
            f"samples = {samples}: even {samples}/{samples} successes give a 95 % Wilson lower "
            f"bound of {wilson_interval(samples, samples)[0]:.4g} < target {target:g}; need at "
            f"least {floor} flights per candidate", field="samples")
    if len(tuple(study.get("noise_levels", ()))) != 1:
        raise CodesignError("noise_levels: the co-design flies one noise level",
                            field="noise_levels")
    if robot.motor is None and not catalog:
        raise CodesignError("motor: the robot file has no motor; give it one or a catalog",
                            field="motor")
    if gear_range is not None and not catalog:
        lo, hi = (float(v) for v in gear_range)
        if not (0 < lo < hi <= 1e4):
            raise CodesignError(f"gear_range = {gear_range}: need 0 < low < high <= 1e4",
                                field="gear_range")
    if bandwidth_range is not None:
        try:
            lo, hi = (float(v) for v in bandwidth_range)
        except (TypeError, ValueError):
            raise CodesignError(f"bandwidth_range = {bandwidth_range!r}: give (low, high)",
                                field="bandwidth_range") from None
        b = BOUNDS["bandwidth"]
        if not (b.contains(lo) and b.contains(hi) and lo < hi):
            raise CodesignError(f"bandwidth_range = {bandwidth_range}: need {b.low:g} <= low < "
                                f"high <= {b.high:g}", field="bandwidth_range")
    if not (isinstance(max_candidates, (int, np.integer)) and max_candidates >= 2):
        raise CodesignError(f"max_candidates = {max_candidates!r}: accepted range >= 2",
                            field="max_candidates")
    estimator = robot.estimator if estimator is None else estimator
    base = dataclasses.replace(robot, estimator=estimator)
    study = robot_study(base, study)
    duration = maneuver_time(base, study)
    scenario = study.get("scenario", {})
    rate_scale = scenario.get("rate_noise_scale")
    if rate_scale is None and base.sensor is not None:
        rate_scale = base.sensor.rate_noise_scale
    if bandwidth_range is not None and rate_scale is None:
        # the sensor's rate noise, not the candidate's sqrt(kp): a lower bandwidth must not
        # buy a better gyro
        rate_scale = math.sqrt(_gains(study, duration).kp)
    if rate_scale is not None:  # held for every candidate, and written in their robot files
        rate_scale = float(rate_scale)
        study = dict(study, scenario=dict(scenario, rate_noise_scale=rate_scale))
        base = dataclasses.replace(base, sensor=SensorSpec(rate_noise_scale=rate_scale))
    bounds, integrality, decode, encode = _decoder(base, budget, gear_range=gear_range,
                                                   catalog=catalog, estimator=estimator,
                                                   bandwidth_range=bandwidth_range)
    job = {"robot": base, "study": study, "max_step": float(max_step), "duration": duration,
           "template": study_template(base, study)}
    nominal, note = nominal_candidate(base, study, budget)
    records, cache = [], {}
    parts = _parts(scheduler, processes)

    def run(candidates, label):
        size = -(-len(candidates) // min(parts, len(candidates)))  # ceil: one task per process
        jobs = [dict(job, candidates=candidates[i:i + size])
                for i in range(0, len(candidates), size)]
        return [summary for part in run_tasks(evaluate_population, jobs, scheduler=scheduler,
                                              processes=processes, progress=progress,
                                              label=label)
                for summary in part]

    include = list(include or ())
    nominal_summary, *included = evaluate_population(dict(job, candidates=[nominal, *include]))
    popsize = max(1, min(int(popsize), max_candidates // len(bounds)))
    population = max(5, popsize * len(bounds))  # scipy's smallest population is 5
    generations = max(0, max_candidates // population - 1)

    def score(summary):
        if summary["ci_low"] >= target:
            return summary["design_mass"] / (budget.m1_max + _largest_motor_mass(catalog))
        demand = summary["demand_ratio"]
        demand = 10.0 if not math.isfinite(demand) else min(demand, 10.0)
        return 2.0 + (target - summary["ci_low"]) + 0.01 * demand

    def mapper(func, xs):
        xs = [np.asarray(x, dtype=float) for x in xs]
        fresh = [x for x in xs if tuple(x) not in cache]
        if fresh:
            candidates = [decode(x) for x in fresh]
            for x, c, summary in zip(fresh, candidates,
                                     run(candidates, f"generation of {len(fresh)} candidates")):
                summary = dict(summary, score=score(summary), generation=generation[0])
                cache[tuple(x)] = summary
                records.append(summary)
                summary["_candidate"] = c
        generation[0] += 1
        return [func(x) for x in xs]

    generation = [0]

    def objective(x):
        return cache[tuple(np.asarray(x, dtype=float))]["score"]

    start_at = encode(nominal, nominal_summary["bandwidth"])
    result = differential_evolution(
        objective, bounds, popsize=popsize, maxiter=generations, seed=seed, polish=False,
        updating="deferred", workers=mapper, integrality=integrality, tol=0.0, atol=0.0,
        init="latinhypercube", x0=start_at)
    nominal_record = dict(nominal_summary, score=score(nominal_summary), generation=-1,
                          _candidate=nominal)
    extra = [dict(r, score=score(r), generation=-1, _candidate=c)
             for r, c in zip(included, include)]
    records = extra + records
    feasible = [r for r in records + [nominal_record] if r["ci_low"] >= target]
    best = min(feasible, key=lambda r: (r["design_mass"], -r["ci_low"])) if feasible else None
    best_robot = None if best is None else candidate_robot(base, best["_candidate"])
    verification = None
    if verify and best_robot is not None:
        verification = verify_design(best_robot, candidate_study(study, best["_candidate"],
                                                                 duration),
                                     count=verify, max_step=max_step,
                                     scheduler=scheduler, processes=processes,
                                     progress=progress)
    public = [{k: v for k, v in r.items() if k != "_candidate"} for r in records]

    def strip(record):
        return None if record is None else {k: v for k, v in record.items() if k != "_candidate"}

    return CodesignResult(
        best=strip(best), nominal=nominal_summary, best_robot=best_robot,
        best_candidate=None if best is None else best["_candidate"],
        nominal_robot=candidate_robot(base, nominal), nominal_note=note, candidates=public,
        pareto=pareto_front(public), target=float(target),
        optimizer={"method": "scipy.optimize.differential_evolution", "population": population,
                   "generations": generations, "evaluated": len(records),
                   "message": str(result.message), "seed": int(seed),
                   "variables": _variable_names(base, catalog, gear_range, estimator,
                                                bandwidth_range),
                   "bandwidth_range": None if bandwidth_range is None else list(bandwidth_range),
                   "rate_noise_scale": study.get("scenario", {}).get("rate_noise_scale")},
        verification=verification, wall_time=time.perf_counter() - start)


def _parts(scheduler, processes) -> int:
    """Tasks per generation: one per local process (two on a scheduler, whose workers share
    them)."""
    if scheduler is not None:
        return 2
    return max(1, int(processes) if processes is not None else max_processes() // 4)


def _largest_motor_mass(catalog) -> float:
    return max((o.mass for o in catalog), default=0.0) if catalog else 0.0


def _variable_names(robot, catalog, gear_range, estimator, bandwidth_range) -> list:
    names = ["m1", "rho" if robot.appendage.type == "wheel" else "l"]
    if catalog:
        names.append("catalog_option")
    elif gear_range is not None:
        names.append("log10_gear_ratio")
    if bandwidth_range is not None:
        names.append("log10_bandwidth")
    if estimator is not None and estimator.type != "none":
        names.append("log10_" + ("cutoff_hz" if estimator.type == "lowpass" else "process_std"))
    return names


def verify_design(robot: Robot, study: dict, *, count: int, max_step: float, scheduler=None,
                  processes=None, progress=False) -> dict:
    """Re-fly ``count`` of ``robot``'s samples under ``study`` on the Drake Diagram (the
    worst touchdown pitch error and seeded random ones) with montecarlo's comparison
    (:func:`~drake_tail.analysis.monte_carlo.verify_against_drake`)."""
    rows, tasks = evaluate(robot, study, max_step=max_step)
    indices = select_for_verification(rows, count, seed=int(study.get("seed", 0)))
    return verify_against_drake(rows, tasks, indices, scheduler=scheduler, processes=processes,
                                progress=progress)
