"""The legs of the planar quadruped template: the robot file's ``legs:`` section and its
resolved numbers (SI, radians).

The sagittal-plane template carries one front and one hind leg (each stands for a pair of legs,
so its masses are a pair's), each a thigh on a hip joint and a shank on a knee joint, with a foot
sphere at the shank's end. Angles are relative, in the sense of the body pitch theta (nose-up
positive about the body's -y axis): a hip at 0 hangs the thigh straight down the body's -z axis
and a positive hip swings the foot forward; the knee is the shank's angle relative to the thigh.
The hips sit on the body's x axis, ``hip_spacing`` apart, centred on the body's CoM.

A robot file::

    legs:
      hip_spacing: 0.64        # m, front hip to hind hip
      thigh: 0.24              # m
      shank: 0.24              # m
      m_thigh: 1.0             # kg (a pair of thighs)
      m_shank: 0.5             # kg (a pair of shanks, with the feet)
      foot_radius: 0.024       # m
      hip_min_deg: -90.0
      hip_max_deg: 90.0
      knee_min_deg: 0.0
      knee_max_deg: 160.0
      hip_torque_limit: 205.0  # N m
      knee_torque_limit: 205.0 # N m
      kp: 307.0                # N m / rad, the joints' implicit PD
      kd: 19.0                 # N m s / rad
      flight_pose: {front_hip_deg: -45, front_knee_deg: 90, hind_hip_deg: -45, hind_knee_deg: 90}
      landing_pose: {front_hip_deg: -30, front_knee_deg: 60, hind_hip_deg: -30, hind_knee_deg: 60}

**Defaults** (any key left out; also the whole section when a robot file has no ``legs``):
with the body length ``L = 2 r`` (the hinge at the body's rear end; 0.8 m for the paper's body)
and the body mass ``m0``: ``hip_spacing = 0.8 L``, ``thigh = shank = 0.3 L``, ``foot_radius =
0.03 L``, body box height ``0.25 L``; light legs ``m_thigh = 0.025 m0`` and ``m_shank = 0.0125
m0`` (the legs together 7.5 % of the body: 3 kg on the paper's 40 kg body); joint torque limits
``M g (thigh + shank)`` with ``M`` the whole robot's mass (a leg carrying 2 robot weights at
half its length); ``kp = 1.5 M g (thigh + shank)`` [N m/rad] (a leg that stops the
robot's fall from a 0.3 s flight over ~5 cm; a standing knee gives ~0.1 rad) and
``kd = 2 sqrt(kp (M / 2) (thigh / 2)^2)`` (half the robot critically damped on a knee's
lever). The body keeps the mass ``m0`` and inertia ``I0`` of ``body``: the legs are added to it.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional

from drake_tail.model import bounds
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import GRAVITY

__all__ = ["LegsError", "LegPose", "LegsSpec", "Legs", "LEG_JOINTS", "default_legs"]

#: The leg joints, in the order of every leg vector (poses, targets, torques).
LEG_JOINTS = ("front_hip", "front_knee", "hind_hip", "hind_knee")


class LegsError(DrakeTailError):
    """A ``legs`` entry is out of range (``field`` is its dotted key)."""


@dataclass
class LegPose:
    """Joint angles of both legs [deg] (see the module docstring for the sense)."""

    front_hip_deg: float = -30.0
    front_knee_deg: float = 60.0
    hind_hip_deg: float = -30.0
    hind_knee_deg: float = 60.0

    def radians(self) -> tuple:
        """``(front_hip, front_knee, hind_hip, hind_knee)`` [rad]."""
        return tuple(math.radians(getattr(self, f"{name}_deg")) for name in LEG_JOINTS)


def _flight_pose() -> LegPose:
    return LegPose(-45.0, 90.0, -45.0, 90.0)


@dataclass
class LegsSpec:
    """The robot file's ``legs:`` section (``None``: the documented default)."""

    hip_spacing: Optional[float] = None
    thigh: Optional[float] = None
    shank: Optional[float] = None
    m_thigh: Optional[float] = None
    m_shank: Optional[float] = None
    foot_radius: Optional[float] = None
    body_length: Optional[float] = None
    body_height: Optional[float] = None
    hip_min_deg: float = -90.0
    hip_max_deg: float = 90.0
    knee_min_deg: float = 0.0
    knee_max_deg: float = 160.0
    hip_torque_limit: Optional[float] = None
    knee_torque_limit: Optional[float] = None
    kp: Optional[float] = None
    kd: Optional[float] = None
    flight_pose: LegPose = field(default_factory=_flight_pose)
    landing_pose: LegPose = field(default_factory=LegPose)

    def resolve(self, *, m0: float, r: float, m_appendage: float) -> "Legs":
        """The :class:`Legs` of a body of mass ``m0`` [kg] with its hinge ``r`` [m] behind the
        CoM and an appendage of mass ``m_appendage`` [kg] (for the defaults).

        Raises:
            LegsError: naming the first bad key (``legs.thigh``) and its accepted range.
        """
        length = _positive("legs.body_length", self.body_length, 2.0 * r)
        height = _positive("legs.body_height", self.body_height, 0.25 * length)
        thigh = _positive("legs.thigh", self.thigh, 0.3 * length)
        shank = _positive("legs.shank", self.shank, 0.3 * length)
        m_thigh = _positive("legs.m_thigh", self.m_thigh, 0.025 * m0)
        m_shank = _positive("legs.m_shank", self.m_shank, 0.0125 * m0)
        total = m0 + m_appendage + m_thigh + m_shank + m_thigh + m_shank
        weight_moment = total * GRAVITY * (thigh + shank)
        legs = Legs(
            hip_spacing=_positive("legs.hip_spacing", self.hip_spacing, 0.8 * length),
            thigh=thigh, shank=shank, m_thigh=m_thigh, m_shank=m_shank,
            foot_radius=_positive("legs.foot_radius", self.foot_radius, 0.03 * length),
            body_length=length, body_height=height,
            hip_range=_range("legs.hip", self.hip_min_deg, self.hip_max_deg),
            knee_range=_range("legs.knee", self.knee_min_deg, self.knee_max_deg),
            hip_torque_limit=_positive("legs.hip_torque_limit", self.hip_torque_limit,
                                       weight_moment),
            knee_torque_limit=_positive("legs.knee_torque_limit", self.knee_torque_limit,
                                        weight_moment),
            kp=_positive("legs.kp", self.kp, 1.5 * weight_moment),
            kd=None, flight_pose=_pose("legs.flight_pose", self.flight_pose),
            landing_pose=_pose("legs.landing_pose", self.landing_pose))
        # critical damping of half the robot on a knee with a thigh / 2 lever
        kd = _positive("legs.kd", self.kd,
                       2.0 * math.sqrt(legs.kp * total / 2.0 * (thigh / 2.0) ** 2),
                       zero_ok=True)
        legs = dataclasses.replace(legs, kd=kd)
        if not legs.foot_radius < min(thigh, shank):
            raise LegsError(f"legs.foot_radius = {legs.foot_radius:g}: accepted range below the "
                            f"shortest leg segment ({min(thigh, shank):g} m)",
                            field="legs.foot_radius")
        for name in ("flight_pose", "landing_pose"):
            pose = getattr(legs, name)
            for joint, value in zip(LEG_JOINTS, pose):
                low, high = legs.hip_range if joint.endswith("hip") else legs.knee_range
                if not low <= value <= high:
                    raise LegsError(
                        f"legs.{name}.{joint}_deg = {math.degrees(value):g}: outside the joint's "
                        f"range {math.degrees(low):g} .. {math.degrees(high):g} deg",
                        field=f"legs.{name}.{joint}_deg")
        return legs


