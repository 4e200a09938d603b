"""One Monte Carlo study's draws flown by many designs in one batch (the co-design's
population): the study's design-independent inputs are resolved once (:class:`StudyTemplate`),
each design then sets only what depends on it, and every design's flights share one call of
:func:`~drake_tail.analysis.batch.simulate_batch` (numpy arrays over designs x samples).

**What a design sets** (the rest - lift-off state, plan, touchdown time, hinge range, effort
limit, control rate, delay, tolerances and the noise's standard normals - is the study's, the
same for every design: common random numbers): the plant (one design for all its samples), the
controllers' models (the sample's relative errors on the design,
:func:`~drake_tail.analysis.monte_carlo.perturbed_params`'s arithmetic), the gains, the noise
stds (the rate noise scales with the gains), the motor (one per design, a
:class:`~drake_tail.analysis.batch_control.MotorArrays` over the population) and the estimator
(the low-pass time constant, the Kalman gain and the controllers' unit torque response).

**The same numbers as the per-flight path.** A design's rows are those of
:func:`~drake_tail.analysis.monte_carlo.run_batch_task` on
:func:`~drake_tail.analysis.monte_carlo.monte_carlo_tasks` of that design, number for number
(``tests/analysis/test_codesign.py`` compares them bit for bit): every input above is formed with
the same floating-point operations, and the batch engine is elementwise. The checks the per-flight
path makes on each controller model are made here too: a model near the D* singularity
(I1 + mu l^2 within 1e-12 of mu r l or below it, docs/errata.md item 4) has its plan checked by
:func:`~drake_tail.drake.controllers.check_body_angle_plan` on its own parameters (a refused plan
is a failed row); a design whose resolved scenario differs from the study's in a
design-independent input, or one of whose models leaves the plausibility bounds
(:data:`~drake_tail.model.bounds.BOUNDS`, the inertia ratio within 1e-12 of its bound), takes
the per-flight path itself.

Rows here carry the verdict and the peaks (``success``, ``error``, the failure flags,
``touchdown_pitch_error``, ``touchdown_body_rate``, ``peak_torque``, ``peak_commanded_torque``,
``peak_shaft_torque``, ``peak_rotor_speed``, ``peak_hinge_rate``), not every column of a
Monte Carlo table.
"""

import dataclasses
import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from drake_tail.analysis.batch import FlightBatch, simulate_batch
from drake_tail.analysis.batch_control import DesignArrays, MotorArrays
from drake_tail.analysis.batch_estimator import BatchEstimator
from drake_tail.analysis.batch_inputs import batch_from_scenarios
from drake_tail.analysis.monte_carlo import flight_verdict, monte_carlo_tasks, run_batch_task
from drake_tail.drake.controllers import (
    ControllerConfigurationError,
    check_body_angle_plan,
    gains_for_duration,
)
from drake_tail.drake.estimator import kalman_gain, lowpass_time_constant, unit_torque_response
from drake_tail.drake.flight import DIVERGED_RATE, flight_measurement
from drake_tail.drake.plant import params_with_motor
from drake_tail.model import dynamics
from drake_tail.model.bounds import BOUNDS
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import FlightError
from drake_tail.model.robot import Robot

__all__ = ["ROW_KEYS", "StudyTemplate", "study_tasks", "study_template", "fly_population"]

#: The entries of a population row.
ROW_KEYS = ("success", "error", "failure_cause", "pitch_out_of_tolerance",
            "rate_out_of_tolerance", "motor_envelope_exceeded", "hinge_out_of_range",
            "touchdown_pitch_error", "touchdown_body_rate", "peak_torque",
            "peak_commanded_torque", "peak_shaft_torque", "peak_rotor_speed", "peak_hinge_rate")

#: The resolved scenario's inputs that must not depend on the design.
_SHARED = ("theta0", "touchdown_pitch", "q0", "q_min", "q_max", "body_rate", "vz", "com_height",
           "touchdown_height", "control_rate", "delay", "torque_limit", "maneuver_time",
           "noise", "rate_noise_scale")

#: Relative slack of the checks whose value involves a square (numpy's and Python's may differ
#: in the last bit): within it, the per-flight path decides.
_SLACK = 1e-12


