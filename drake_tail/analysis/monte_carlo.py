"""Monte Carlo robustness studies of the flight phase (beyond the paper): model error, lift-off
rate error and measurement noise against the touchdown pitch.

Per sample, the controller's m1, l (tail) or rho (wheel), I0 and r are each multiplied by
``(1 + e)``, ``e`` uniform in ``[-level, level]`` or normal with std ``level``, and the lift-off
rate gets its own relative error. ``numpy.random.default_rng(seed)`` makes the per-sample seeds up
front (:func:`sample_seeds`); each sample draws its errors and its noise seed from its own
generator and shares them with every appendage and noise level (common random numbers), so
results depend neither on scheduling nor on the number of samples. The noise sequence itself is
drawn from the noise seed (:func:`drake_tail.drake.sensing.noise_sequence`), identically for both
engines.

**Engines.** ``"batch"`` (default) flies chunks of samples at once on the reduced model
(:mod:`drake_tail.analysis.batch`: the same loop, noise, delay, motor envelope and touchdown as
the Diagram, ~1e-10 rad apart); ``"drake"`` flies each sample on the Drake flight Diagram
(:func:`drake_tail.drake.flight.simulate_flight`). Either way the tasks (chunks of
``chunk_size`` flights, or single flights) run through
:func:`drake_tail.analysis.parallel.run_tasks` (local process pool or Dask), and a flight that
cannot be built or integrated is a failed row, not a crash. ``verify=K`` re-flies K batch samples
(the worst touchdown pitch error and K - 1 seeded random ones) on the Diagram and reports the
largest differences.

**Verdict** (:func:`flight_verdict`): a flight succeeds when |touchdown pitch error| <
``tolerance``, |touchdown body rate| < ``rate_tolerance``, the motor never left its envelope (no
request was clipped) and the hinge stayed in its range; each failed condition is counted.

:func:`monte_carlo` computes; :func:`drake_tail.apps.montecarlo.run_monte_carlo` also writes the
tables and plots.
"""

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from drake_tail.analysis.batch import DEFAULT_MAX_STEP, simulate_batch
from drake_tail.analysis.batch_inputs import batch_from_scenarios, true_liftoff_rate
from drake_tail.analysis.parallel import run_tasks
from drake_tail.drake.controllers import ControllerConfigurationError, check_body_angle_plan
from drake_tail.drake.flight import DIVERGED_RATE, FAILURE_CAUSES, simulate_flight
from drake_tail.drake.flight_scenario import (
    DEFAULT_RATE_TOLERANCE,
    FlightScenario,
    estimator_row,
)
from drake_tail.model import bounds
from drake_tail.model.constants import DEFAULT_CHUNK_SIZE, ENGINES
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import DEFAULT_TOLERANCE, FlightError, flight_time
from drake_tail.model.params import TemplateParams, paper_preset

__all__ = ["DISTRIBUTIONS", "ERROR_NAMES", "ENGINES", "DEFAULT_CHUNK_SIZE",
           "perturbed_params", "monte_carlo_tasks", "sample_seeds",
           "sample_draws", "flight_verdict", "run_flight_task", "run_batch_task",
           "select_for_verification", "verify_against_drake", "MonteCarloResult",
           "success_statistics", "monte_carlo", "SMALLEST_RELATIVE_ERROR", "WALL_TIME_BASE",
           "WALL_TIME_PER_SECOND", "flight_wall_time"]
DISTRIBUTIONS = ("uniform", "normal")
ERROR_NAMES = ("e_m1", "e_size", "e_I0", "e_r", "e_rate")


def perturbed_params(params: TemplateParams, *, e_m1: float = 0.0, e_size: float = 0.0,
                     e_I0: float = 0.0, e_r: float = 0.0) -> TemplateParams:
    """``params`` with m1, the size (l for a tail, rho for a wheel), I0 and r each multiplied by
    ``(1 + e)``. A wheel's I1 scales as m1 rho^2; a tail's I1 is kept."""
    p = params
    changes = dict(m1=p.m1 * (1 + e_m1), I0=p.I0 * (1 + e_I0), r=p.r * (1 + e_r))
    if p.appendage == "tail":
        changes["l"] = p.l * (1 + e_size)
    else:
        changes["rho"] = p.rho * (1 + e_size)
        changes["I1"] = p.I1 * (1 + e_m1) * (1 + e_size) ** 2
    return p.replace(**changes)