def _positive(key, value, default, *, zero_ok=False):
    value = default if value is None else value
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise LegsError(f"{key}: {value!r} is not a number", field=key) from None
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero_ok):
        raise LegsError(f"{key} = {value:g}: accepted range {'>=' if zero_ok else '>'} 0",
                        field=key)
    bound = _LEG_BOUNDS.get(key.rsplit(".", 1)[-1])
    if bound is not None and not (zero_ok and value == 0):
        bounds.check(bound, value, name=key, error=LegsError)
    if value > 1e6:
        raise LegsError(f"{key} = {value:g}: accepted range up to 1e6 (SI)", field=key)
    return value


#: A ``legs`` key -> its entry of :data:`drake_tail.model.bounds.BOUNDS`.
_LEG_BOUNDS = {"body_length": "leg_length", "body_height": "leg_length", "thigh": "leg_length",
               "shank": "leg_length", "hip_spacing": "leg_length", "foot_radius": "leg_length",
               "m_thigh": "leg_mass", "m_shank": "leg_mass", "hip_torque_limit": "torque_limit",
               "knee_torque_limit": "torque_limit", "kp": "leg_kp", "kd": "leg_kd"}


def _range(key, low_deg, high_deg):
    for suffix, value in (("min_deg", low_deg), ("max_deg", high_deg)):
        if not math.isfinite(float(value)) or abs(float(value)) > 180.0:
            raise LegsError(f"{key}_{suffix} = {value}: accepted range -180 .. 180 deg",
                            field=f"{key}_{suffix}")
    if not low_deg < high_deg:
        raise LegsError(f"{key}_min_deg = {low_deg:g} must be below {key}_max_deg = "
                        f"{high_deg:g}", field=f"{key}_min_deg")
    return (math.radians(low_deg), math.radians(high_deg))


