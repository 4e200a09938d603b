"""The robot file's hardware sections: the ``body``, the ``appendage`` (a tail or a reaction
wheel), the ``hinge`` stops and the ``motor`` at the shaft; with :class:`HingeRange` (the stops in
radians, as the simulations take them) and :class:`RobotError`, the error every section of a robot
file raises, and its number check.

They are what the planar template and its actuator are made of
(:meth:`drake_tail.model.robot.Robot.params`, :meth:`~drake_tail.model.robot.Robot.motor_model`,
:meth:`~drake_tail.model.robot.Robot.hinge_range`); the whole record and its validation is
:class:`drake_tail.model.robot.Robot`. Plain data, apart from numpy for
:meth:`HingeRange.contains`.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from drake_tail.model.errors import DrakeTailError

__all__ = ["RobotError", "APPENDAGE_TYPES", "BodySpec", "AppendageSpec", "HINGE_RANGE_TOL",
           "HingeRange", "HingeSpec", "MOTOR_REQUIRED", "MotorSpec"]

#: The ``appendage.type`` values: a tail or a reaction wheel.
APPENDAGE_TYPES = ("tail", "wheel")


class RobotError(DrakeTailError):
    """A robot-file entry is missing or out of range (``field`` is its dotted key)."""


def _number(key, value, unit, *, zero_ok=False, negative_ok=False):
    """``value`` as a finite float, > 0 (``zero_ok``: >= 0; ``negative_ok``: any finite value),
    else a :class:`RobotError` naming ``key`` and the accepted range in ``unit``."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise RobotError(f"{key}: {value!r} is not a number", field=key) from None
    accepted = "any finite value" if negative_ok else f"{'>=' if zero_ok else '>'} 0 {unit}"
    if (not math.isfinite(value) or (not negative_ok and value < 0)
            or (value == 0 and not zero_ok and not negative_ok)):
        raise RobotError(f"{key} = {value:g}: accepted range {accepted}", field=key)
    return value


def _optional(key, value, unit, **kwargs):
    """:func:`_number` of ``value``, or ``None`` when the key is not given."""
    return None if value is None else _number(key, value, unit, **kwargs)


@dataclass
class BodySpec:
    """The body: mass ``m0`` [kg] and pitch inertia ``I0`` about its CoM [kg m^2]."""

    m0: float = 40.0
    I0: float = 2.0


@dataclass
class AppendageSpec:
    """The appendage. ``type`` is ``tail`` (mass ``m1`` with CoM ``l`` beyond the hinge, own
    inertia ``I1``) or ``wheel`` (mass ``m1``, radius ``rho``; ``l = 0``, ``I1 = m1 rho^2``).
    ``r`` [m] is the hinge's distance behind the body CoM."""

    type: str = "tail"
    m1: float = 0.5
    r: float = 0.4
    l: Optional[float] = None
    I1: Optional[float] = None
    rho: Optional[float] = None


#: Slack [rad] of every hinge-range check (an enforced stop is a stiff constraint, not a rigid
#: one: the discrete plant lets the hinge pass its limit by well under this).
HINGE_RANGE_TOL = 1e-3


@dataclass(frozen=True)
class HingeRange:
    """The hinge's allowed range [rad] (``-inf, inf`` when unlimited) and whether the plant
    enforces it as a joint limit."""

    q_min: float = -math.inf
    q_max: float = math.inf
    enforce: bool = False

    @property
    def limited(self) -> bool:
        return math.isfinite(self.q_min) or math.isfinite(self.q_max)

    def contains(self, q, tol: float = 1e-9):
        """True where hinge angle(s) ``q`` [rad] lie within the range (``tol`` rad of slack)."""
        q = np.asarray(q, dtype=float)
        return (q >= self.q_min - tol) & (q <= self.q_max + tol)


@dataclass
class HingeSpec:
    """The hinge stops in degrees; ``enforce`` makes them a joint limit of the plant."""

    q_min_deg: float = -180.0
    q_max_deg: float = 180.0
    enforce: bool = False


#: The keys a robot file's ``motor:`` entry must give (no motor is made up from defaults).
MOTOR_REQUIRED = ("stall_torque", "free_speed", "gear_ratio")


@dataclass
class MotorSpec:
    """The motor at its shaft (see :class:`~drake_tail.model.actuator.Motor` for each key).
    :data:`MOTOR_REQUIRED` must be given; ``rotor_inertia`` defaults to 0 (a rotor the hinge
    does not feel), the electrical keys are optional."""

    stall_torque: Optional[float] = None
    free_speed: Optional[float] = None
    rotor_inertia: float = 0.0
    gear_ratio: Optional[float] = None
    torque_constant: Optional[float] = None
    resistance: Optional[float] = None
    voltage: Optional[float] = None
    peak_current: Optional[float] = None