#: The smallest relative error a draw may have: at -1 a parameter would vanish. A draw below it
#: is refused up front (:func:`monte_carlo_tasks`), never clipped.
SMALLEST_RELATIVE_ERROR = -0.99


def _draw(rng, distribution, level):
    e = rng.uniform(-1.0, 1.0) if distribution == "uniform" else rng.normal()
    return float(level * e)


def monte_carlo_tasks(*, samples: int = 20, seed: int = 0, appendages=("tail", "wheel"),
                      noise_levels=(0.0, 0.005, 0.01, 0.02, 0.04), model_error: float = 0.1,
                      rate_error: float = 0.1, rate_error_abs: float = 0.0,
                      distribution: str = "uniform", designs: "dict | None" = None,
                      tolerance: float = DEFAULT_TOLERANCE,
                      rate_tolerance: float = DEFAULT_RATE_TOLERANCE,
                      **scenario_fields) -> list:
    """The task list of a Monte Carlo study (plain dicts, picklable, one flight each).

    Per sample ``i`` the relative errors ``e_m1, e_size, e_I0, e_r`` of the controller's model
    (level ``model_error``), ``e_rate`` of the lift-off rate (level ``rate_error``), a noise seed
    and ``e_rate_abs`` [rad/s], an absolute lift-off rate error (level ``rate_error_abs``), are
    drawn from ``distribution`` (``"uniform"`` in [-level, level] or ``"normal"`` with std level,
    relative errors clipped at -0.99), all up front from the sample's own generator seeded by
    :func:`sample_seeds`; sample ``i`` uses them for every appendage and noise level (common
    random numbers), and its draws do not depend on ``samples``. The true lift-off rate is
    ``body_rate (1 + e_rate) + e_rate_abs``.

    Args:
        samples: samples per (appendage, noise level), >= 1.
        seed: the study's seed.
        appendages: ``"tail"`` and/or ``"wheel"``.
        noise_levels: angle-noise stds [rad] (see :class:`FlightScenario`).
        model_error, rate_error: relative error levels (>= 0).
        rate_error_abs: absolute lift-off rate error level [rad/s] (>= 0).
        designs: ``{appendage: TemplateParams}`` plant designs (default the paper's presets).
        tolerance: success tolerance on |touchdown pitch error| [rad].
        rate_tolerance: success tolerance on |touchdown body rate| [rad/s].
        **scenario_fields: other :class:`FlightScenario` fields (phase, control_rate, delay,
            torque_limit, q_min, q_max, ...), shared by every flight.

    Returns:
        Tasks for :func:`run_flight_task`, in the order appendage, noise level, sample.
    """
    if not (isinstance(samples, (int, np.integer)) and samples >= 1):
        raise FlightError(f"samples = {samples!r}: accepted range >= 1 (an integer)",
                          field="samples")
    if distribution not in DISTRIBUTIONS:
        raise FlightError(f"distribution: {distribution!r}; accepted: {', '.join(DISTRIBUTIONS)}",
                          field="distribution")
    for name, value in (("model_error", model_error), ("rate_error", rate_error),
                        ("rate_error_abs", rate_error_abs)):
        bounds.check(name, value, error=FlightError)
    for name, value in (("tolerance", tolerance), ("rate_tolerance", rate_tolerance)):
        if not (math.isfinite(value) and value >= 0):
            raise FlightError(f"{name} = {value}: accepted range >= 0", field=name)
    appendages = tuple(appendages)
    if not appendages or any(a not in ("tail", "wheel") for a in appendages):
        raise FlightError(f"appendages = {appendages!r}: accepted 'tail' and/or 'wheel'",
                          field="appendages")
    noise_levels = tuple(noise_levels)
    bounds.check_count("noise_levels", len(noise_levels), error=FlightError)
    noise_levels = tuple(bounds.check("noise", v, name="noise_levels", error=FlightError)
                         for v in noise_levels)
    unknown = set(scenario_fields) - {f.name for f in dataclasses.fields(FlightScenario)}
    unknown |= {"params", "controller_params", "noise", "seed", "liftoff_rate_error",
                "liftoff_rate_offset"} & set(scenario_fields)
    if unknown:
        raise FlightError(f"unknown or reserved scenario fields: {', '.join(sorted(unknown))}",
                          field=sorted(unknown)[0])
    designs = dict(designs or {})
    for appendage in appendages:
        designs.setdefault(appendage, paper_preset(appendage))
    for appendage in appendages:
        bounds.check_design(designs[appendage], error=FlightError, name=lambda f: f"designs.{f}")
    draws = [sample_draws(sample_seed, distribution, model_error, rate_error, rate_error_abs)
             for sample_seed in sample_seeds(seed, samples)]
    for i, (_, e, _) in enumerate(draws):
        for name in ERROR_NAMES:
            if e[name] < SMALLEST_RELATIVE_ERROR:
                level = "rate_error" if name == "e_rate" else "model_error"
                raise FlightError(
                    f"{level} = {rate_error if level == 'rate_error' else model_error:g}: sample "
                    f"{i} draws {name} = {e[name]:.3g}, below {SMALLEST_RELATIVE_ERROR:g} (a "
                    f"parameter would vanish or turn negative; a draw is never clipped); "
                    f"accepted: a level whose {distribution} draws stay above "
                    f"{SMALLEST_RELATIVE_ERROR:g}", field=level)
    tasks = []
    for appendage in appendages:
        plant = designs[appendage]
        for noise in noise_levels:
            for i, (sample_seed, e, noise_seed) in enumerate(draws):
                scenario = FlightScenario(
                    params=plant,
                    controller_params=perturbed_params(plant, e_m1=e["e_m1"],
                                                       e_size=e["e_size"], e_I0=e["e_I0"],
                                                       e_r=e["e_r"]),
                    noise=noise, seed=noise_seed, liftoff_rate_error=e["e_rate"],
                    liftoff_rate_offset=e["e_rate_abs"], **scenario_fields)
                tasks.append({"sample": i, "study_seed": int(seed), "sample_seed": sample_seed,
                              "distribution": distribution, "model_error": float(model_error),
                              "rate_error": float(rate_error),
                              "rate_error_abs": float(rate_error_abs), **e,
                              "tolerance": float(tolerance),
                              "rate_tolerance": float(rate_tolerance), "scenario": scenario})
    return tasks


