"""Every simulation bounded by construction: a step budget (and optionally a wall-time guard)
derived from its inputs, as a Simulator monitor.

A closed loop that is too stiff (a motor whose line is nearly vertical at the hinge: a tiny free
speed, a huge gear ratio or stall torque against a light appendage) makes an error-controlled
integrator reject step after step, so that a 0.25 s maneuver integrates for hours. The budget
counts what the run costs, the integrator's derivative evaluations (rejected steps included) and
the steps (discrete updates included): :data:`BASE_STEPS` plus :data:`STEPS_PER_SECOND` per
simulated second plus :data:`STEPS_PER_PERIOD` per control period plus
:data:`STEPS_PER_SAMPLE` per log sample, and :data:`BASE_EVALUATIONS` plus
:data:`EVALUATIONS_PER_SECOND` per simulated second plus :data:`EVALUATIONS_PER_PERIOD` per
control period plus :data:`EVALUATIONS_PER_SAMPLE` per log sample. Past either
the run ends with :class:`StepBudgetError` naming the input that made it expensive.

Measured (2-core machine, loaded): the paper's 0.25 s maneuver takes 188 steps and 1,729
evaluations (RK5 at accuracy 3e-8; 4,263 at Drake's default accuracy), the 3D maneuver 5,019 in
0.25 s, a cone loop 7,112 in 1.1 s (the most per simulated second: 20,000), a flight ~14,000
(its 2,000 log samples end a step each); a hinge-enforced (discrete, 0.1 ms) run has one step
per 0.1 ms and no evaluations. The budget is 5x the worst of these per simulated second. A
motor of 1e5 N m stall at 1 rad/s free speed on the paper's tail (0.31 s simulated) managed
~2,000 evaluations per wall second: it ends after ~51,000 evaluations, in ~25 s on the loaded
machine, instead of integrating for hours.

A **discrete plant** (the landing's SAP contact, the full robot's PD-held legs, a hinge-enforced
template) takes exactly one step per time step: its count is known before the run, so
:func:`check_discrete_steps` refuses a run of more than :data:`MAX_DISCRETE_STEPS` steps up front
(naming the input that made it long), and :func:`discrete_wall_time` gives its wall-time guard
(:data:`DISCRETE_WALL_BASE` plus :data:`DISCRETE_WALL_PER_STEP` per step, ~9x the landing's
0.23 ms per SAP step measured on the 2-core machine), which :func:`budget_monitor` enforces. The
documented smallest landing step (1e-5 s) with the default settle time and a 0.3 s flight takes
~135,000 steps: it passes.

A run that Drake stops for another reason is reported by its error's first line
(:func:`error_line`).
"""

import math
import time
import weakref

from pydrake.systems.framework import EventStatus

from drake_tail.model.errors import DrakeTailError

__all__ = ["BASE_EVALUATIONS", "BASE_STEPS", "DISCRETE_WALL_BASE", "DISCRETE_WALL_PER_STEP",
           "EVALUATIONS_PER_PERIOD", "EVALUATIONS_PER_SAMPLE", "EVALUATIONS_PER_SECOND",
           "MAX_DISCRETE_STEPS", "STEPS_PER_PERIOD", "STEPS_PER_SAMPLE", "STEPS_PER_SECOND",
           "STIFF_KP", "StepBudgetError", "budget_error", "budget_monitor", "check_discrete_steps",
           "error_line",
           "discrete_wall_time", "expensive_input", "guard_simulation", "step_budget"]

BASE_STEPS = 20_000
STEPS_PER_SECOND = 400_000
STEPS_PER_PERIOD = 8
BASE_EVALUATIONS = 20_000
EVALUATIONS_PER_SECOND = 100_000
EVALUATIONS_PER_PERIOD = 20
#: Each log sample ends a step (a flight logs 2,000 samples: ~14,000 evaluations).
STEPS_PER_SAMPLE, EVALUATIONS_PER_SAMPLE = 2, 10
#: The most steps of one run of a discrete plant (~45 s of SAP landing steps).
MAX_DISCRETE_STEPS = 200_000
#: A discrete run's wall-time guard: this base [s] plus this much per step [s].
DISCRETE_WALL_BASE, DISCRETE_WALL_PER_STEP = 60.0, 2e-3