def study_tasks(robot: Robot, study: dict) -> list:
    """The Monte Carlo tasks of ``robot`` under ``study`` (:func:`monte_carlo_tasks`'s options
    and ``scenario``, the FlightScenario fields): the seeded draws, the same for every robot."""
    kind = robot.appendage.type
    options = dict(study)
    scenario = dict(options.pop("scenario", {}))
    scenario.update(motor=robot.motor_model(), estimator=robot.estimator)
    return monte_carlo_tasks(appendages=(kind,), designs={kind: robot.params()}, **options,
                             **scenario)


@dataclass
class StudyTemplate:
    """The design-independent inputs of a study, resolved once (SI units, radians).

    Attributes:
        batch: the study's flights as a batch (its lift-off states, plans, touchdown times,
            hinge ranges, effort limits, loop timing and standard normals are used; its
            designs are the base robot's and are not).
        errors: ``{"e_m1", "e_size", "e_I0", "e_r"}`` -> (N,) the controllers' relative errors.
        reference: the resolved scenario's design-independent inputs (pitch, hinge start and
            range, lift-off rate and speeds, loop timing, effort limit, maneuver time, noise) of
            sample 0.
        tolerance, rate_tolerance: the verdict's tolerances [rad], [rad/s].
    """

    batch: FlightBatch
    errors: dict
    reference: dict
    tolerance: float
    rate_tolerance: float

    def __len__(self) -> int:
        return len(self.batch)


def _shared(s) -> dict:
    return {name: getattr(s, name) for name in _SHARED}


def study_template(robot: Robot, study: dict) -> "StudyTemplate | None":
    """The :class:`StudyTemplate` of ``study`` (resolved on ``robot``), or ``None`` when a
    sample does not resolve or the samples differ in a design-independent input (then every
    design takes the per-flight path)."""
    tasks = study_tasks(robot, study)
    try:
        scenarios = [t["scenario"].resolved() for t in tasks]
    except DrakeTailError:
        return None
    reference = _shared(scenarios[0])
    if any(_shared(s) != reference for s in scenarios):
        return None
    errors = {name: np.array([t[name] for t in tasks], dtype=float)
              for name in ("e_m1", "e_size", "e_I0", "e_r")}
    return StudyTemplate(batch=batch_from_scenarios(scenarios, resolved=True), errors=errors,
                         reference=reference, tolerance=float(tasks[0]["tolerance"]),
                         rate_tolerance=float(tasks[0]["rate_tolerance"]))


def _inside(field: str, values) -> np.ndarray:
    """Elementwise :meth:`~drake_tail.model.bounds.Bound.contains`."""
    b = BOUNDS[field]
    above = values > b.low if b.low_open else values >= b.low
    return np.isfinite(values) & above & (values <= b.high)


class _Fallback(Exception):
    """The design takes the per-flight path."""


def _design_inputs(template: StudyTemplate, robot: Robot, study: dict) -> dict:
    """What ``robot`` sets in the template's flights (module docstring); raises ``_Fallback``
    when the design takes the per-flight path."""
    try:
        s = study_tasks(robot, dict(study, samples=1))[0]["scenario"].resolved()
    except DrakeTailError:
        raise _Fallback() from None
    if _shared(s) != template.reference:
        raise _Fallback()
    p, e = s.params, template.errors
    ones = np.ones(len(template))
    ctrl = dict(m0=p.m0 * ones, I0=p.I0 * (1 + e["e_I0"]), m1=p.m1 * (1 + e["e_m1"]),
                r=p.r * (1 + e["e_r"]), Jr=p.Jr * ones)
    if p.appendage == "tail":
        ctrl.update(l=p.l * (1 + e["e_size"]), I1=p.I1 * ones, rho=p.rho * ones)
    else:  # perturbed_params's I1, in Python's arithmetic
        ctrl.update(l=p.l * ones, rho=p.rho * (1 + e["e_size"]), I1=np.array(
            [p.I1 * (1 + a) * (1 + b) ** 2 for a, b in zip(e["e_m1"].tolist(),
                                                            e["e_size"].tolist())]))
    for name, values in ctrl.items():
        if not np.all(_inside(name, values)):
            raise _Fallback()
    if not np.all(_inside("mass_ratio", ctrl["m1"] / ctrl["m0"])):
        raise _Fallback()
    mu = dynamics.effective_mass(ctrl["m0"], ctrl["m1"])
    c = ctrl["I1"] + mu * ctrl["l"] ** 2
    ratio, bound = c / ctrl["I0"], BOUNDS["inertia_ratio"]
    if np.any((ratio < bound.low * (1 + _SLACK)) | (ratio > bound.high * (1 - _SLACK))):
        raise _Fallback()
    flying, refused = np.ones(len(template), dtype=bool), {}
    near = np.flatnonzero(c < mu * ctrl["r"] * ctrl["l"] * (1 + _SLACK))
    if near.size:  # the D* singularity: the plan check on the model's own parameters
        b = template.batch
        for i in near.tolist():
            model = params_with_motor(p.replace(**{k: float(ctrl[k][i]) for k in (
                "I0", "m1", "r", "l", "rho", "I1")}), s.motor)
            try:
                check_body_angle_plan(model, q0=float(b.q0[i]),
                                      dtheta=float(b.plan.target[i] - b.theta0[i]),
                                      h0=float(p.M11(b.q0[i]) * s.body_rate))
            except (FlightError, ControllerConfigurationError) as err:
                flying[i] = False
                refused[i] = f"{type(err).__name__}: {err}"
    gains = s.gains or gains_for_duration(s.maneuver_time)
    measurement = flight_measurement(s)
    return {"scenario": s, "ctrl": ctrl, "flying": flying, "refused": refused, "gains": gains,
            "noise_std": measurement.noise_std, "period": measurement.control_period}


