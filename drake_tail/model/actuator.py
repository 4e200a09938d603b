"""The hinge actuator: a DC motor behind a gearbox (numpy; used by the Drake motor system and the
batch engine alike, so both clip torque the same way).

Shaft and hinge. ``stall_torque`` [N m], ``free_speed`` [rad/s] and ``rotor_inertia`` [kg m^2]
are at the motor shaft. A gearbox of ratio N gives the hinge N times the shaft torque and 1/N of
its speed, and the rotor's inertia appears at the hinge as the reflected inertia N^2 J_m (Drake's
``drake:gear_ratio``/``drake:rotor_inertia`` model).

What that model leaves out. The rotor (on the body, its axis along the hinge's) turns at
thetadot + N qdot, so its kinetic energy is J_m (thetadot + N qdot)^2 / 2 = N^2 J_m qdot^2 / 2
(the reflected inertia, in the model) + N J_m thetadot qdot (left out: it couples body and hinge,
adding N J_m to M12 of eq. 3, 1/N of the reflected inertia) + J_m thetadot^2 / 2 (left out: J_m
on the body's M11, 1/N^2 of it). The coupling is the larger part. Its size on the shipped
``geared_tail`` robot (N = 15, J_m = 1e-5 kg m^2): N J_m = 1.5e-4 kg m^2 against M12 = 0.029 ..
0.051 kg m^2 over the hinge range (0.29 .. 0.52 % of it), so a 10 deg open-loop rotation at
zero momentum (dtheta/dq = -M12/M11) comes out 0.3 .. 0.75 % larger with it (0.49 % for the
sweep from q0 = -30 deg; ``tests/model/test_actuator.py`` integrates it); a reversing gear train
(thetadot - N qdot) flips its sign. Closed-loop control absorbs it; open-loop predictions carry it
as an error of that size.

Envelope. The torque-speed line of a DC motor at its supply voltage, in all four quadrants, at
shaft speed w (signed) and shaft torque t (signed):

* motoring (t w >= 0): |t| <= stall_torque (1 - |w| / free_speed), so no driving torque past the
  free speed;
* braking (t w < 0): |t| <= stall_torque. The line would allow stall_torque (1 + |w|/free_speed)
  when braking, but that needs more than the stall current; the drive's current limit (the stall
  current, or ``peak_current`` where it is given) caps it. Regenerated energy is not stored.

With ``peak_current`` and ``torque_constant`` the torque is capped at ``torque_constant x
peak_current`` in every quadrant as well. The electrical read-outs (current, terminal voltage,
electrical power, copper loss) follow from the torque constant (= back-EMF constant in SI) and the
winding resistance: i = t / k_t, u = R i + k_t w, P = u i, P_cu = R i^2.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError

__all__ = ["ActuatorError", "Motor", "shaft_torque_bounds", "hinge_torque_bounds", "clip_torque",
           "electrical", "rotor_speed", "exceeds_envelope"]

ENVELOPE_RTOL = 1e-9   # a torque within this fraction of the bound counts as inside it


class ActuatorError(DrakeTailError):
    """A motor parameter is outside its accepted range (``field`` names it)."""


@dataclass
class Motor:
    """A DC motor and gearbox; SI units, at the motor shaft.

    Attributes:
        stall_torque: torque at zero speed [N m], > 0.
        free_speed: no-load speed [rad/s], > 0.
        rotor_inertia: rotor inertia [kg m^2], >= 0 (reflected to the hinge as gear_ratio^2 x it).
        gear_ratio: hinge speed = shaft speed / gear_ratio, hinge torque = gear_ratio x shaft
            torque; > 0.
        torque_constant: [N m/A] (optional; gives current, voltage, power and copper loss).
        resistance: winding resistance [ohm] (optional).
        voltage: supply voltage [V] (optional, informational; the line is stall/free speed).
        peak_current: the drive's current limit [A] (optional; caps |torque| at k_t x it).
    """

    stall_torque: float = 1.0
    free_speed: float = 600.0
    rotor_inertia: float = 0.0
    gear_ratio: float = 1.0
    torque_constant: "float | None" = None
    resistance: "float | None" = None
    voltage: "float | None" = None
    peak_current: "float | None" = None

    def __post_init__(self):
        self.validate()

    def validate(self, prefix: str = "motor.") -> "Motor":
        """Raise :class:`ActuatorError` naming the first bad field and its accepted range."""
        rules = (("stall_torque", "N m", False, True), ("free_speed", "rad/s", False, True),
                 ("rotor_inertia", "kg m^2", True, True), ("gear_ratio", "", False, True),
                 ("torque_constant", "N m/A", False, False), ("resistance", "ohm", False, False),
                 ("voltage", "V", False, False), ("peak_current", "A", False, False))
        for name, unit, zero_ok, required in rules:
            value = getattr(self, name)
            if value is None and not required:
                continue
            accepted = f"{'>=' if zero_ok else '>'} 0 {unit}".rstrip()
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ActuatorError(f"{prefix}{name}: {value!r} is not a number; accepted "
                                    f"{accepted}", field=prefix + name) from None
            if not math.isfinite(value) or value < 0 or (value == 0 and not zero_ok):
                raise ActuatorError(f"{prefix}{name} = {value:g}: accepted range {accepted}"
                                    + (" and finite" if not math.isfinite(value) else ""),
                                    field=prefix + name)
            setattr(self, name, bounds.check(name, value, name=prefix + name,
                                             error=ActuatorError))
        return self

    def replace(self, **changes) -> "Motor":
        """A validated copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    @property
    def reflected_inertia(self) -> float:
        """gear_ratio^2 x rotor_inertia [kg m^2]: the rotor's inertia as the hinge feels it."""
        return self.gear_ratio ** 2 * self.rotor_inertia

    @property
    def hinge_stall_torque(self) -> float:
        """gear_ratio x stall_torque [N m] (capped by the current limit where given)."""
        return self.gear_ratio * self.torque_cap

    @property
    def hinge_free_speed(self) -> float:
        """free_speed / gear_ratio [rad/s]."""
        return self.free_speed / self.gear_ratio

    @property
    def torque_cap(self) -> float:
        """The largest shaft torque in any quadrant [N m]: the stall torque, or k_t x the peak
        current where smaller."""
        cap = self.stall_torque
        if self.peak_current is not None and self.torque_constant is not None:
            cap = min(cap, self.torque_constant * self.peak_current)
        return cap

    @property
    def has_electrical(self) -> bool:
        """True when current, voltage and power can be computed (torque constant and resistance)."""
        return self.torque_constant is not None and self.resistance is not None


