"""The ``drake-tail holonomy`` result: classification of the momentum constraint for one design
and h0 (paper III.C-E) and, for a hinge sweep, the body rotation where a closed form gives it
(eqs. 8-11)."""

from drake_tail.model import dynamics
from drake_tail.model.closed_forms import body_angle_zero_momentum
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.symbolic.classification import classify

__all__ = ["holonomy_report"]


def holonomy_report(params: TemplateParams, h0: float = 0.0, q_from: "float | None" = None,
                    q_to: "float | None" = None, hinge: "HingeRange | None" = None) -> dict:
    """The ``drake-tail holonomy`` result as a JSON-ready dict.

    Args:
        params: the design. h0: initial angular momentum [kg m^2/s].
        q_from, q_to: optional hinge sweep [rad] (unwrapped; both or neither).
        hinge: the robot's hinge range (default unlimited): a sweep that leaves it is reported.

    Returns:
        ``parameters`` (the design, mu [kg] and h0), ``condition`` (eq. 6, symbolic text),
        ``condition_value`` (with the numbers), ``holonomic``, ``time_invariant`` (None when
        nonholonomic), ``constraint`` (words), ``case``, ``closed_form``, ``reason``; with a sweep
        also ``q_from``/``q_to`` [rad], ``body_rotation`` [rad] (theta_end - theta_start by eq. 8
        when h0 = 0, else None) and, when None, ``body_rotation_note``; for h0 != 0 holonomic
        also ``body_rotation_shape_part`` [rad] (-M12 dq / M11) and ``body_drift_rate`` [rad/s]
        (h0 / M11), whose sum over the elapsed time gives the rotation (eqs. 9-11); with a
        sweep and a limited ``hinge`` also ``q_min``/``q_max`` [rad] and
        ``hinge_range_exceeded`` (the sweep from q_from to q_to passes a stop: the robot cannot
        make it).
    """
    if (q_from is None) != (q_to is None):
        raise DrakeTailError("q_from and q_to go together (both or neither)",
                             field="q_to" if q_to is None else "q_from")
    cls = classify(params, h0)
    parameters = params.as_dict()
    parameters.update(mu=params.mu, h0=float(h0))
    if cls.holonomic:
        constraint = "holonomic, " + ("scleronomic (time invariant)" if cls.time_invariant
                                      else "rheonomic (time varying)")
    else:
        constraint = "nonholonomic"
    report = {
        "parameters": parameters,
        "condition": cls.condition,
        "condition_value": cls.condition_value,
        "holonomic": cls.holonomic,
        "time_invariant": cls.time_invariant,
        "constraint": constraint,
        "case": cls.case,
        "closed_form": cls.closed_form,
        "reason": cls.reason,
    }
    if q_from is None:
        return report
    q_from, q_to = float(q_from), float(q_to)
    report.update(q_from=q_from, q_to=q_to)
    if hinge is not None and hinge.limited:
        report.update(q_min=hinge.q_min, q_max=hinge.q_max,
                      hinge_range_exceeded=not bool(hinge.contains([q_from, q_to]).all()))
    if cls.time_invariant:
        report["body_rotation"] = float(body_angle_zero_momentum(params, q_to, q0=q_from))
    elif cls.holonomic:
        k = dynamics.coefficients(params)  # r l = 0: M11 = a, M12 = c (eqs. 9-11)
        m11, m12 = k.a, k.c
        shape = -m12 * (q_to - q_from) / m11
        rate = float(h0) / m11
        report["body_rotation"] = None
        report["body_rotation_shape_part"] = shape
        report["body_drift_rate"] = rate
        report["body_rotation_note"] = (
            f"h0 != 0: the constraint is holonomic but rheonomic ({cls.closed_form}), "
            f"theta_end - theta_start = (h0 dt - M12 dq) / M11 = {shape:.6g} rad + "
            f"{rate:.6g} rad/s * dt depends on the elapsed time dt of the sweep, which is not "
            "given")
    else:
        report["body_rotation"] = None
        report["body_rotation_note"] = (
            "nonholonomic (h0, r, l all nonzero): theta_end - theta_start depends on the whole "
            "hinge history q(t) (its path and timing), not only on q_from and q_to (III.D); "
            "simulate a history with drake_tail.drake.drive.drive_hinge")
    return report