def _estimator(inputs: dict, rows: np.ndarray, q0: np.ndarray) -> "tuple | None":
    """``(kind, tau, gain, unit_response)`` of one design's flights ``rows``."""
    spec = inputs["scenario"].estimator
    if spec is None:
        return None
    n = rows.size
    tau = np.full(n, lowpass_time_constant(spec.cutoff_hz))
    gain = np.zeros((n, 4, 4))
    response = np.zeros((n, 2))
    if spec.type == "kalman":
        gain[:] = kalman_gain(inputs["period"], inputs["noise_std"], spec.process_std)
        c = inputs["ctrl"]
        for j, i in enumerate(rows.tolist()):  # the per-flight path's scalar arithmetic
            model = SimpleNamespace(mu=dynamics.effective_mass(float(c["m0"][i]),
                                                               float(c["m1"][i])),
                                    **{k: float(c[k][i]) for k in ("I0", "I1", "r", "l", "Jr")})
            response[j] = unit_torque_response(model, float(q0[i]))
    return spec.type, tau, gain, response


def _fly_group(template: StudyTemplate, group: list, max_step: float) -> list:
    """Fly the designs ``group`` (``(index, inputs)``, one motor kind and estimator kind) in
    one batch; ``{index: rows}``."""
    b = template.batch
    pieces, kinds = [], set()
    for index, inputs in group:
        rows = np.flatnonzero(inputs["flying"])
        pieces.append((index, inputs, rows, _estimator(inputs, rows, b.q0)))
        kinds.add(None if pieces[-1][3] is None else pieces[-1][3][0])
    if len(kinds) != 1:
        raise DrakeTailError("population: one batch needs one estimator kind",
                             field="estimator")
    kind = kinds.pop()
    rows = np.concatenate([piece[2] for piece in pieces])
    if rows.size == 0:
        return {index: _rows(template, inputs, None, None, 0) for index, inputs, _, _ in pieces}
    sizes = [piece[2].size for piece in pieces]

    def column(value_of) -> np.ndarray:
        """(rows,): one design's value (a number) or its samples' (indexed by its rows)."""
        parts = []
        for _, inputs, r, _ in pieces:
            value = value_of(inputs)
            parts.append(value[r] if np.ndim(value) else np.full(r.size, float(value)))
        return np.concatenate(parts)

    plant = {name: column(lambda d, name=name: getattr(d["scenario"].params, name))
             for name in DesignArrays.FIELDS}
    ctrl = {name: column(lambda d, name=name: d["ctrl"][name]) for name in DesignArrays.FIELDS}
    motors = [inputs["scenario"].motor for _, inputs, _, _ in pieces]
    motor = None
    if motors[0] is not None:
        motor = MotorArrays.from_motors([m for m, size in zip(motors, sizes)
                                         for _ in range(size)])
    estimator = None
    if kind is not None:
        estimator = BatchEstimator(kind, *(np.concatenate([piece[3][k] for piece in pieces])
                                           for k in (1, 2, 3)))
    std = np.concatenate([np.tile(np.asarray(d["noise_std"], dtype=float), (r.size, 1))
                          for _, d, r, _ in pieces])
    base = dataclasses.replace(b, noise=None).take(rows)  # the standard normals are shared
    batch = dataclasses.replace(
        base, plant=DesignArrays(**plant), ctrl=DesignArrays(**ctrl),
        kp=column(lambda d: d["gains"].kp), kv=column(lambda d: d["gains"].kv), noise_std=std,
        noise=b.noise, noise_rows=None if b.noise is None else rows, motor=motor,
        estimator=estimator).check()
    result = simulate_batch(batch, max_step=max_step)
    out, start = {}, 0
    for (index, inputs, r, _), size in zip(pieces, sizes):
        out[index] = _rows(template, inputs, result, r, start)
        start += size
    return out


