"""The hinge motor's limits for planning (beyond the paper): torque, hinge speed, the DC-motor
line and the hinge range.

``|tau| <= torque_limit``, ``|qdot| <= speed_limit``, the motor line
``|tau| <= hinge_stall_torque (1 - |qdot| / hinge_free_speed)`` and ``q_min <= q <= q_max``, all
at the hinge
(SI units: N m, rad/s, rad). :meth:`ActuatorLimits.from_motor` derives them from a
:class:`~drake_tail.model.actuator.Motor` at its gear ratio (the one source of the motor's
numbers). :class:`ActuatorLimits` validates them and checks sampled plans against them;
:class:`OptimalControlError` is the error of a request (limits, objective, knots) that cannot be
posed.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_tail.model import bounds as plausibility
from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError

__all__ = ["LIMIT_NAMES", "OptimalControlError", "ActuatorLimits"]

LIMIT_NAMES = ("torque", "speed", "motor_line", "q_min", "q_max")


class OptimalControlError(DrakeTailError):
    """A request that cannot be posed (bad limits, no limit for min-time, ...); ``field`` names
    the input. A request that is well posed but physically impossible is *not* an error: it gives
    an infeasible result."""


@dataclass
class ActuatorLimits:
    """The hinge motor's limits; ``None`` means unlimited.

    Attributes:
        torque_limit: ``|tau| <= torque_limit`` [N m].
        speed_limit: ``|qdot| <= speed_limit`` [rad/s].
        hinge_stall_torque, hinge_free_speed: the motor line at the hinge
            ``|tau| <= hinge_stall_torque (1 - |qdot| / hinge_free_speed)`` [N m], [rad/s]; give
            both or neither.
        q_min, q_max: hinge range [rad] (a tail's mechanical stops).
    """

    torque_limit: "float | None" = None
    speed_limit: "float | None" = None
    hinge_stall_torque: "float | None" = None
    hinge_free_speed: "float | None" = None
    q_min: "float | None" = None
    q_max: "float | None" = None

    def __post_init__(self):
        self.validate()

    @classmethod
    def from_motor(cls, motor: Motor, *, gear_ratio: "float | None" = None,
                   q_min: "float | None" = None, q_max: "float | None" = None,
                   torque_limit: "float | None" = None,
                   speed_limit: "float | None" = None) -> "ActuatorLimits":
        """The hinge limits of ``motor`` at ``gear_ratio`` (default the motor's own): the motor
        line at the hinge, stall ``N motor.stall_torque`` and free speed ``motor.free_speed / N``,
        and a torque limit ``N torque_constant peak_current`` where the drive's current limit is
        below the stall torque (the smaller of that and ``torque_limit``); ``q_min``, ``q_max``
        the hinge range [rad] (``None`` or infinite: unlimited).

        The planner's motor line is the motoring quadrant's, imposed in all four quadrants: a
        convex subset of the envelope of :mod:`drake_tail.model.actuator`, which also lets the
        motor brake with up to the stall torque at any speed. A plan inside these limits is
        inside the motor's envelope."""
        if gear_ratio is not None:
            motor = motor.replace(gear_ratio=gear_ratio)
        N = motor.gear_ratio
        cap = None
        if motor.torque_cap < motor.stall_torque:
            cap = N * motor.torque_cap
        if torque_limit is not None:
            cap = torque_limit if cap is None else min(cap, float(torque_limit))
        finite = [None if v is None or not math.isfinite(v) else v for v in (q_min, q_max)]
        return cls(torque_limit=cap, speed_limit=speed_limit,
                   hinge_stall_torque=N * motor.stall_torque, hinge_free_speed=motor.free_speed / N,
                   q_min=finite[0], q_max=finite[1])

    def validate(self) -> "ActuatorLimits":
        """Check (and convert to float) every limit; returns ``self``.

        Raises:
            OptimalControlError: a bound that is not > 0, a motor line with only one of its two
                numbers, a non-finite or empty hinge range (``field`` names the input).
        """
        for name in ("torque_limit", "speed_limit", "hinge_stall_torque", "hinge_free_speed"):
            value = getattr(self, name)
            if value is None:
                continue
            value = float(value)
            if not (math.isfinite(value) and value > 0):
                raise OptimalControlError(f"{name} = {value:g}: accepted range > 0 (or None)",
                                          field=name)
            setattr(self, name, plausibility.check(name, value, error=OptimalControlError))
        if (self.hinge_stall_torque is None) != (self.hinge_free_speed is None):
            raise OptimalControlError(
                "hinge_stall_torque and hinge_free_speed: the motor line needs both (or neither)",
                field="hinge_free_speed" if self.hinge_free_speed is None else "hinge_stall_torque")
        for name in ("q_min", "q_max"):
            value = getattr(self, name)
            if value is not None:
                value = float(value)
                if not math.isfinite(value):
                    raise OptimalControlError(f"{name} = {value}: must be finite (or None)",
                                              field=name)
                setattr(self, name, value)
        if self.q_min is not None and self.q_max is not None and not self.q_min < self.q_max:
            raise OptimalControlError(
                f"hinge range q_min = {self.q_min:g} rad, q_max = {self.q_max:g} rad: need "
                "q_min < q_max", field="q_max")
        return self

    @property
    def has_motor_line(self) -> bool:
        return self.hinge_stall_torque is not None

    @property
    def torque_bound(self) -> "float | None":
        """The largest torque any limit allows (min of torque_limit and hinge_stall_torque), or
        None.
        This is the effort limit written into the URDF for the closed-loop check."""
        bounds = [b for b in (self.torque_limit, self.hinge_stall_torque) if b is not None]
        return min(bounds) if bounds else None

    def present(self) -> tuple:
        """Names (of :data:`LIMIT_NAMES`) of the limits that are set."""
        names = []
        if self.torque_limit is not None:
            names.append("torque")
        if self.speed_limit is not None:
            names.append("speed")
        if self.has_motor_line:
            names.append("motor_line")
        if self.q_min is not None:
            names.append("q_min")
        if self.q_max is not None:
            names.append("q_max")
        return tuple(names)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)

    def margins(self, tau, qdot, q) -> dict:
        """Per limit, the largest excess over the limit along the samples (<= 0: it holds) and the
        limit's scale: ``{name: (excess, scale)}``. Units: N m (torque, motor line), rad/s
        (speed), rad (range)."""
        tau, qdot, q = (np.abs(np.asarray(tau, float)), np.abs(np.asarray(qdot, float)),
                        np.asarray(q, float))
        out = {}
        if self.torque_limit is not None:
            out["torque"] = (float(np.max(tau) - self.torque_limit), self.torque_limit)
        if self.speed_limit is not None:
            out["speed"] = (float(np.max(qdot) - self.speed_limit), self.speed_limit)
        if self.has_motor_line:
            S = self.hinge_stall_torque
            line = tau + S / self.hinge_free_speed * qdot - S
            out["motor_line"] = (float(np.max(line)), self.hinge_stall_torque)
        if self.q_min is not None:
            out["q_min"] = (float(self.q_min - np.min(q)), 1.0)
        if self.q_max is not None:
            out["q_max"] = (float(np.max(q) - self.q_max), 1.0)
        return out

    def check(self, tau, qdot, q, *, rtol: float = 1e-3) -> dict:
        """``{name: {"excess": .., "held": bool}}``: a limit holds when its excess is at most
        ``rtol`` times its scale (the limit itself; 1 rad for the hinge range)."""
        return {name: {"excess": excess, "held": bool(excess <= rtol * scale)}
                for name, (excess, scale) in self.margins(tau, qdot, q).items()}

