"""The landing study: how much the tail or the wheel widens the range of lift-off pitch-rate
errors the robot survives, landing on its feet (the package's answer to the paper's question).

For each appendage (``tail``, ``wheel``, ``none``: the appendage's mass a lump on the hinge) and
each lift-off pitch-rate error ``e`` [rad/s] (the body leaves at the planned rate + e), ``samples``
landings (:func:`~drake_tail.drake.legged.landing.simulate_landing`) differ by their seeded draws
(:func:`~drake_tail.analysis.monte_carlo.sample_draws`: the controller's model error on m1, size,
I0 and r, a uniform rate jitter of +-``rate_jitter`` rad/s on top of ``e``, and the noise seed),
the same for every appendage and error (common random numbers), so the comparison is paired and
reruns are bitwise identical on a pool or on Dask.

**Same robot, same budget.** The tail and the wheel are the paper's pairing: equal inertia about
the hinge, the wheel's radius half the tail's length (so 4x the tail's mass: the paper's 0.5 kg
tail at 0.5 m and 2 kg wheel of 0.25 m), the same hinge position, motor and body. The robot
file's appendage is one of them; :func:`counterpart` makes the other.

**The full robot** (``plant="full"``): the robot file's own model lands in 3D
(:func:`~drake_tail.drake.robot_model.full_landing.simulate_full_landing`, its leg gains
``kp``, ``kd``) with its own appendage or none; the draws are the rate jitter and the noise seed
(the full landing's controller has no model error to draw: ``model_error`` must be 0).

Per point the success rate and its Wilson 95 % interval (``scipy.stats.binomtest``); per
appendage the surviving range: the widest interval of consecutive swept errors containing the
error closest to zero, every point of it at >= 90 % success (``None`` when none is).
"""

import dataclasses
import math

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from scipy.stats import binomtest

from drake_tail.analysis.monte_carlo import perturbed_params, sample_draws, sample_seeds
from drake_tail.analysis.parallel import run_tasks
from drake_tail.drake.legged.landing import simulate_landing
from drake_tail.drake.legged.plant import APPENDAGE_MODES
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.robot_model.full_landing import simulate_full_landing
from drake_tail.io.model_import import prepare_robot_model
from drake_tail.model.constants import DEFAULT_RATE_ERRORS
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import AppendageSpec

__all__ = ["SURVIVAL_LEVEL", "DEFAULT_RATE_ERRORS", "counterpart", "robot_with",
           "landing_tasks", "run_landing_task", "wilson_interval", "surviving_range",
           "landing_study"]

#: The success rate a rate error must reach to be survived.
SURVIVAL_LEVEL = 0.9



def counterpart(appendage: AppendageSpec) -> AppendageSpec:
    """The other appendage of the paper's pairing (equal inertia about the hinge; the wheel's
    radius half the tail's CoM distance): a tail of ``m1``, ``l`` (and ``I1``) becomes a wheel of
    radius ``l / 2`` and mass ``4 (I1 + m1 l^2) / l^2``; a wheel of ``m1``, ``rho`` a point-mass
    tail at ``l = 2 rho`` of mass ``m1 / 4``."""
    if appendage.type == "tail":
        inertia = (appendage.I1 or 0.0) + appendage.m1 * appendage.l ** 2
        rho = appendage.l / 2
        return AppendageSpec(type="wheel", m1=inertia / rho ** 2, r=appendage.r, rho=rho)
    return AppendageSpec(type="tail", m1=appendage.m1 / 4, r=appendage.r, l=2 * appendage.rho,
                         I1=0.0)


def robot_with(robot: Robot, appendage: str) -> Robot:
    """``robot`` with the ``appendage`` (``tail``/``wheel``: its own or its counterpart;
    ``none``: its own, flown as a lump)."""
    if appendage in ("none", robot.appendage.type):
        return robot
    # the robot file's other sections (motor, legs, flight, budget, controller) stay
    return dataclasses.replace(robot, appendage=counterpart(robot.appendage),
                               hinge=None if appendage == "wheel" else robot.hinge).validate()


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple:
    """The Wilson score interval of a success rate (``scipy.stats.binomtest``)."""
    if trials == 0:
        return math.nan, math.nan
    ci = binomtest(int(successes), int(trials)).proportion_ci(confidence_level=confidence,
                                                              method="wilson")
    return float(ci.low), float(ci.high)