def sample_seeds(seed: int, samples: int) -> list:
    """The per-sample seeds of a study: ``numpy.random.default_rng(seed)`` draws them up front
    (sample i's seed does not depend on how many samples follow)."""
    rng = np.random.default_rng(seed)
    return [int(rng.integers(0, 2 ** 63)) for _ in range(samples)]


def sample_draws(sample_seed, distribution, model_error, rate_error, rate_error_abs=0.0):
    """One sample's errors (dict: the relative ``ERROR_NAMES`` and ``e_rate_abs`` [rad/s]) and
    noise seed, from its own generator (``e_rate_abs`` is drawn last, so adding it left the
    other draws as they were)."""
    rng = np.random.default_rng(sample_seed)
    e = {name: _draw(rng, distribution, rate_error if name == "e_rate" else model_error)
         for name in ERROR_NAMES}
    noise_seed = int(rng.integers(0, 2 ** 32))
    u = rng.uniform(-1.0, 1.0) if distribution == "uniform" else rng.normal()
    e["e_rate_abs"] = float(rate_error_abs * u)
    return sample_seed, e, noise_seed


def flight_verdict(*, touchdown_pitch_error, touchdown_body_rate, hinge_in_range,
                   motor_envelope_exceeded, tolerance, rate_tolerance) -> dict:
    """The success verdict of one flight and its causes (the criteria of
    :meth:`drake_tail.drake.flight.FlightResult.failure_causes`): ``success``,
    ``pitch_out_of_tolerance`` (not |pitch error| < ``tolerance`` [rad]),
    ``rate_out_of_tolerance`` (not |body rate| < ``rate_tolerance`` [rad/s]),
    ``motor_envelope_exceeded`` (a request was clipped), ``hinge_out_of_range``, and
    ``failure_cause``: the :data:`~drake_tail.drake.flight.FAILURE_CAUSES` that hold, joined by
    ``+`` (``""`` on success)."""
    flags = {"pitch_out_of_tolerance": not abs(touchdown_pitch_error) < tolerance,
             "rate_out_of_tolerance": not abs(touchdown_body_rate) < rate_tolerance,
             "motor_envelope_exceeded": bool(motor_envelope_exceeded),
             "hinge_out_of_range": not hinge_in_range}
    cause = "+".join(name for name, flag in zip(FAILURE_CAUSES, flags.values()) if flag)
    return {"success": not cause, **flags, "failure_cause": cause}


