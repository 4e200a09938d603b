"""Actuator panels shared by the maneuver and flight figures: the torque asked for and applied
against the torque limit or the motor's envelope, the rotor speed, and the torque-speed plane.

They read whatever a result carries: its ``motor`` (a :class:`drake_tail.model.actuator.Motor`,
or None), ``rotor_speed`` (else gear ratio x the hinge rate, the gear ratio 1 when there is no
motor), ``commanded_torque`` (the torque asked for) and ``applied_torque``, and the torque limit
(``torque_limit`` on a maneuver, ``scenario.torque_limit`` on a flight). The envelope is
:func:`drake_tail.model.actuator.hinge_torque_bounds` at the logged hinge rate.
"""

import math

import numpy as np

from drake_tail.model.actuator import hinge_torque_bounds
from drake_tail.viz import style

__all__ = ["motor_of", "gear_ratio_of", "torque_limit_of", "rotor_speed_of", "was_clipped",
           "hinge_range_of", "draw_hinge_range", "draw_torque", "draw_rotor_speed",
           "rotor_speed_label", "draw_torque_speed"]

_ENVELOPE = "0.35"      # the motor envelope's colour


def motor_of(result):
    """The result's motor (``result.motor``, else ``result.scenario.motor``), or None."""
    motor = getattr(result, "motor", None)
    if motor is None:
        motor = getattr(getattr(result, "scenario", None), "motor", None)
    return motor


def gear_ratio_of(result) -> float:
    """The motor's gear ratio, 1 without a motor."""
    motor = motor_of(result)
    return 1.0 if motor is None else float(motor.gear_ratio)


def torque_limit_of(result):
    """The hinge effort limit [N m] of a maneuver (``torque_limit``) or a flight
    (``scenario.torque_limit``), or None."""
    limit = getattr(result, "torque_limit", None)
    if limit is None:
        limit = getattr(getattr(result, "scenario", None), "torque_limit", None)
    return None if limit is None else float(limit)


def rotor_speed_of(result) -> np.ndarray:
    """The motor shaft speed [rad/s]: the logged ``rotor_speed`` if the result has one, else
    gear ratio x hinge rate."""
    logged = getattr(result, "rotor_speed", None)
    if logged is not None:
        return np.asarray(logged, dtype=float)
    return gear_ratio_of(result) * np.asarray(result.qdot, dtype=float)


def hinge_range_of(result):
    """The hinge range ``(q_min, q_max)`` [rad] of a maneuver (``result.hinge``) or a flight
    (``scenario.q_min``/``q_max``); ``(-inf, inf)`` when unlimited."""
    hinge = getattr(result, "hinge", None)
    if hinge is not None and not callable(hinge):
        return float(hinge.q_min), float(hinge.q_max)
    scenario = getattr(result, "scenario", None)
    if scenario is not None:
        return float(scenario.q_min), float(scenario.q_max)
    return -math.inf, math.inf


def draw_hinge_range(ax, q_min, q_max):
    """The finite hinge stops [rad] as dotted lines on a hinge-angle panel in degrees, labelled
    with the range."""
    finite = [b for b in (q_min, q_max) if math.isfinite(b)]
    text = ("hinge range " + " .. ".join(style.number(math.degrees(b)) for b in (q_min, q_max))
            + " deg")
    for bound in finite:
        style.limit_line(ax, math.degrees(bound), ls=":", label=text)


def _commanded(result):
    return np.asarray(result.commanded_torque, dtype=float)


def was_clipped(result, rtol: float = 1e-9) -> bool:
    """True when the applied torque differs from the torque asked for (a limit or the envelope
    clipped it) anywhere."""
    asked, applied = _commanded(result), np.asarray(result.applied_torque, dtype=float)
    scale = max(float(np.max(np.abs(asked), initial=0.0)), 1e-12)
    return bool(np.any(np.abs(asked - applied) > rtol * scale))


def _view_scale(result) -> float:
    """The torque scale [N m] the panels show: the applied torque, the limit and the motor's
    stall torque at the hinge."""
    scale = float(np.max(np.abs(result.applied_torque), initial=0.0))
    limit = torque_limit_of(result)
    motor = motor_of(result)
    for value in (limit, None if motor is None else motor.hinge_stall_torque):
        if value is not None:
            scale = max(scale, value)
    return max(scale, 1e-9)


def _commanded_curve(result, label):
    """The commanded torque to draw and its legend label: clipped to 3x the view's torque
    scale (and said so, with its peak) when it is far larger, so that the applied torque and
    the limits stay readable."""
    asked = _commanded(result)
    peak = float(np.max(np.abs(asked), initial=0.0))
    cap = 3.0 * _view_scale(result)
    if peak <= cap:
        return asked, label
    return (np.clip(asked, -cap, cap),
            f"{label}\n(peak {style.number(peak)} N m, drawn to ±{style.number(cap)})")