def landing_tasks(*, robot: Robot, appendages=("tail", "wheel", "none"),
                  rate_errors=DEFAULT_RATE_ERRORS, samples: int = 4, seed: int = 0,
                  model_error: float = 0.1, rate_jitter: float = 0.1, noise: float = 0.0,
                  distribution: str = "uniform", scenario: "LandingScenario | None" = None,
                  plant: str = "template", kp: "float | None" = None, kd: "float | None" = None,
                  **flight) -> list:
    """The study's tasks (picklable dicts, one landing each), in the order appendage, rate
    error, sample; ``plant="full"`` lands the robot file's model (leg gains ``kp``, ``kd``
    [N m/rad], [N m s/rad]; default the full landing's).

    Raises:
        DrakeTailError: a bad count, appendage, error, level or plant (``field`` names it).
    """
    if plant not in ("template", "full"):
        raise DrakeTailError(f"plant: {plant!r}; accepted: template, full", field="plant")
    if plant == "full":
        if robot.model is None:
            raise DrakeTailError("plant: the full robot's study needs a robot file with a "
                                 "model: section", field="plant")
        own = robot.params().appendage
        for name in appendages:
            if name not in (own, "none"):
                raise DrakeTailError(f"appendages: {name!r}; the full robot lands with its own "
                                     f"appendage ({own}) or none", field="appendages")
        if model_error != 0:
            raise DrakeTailError(f"model_error = {model_error}: the full robot's landing draws "
                                 "no controller model error (accepted: 0)", field="model_error")
    if not (isinstance(samples, int) and 1 <= samples <= 100000):
        raise DrakeTailError(f"samples = {samples!r}: accepted range 1 .. 100000",
                             field="samples")
    for name in appendages:
        if name not in APPENDAGE_MODES:
            raise DrakeTailError(f"appendages: {name!r}; accepted: "
                                 f"{', '.join(APPENDAGE_MODES)}", field="appendages")
    if not rate_errors:
        raise DrakeTailError("rate_errors: give at least one", field="rate_errors")
    for value in rate_errors:
        if not (math.isfinite(value) and abs(value) <= 20.0):
            raise DrakeTailError(f"rate_errors: {value}: accepted range -20 .. 20 rad/s",
                                 field="rate_errors")
    for name, value, high in (("model_error", model_error, 0.9), ("rate_jitter", rate_jitter,
                                                                  10.0), ("noise", noise, 1.0)):
        if not (math.isfinite(value) and 0 <= value <= high):
            raise DrakeTailError(f"{name} = {value}: accepted range 0 .. {high:g}", field=name)
    # Drake's config structs do not pickle: the settings travel as their typed YAML
    scenario = yaml_dump_typed((scenario or LandingScenario()).validate())
    seeds = sample_seeds(seed, samples)
    tasks = []
    for appendage in appendages:
        member = robot_with(robot, appendage)
        for error in rate_errors:
            for index, sample_seed in enumerate(seeds):
                _, e, noise_seed = sample_draws(sample_seed, distribution, model_error, 0.0,
                                                rate_jitter)
                tasks.append({"robot": member, "appendage": appendage, "rate_error": float(error),
                              "sample": index, "errors": e, "noise": noise,
                              "seed": noise_seed, "scenario": scenario, "flight": dict(flight),
                              "plant": plant, "gains": {key: value for key, value in
                                                        (("kp", kp), ("kd", kd))
                                                        if value is not None}})
    return tasks


def _land(task: dict, scenario: LandingScenario):
    """The task's landing: the planar quadruped (its controller's model perturbed by the
    task's draws) or the full robot of the robot file's model."""
    robot, e = task["robot"], task["errors"]
    rate = task["rate_error"] + e["e_rate_abs"]
    if task.get("plant", "template") == "full":
        return simulate_full_landing(
            robot=robot, source=prepare_robot_model(robot.model), appendage=task["appendage"],
            scenario=scenario, noise=task["noise"], seed=task["seed"], liftoff_rate_offset=rate,
            **task["gains"], **task["flight"]).result
    errors = {name: e[name] for name in ("e_m1", "e_size", "e_I0", "e_r")}

    def controller(lumped):
        return perturbed_params(lumped, **errors)

    return simulate_landing(
        robot=robot, appendage=task["appendage"], scenario=scenario,
        controller_params=controller if task["appendage"] != "none" else None,
        noise=task["noise"], seed=task["seed"], liftoff_rate_offset=rate, **task["flight"])


