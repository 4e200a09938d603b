"""The cheetah's flight phases (paper Table I) and the ballistic flight of the system CoM.

The CoM of a template leaving the ground at height ``z0`` with velocity ``(vx, vz)`` follows the
parabola ``p(t) = p0 + v0 t - g t^2 / 2 e_z`` and comes back to ``z_td`` at

    t_td = (vz + sqrt(vz^2 + 2 g (z0 - z_td))) / g            (:func:`flight_time`)

For the Table I presets :data:`PHASES` the lift-off vertical speed is ``vz = g dt / 2``, so the
flight lasts the phase's ``dt`` exactly.
"""

import math
from dataclasses import dataclass

import numpy as np

from drake_tail.model.cheetah import flight_phases
from drake_tail.model.errors import DrakeTailError

__all__ = ["GRAVITY", "DEFAULT_TAIL_RANGE", "DEFAULT_TOLERANCE", "DEFAULT_COM_HEIGHT",
           "DEFAULT_FORWARD_SPEED", "FlightError", "FlightPhase", "PHASES", "get_phase",
           "flight_time", "ballistic_com"]

#: Drake's default gravity magnitude [m/s^2] (make_plant keeps it).
GRAVITY = 9.81

#: Default hinge range of a tail [rad]: it lives behind the body and may sweep from 10 deg past
#: straight up (-100 deg) through straight back (0) to 10 deg past straight down (+100 deg).
#: A wheel spins freely (no range).
DEFAULT_TAIL_RANGE = (math.radians(-100.0), math.radians(100.0))

#: Default success tolerance on |touchdown pitch error| [rad] for the Monte Carlo (1 deg).
DEFAULT_TOLERANCE = math.radians(1.0)

#: Default CoM height at lift-off [m] and forward speed [m/s] (they only move the parabola).
DEFAULT_COM_HEIGHT = 0.5
DEFAULT_FORWARD_SPEED = 5.0


class FlightError(DrakeTailError):
    """A flight scenario is ill-posed (the message names the input and its accepted range)."""


@dataclass(frozen=True)
class FlightPhase:
    """One flight phase of the cheetah's rotary gallop (paper Table I).

    Attributes:
        name: ``"extended"`` or ``"gathered"``.
        duration: phase time dt [s].
        dtheta: body pitch change over the phase [rad] (what the body does with no appendage
            motion: ~ body_rate * duration).
        body_rate: omega = dtheta / dt [rad/s], the lift-off pitch rate.
    """

    name: str
    duration: float
    dtheta: float
    body_rate: float

    def liftoff_vertical_speed(self, g: float = GRAVITY) -> float:
        """vz = g dt / 2 [m/s]: the CoM comes back to its lift-off height after ``duration``."""
        return g * self.duration / 2.0


#: The two flight phases of paper Table I (derived from the shipped data, drake_tail.model.cheetah):
#: extended dt = 0.08 s, omega = -3.05 rad/s; gathered dt = 0.06 s, omega = 1.83 rad/s.
PHASES = {name: FlightPhase(name, duration=ph["dt"], dtheta=ph["dtheta"], body_rate=ph["omega"])
          for name, ph in flight_phases().items()}


def get_phase(name: str) -> FlightPhase:
    """The :data:`PHASES` entry ``name`` (raises :class:`FlightError` naming the accepted ones)."""
    try:
        return PHASES[name]
    except KeyError:
        raise FlightError(f"phase: unknown phase {name!r}; accepted: "
                          f"{', '.join(sorted(PHASES))}", field="phase") from None


def flight_time(vz: float, *, z0: float = 0.0, z_td: "float | None" = None,
                g: float = GRAVITY) -> float:
    """Time [s] for a CoM leaving height ``z0`` [m] at vertical speed ``vz`` [m/s] to come down to
    ``z_td`` (default ``z0``) on the parabola: ``(vz + sqrt(vz^2 + 2 g (z0 - z_td))) / g``.

    Raises:
        FlightError: the CoM never reaches ``z_td`` on the way down (apex below it), or the
            flight time is not positive.
    """
    z_td = z0 if z_td is None else z_td
    for name, value in (("vz", vz), ("z0", z0), ("z_td", z_td)):
        if not math.isfinite(value):
            raise FlightError(f"{name} = {value}: must be finite", field=name)
    if not (math.isfinite(g) and g > 0):
        raise FlightError(f"g = {g}: accepted range > 0 m/s^2", field="g")
    disc = vz ** 2 + 2.0 * g * (z0 - z_td)
    if disc < 0:
        apex = z0 + vz ** 2 / (2 * g)
        raise FlightError(f"touchdown height {z_td:g} m is above the apex {apex:.6g} m of the "
                          f"parabola (vz = {vz:g} m/s from z0 = {z0:g} m)",
                          field="touchdown_height")
    t = (vz + math.sqrt(disc)) / g
    if not t > 0:
        raise FlightError(f"flight time {t:g} s: accepted range > 0 s (give vz > 0 when "
                          "touching down at the lift-off height)", field="vz")
    return t


def ballistic_com(t, p0, v0, g: float = GRAVITY) -> np.ndarray:
    """The CoM ``[x, z]`` [m] on the parabola at times ``t``: ``p0 + v0 t - g t^2 / 2 e_z``;
    shape (len(t), 2)."""
    t = np.asarray(t, dtype=float)[..., None]
    return (np.asarray(p0, dtype=float) + np.asarray(v0, dtype=float) * t
            - 0.5 * g * t ** 2 * np.array([0.0, 1.0]))