def _rows(template: StudyTemplate, inputs: dict, result, flown, start: int) -> list:
    """The design's rows: refused plans as failed rows, the flown ones with their verdict (as
    :func:`~drake_tail.analysis.monte_carlo.run_batch_task`'s)."""
    s, b = inputs["scenario"], template.batch
    gear = 1.0 if s.motor is None else s.motor.gear_ratio
    rows = [None] * len(template)
    target = b.plan.target
    for i, message in inputs["refused"].items():
        rows[i] = _failed(message)
    for j, i in enumerate([] if flown is None else flown.tolist()):
        k = start + j
        if np.isfinite(result.diverged_time[k]):
            rows[i] = _failed(f"FlightError: the closed loop diverged: a body or hinge rate "
                              f"passed {DIVERGED_RATE:g} rad/s at t = "
                              f"{result.diverged_time[k]:.6g} s (batch engine)")
            continue
        peak_torque, peak_rate = float(result.peak_torque[k]), float(result.peak_hinge_rate[k])
        row = {"touchdown_pitch_error": float(result.touchdown_pitch[k] - target[i]),
               "touchdown_body_rate": float(result.touchdown_body_rate[k]),
               "peak_torque": peak_torque,
               "peak_commanded_torque": float(result.peak_commanded_torque[k]),
               "peak_shaft_torque": peak_torque / gear, "peak_rotor_speed": gear * peak_rate,
               "peak_hinge_rate": peak_rate}
        bad = [key for key in ("touchdown_pitch_error", "touchdown_body_rate", "peak_torque")
               if not math.isfinite(row[key])]
        if bad:
            rows[i] = _failed(f"FlightError: {bad[0]} = {row[bad[0]]}: the flight could not "
                              "be computed (a non-finite output)")
            continue
        row.update(flight_verdict(
            touchdown_pitch_error=row["touchdown_pitch_error"],
            touchdown_body_rate=row["touchdown_body_rate"],
            hinge_in_range=bool(result.hinge_in_range[k]),
            motor_envelope_exceeded=bool(result.motor_envelope_exceeded[k]
                                         or result.saturated[k]),
            tolerance=template.tolerance, rate_tolerance=template.rate_tolerance), error="")
        rows[i] = row
    return rows


def _failed(message: str) -> dict:
    return {"success": False, "pitch_out_of_tolerance": False, "rate_out_of_tolerance": False,
            "motor_envelope_exceeded": False, "hinge_out_of_range": False,
            "failure_cause": "error", "error": message}


def fly_population(template: "StudyTemplate | None", designs, *, max_step: float) -> list:
    """Fly every design of ``designs`` (``(robot, study)`` pairs: each robot under its study,
    studies differing from the template's in the gains at most) on the template's draws, the
    designs of one motor and estimator kind in one batch; per design its rows (module
    docstring; the per-flight path's full rows where a design takes it).

    Args:
        template: :func:`study_template` (``None``: every design the per-flight path).
        designs: the ``(robot, study)`` pairs.
        max_step: the batch engine's RK4 step [s].
    """
    designs = list(designs)
    out, groups = {}, {}
    for index, (robot, study) in enumerate(designs):
        try:
            if template is None:
                raise _Fallback()
            inputs = _design_inputs(template, robot, study)
        except _Fallback:
            out[index] = run_batch_task({"flights": study_tasks(robot, study),
                                         "max_step": float(max_step)})
            continue
        s = inputs["scenario"]
        key = (s.motor is None, s.motor is not None and s.motor.has_electrical,
               None if s.estimator is None else s.estimator.type)
        groups.setdefault(key, []).append((index, inputs))
    for group in groups.values():
        out.update(_fly_group(template, group, float(max_step)))
    return [out[i] for i in range(len(designs))]
