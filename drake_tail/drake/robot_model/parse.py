"""The user's model in a MultibodyPlant: Drake's Parser on a prepared
:class:`~drake_tail.model.model_source.ModelSource`, the base link, the body frame and the
joint pose by name.

**Base.** The base body is ``base`` when given, else the model's root link, skipping massless
dummies joined to the next link by a fixed joint (a ROS ``base_footprint``/``base_link`` pair).

**Body frame.** The package's body frame B has x forward, y left, z up. The model's forward axis
in the base link's frame L is ``forward`` (``+x``, ``-x``, ``+y``, ``-y``; the model's z is up), so
``R_LB`` is a rotation about z (:func:`body_rotation`).

**Joints.** The leg joints are every joint of the model with one or more degrees of freedom
(revolute, prismatic, ...), the floating joint Drake adds to the root excepted; a pose gives their
positions by name (unnamed ones stay at 0, or at their limit's nearest value when 0 is out of it).
"""

import logging
import math
import xml.etree.ElementTree as ET

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.tree import WeldJoint

from drake_tail.model.constants import FORWARD_AXES
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.model_source import ModelSource

__all__ = ["RobotModelError", "robot_file_error", "add_user_model", "find_base",
           "body_rotation", "leg_joints", "pose_positions", "joint_range"]

#: Yaw [rad] of the body frame's x axis in the base link's frame, per forward axis.
_FORWARD_YAW = {"+x": 0.0, "-x": math.pi, "+y": math.pi / 2, "-y": -math.pi / 2}


class RobotModelError(DrakeTailError):
    """The user's model cannot be used as asked (``field``: ``model``, ``base``, ``pose``, ...)."""


def robot_file_error(err: RobotModelError) -> RobotModelError:
    """``err`` named by the robot file's ``model:`` key when it is about one of its entries
    (``base``, ``mount``, ``forward``, ``landing_pose``, and ``pose``: the file's
    ``flight_pose``), else ``err`` itself."""
    if err.field not in ("base", "pose", "mount", "forward", "landing_pose"):
        return err
    key = "flight_pose" if err.field == "pose" else err.field
    message = str(err)
    for prefix in (err.field, "--pose"):
        if message.startswith(prefix):
            message = message[len(prefix):].lstrip(".: ")
    if message.startswith("pose."):
        message = message[len("pose."):]
    return RobotModelError(f"robot file model.{key}: {message}", field=f"model.{key}")


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def add_user_model(plant, source: ModelSource, *, model_name: "str | None" = None):
    """Parse ``source`` into the not yet finalized ``plant``.

    Args:
        plant: a MultibodyPlant (with a SceneGraph when the geometry is wanted), not finalized.
        source: the prepared model (:func:`drake_tail.io.model_import.prepare_model`).
        model_name: rename the model instance (URDF only; else Drake's name).

    Returns:
        ``(model_instance, warnings)``: Drake's own parser warnings, one string each.

    Raises:
        RobotModelError: Drake's Parser refuses the file (the message names it).
    """
    parser = Parser(plant)
    for name, folder in source.packages:
        if not parser.package_map().Contains(name):
            parser.package_map().Add(name, folder)
    text = source.text
    if model_name is not None and text is not None:
        root = ET.fromstring(text)
        root.set("name", model_name)
        text = ET.tostring(root, encoding="unicode")
    collect = _Collect()
    logger = logging.getLogger("drake")
    logger.addHandler(collect)
    try:
        if text is not None:
            models = parser.AddModelsFromString(text, source.format)
        else:
            models = parser.AddModels(source.filename)
    except RuntimeError as err:
        raise RobotModelError(f"{source.filename}: Drake's Parser cannot read the model: "
                              f"{str(err).strip()}", field="model") from None
    finally:
        logger.removeHandler(collect)
    if len(models) != 1:
        raise RobotModelError(f"{source.filename}: holds {len(models)} models; drake-tail "
                              "imports one robot", field="model")
    return models[0], [f"Drake: {m.strip()}" for m in collect.messages]