#: Summary entries that are not table cells (the units block, the causes as a list).
_NOT_IN_ROWS = ("units", "failure_causes")


def _failed_row(row, scenario, err):
    row.update(scenario.as_row())
    row.update(success=False, pitch_out_of_tolerance=False, rate_out_of_tolerance=False,
               motor_envelope_exceeded=False, hinge_out_of_range=False, failure_cause="error",
               error=f"{type(err).__name__}: {err}")
    return row


#: The outputs a flight's verdict and statistics read: a non-finite one makes the flight a failed
#: row (it could not be computed), never a number in a table.
_COMPUTED = ("touchdown_pitch_error", "touchdown_body_rate", "peak_torque")


def _finish_row(row, inputs, summary, task):
    """``row`` + the scenario's inputs, then the summary's outputs (inputs first, as
    :meth:`FlightResult.as_row`), then the verdict."""
    for key in _COMPUTED:
        value = summary.get(key)
        if value is not None and not math.isfinite(float(value)):
            row.update(inputs)
            return _failed_row(row, task["scenario"], FlightError(
                f"{key} = {value}: the flight could not be computed (a non-finite output)"))
    row.update(inputs)
    for key, value in summary.items():
        if key not in _NOT_IN_ROWS:
            row.setdefault(key, value)
    row.update(flight_verdict(
        touchdown_pitch_error=row["touchdown_pitch_error"],
        touchdown_body_rate=row["touchdown_body_rate"], hinge_in_range=row["hinge_in_range"],
        motor_envelope_exceeded=row["motor_envelope_exceeded"], tolerance=task["tolerance"],
        rate_tolerance=task["rate_tolerance"]), error="")
    return row


#: The wall-time guard of one Drake flight of a study [s]: this base plus
#: :data:`WALL_TIME_PER_SECOND` per simulated second (a flight takes 1-10 s on a loaded 2-core
#: machine). Past it the flight is a failed row naming the guard, never a study that hangs.
WALL_TIME_BASE = 120.0
WALL_TIME_PER_SECOND = 600.0


def flight_wall_time(scenario) -> float:
    """The wall-time guard [s] of one Drake flight of a study (derived from its flight time)."""
    try:
        t = scenario.flight_time
    except DrakeTailError:
        t = 0.0
    return WALL_TIME_BASE + WALL_TIME_PER_SECOND * t


def run_flight_task(task: dict) -> dict:
    """Fly one Monte Carlo task (:func:`monte_carlo_tasks`) on the Drake Diagram and return its
    flat table row: the task's inputs, every scenario input, the summary and the verdict
    (:func:`flight_verdict`). A flight that cannot be built or integrated is a failure with its
    message in ``error``. Flights run on the process's cached Diagram
    (``simulate_flight(..., reuse=True)``: one URDF parse per worker)."""
    row = {key: value for key, value in task.items() if key != "scenario"}
    row["engine"] = "drake"
    scenario = task["scenario"]
    try:
        result = simulate_flight(scenario, reuse=True, wall_time=flight_wall_time(scenario))
    except (DrakeTailError, RuntimeError) as err:  # StepBudgetError: over its guard
        return _failed_row(row, scenario, err)
    return _finish_row(row, result.scenario.as_row(),
                       result.summary(task["tolerance"], task["rate_tolerance"]), task)


def run_batch_task(chunk: dict) -> list:
    """Fly a chunk of Monte Carlo tasks at once on the batch engine
    (:func:`drake_tail.analysis.batch.simulate_batch`, RK4 step ``chunk["max_step"]``) and
    return their rows, with the same columns as :func:`run_flight_task`'s (no wall time: a
    row does not depend on the chunk it ran in). A flight whose plan the controller refuses is a
    failed row, as on the Diagram, and so is one whose loop diverges
    (:data:`~drake_tail.drake.flight.DIVERGED_RATE`)."""
    tasks = chunk["flights"]
    rows, flying, scenarios = [], [], []
    for task in tasks:
        row = {key: value for key, value in task.items() if key != "scenario"}
        row["engine"] = "batch"
        rows.append(row)
        try:
            s = task["scenario"].resolved()
            check_body_angle_plan(s.controller_params, q0=s.q0,
                                  dtheta=s.touchdown_pitch - s.theta0,
                                  h0=float(s.params.M11(s.q0) * s.body_rate))
        except (FlightError, ControllerConfigurationError) as err:
            _failed_row(row, task["scenario"], err)
            continue
        flying.append(len(rows) - 1)
        scenarios.append(s)
    if not scenarios:
        return rows
    batch = batch_from_scenarios(scenarios, resolved=True)
    result = simulate_batch(batch, max_step=chunk["max_step"])
    for j, (index, s) in enumerate(zip(flying, scenarios)):
        if np.isfinite(result.diverged_time[j]):  # as the Drake flight: an error, no landing
            _failed_row(rows[index], tasks[index]["scenario"], FlightError(
                f"the closed loop diverged: a body or hinge rate passed {DIVERGED_RATE:g} rad/s "
                f"at t = {result.diverged_time[j]:.6g} s (batch engine)"))
            continue
        _finish_row(rows[index], _scenario_row(s, batch.kp[j], batch.kv[j]),
                    _batch_summary(s, result, j, tasks[index]), tasks[index])
    return rows


