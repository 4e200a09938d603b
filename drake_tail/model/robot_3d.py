"""The robot file's 3D sections, both written by ``drake-tail import-robot``: ``model`` (the
robot's own model file, URDF, SDF or MJCF, that the full plant is parsed from) and ``spatial``
(what the robot is in 3D: a 2-DOF tail or three reaction wheels, with the body's roll and yaw
inertias).

The planar commands need neither; :meth:`drake_tail.model.robot.Robot.spatial_params` makes the
spatial template of ``spatial`` and :meth:`~drake_tail.model.robot.Robot.validate` checks it
against the ``appendage`` section.
"""

from dataclasses import dataclass, field
from typing import Optional

from drake_tail.model import bounds
from drake_tail.model.constants import FORWARD_AXES
from drake_tail.model.robot_hardware import RobotError, _number

__all__ = ["ModelSpec", "SPATIAL_APPENDAGES", "SpatialSpec"]

#: The spatial appendages and the planar ``appendage.type`` each projects onto.
SPATIAL_APPENDAGES = {"tail2": "tail", "wheels3": "wheel"}


@dataclass
class ModelSpec:
    """The robot's own model file (the ``model:`` section; written by ``drake-tail
    import-robot``): ``path`` (URDF, SDF or MJCF ``.xml``; relative to the robot file, or a
    ``package://`` URL), the ``base`` link (default: the root link, skipping massless dummies on
    fixed joints), the appendage's ``mount`` (the hinge point [m] in the base link's frame), the
    model's ``forward`` axis in that frame (one of
    :data:`~drake_tail.model.constants.FORWARD_AXES`; z is up), joint positions [rad or m] by
    name for the ``flight_pose`` and ``landing_pose``, and
    ``package_paths`` (package name -> directory, relative to the robot file)."""

    path: str = ""
    base: Optional[str] = None
    mount: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    forward: str = "+x"
    flight_pose: dict[str, float] = field(default_factory=dict)
    landing_pose: dict[str, float] = field(default_factory=dict)
    package_paths: dict[str, str] = field(default_factory=dict)

    def validate(self) -> "ModelSpec":
        """Raise :class:`~drake_tail.model.robot_hardware.RobotError` naming the first bad
        ``model.*`` key."""
        if not self.path:
            raise RobotError("model.path: the model file (URDF, SDF or MJCF) is required",
                             field="model.path")
        if self.forward not in FORWARD_AXES:
            raise RobotError(f"model.forward: {self.forward!r}; accepted: "
                             f"{', '.join(FORWARD_AXES)}", field="model.forward")
        if len(self.mount) != 3:
            raise RobotError(f"model.mount: {list(self.mount)} needs 3 coordinates [m]",
                             field="model.mount")
        for i, value in enumerate(self.mount):
            _number(f"model.mount[{i}]", value, "m", negative_ok=True)
            bounds.check("mount", value, name=f"model.mount[{i}]", error=RobotError)
        for pose in ("flight_pose", "landing_pose"):
            for name, value in getattr(self, pose).items():
                _number(f"model.{pose}.{name}", value, "rad", negative_ok=True)
                bounds.check("joint_angle", value, name=f"model.{pose}.{name}",
                             error=RobotError)
        return self


@dataclass
class SpatialSpec:
    """The robot in 3D (the ``spatial:`` section; written by ``drake-tail import-robot
    --appendage tail2|wheels3``).

    ``appendage``: ``tail2`` (the 2-DOF tail: the ``appendage`` section is its tail, ``type:
    tail``; it swings in yaw too) or ``wheels3`` (three reaction wheels about the body's x, y, z:
    the ``appendage`` section is each wheel, ``type: wheel``, mass m1 and radius rho, spin inertia
    m1 rho^2, transverse half of it). ``Ix``, ``Iz`` [kg m^2]: the body's roll and yaw inertias
    about its CoM (``Iy`` is ``body.I0``), in the template's body frame (tail2: x from the hinge
    through the CoM; wheels3: the body frame; omitted:
    :data:`~drake_tail.model.constants.ROLL_TO_PITCH` and
    :data:`~drake_tail.model.constants.YAW_TO_PITCH` times I0). ``wheel_offset`` [m]: wheels3's
    centre from the body CoM in the body frame (default r behind it, ``(-r, 0, 0)``); its x-z
    length must be ``appendage.r``."""

    appendage: str = "tail2"
    Ix: Optional[float] = None
    Iz: Optional[float] = None
    wheel_offset: Optional[list[float]] = None