def run_landing_task(task: dict) -> dict:
    """One landing of :func:`landing_tasks` -> a row (inputs and verdict; no wall time, so that
    a seeded study is reproducible bit for bit). A landing that cannot be set up or integrated
    is a failed row naming the error."""
    row = {"appendage": task["appendage"], "rate_error": task["rate_error"],
           "sample": task["sample"], "seed": task["seed"], **task["errors"]}
    try:
        result = _land(task, yaml_load_typed(schema=LandingScenario, data=task["scenario"]))
    except DrakeTailError as err:
        return {**row, "success": False, "failure_causes": "error", "error": str(err)}
    summary = result.summary()
    td = summary["touchdown"]
    return {**row, "success": summary["success"],
            "failure_causes": "+".join(summary["failure_causes"]),
            "first_contact_time": summary["first_contact_time"],
            "touchdown_pitch": td["pitch"], "touchdown_pitch_rate": td["pitch_rate"],
            "final_pitch": summary["final_pitch"],
            "peak_foot_force": summary["peak_foot_force"],
            "peak_joint_torque": summary["peak_joint_torque"], "error": None}


def surviving_range(points) -> "list | None":
    """``[low, high]`` [rad/s]: the widest run of consecutive swept errors around the one
    closest to zero with every success rate >= :data:`SURVIVAL_LEVEL`; ``points`` are
    ``(rate_error, success_rate)`` pairs. ``None`` when the error closest to zero fails."""
    points = sorted(points)
    if not points:
        return None
    centre = min(range(len(points)), key=lambda k: abs(points[k][0]))
    if points[centre][1] < SURVIVAL_LEVEL:
        return None
    low = high = centre
    while low > 0 and points[low - 1][1] >= SURVIVAL_LEVEL:
        low -= 1
    while high < len(points) - 1 and points[high + 1][1] >= SURVIVAL_LEVEL:
        high += 1
    return [points[low][0], points[high][0]]


def landing_study(*, robot: Robot, appendages=("tail", "wheel", "none"),
                  rate_errors=DEFAULT_RATE_ERRORS, samples: int = 4, seed: int = 0,
                  scheduler=None, processes: "int | None" = None, progress: bool = False,
                  **options) -> dict:
    """Run the study (module docstring) on a local process pool or a Dask scheduler.

    Args:
        robot: the robot (its appendage and the counterpart, its legs, motor).
        appendages: any of ``tail``, ``wheel``, ``none``.
        rate_errors: the swept lift-off pitch-rate errors [rad/s].
        samples: landings per appendage and error.
        seed: the study's seed (bitwise reproducible).
        scheduler, processes, progress: as :func:`~drake_tail.analysis.parallel.run_tasks`.
        **options: :func:`landing_tasks` options (``model_error``, ``rate_jitter``, ``noise``,
            ``scenario``) and lift-off flight fields (``time_of_flight``, ``body_rate``, ...).

    Returns:
        ``{"rows": [...], "surviving_range": {appendage: [low, high] or None}, "landings": [...]}``
        with ``rows`` one per appendage and error (``appendage``, ``rate_error``, ``landings``,
        ``successes``, ``success_rate``, ``ci_low``, ``ci_high``, ``failure_causes`` counts).
    """
    tasks = landing_tasks(robot=robot, appendages=appendages, rate_errors=rate_errors,
                          samples=samples, seed=seed, **options)
    landings = run_tasks(run_landing_task, tasks, scheduler=scheduler, processes=processes,
                         progress=progress, label="landings")
    rows = []
    for appendage in appendages:
        for error in rate_errors:
            mine = [row for row in landings
                    if row["appendage"] == appendage and row["rate_error"] == float(error)]
            successes = sum(bool(row["success"]) for row in mine)
            low, high = wilson_interval(successes, len(mine))
            causes = {}
            for row in mine:
                for cause in filter(None, row["failure_causes"].split("+")):
                    causes[cause] = causes.get(cause, 0) + 1
            rows.append({"appendage": appendage, "rate_error": float(error),
                         "landings": len(mine), "successes": successes,
                         "success_rate": successes / len(mine), "ci_low": low, "ci_high": high,
                         "failure_causes": causes})
    surviving = {appendage: surviving_range([(row["rate_error"], row["success_rate"])
                                             for row in rows if row["appendage"] == appendage])
                 for appendage in appendages}
    return {"rows": rows, "surviving_range": surviving, "landings": landings}