def _pose(key, pose: LegPose) -> tuple:
    for name in LEG_JOINTS:
        value = getattr(pose, f"{name}_deg")
        if not math.isfinite(float(value)):
            raise LegsError(f"{key}.{name}_deg = {value}: must be finite",
                            field=f"{key}.{name}_deg")
    return pose.radians()


@dataclass(frozen=True)
class Legs:
    """Resolved legs (SI, radians): see :class:`LegsSpec` and the module docstring.

    ``flight_pose`` and ``landing_pose`` are ``(front_hip, front_knee, hind_hip, hind_knee)``;
    ``hip_range``, ``knee_range`` are ``(low, high)``.
    """

    hip_spacing: float
    thigh: float
    shank: float
    m_thigh: float
    m_shank: float
    foot_radius: float
    body_length: float
    body_height: float
    hip_range: tuple
    knee_range: tuple
    hip_torque_limit: float
    knee_torque_limit: float
    kp: float
    kd: "float | None"
    flight_pose: tuple
    landing_pose: tuple

    @property
    def mass(self) -> float:
        """Both legs' mass [kg]."""
        return 2.0 * (self.m_thigh + self.m_shank)

    @property
    def torque_limits(self) -> tuple:
        """Effort limits [N m] in :data:`LEG_JOINTS` order."""
        return (self.hip_torque_limit, self.knee_torque_limit) * 2

    def foot_below_hip(self, pose) -> tuple:
        """``(forward, down)`` [m] of the foot centre of a leg at ``(hip, knee)`` [rad] from its
        hip, in the body frame."""
        hip, knee = pose
        forward = self.thigh * math.sin(hip) + self.shank * math.sin(hip + knee)
        down = self.thigh * math.cos(hip) + self.shank * math.cos(hip + knee)
        return forward, down

    def standing_height(self, pose=None) -> float:
        """Height [m] of the body frame (its CoM) above the ground when both feet at ``pose``
        (default the landing pose) touch it with the body level: the lower foot's depth below
        the hips plus the foot radius."""
        pose = self.landing_pose if pose is None else pose
        down = max(self.foot_below_hip(pose[:2])[1], self.foot_below_hip(pose[2:])[1])
        return down + self.foot_radius


def default_legs(*, m0: float, r: float, m_appendage: float) -> Legs:
    """The documented default legs of a body (``LegsSpec().resolve``)."""
    return LegsSpec().resolve(m0=m0, r=r, m_appendage=m_appendage)