class StepBudgetError(DrakeTailError):
    """A simulation needed more integrator steps (or wall time) than its inputs justify;
    ``field`` names the input that made it expensive."""


def step_budget(t_final: float, *, control_rate: "float | None" = None,
                log_period: "float | None" = None) -> tuple:
    """``(steps, evaluations)``: the most steps and derivative evaluations a run of ``t_final``
    simulated seconds may take (logging every ``log_period`` s, controlled at
    ``control_rate`` Hz)."""
    steps = BASE_STEPS + STEPS_PER_SECOND * t_final
    evaluations = BASE_EVALUATIONS + EVALUATIONS_PER_SECOND * t_final
    if log_period:
        steps += STEPS_PER_SAMPLE * t_final / log_period
        evaluations += EVALUATIONS_PER_SAMPLE * t_final / log_period
    if control_rate is not None:
        steps += STEPS_PER_PERIOD * control_rate * t_final
        evaluations += EVALUATIONS_PER_PERIOD * control_rate * t_final
    return int(math.ceil(steps)), int(math.ceil(evaluations))


def check_discrete_steps(t_final: float, time_step: float, *, field: str, what: str) -> int:
    """The number of steps of a discrete plant's run of ``t_final`` s at ``time_step`` s; raise
    :class:`StepBudgetError` naming ``field`` past :data:`MAX_DISCRETE_STEPS` (``what`` says
    what makes ``t_final``, for the message)."""
    steps = t_final / time_step
    if not math.isfinite(steps) or steps > MAX_DISCRETE_STEPS:
        raise StepBudgetError(
            f"{field}: {what} = {t_final:.4g} s at a time step of {time_step:g} s needs "
            f"{steps:.3g} discrete steps; accepted at most {MAX_DISCRETE_STEPS} (a larger time "
            "step or a shorter run)", field=field)
    return int(math.ceil(steps))


def discrete_wall_time(steps: int) -> float:
    """The wall-time guard [s] of a discrete run of ``steps`` steps."""
    return DISCRETE_WALL_BASE + DISCRETE_WALL_PER_STEP * steps


#: Above this loop stiffness kp [1/s^2] (a natural frequency of 1,000 rad/s) the gains are named
#: as the expensive input.
STIFF_KP = 1e6


def expensive_input(*, params=None, motor=None, control_rate=None, gains=None) -> tuple:
    """``(field, words)``: the input most likely to make a run stiff, for the error (the loop's
    gains first when ``kp`` exceeds :data:`STIFF_KP`)."""
    if gains is not None and gains.kp > STIFF_KP:
        return ("kp", f"the loop's gains kp = {gains.kp:.3g} 1/s^2, kv = {gains.kv:.3g} 1/s "
                f"(natural frequency sqrt(kp) = {gains.kp ** 0.5:.3g} rad/s); softer gains "
                "integrate in reasonable time")
    if motor is not None:
        inertia = params.M22 if params is not None else float("nan")
        tau = inertia * motor.hinge_free_speed / max(motor.hinge_stall_torque, 1e-300)
        field = ("motor.gear_ratio" if motor.gear_ratio > 100 else "motor.free_speed"
                 if motor.free_speed < 10 else "motor.stall_torque")
        return (field, f"the motor's time constant at the hinge M22 x (free_speed / "
                f"N) / (N x stall_torque) = {tau:.3g} s (gear_ratio {motor.gear_ratio:g}, "
                f"free_speed {motor.free_speed:g} rad/s, stall_torque {motor.stall_torque:g} N m)"
                "; a slower, weaker or less geared motor integrates in reasonable time")
    if control_rate is not None:
        return ("control_rate", f"the control rate {control_rate:g} Hz")
    if params is not None:
        return ("I1", f"the design's stiffness (I1 + mu l^2 = {params.appendage_inertia:.3g} "
                f"kg m^2 against I0 = {params.I0:g} kg m^2)")
    return (None, "the inputs")


#: Steps between two reads of the integrator's evaluation count in :func:`budget_monitor`.
_EVERY = 16


