"""The one rule for a starting hinge angle nobody gave: :func:`default_q0`.

Every command that needs a starting (lift-off) hinge angle and was not given one (``--q0-deg``
or the robot file's ``flight.q0_deg``) uses this rule, so a robot's q0 follows from the same
three things in ``maneuver``, ``flight``, ``montecarlo``, ``design``, ``optimize``, ``sweep`` and
``spatial maneuver``: the appendage, the hinge range and the sign of the body rotation the hinge
has to produce.

* The preferred angle: a wheel 0; a tail +90 deg (straight down) when the hinge has to turn the
  body nose-up (or not at all), -90 deg (straight up) when nose-down. At zero momentum the body
  turns against the hinge (dtheta = -(M12 / M11) dq, eq. 8, with M12 / M11 > 0 for a tail below
  the hinge line), so a nose-up rotation sweeps the tail down from +90 deg through the back: the
  start leaves it the whole half turn. The rotation to produce is the one asked for minus the
  drift of the lift-off rate, ``dtheta - body_rate T`` (:func:`rotation_to_produce`): the
  cheetah's extended phase (-3.05 rad/s, nose-down) gives +90 deg and its gathered phase
  (+1.83 rad/s) -90 deg, the paper's defaults.
* If the preferred angle lies in the hinge range it is used; otherwise the middle of the range
  (the only start that leaves the hinge room to move either way).
"""

import math

__all__ = ["Q0_RULE", "default_q0", "preferred_q0", "rotation_to_produce"]

#: The rule in one sentence (the help texts and the README quote it).
Q0_RULE = ("a tail +90 deg (straight down) if the hinge must turn the body nose-up (dtheta - "
           "body rate x time >= 0), else -90 deg; a wheel 0; the middle of the hinge range when "
           "that angle is outside it")


def rotation_to_produce(dtheta: float = 0.0, body_rate: float = 0.0,
                        duration: float = 0.0) -> float:
    """The body rotation the hinge has to produce [rad]: the rotation asked for ``dtheta``
    [rad] minus the drift ``body_rate`` [rad/s] x ``duration`` [s] of the initial rate."""
    return dtheta - body_rate * duration


def preferred_q0(appendage: str, rotation: float = 0.0) -> float:
    """The paper's start [rad]: a wheel 0, a tail +pi/2 for a nose-up ``rotation`` >= 0 [rad]
    (:func:`rotation_to_produce`), else -pi/2."""
    if appendage == "wheel":
        return 0.0
    return math.pi / 2 if rotation >= 0 else -math.pi / 2


def default_q0(appendage: str, rotation: float = 0.0, q_min: float = -math.inf,
               q_max: float = math.inf) -> float:
    """The default hinge angle [rad] (the module's rule).

    Args:
        appendage: ``"tail"`` or ``"wheel"`` (a spatial ``"tail2"`` counts as a tail).
        rotation: the body rotation the hinge has to produce [rad], nose-up > 0
            (:func:`rotation_to_produce`).
        q_min, q_max: the hinge range [rad] (``-inf``/``inf`` when unlimited).

    Returns:
        :func:`preferred_q0` when it lies in ``[q_min, q_max]``, else the range's middle (or,
        with one end unlimited, the finite end).
    """
    q = preferred_q0("wheel" if appendage == "wheel" else "tail", rotation)
    if q_min <= q <= q_max:
        return q
    if math.isfinite(q_min) and math.isfinite(q_max):
        return 0.5 * (q_min + q_max)
    return q_min if math.isfinite(q_min) else q_max