def _scenario_row(s, kp, kv) -> dict:
    """:meth:`FlightScenario.as_row` of the resolved scenario ``s`` with its gains (without
    resolving it again: the batch engine writes thousands of rows)."""
    row = {"appendage": s.params.appendage}
    for prefix, params in (("plant", s.params), ("ctrl", s.controller_params)):
        for f in dataclasses.fields(params):
            if f.name != "appendage":
                row[f"{prefix}_{f.name}"] = getattr(params, f.name)
    for f in dataclasses.fields(s):
        if f.name not in ("params", "controller_params", "gains", "motor", "estimator"):
            row[f.name] = getattr(s, f.name)
    row.update(estimator_row(s.estimator))
    if s.motor is not None:
        for f in dataclasses.fields(s.motor):
            row[f"motor_{f.name}"] = getattr(s.motor, f.name)
    row["kp"], row["kv"] = float(kp), float(kv)
    return row


def _batch_summary(s, r, j, task) -> dict:
    """The :meth:`FlightResult.summary` fields of flight ``j`` of the batch result ``r`` (no
    wall time; no stop was hit: the batch engine has no enforced stops)."""
    t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
    motor = s.motor
    gear = 1.0 if motor is None else motor.gear_ratio
    electrical = motor is not None and motor.has_electrical
    peak_torque, peak_rate = float(r.peak_torque[j]), float(r.peak_hinge_rate[j])
    exceeded = bool(r.motor_envelope_exceeded[j] or r.saturated[j])
    return {
        "phase": s.phase, "appendage": s.params.appendage, "flight_time": t_td,
        "maneuver_time": s.maneuver_time, "touchdown_time": t_td,
        "touchdown_pitch_error": float(r.touchdown_pitch[j] - s.touchdown_pitch),
        "touchdown_pitch": float(r.touchdown_pitch[j]),
        "touchdown_body_rate": float(r.touchdown_body_rate[j]),
        "touchdown_hinge_angle": float(r.touchdown_hinge_angle[j]),
        "touchdown_hinge_rate": float(r.touchdown_hinge_rate[j]),
        "touchdown_com_height": s.touchdown_height,
        "hinge_in_range": bool(r.hinge_in_range[j]),
        "hinge_range_exceeded": not bool(r.hinge_in_range[j]),
        "hinge_range_enforced": False, "hinge_stop_hit": False,
        "hinge_min": float(r.hinge_min[j]), "hinge_max": float(r.hinge_max[j]),
        "q_min": s.q_min, "q_max": s.q_max,
        "peak_torque": peak_torque,
        "peak_commanded_torque": float(r.peak_commanded_torque[j]),
        "peak_shaft_torque": peak_torque / gear, "peak_hinge_rate": peak_rate,
        "peak_rotor_speed": gear * peak_rate,
        "torque_limit": s.torque_limit, "saturated": bool(r.saturated[j]),
        "motor": motor is not None, "gear_ratio": gear,
        "reflected_inertia": float(getattr(s.params, "Jr", 0.0)),
        "motor_envelope_exceeded": exceeded,
        "peak_current": (peak_torque / (gear * motor.torque_constant) if electrical else None),
        "energy": float(r.energy[j]) if electrical else None,
        "controller_clamped": bool(r.controller_clamped[j]),
        "initial_momentum": float(r.h0[j]), "momentum_drift": float(r.momentum_drift[j]),
        "natural_rotation": true_liftoff_rate(s) * t_td,
        "control_rate": s.control_rate, "noise": s.noise, "delay": s.delay,
        "tolerance": task["tolerance"], "rate_tolerance": task["rate_tolerance"],
    }