def budget_monitor(simulator, diagram, *, t_final: float, control_rate=None, log_period=None,
                   wall_time=None, record: dict, inner=None):
    """A Simulator monitor that fails the run (``EventStatus.Failed``) past :func:`step_budget`
    (steps or derivative evaluations of ``simulator``'s integrator) or ``wall_time`` seconds,
    recording ``record["steps"]``, ``record["evaluations"]``, ``record["budget"]`` and
    ``record["over"]``; ``inner`` is another monitor run first. The steps are counted at every
    step, the evaluations read from the integrator every 16 steps (the budgets are
    thousands) and the wall time every 64 steps."""
    budget, evaluation_budget = step_budget(t_final, control_rate=control_rate,
                                            log_period=log_period)
    record.update(steps=0, evaluations=0, budget=budget, evaluation_budget=evaluation_budget,
                  over=None)
    start = time.perf_counter()
    counted = {}

    # The Simulator keeps its monitor (a C++ std::function) alive; a monitor holding the
    # Simulator would be a cycle Python's collector cannot see, which keeps every Simulator and
    # its Diagram alive for good: the monitor holds it weakly.
    simulator = weakref.ref(simulator)

    def evaluations():
        return simulator().get_integrator().get_num_derivative_evaluations()

    def monitor(root):
        if inner is not None:
            status = inner(root)
            if status.severity() == EventStatus.Severity.kFailed:
                return status
        record["steps"] += 1
        steps = record["steps"]
        if "first" not in counted:
            counted["first"] = evaluations()
        if steps % _EVERY == 0 or steps > budget:
            record["evaluations"] = evaluations() - counted["first"]
        if steps > budget or record["evaluations"] > evaluation_budget:
            record["evaluations"] = evaluations() - counted["first"]
            record["over"] = "steps"
            return EventStatus.Failed(diagram, "step budget")
        if wall_time is not None and steps % (4 * _EVERY) == 0:
            if time.perf_counter() - start > wall_time:
                record["over"] = "wall"
                record["wall"] = time.perf_counter() - start
                return EventStatus.Failed(diagram, "wall time")
        return EventStatus.Succeeded()
    return monitor


def guard_simulation(simulator, diagram, *, t_final: float, time_step: float, field: str,
                     what: str, record: dict, log_period=None, inner=None) -> "float | None":
    """Bound one run of ``simulator`` by construction: a discrete plant (``time_step`` > 0 s)
    has its step count checked up front (:func:`check_discrete_steps`, naming ``field``) and a
    wall-time guard (:func:`discrete_wall_time`); either kind gets the :func:`budget_monitor`
    (``inner``: a monitor of the caller's, run first). Returns the wall-time guard [s] (``None``
    for a continuous plant), for :func:`budget_error`."""
    wall_time = None
    if time_step > 0:
        wall_time = discrete_wall_time(check_discrete_steps(t_final, time_step, field=field,
                                                            what=what))
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=t_final,
                                         log_period=log_period, wall_time=wall_time,
                                         record=record, inner=inner))
    return wall_time


def budget_error(record: dict, *, t: float, t_final: float, wall_time=None, params=None,
                 motor=None, control_rate=None, gains=None,
                 blame: "tuple | None" = None) -> StepBudgetError:
    """The error of a run that :func:`budget_monitor` stopped; ``blame`` = ``(field, words)``
    names the expensive input when the caller knows it (else :func:`expensive_input`)."""
    field, words = blame or expensive_input(params=params, motor=motor,
                                            control_rate=control_rate, gains=gains)
    if record.get("over") == "wall":
        spent = f"more than its wall-time guard of {wall_time:g} s"
    else:
        spent = (f"more than its budget of {record['budget']} integrator steps or "
                 f"{record['evaluation_budget']} derivative evaluations ({record['steps']} "
                 f"steps, {record['evaluations']} evaluations)")
    return StepBudgetError(
        f"{field or 'inputs'}: the simulation needed {spent} by t = {t:.4g} s of {t_final:.4g} s "
        f"(average step {t / max(record['steps'], 1):.2g} s); the loop is too stiff to integrate: "
        f"{words}", field=field)


def error_line(err: Exception) -> str:
    """The first line of a run's error (Drake's messages run to many lines), or the error's
    type name when it has no message."""
    text = str(err).strip()
    return text.splitlines()[0] if text else type(err).__name__
