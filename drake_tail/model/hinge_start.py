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

**A landing** (``land``, ``landing-study``) starts from the ground, standing on its legs, so the
rule has one clause more (:func:`landing_q0`): a tail whose tip at the rule's angle would reach
the ground with the robot standing level in its landing pose (hinge height <= the tip's reach
below the hinge, ``reach sin q0``) starts straight back instead (0, or the middle of the hinge
range when 0 is outside it: the wheel's start). On the paper's tail and default legs the hinge
stands 0.44 m high and the tip reaches 0.54 m (l = 0.5 m and the 0.04 m tip sphere), so the
rule's +90 deg (any nose-up or zero correction, every rate-error landing of the study) would put
the tip 0.10 m into the ground at lift-off; -90 deg (straight up) clears it and is kept.
"""

import math

__all__ = ["Q0_RULE", "LANDING_Q0_RULE", "default_q0", "preferred_q0", "rotation_to_produce",
           "landing_q0"]

#: The rule in one sentence (the help texts and the README quote it).
Q0_RULE = ("a tail +90 deg (straight down) if the hinge must turn the body nose-up (dtheta - "
           "body rate x time >= 0), else -90 deg; a wheel 0; the middle of the hinge range when "
           "that angle is outside it")


#: The landing's clause in one sentence (``land`` and ``landing-study`` quote it).
LANDING_Q0_RULE = (Q0_RULE + "; a landing starts a tail straight back (0, or the middle of the "
                   "hinge range) when that angle would put its tip in the ground with the robot "
                   "standing in its landing pose")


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


def landing_q0(rule_q0: float, *, appendage: str, hinge_height: float, reach: float,
               q_min: float = -math.inf, q_max: float = math.inf) -> float:
    """The landing's start [rad] (the module's landing clause).

    Args:
        rule_q0: :func:`default_q0`'s angle [rad] for this flight.
        appendage: ``"tail"`` or ``"wheel"`` (a wheel's rim does not move with the hinge).
        hinge_height: the hinge's height [m] with the robot standing level in its landing pose.
        reach: how far below the hinge the tail's lowest point gets when it hangs straight down
            [m] (the tip's distance plus its radius).
        q_min, q_max: the hinge range [rad].

    Returns:
        ``rule_q0``, unless a tail's lowest point ``hinge_height - reach sin(rule_q0)`` is at or
        below the ground: then :func:`default_q0` of a wheel (0, or the range's middle).
    """
    if appendage == "wheel" or hinge_height - reach * math.sin(rule_q0) > 0.0:
        return rule_q0
    return default_q0("wheel", 0.0, q_min, q_max)