def chunk_tasks(tasks, chunk_size: int, *, max_step: float = DEFAULT_MAX_STEP) -> list:
    """The batch engine's tasks: consecutive runs of ``chunk_size`` flight tasks."""
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise FlightError(f"chunk_size = {chunk_size!r}: accepted range >= 1 (an integer)",
                          field="chunk_size")
    return [{"flights": tasks[i:i + chunk_size], "max_step": float(max_step)}
            for i in range(0, len(tasks), chunk_size)]


def select_for_verification(rows, count: int, *, seed: int = 0) -> list:
    """Indices of ``count`` rows to re-fly on the Diagram: the largest |touchdown pitch error|
    first, then distinct seeded random ones (``numpy.random.default_rng(seed)``), among the
    flights that ran."""
    if not (isinstance(count, (int, np.integer)) and count >= 0):
        raise FlightError(f"verify = {count!r}: accepted range >= 0 (an integer)",
                          field="verify")
    ran = [i for i, row in enumerate(rows) if not row.get("error")]
    if count == 0 or not ran:
        return []
    worst = max(ran, key=lambda i: abs(rows[i]["touchdown_pitch_error"]))
    others = [i for i in ran if i != worst]
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(others), size=min(count - 1, len(others)), replace=False)
    return [worst] + sorted(others[int(k)] for k in picked)


def verify_against_drake(rows, tasks, indices, *, scheduler=None, processes=None,
                         progress=False) -> dict:
    """Re-fly the flights ``indices`` (of ``tasks``, whose batch rows are ``rows``) on the Drake
    Diagram and compare: the largest |difference| in touchdown pitch [rad], touchdown hinge
    angle [rad] and peak torque [N m], and the number of differing verdicts (success or cause).
    """
    drake_rows = run_tasks(run_flight_task, [tasks[i] for i in indices], scheduler=scheduler,
                           processes=processes, progress=progress, label="verify")
    compared = []
    for index, drake in zip(indices, drake_rows):
        batch = rows[index]
        if drake.get("error"):
            compared.append({"index": index, "error": drake["error"]})
            continue
        compared.append({
            "index": index, "sample": batch["sample"], "appendage": batch["appendage"],
            "noise": batch["noise"],
            "pitch_difference": abs(batch["touchdown_pitch_error"]
                                    - drake["touchdown_pitch_error"]),
            "hinge_difference": abs(batch["touchdown_hinge_angle"]
                                    - drake["touchdown_hinge_angle"]),
            "peak_torque_difference": abs(batch["peak_torque"] - drake["peak_torque"]),
            "same_verdict": (batch["success"] == drake["success"]
                             and batch["failure_cause"] == drake["failure_cause"])})
    ok = [c for c in compared if "error" not in c]

    def largest(key):
        return max((c[key] for c in ok), default=math.nan)

    return {"samples": len(indices), "max_pitch_difference": largest("pitch_difference"),
            "max_hinge_difference": largest("hinge_difference"),
            "max_peak_torque_difference": largest("peak_torque_difference"),
            "verdict_mismatches": sum(not c["same_verdict"] for c in ok),
            "failed": len(compared) - len(ok), "flights": compared}


@dataclass
class MonteCarloResult:
    """The rows of a Monte Carlo study (one per flight), its per-group statistics, the engine,
    the verification against the Diagram (``verify > 0``) and the wall time [s]."""

    rows: list
    statistics: list
    engine: str = "batch"
    verification: "dict | None" = None
    wall_time: float = 0.0
    files: dict = field(default_factory=dict)