def rotor_speed(motor: Motor, hinge_rate):
    """Shaft speed [rad/s] = gear_ratio x hinge rate (arrays broadcast)."""
    return motor.gear_ratio * np.asarray(hinge_rate, dtype=float)


def shaft_torque_bounds(motor: Motor, shaft_speed):
    """``(lower, upper)`` shaft torque [N m] the motor can give at ``shaft_speed`` [rad/s].

    The four-quadrant envelope of the module docstring; arrays broadcast. Past the free speed
    the motor can only brake (the bound on the driving side crosses zero and is then capped at
    the braking limit)."""
    w = np.asarray(shaft_speed, dtype=float)
    cap = motor.torque_cap
    line = motor.stall_torque * (1.0 - np.abs(w) / motor.free_speed)
    drive = np.clip(line, -cap, cap)   # the bound in the direction of motion
    upper = np.where(w >= 0.0, drive, cap)
    lower = np.where(w >= 0.0, -cap, -drive)
    return lower, upper


def hinge_torque_bounds(motor: Motor, hinge_rate):
    """``(lower, upper)`` hinge torque [N m] at hinge rate [rad/s]: gear_ratio x the shaft bounds
    at shaft speed gear_ratio x hinge rate."""
    lower, upper = shaft_torque_bounds(motor, rotor_speed(motor, hinge_rate))
    return motor.gear_ratio * lower, motor.gear_ratio * upper


def clip_torque(motor: Motor, hinge_torque, hinge_rate):
    """The hinge torque [N m] the motor actually gives when ``hinge_torque`` is asked for at
    ``hinge_rate``: the request clipped to the envelope (arrays broadcast)."""
    lower, upper = hinge_torque_bounds(motor, hinge_rate)
    return np.minimum(np.maximum(np.asarray(hinge_torque, dtype=float), lower), upper)


def exceeds_envelope(motor: Motor, hinge_torque, hinge_rate, *, rtol: float = ENVELOPE_RTOL):
    """True where ``hinge_torque`` at ``hinge_rate`` lies outside the envelope (slack ``rtol``
    times the hinge stall torque)."""
    lower, upper = hinge_torque_bounds(motor, hinge_rate)
    tol = rtol * motor.hinge_stall_torque
    tau = np.asarray(hinge_torque, dtype=float)
    return (tau > upper + tol) | (tau < lower - tol)


def electrical(motor: Motor, hinge_torque, hinge_rate) -> dict:
    """Current [A], terminal voltage [V], electrical power [W] and copper loss [W] for the
    applied hinge torque [N m] at hinge rate [rad/s] (needs ``torque_constant`` and
    ``resistance``; arrays broadcast)."""
    if not motor.has_electrical:
        raise ActuatorError("motor.torque_constant and motor.resistance are both needed for "
                            "current and power", field="motor.torque_constant")
    shaft_torque = np.asarray(hinge_torque, dtype=float) / motor.gear_ratio
    current = shaft_torque / motor.torque_constant
    voltage = motor.resistance * current + motor.torque_constant * rotor_speed(motor, hinge_rate)
    return {"current": current, "voltage": voltage, "power": voltage * current,
            "copper_loss": motor.resistance * current ** 2}
