"""Monte Carlo robustness studies of the flight phase (beyond the paper): model error, lift-off
rate error and measurement noise against the touchdown pitch.

Per sample, the controller's m1, l (tail) or rho (wheel), I0 and r are each multiplied by
``(1 + e)``, ``e`` uniform in ``[-level, level]`` or normal with std ``level``, and the lift-off
rate gets its own relative error. ``numpy.random.default_rng(seed)`` makes the per-sample seeds up
front (:func:`sample_seeds`); each sample draws its errors and its noise seed from its own
generator and shares them with every appendage and noise level (common random numbers), so
results depend neither on scheduling nor on the number of samples. Flights run through
:func:`drake_tail.analysis.parallel.run_tasks` (local process pool or Dask); a flight that fails
to build or integrate is a failed row, not a crash. :func:`monte_carlo` computes;
:func:`drake_tail.apps.montecarlo.run_monte_carlo` also writes the tables and plots.
"""

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from drake_tail.analysis.parallel import run_tasks
from drake_tail.drake.controllers import ControllerConfigurationError
from drake_tail.drake.flight import FlightScenario, simulate_flight
from drake_tail.model.flight_phase import DEFAULT_TOLERANCE, FlightError
from drake_tail.model.params import TemplateParams, paper_preset

__all__ = ["DISTRIBUTIONS", "ERROR_NAMES", "perturbed_params", "monte_carlo_tasks",
           "sample_seeds", "sample_draws", "run_flight_task", "MonteCarloResult",
           "success_statistics", "monte_carlo"]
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


def _draw(rng, distribution, level):
    e = rng.uniform(-1.0, 1.0) if distribution == "uniform" else rng.normal()
    return float(max(level * e, -0.99))  # keep every parameter positive