def success_statistics(rows) -> list:
    """Per (appendage, noise level): samples, successes, success rate, failed flights, the
    failure causes (counts of flights: ``hinge_out_of_range``, ``motor_envelope_exceeded``,
    ``pitch_out_of_tolerance``, ``rate_out_of_tolerance``; a flight may have several), and the
    touchdown pitch error's mean, std, |max| and 95th percentile of |error| [rad] (over the
    flights that ran)."""
    groups = {}
    for row in rows:
        groups.setdefault((row["appendage"], float(row["noise"])), []).append(row)
    table = []
    for (appendage, noise), members in sorted(groups.items()):
        ran = [r for r in members if not r.get("error")]
        errors = np.array([r["touchdown_pitch_error"] for r in ran], dtype=float)
        torques = [r["peak_torque"] for r in ran]
        successes = sum(bool(r["success"]) for r in members)
        table.append({
            "appendage": appendage, "noise": noise, "samples": len(members),
            "successes": successes, "success_rate": successes / len(members),
            "failed_flights": len(members) - len(ran),
            "hinge_out_of_range": sum(bool(r["hinge_out_of_range"]) for r in ran),
            "motor_envelope_exceeded": sum(bool(r["motor_envelope_exceeded"]) for r in ran),
            "pitch_out_of_tolerance": sum(bool(r["pitch_out_of_tolerance"]) for r in ran),
            "rate_out_of_tolerance": sum(bool(r["rate_out_of_tolerance"]) for r in ran),
            "tolerance": float(members[0]["tolerance"]),
            "rate_tolerance": float(members[0]["rate_tolerance"]),
            "pitch_error_mean": float(np.mean(errors)) if errors.size else None,
            "pitch_error_std": float(np.std(errors)) if errors.size else None,
            "pitch_error_abs_max": float(np.max(np.abs(errors))) if errors.size else None,
            "pitch_error_abs_p95": (float(np.percentile(np.abs(errors), 95)) if errors.size
                                    else None),
            "peak_torque_median": float(np.median(torques)) if ran else None,
            "statistics_note": ("" if ran else f"no statistics: none of the {len(members)} "
                                "flights could be computed (see the error column of "
                                "flights.csv)"),
        })
    return table


def monte_carlo(*, engine: str = "batch", verify: int = 0, chunk_size: int = DEFAULT_CHUNK_SIZE,
                max_step: float = DEFAULT_MAX_STEP, scheduler=None,
                processes: "int | None" = None, progress: bool = True,
                **task_options) -> MonteCarloResult:
    """Run a Monte Carlo study (tasks from :func:`monte_carlo_tasks`, options as there) through
    :func:`drake_tail.analysis.parallel.run_tasks`; compute only (no files).

    Args:
        engine: ``"batch"`` (chunks of ``chunk_size`` flights on the batch engine, RK4 step
            ``max_step`` [s]) or ``"drake"`` (one Diagram flight per task).
        verify: batch engine: re-fly this many samples on the Diagram
            (:func:`select_for_verification`, :func:`verify_against_drake`).
        scheduler, processes, progress: as :func:`~drake_tail.analysis.parallel.run_tasks`.

    Raises:
        FlightError: bad options (``field`` names them).
    """
    if engine not in ENGINES:
        raise FlightError(f"engine: {engine!r}; accepted: {', '.join(ENGINES)}", field="engine")
    if not (isinstance(verify, (int, np.integer)) and verify >= 0):
        raise FlightError(f"verify = {verify!r}: accepted range >= 0 (an integer)",
                          field="verify")
    if verify and engine != "batch":
        raise FlightError("verify: re-flying samples on the Drake Diagram checks the batch "
                          "engine; use engine='batch'", field="verify")
    if not (math.isfinite(max_step) and max_step > 0):
        raise FlightError(f"max_step = {max_step}: accepted range > 0 s", field="max_step")
    tasks = monte_carlo_tasks(**task_options)
    if engine == "batch" and any(t["scenario"].hinge_enforce for t in tasks):
        raise FlightError("engine: enforced hinge stops (hinge_enforce) are a joint limit of "
                          "the Drake plant, which the batch engine does not have; use the "
                          "drake engine", field="engine")
    start = time.perf_counter()
    if engine == "drake":
        rows = run_tasks(run_flight_task, tasks, scheduler=scheduler, processes=processes,
                         progress=progress, label="flights")
    else:
        chunks = chunk_tasks(tasks, chunk_size, max_step=max_step)
        rows = [row for part in run_tasks(run_batch_task, chunks, scheduler=scheduler,
                                          processes=processes, progress=progress,
                                          label=f"chunks of {chunk_size} flights")
                for row in part]
    verification = None
    if verify:
        indices = select_for_verification(rows, verify, seed=task_options.get("seed", 0))
        verification = verify_against_drake(rows, tasks, indices, scheduler=scheduler,
                                            processes=processes, progress=progress)
    return MonteCarloResult(rows=rows, statistics=success_statistics(rows), engine=engine,
                            verification=verification, wall_time=time.perf_counter() - start)