def draw_torque(ax, result, *, color="C0", label="", show_limit=True):
    """Applied hinge torque against time (solid); the commanded torque (asked for, dotted) when
    a limit clipped it; the torque limit ±tau_max (``show_limit``: overlaid runs that share a
    limit draw it once) and, for a result with a motor, the motor envelope at the logged hinge
    rate; each with a legend label."""
    t = np.asarray(result.time, dtype=float)
    prefix = f"{label}: " if label else ""
    ax.plot(t, result.applied_torque, color=color, lw=1.6, label=label or "applied torque")
    if was_clipped(result):
        asked, text = _commanded_curve(result, f"{label} (commanded)" if label
                                       else "commanded torque")
        ax.plot(t, asked, color=color, lw=1.0, ls=":", label=text)
    limit = torque_limit_of(result)
    if show_limit and limit is not None:
        text = f"torque limit ±{style.number(limit)} N m"
        style.limit_line(ax, limit, label=text, color=style.LIMIT_COLOR, ls="-.")
        style.limit_line(ax, -limit, label=text, color=style.LIMIT_COLOR, ls="-.")
    motor = motor_of(result)
    if motor is not None:
        lower, upper = hinge_torque_bounds(motor, result.qdot)
        text = f"{prefix}motor envelope at the hinge rate"
        ax.plot(t, upper, color=color, lw=0.9, ls="--", alpha=0.6, label=text)
        ax.plot(t, lower, color=color, lw=0.9, ls="--", alpha=0.6, label=text)


def draw_rotor_speed(ax, result, *, color="C0", label="", show_limits=True):
    """Rotor (motor shaft) speed against time; with a motor, its free speed ±w_free."""
    t = np.asarray(result.time, dtype=float)
    motor = motor_of(result)
    ax.plot(t, rotor_speed_of(result), color=color, lw=1.6,
            label=label or ("hinge rate" if motor is None else "rotor speed"))
    if show_limits and motor is not None:
        text = f"motor free speed ±{style.number(motor.free_speed)} rad/s"
        style.limit_line(ax, motor.free_speed, label=text, color=_ENVELOPE)
        style.limit_line(ax, -motor.free_speed, label=text, color=_ENVELOPE)


def rotor_speed_label(result) -> str:
    """The y label of the rotor-speed panel: the gear ratio it was computed with."""
    gear = gear_ratio_of(result)
    if motor_of(result) is None:
        return style.label("hinge rate (no gearbox)", "rad/s")
    return style.label(f"rotor speed = {style.number(gear)} x hinge rate", "rad/s")


def draw_torque_speed(ax, result, *, color="C0"):
    """The torque-speed plane at the hinge: the applied torque against the hinge rate over the
    run, the commanded torque where it was clipped, and the torque limit or the motor's
    four-quadrant envelope (:func:`drake_tail.model.actuator.hinge_torque_bounds`) over the
    hinge rates around the run."""
    qdot = np.asarray(result.qdot, dtype=float)
    ax.plot(qdot, result.applied_torque, color=color, lw=1.4, label="applied torque")
    if was_clipped(result):
        asked, text = _commanded_curve(result, "commanded torque")
        ax.plot(qdot, asked, color=color, lw=0.9, ls=":", label=text)
    ax.plot(qdot[:1], np.asarray(result.applied_torque)[:1], "o", color=color, ms=4,
            label="start")
    peak = max(float(np.max(np.abs(qdot), initial=0.0)), 1e-9)
    limit = torque_limit_of(result)
    if limit is not None:
        text = f"torque limit ±{style.number(limit)} N m"
        style.limit_line(ax, limit, label=text, ls="-.")
        style.limit_line(ax, -limit, label=text, ls="-.")
    motor = motor_of(result)
    if motor is not None:
        free = motor.hinge_free_speed
        span = 1.1 * free if free <= 4.0 * peak else 1.5 * peak
        w = np.linspace(-span, span, 401)
        lower, upper = hinge_torque_bounds(motor, w)
        text = (f"motor envelope (stall {style.number(motor.hinge_stall_torque)} N m, free "
                f"{style.number(free)} rad/s at the hinge)")
        ax.plot(w, upper, color=_ENVELOPE, lw=1.0, ls="--", label=text)
        ax.plot(w, lower, color=_ENVELOPE, lw=1.0, ls="--", label=text)
    style.guide_line(ax, 0.0)
    style.guide_line(ax, 0.0, which="x")
    ax.set_xlabel(style.label("hinge rate", "rad/s"))
    ax.set_ylabel(style.label("hinge torque", "N m"))