def _is_massless(body) -> bool:
    return not body.default_mass() > 0


def find_base(plant, model, base: "str | None" = None):
    """The base body of ``model`` (see the module docstring).

    Raises:
        RobotModelError: ``base`` names no link of the model, or the model has several root links.
    """
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(model)]
    if base is not None:
        if not plant.HasBodyNamed(base, model):
            names = ", ".join(b.name() for b in bodies)
            raise RobotModelError(f"base: no link {base!r} in the model; its links: {names}",
                                  field="base")
        return plant.GetBodyByName(base, model)
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(model)]
    world = plant.world_body().index()
    children = {j.child_body().index() for j in joints if j.parent_body().index() != world}
    roots = [b for b in bodies if b.index() not in children]
    if len(roots) != 1:
        raise RobotModelError(f"base: the model has {len(roots)} root links "
                              f"({', '.join(b.name() for b in roots)}); name one", field="base")
    body = roots[0]
    while _is_massless(body):
        out = [j for j in joints if j.parent_body().index() == body.index()]
        if len(out) != 1 or not isinstance(out[0], WeldJoint):
            break
        body = out[0].child_body()
    return body


def body_rotation(forward: str) -> RotationMatrix:
    """``R_LB``: the body frame B (x forward, y left, z up) in the base link's frame L."""
    if forward not in FORWARD_AXES:
        raise RobotModelError(f"forward: {forward!r}; accepted: {', '.join(FORWARD_AXES)}",
                              field="forward")
    return RotationMatrix.MakeZRotation(_FORWARD_YAW[forward])


def leg_joints(plant, model) -> list:
    """The joints of ``model`` with degrees of freedom, the floating base excepted (in index
    order)."""
    out = []
    for index in plant.GetJointIndices(model):
        joint = plant.get_joint(index)
        if joint.num_positions() == 0:
            continue
        if joint.parent_body().index() == plant.world_body().index() and \
                joint.num_velocities() == 6:
            continue  # the floating base
        out.append(joint)
    return out


def joint_range(joint, *, center: float = 0.0, default: float = 0.5) -> tuple:
    """``(lower, upper)`` of a one-dof joint: its limits, or ``center -+ default`` where it has
    none."""
    lo = float(joint.position_lower_limits()[0])
    hi = float(joint.position_upper_limits()[0])
    if not math.isfinite(lo):
        lo = center - default
    if not math.isfinite(hi):
        hi = center + default
    return lo, hi


def pose_positions(plant, model, pose: "dict | None", *, field: str = "pose") -> dict:
    """``{joint name: position}`` of every leg joint: ``pose`` by name, else 0 clipped into the
    joint's limits.

    Raises:
        RobotModelError: a name that is no leg joint, a non-finite value, a joint with more than one
            position named, or a value outside the joint's limits (naming ``field.name``).
    """
    joints = {j.name(): j for j in leg_joints(plant, model)}
    pose = dict(pose or {})
    for name, value in pose.items():
        if name not in joints:
            raise RobotModelError(f"{field}.{name}: no such joint; the model's joints: "
                                  f"{', '.join(joints)}", field=field)
        if not math.isfinite(float(value)):
            raise RobotModelError(f"{field}.{name} = {value}: not finite", field=field)
    out = {}
    for name, joint in joints.items():
        if joint.num_positions() != 1:
            if name in pose:
                raise RobotModelError(f"{field}.{name}: a joint with {joint.num_positions()} "
                                      "positions cannot be set by one number", field=field)
            continue
        lo = float(joint.position_lower_limits()[0])
        hi = float(joint.position_upper_limits()[0])
        if name in pose:
            value = float(pose[name])
            if not lo - 1e-12 <= value <= hi + 1e-12:
                raise RobotModelError(f"{field}.{name} = {value:g}: outside the joint's "
                                      f"limits [{lo:g}, {hi:g}]", field=field)
        else:
            value = float(np.clip(0.0, lo, hi))
        out[name] = value
    return out
