"""The one rule for a lift-off (or initial) hinge angle nobody gave: :func:`default_q0`.

Every command that needs a starting hinge angle and was not given one (``--q0-deg`` or the robot
file's ``flight.q0_deg``) uses this rule, so a robot's q0 is the same in ``maneuver``,
``flight``, ``montecarlo``, ``design``, ``optimize``, ``sweep`` and ``spatial maneuver``:

* the preferred angle is the paper's: a wheel 0; a tail +90 deg (straight down) when the body
  starts nose-down or at rest (body rate <= 0: the tail then sweeps up through the back) and
  -90 deg (straight up) when it starts nose-up;
* if the preferred angle lies in the hinge range it is used; otherwise the middle of the hinge
  range (the only start that leaves the hinge room to move either way).

Without a hinge range (unlimited, or the paper's -100 .. 100 deg) this is the paper's cheetah
default.
"""

import math

__all__ = ["Q0_RULE", "default_q0", "preferred_q0"]

#: The rule in one sentence (the help texts and the README quote it).
Q0_RULE = ("q0 default: a tail +90 deg (straight down) if the lift-off body rate is <= 0, else "
           "-90 deg; a wheel 0; the middle of the hinge range when that angle is outside it")


def preferred_q0(appendage: str, body_rate: float = 0.0) -> float:
    """The paper's start [rad]: a wheel 0, a tail +pi/2 for ``body_rate`` <= 0 [rad/s], else
    -pi/2."""
    if appendage == "wheel":
        return 0.0
    return math.pi / 2 if body_rate <= 0 else -math.pi / 2


def default_q0(appendage: str, body_rate: float = 0.0, q_min: float = -math.inf,
               q_max: float = math.inf) -> float:
    """The default hinge angle [rad] (the module's rule).

    Args:
        appendage: ``"tail"`` or ``"wheel"`` (a spatial ``"tail2"`` counts as a tail).
        body_rate: the initial (lift-off) body pitch rate [rad/s].
        q_min, q_max: the hinge range [rad] (``-inf``/``inf`` when unlimited).

    Returns:
        :func:`preferred_q0` when it lies in ``[q_min, q_max]``, else the range's middle (or,
        with one end unlimited, the finite end).
    """
    q = preferred_q0("wheel" if appendage == "wheel" else "tail", body_rate)
    if q_min <= q <= q_max:
        return q
    if math.isfinite(q_min) and math.isfinite(q_max):
        return 0.5 * (q_min + q_max)
    return q_min if math.isfinite(q_min) else q_max