def monte_carlo_tasks(*, samples: int = 20, seed: int = 0, appendages=("tail", "wheel"),
                      noise_levels=(0.0, 0.005, 0.01, 0.02, 0.04), model_error: float = 0.1,
                      rate_error: float = 0.1, distribution: str = "uniform",
                      designs: "dict | None" = None, tolerance: float = DEFAULT_TOLERANCE,
                      **scenario_fields) -> list:
    """The task list of a Monte Carlo study (plain dicts, picklable, one flight each).

    Per sample ``i`` the relative errors ``e_m1, e_size, e_I0, e_r`` of the controller's model
    (level ``model_error``) and ``e_rate`` of the lift-off rate (level ``rate_error``) are drawn
    from ``distribution`` (``"uniform"`` in [-level, level] or ``"normal"`` with std level,
    clipped at -0.99), and a noise seed, all up front from the sample's own generator seeded by
    :func:`sample_seeds`; sample ``i`` uses them for every appendage and noise level (common
    random numbers), and its draws do not depend on ``samples``.

    Args:
        samples: samples per (appendage, noise level), >= 1.
        seed: the study's seed.
        appendages: ``"tail"`` and/or ``"wheel"``.
        noise_levels: angle-noise stds [rad] (see :class:`FlightScenario`).
        model_error, rate_error: relative error levels (>= 0).
        designs: ``{appendage: TemplateParams}`` plant designs (default the paper's presets).
        tolerance: success tolerance on |touchdown pitch error| [rad].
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
                        ("tolerance", tolerance)):
        if not (math.isfinite(value) and value >= 0):
            raise FlightError(f"{name} = {value}: accepted range >= 0")
    appendages = tuple(appendages)
    if not appendages or any(a not in ("tail", "wheel") for a in appendages):
        raise FlightError(f"appendages = {appendages!r}: accepted 'tail' and/or 'wheel'",
                          field="appendages")
    noise_levels = tuple(float(v) for v in noise_levels)
    if not noise_levels or any(not (math.isfinite(v) and v >= 0) for v in noise_levels):
        raise FlightError(f"noise_levels = {noise_levels!r}: need one or more values >= 0 rad",
                          field="noise_levels")
    unknown = set(scenario_fields) - {f.name for f in dataclasses.fields(FlightScenario)}
    unknown |= {"params", "controller_params", "noise", "seed", "liftoff_rate_error"} & set(
        scenario_fields)
    if unknown:
        raise FlightError(f"unknown or reserved scenario fields: {', '.join(sorted(unknown))}",
                          field=sorted(unknown)[0])
    designs = dict(designs or {})
    for appendage in appendages:
        designs.setdefault(appendage, paper_preset(appendage))
    draws = [sample_draws(sample_seed, distribution, model_error, rate_error)
             for sample_seed in sample_seeds(seed, samples)]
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
                    **scenario_fields)
                tasks.append({"sample": i, "study_seed": int(seed), "sample_seed": sample_seed,
                              "distribution": distribution, "model_error": float(model_error),
                              "rate_error": float(rate_error), **e,
                              "tolerance": float(tolerance), "scenario": scenario})
    return tasks


def sample_seeds(seed: int, samples: int) -> list:
    """The per-sample seeds of a study: ``numpy.random.default_rng(seed)`` draws them up front
    (sample i's seed does not depend on how many samples follow)."""
    rng = np.random.default_rng(seed)
    return [int(rng.integers(0, 2 ** 63)) for _ in range(samples)]


def sample_draws(sample_seed, distribution, model_error, rate_error):
    """One sample's relative errors (dict) and noise seed, from its own generator."""
    rng = np.random.default_rng(sample_seed)
    e = {name: _draw(rng, distribution, rate_error if name == "e_rate" else model_error)
         for name in ERROR_NAMES}
    return sample_seed, e, int(rng.integers(0, 2 ** 32))


def run_flight_task(task: dict) -> dict:
    """Fly one Monte Carlo task (:func:`monte_carlo_tasks`) and return its flat table row: the
    task's inputs, every scenario input, the summary and ``success``. A flight that cannot be
    built or integrated is a failure with its message in ``error``. Flights run on the
    process's cached Diagram (``simulate_flight(..., reuse=True)``: one URDF parse per worker)."""
    row = {key: value for key, value in task.items() if key != "scenario"}
    scenario = task["scenario"]
    try:
        result = simulate_flight(scenario, reuse=True)
    except (FlightError, ControllerConfigurationError, RuntimeError) as err:
        row.update(scenario.as_row())
        row.update(success=False, error=f"{type(err).__name__}: {err}")
        return row
    row.update(result.as_row())
    row.update(success=result.success(task["tolerance"]), error="")
    return row


@dataclass
class MonteCarloResult:
    """The rows of a Monte Carlo study (one per flight) and its per-group statistics."""

    rows: list
    statistics: list
    wall_time: float = 0.0
    files: dict = field(default_factory=dict)


def success_statistics(rows) -> list:
    """Per (appendage, noise level): samples, successes, success rate, failed flights, hinge out
    of range, and the touchdown pitch error's mean, std, |max| and 95th percentile of |error|
    [rad] (over the flights that ran)."""
    groups = {}
    for row in rows:
        groups.setdefault((row["appendage"], float(row["noise"])), []).append(row)
    table = []
    for (appendage, noise), members in sorted(groups.items()):
        ran = [r for r in members if not r.get("error")]
        errors = np.array([r["touchdown_pitch_error"] for r in ran], dtype=float)
        successes = sum(bool(r["success"]) for r in members)
        table.append({
            "appendage": appendage, "noise": noise, "samples": len(members),
            "successes": successes, "success_rate": successes / len(members),
            "failed_flights": len(members) - len(ran),
            "hinge_out_of_range": sum(not r["hinge_in_range"] for r in ran),
            "tolerance": float(members[0]["tolerance"]),
            "pitch_error_mean": float(np.mean(errors)) if errors.size else math.nan,
            "pitch_error_std": float(np.std(errors)) if errors.size else math.nan,
            "pitch_error_abs_max": float(np.max(np.abs(errors))) if errors.size else math.nan,
            "pitch_error_abs_p95": (float(np.percentile(np.abs(errors), 95)) if errors.size
                                    else math.nan),
            "peak_torque_median": (float(np.median([r["peak_torque"] for r in ran]))
                                   if ran else math.nan),
        })
    return table


def monte_carlo(*, scheduler=None, processes: "int | None" = None, progress: bool = True,
                **task_options) -> MonteCarloResult:
    """Run a Monte Carlo study (tasks from :func:`monte_carlo_tasks`, options as there) through
    :func:`drake_tail.analysis.parallel.run_tasks`; compute only (no files)."""
    tasks = monte_carlo_tasks(**task_options)
    start = time.perf_counter()
    rows = run_tasks(run_flight_task, tasks, scheduler=scheduler, processes=processes,
                     progress=progress, label="flights")
    return MonteCarloResult(rows=rows, statistics=success_statistics(rows),
                            wall_time=time.perf_counter() - start)
