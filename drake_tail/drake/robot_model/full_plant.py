"""The full multibody robot: the user's model with the appendage attached at the mount.

**The appendage** is the template's own URDF (:func:`drake_tail.drake.plant.urdf_text`: the tail
or wheel link, the hinge joint with its transmission, ``drake:gear_ratio`` and
``drake:rotor_inertia``, the effort limit and optional hinge stops) without the template's body
and planar base: its massless ``body`` frame is welded to the user's base at the mount
(``model.mount``, in the base link's frame) rotated so that the hinge frame's x axis is the
template's body axis (from the hinge through the CoM, ``mount_angle`` nose-up from the body
frame's x). So the hinge angle q is the template's: 0 along the axis backwards, +pi/2 down.
Three reaction wheels (``align="body"``) are welded with their axes along the body frame B
instead (the wheels spin about the robot's own x, y, z).

**The base floats**: Drake gives the model's root link a quaternion floating joint
(``QuaternionFloatingJoint``) at Finalize. The base must be that root or welded to it.

**The legs** (every other joint of the user's model), by ``legs``:

* ``"pd"``: held at the pose by Drake's implicit PD controllers on a discrete plant
  (``JointActuator.set_controller_gains(PdControllerGains(kp, kd))``, desired state on the
  plant's ``desired_state`` input): the PD force is computed implicitly inside the SAP step, so a
  stiff gain stays stable at the plant's time step, and it is clamped at the actuator's effort
  limit like any actuation. A joint without an actuator in the model gets one (unlimited effort,
  reported as a warning): implicit PD on every joint, no PD LeafSystem needed;
* ``"weld"``: welded at the pose (the joint is replaced by a weld; a continuous plant), so the
  robot is two rigid bodies and the template's prediction is exact when the model is symmetric
  about its x-z plane and the mount lies on it;
* ``"free"``: passive joints (a continuous plant), for conservation checks.
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    AddMultibodyPlantSceneGraph,
    MultibodyPlant,
)
from pydrake.multibody.tree import (
    JointActuatorIndex,
    PdControllerGains,
    PrismaticJoint,
    QuaternionFloatingJoint,
    RevoluteJoint,
    WeldJoint,
)

from drake_tail.drake.plant import add_urdf_model, urdf_text
from drake_tail.drake.robot_model.derivation import composite_inertia
from drake_tail.drake.robot_model.parse import (
    RobotModelError,
    add_user_model,
    body_rotation,
    find_base,
    leg_joints,
    pose_positions,
)
from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.model_source import ModelSource
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["LEG_MODES", "FULL_PLANT_TIME_STEP", "LEG_KP", "LEG_KD", "FullRobot",
           "appendage_urdf", "strip_template_body", "build_full_plant"]

LEG_MODES = ("pd", "weld", "free")
#: Time step [s] of the discrete plant of the PD-held legs: 0.1 ms, as the template's enforced
#: hinge stops (3000 steps in a 0.3 s flight).
FULL_PLANT_TIME_STEP = 1e-4
#: Default leg PD gains [N m/rad], [N m s/rad] (stiff: a 0.015 kg m^2 leg swings at ~140 rad/s,
#: well above the tail loop's 30-40 rad/s; damping ratio ~0.7).
LEG_KP = 300.0
LEG_KD = 3.0


@dataclass
class FullRobot:
    """Handles to the full robot in a finalized plant."""

    plant: object
    scene_graph: object
    model: object  # the user's model instance
    appendage_model: object
    base: object
    root: object  # the floating body (the base or a massless dummy welded to it)
    floating_joint: object
    hinge_joint: object
    actuator: object  # the hinge actuator
    leg_actuators: list
    shape_joints: tuple  # the appendage's joints (the hinge alone for a planar appendage)
    actuators: tuple  # the appendage's actuators, in its actuation port's order
    legs: str
    pose: dict  # leg joint -> position at the pose
    mount_angle: float  # [rad]
    r: float  # the hinge's distance from the model's CoM in the x-z plane [m]
    R_LT: np.ndarray  # the template's body frame (T; B with align "body") in the base link's
    R_RL: np.ndarray  # the base link in the root's frame
    p_RL: np.ndarray  # the base link's origin in the root's frame [m]
    derived: tuple  # (mass, com, inertia) of the user's model at the pose, body frame
    warnings: list = field(default_factory=list)
    R_LB: "np.ndarray | None" = None  # the body frame B in the base link's frame
    align: str = "axis"  # the appendage's frame: "axis" (T) or "body" (B)
    mount: "np.ndarray | None" = None  # the mount [m] in the base link's frame

    @property
    def mount_in_body(self) -> np.ndarray:
        """The mount [m] in the body frame B (origin at the base link's origin)."""
        return np.asarray(self.R_LB).T @ np.asarray(self.mount)

    def template_indices(self) -> dict:
        """Indices into the plant's state of the root's quaternion (4) and position (3), its
        angular and translational velocity (3 + 3, world frame), and the hinge's q and qdot."""
        nq = self.plant.num_positions()
        fq, fv = self.floating_joint.position_start(), self.floating_joint.velocity_start()
        return {"quaternion": fq, "position": fq + 4, "angular_velocity": nq + fv,
                "velocity": nq + fv + 3, "q": self.hinge_joint.position_start(),
                "qdot": nq + self.hinge_joint.velocity_start()}


def appendage_urdf(params: TemplateParams, *, torque_limit=None, motor=None, hinge=None) -> str:
    """The template's URDF for ``params`` without its body's mass, visuals and planar base, the
    hinge at the body frame's origin (to weld at the mount)."""
    return strip_template_body(urdf_text(params, torque_limit=torque_limit, motor=motor,
                                         hinge=hinge), "hinge")


def strip_template_body(text: str, first_joint) -> str:
    """A template URDF ``text`` without its body's mass and visuals, its world link and planar
    base, and with ``first_joint`` (the appendage's first joint, or a tuple of the joints on the
    body, e.g. the three wheels) at the body frame's origin."""
    first = (first_joint,) if isinstance(first_joint, str) else tuple(first_joint)
    # the transmission's drake:* tags carry no namespace declaration (Drake reads them so)
    root = ET.fromstring(text.replace("<drake:", "<drake__"))
    for link in root.findall("link"):
        if link.get("name") == "world":
            root.remove(link)
        if link.get("name") == "body":
            for child in list(link):
                link.remove(child)
    for joint in root.findall("joint"):
        if joint.get("name") == "planar_base":
            root.remove(joint)
        if joint.get("name") in first:
            joint.find("origin").set("xyz", "0 0 0")
    root.set("name", "appendage")
    return ET.tostring(root, encoding="unicode").replace("<drake__", "<drake:")


def _weld_joint(plant, joint, value: float) -> None:
    """Replace the one-dof ``joint`` by a weld at position ``value``."""
    parent, child = joint.frame_on_parent(), joint.frame_on_child()
    if isinstance(joint, RevoluteJoint):
        X_FM = RigidTransform(RotationMatrix(_axis_angle(joint.revolute_axis(), value)),
                              [0.0, 0.0, 0.0])
    elif isinstance(joint, PrismaticJoint):
        X_FM = RigidTransform(np.asarray(joint.translation_axis()) * value)
    else:
        raise RobotModelError(f"model: joint {joint.name()!r} ({joint.type_name()}) cannot be "
                              "welded at the pose", field="model")
    name = joint.name()
    plant.RemoveJoint(joint)
    plant.AddJoint(WeldJoint(f"{name}_welded", parent, child, X_FM))


def _axis_angle(axis, angle):
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def build_full_plant(source: ModelSource, params: "TemplateParams | None", *, mount, base=None,
                     forward: str = "+x", pose: "dict | None" = None, legs: str = "pd",
                     torque_limit: "float | None" = None, motor: "Motor | None" = None,
                     hinge: "HingeRange | None" = None, kp: float = LEG_KP, kd: float = LEG_KD,
                     time_step: "float | None" = None, gravity: bool = True,
                     plant_config=None, before_finalize=None,
                     builder=None, appendage_text: "str | None" = None,
                     shape_names=("hinge",), hinge_name: str = "hinge",
                     align: str = "axis") -> FullRobot:
    """The full robot's finalized plant (see the module docstring).

    Args:
        source: the user's prepared model.
        params: the template (the appendage's m1, l, I1 or rho; ``params.Jr`` = the motor's
            reflected inertia); its m0, I0 and r are not used (the model has its own). None
            with ``appendage_text``.
        mount: the hinge point [m] in the base link's frame.
        base, forward: the base link and the model's forward axis.
        pose: the leg joints' positions by name (the flight pose).
        legs: one of :data:`LEG_MODES`.
        torque_limit, motor, hinge: the hinge's effort limit [N m], motor and range (as the
            template's plant).
        kp, kd: leg PD gains [N m/rad], [N m s/rad] (``legs="pd"``).
        time_step: the plant's step [s]; default :data:`FULL_PLANT_TIME_STEP` with PD legs (or
            enforced hinge stops), else 0 (continuous).
        plant_config: a Drake MultibodyPlantConfig for the plant (its time step, contact model
            and approximation; with ``builder``), instead of ``time_step``.
        before_finalize: called as ``before_finalize(plant, scene_graph, model, appendage)``
            just before ``Finalize`` (to add a ground or collision geometry).
        builder: a DiagramBuilder (with a SceneGraph), or None for a bare plant.
        appendage_text: another appendage's URDF, its body stripped
            (:func:`strip_template_body`); default the planar tail or wheel of ``params``.
        shape_names: the appendage's joints (each driven by its ``<name>_motor``);
            hinge_name: the one whose range is the hinge's.
        align: the appendage's frame at the mount: ``"axis"`` (the template's body frame T,
            x from the hinge through the CoM: a tail or wheel on a hinge) or ``"body"`` (the
            body frame B: three reaction wheels spinning about the robot's own x, y, z).

    Raises:
        RobotModelError: a bad leg mode, base, pose or mount, or a base not welded to the root.
    """
    if legs not in LEG_MODES:
        raise RobotModelError(f"legs: {legs!r}; accepted: {', '.join(LEG_MODES)}", field="legs")
    if align not in ("axis", "body"):
        raise RobotModelError(f"align: {align!r}; accepted: axis, body", field="align")
    if not (kp > 0 and kd >= 0 and math.isfinite(kp) and math.isfinite(kd)):
        raise RobotModelError(f"leg gains kp = {kp}, kd = {kd}: accepted kp > 0, kd >= 0",
                              field="leg_gains")
    bounds.check("leg_kp", kp, name="kp", error=RobotModelError)
    bounds.check("leg_kd", kd, name="kd", error=RobotModelError)
    enforce = hinge is not None and hinge.enforce and hinge.limited
    if plant_config is not None:
        time_step = plant_config.time_step
    if time_step is None:
        time_step = FULL_PLANT_TIME_STEP if legs == "pd" or enforce else 0.0
    if legs == "pd" and not time_step > 0:
        raise RobotModelError("time_step: implicit PD legs need a discrete plant (> 0 s)",
                              field="time_step")
    if builder is None:
        plant, scene_graph = MultibodyPlant(time_step), None
    elif plant_config is not None:
        plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    model, warnings = add_user_model(plant, source)
    base_body = find_base(plant, model, base)
    positions = pose_positions(plant, model, pose, field="pose")
    R_LB = body_rotation(forward).matrix()

    # The derived template at the pose, on a scratch plant: the mount angle and r.
    scratch = MultibodyPlant(0.0)
    scratch_model, _ = add_user_model(scratch, source)
    scratch_base = find_base(scratch, scratch_model, base)
    scratch.Finalize()
    context = scratch.CreateDefaultContext()
    q = scratch.GetPositions(context)
    for joint in leg_joints(scratch, scratch_model):
        if joint.num_positions() == 1:
            q[joint.position_start()] = positions[joint.name()]
    scratch.SetPositions(context, q)
    derived = composite_inertia(scratch, context, scratch_model, scratch_base, R_LB)
    mount = np.asarray(mount, dtype=float)
    d = derived[1] - R_LB.T @ mount
    if not math.hypot(d[0], d[2]) > 0:
        raise RobotModelError("mount: the hinge is at the CoM's x-z position", field="mount")
    mount_angle = math.atan2(d[2], d[0])
    R_LT = R_LB @ RotationMatrix.MakeYRotation(-mount_angle).matrix() if align == "axis" else R_LB

    if appendage_text is None:
        appendage_text = appendage_urdf(params, torque_limit=torque_limit, motor=motor,
                                        hinge=hinge)
    appendage = add_urdf_model(plant, appendage_text, what="appendage")
    plant.WeldFrames(base_body.body_frame(), plant.GetBodyByName("body", appendage).body_frame(),
                     RigidTransform(RotationMatrix(R_LT), mount))
    joints = leg_joints(plant, model)
    actuated = {}
    for i in range(plant.num_actuators()):  # GetJointActuatorIndices needs a finalized plant
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        if actuator.model_instance() == model:
            actuated[actuator.joint().name()] = actuator
    if legs == "weld":
        for actuator in actuated.values():
            plant.RemoveJointActuator(actuator)
        for joint in joints:
            if joint.num_positions() == 1:
                _weld_joint(plant, joint, positions[joint.name()])
            else:
                raise RobotModelError(f"model: joint {joint.name()!r} has "
                                      f"{joint.num_positions()} positions; cannot weld it",
                                      field="model")
    elif legs == "pd":
        missing = []
        for joint in joints:
            if joint.num_velocities() != 1:
                raise RobotModelError(f"model: joint {joint.name()!r} has "
                                      f"{joint.num_velocities()} velocities; PD holds one-dof "
                                      "joints only", field="model")
            if joint.name() not in actuated:
                actuated[joint.name()] = plant.AddJointActuator(f"{joint.name()}_pd", joint)
                missing.append(joint.name())
        if missing:
            warnings.append(f"legs: the model has no actuator on {', '.join(missing)}; an "
                            "actuator without effort limit was added to hold each by PD")
        for actuator in actuated.values():
            actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    if before_finalize is not None:
        before_finalize(plant, scene_graph, model, appendage)
    plant.Finalize()

    floating = [plant.get_joint(i) for i in plant.GetJointIndices(model)
                if isinstance(plant.get_joint(i), QuaternionFloatingJoint)]
    if len(floating) != 1:
        raise RobotModelError("model: the model must float freely (one root link, no joint to "
                              "the world)", field="model")
    root = floating[0].child_body()
    if root.index() != base_body.index():
        chain = root
        while chain.index() != base_body.index():
            welds = [plant.get_joint(i) for i in plant.GetJointIndices(model)
                     if plant.get_joint(i).parent_body().index() == chain.index()
                     and isinstance(plant.get_joint(i), WeldJoint)
                     and _leads_to(plant, model, plant.get_joint(i).child_body(), base_body)]
            if not welds:
                raise RobotModelError(f"base: {base_body.name()!r} is not the floating root "
                                      f"{root.name()!r} or welded to it", field="base")
            chain = welds[0].child_body()
    default = plant.CreateDefaultContext()
    X_RL = plant.CalcRelativeTransform(default, root.body_frame(), base_body.body_frame())
    actuators = tuple(sorted((plant.GetJointActuatorByName(f"{n}_motor", appendage)
                              for n in shape_names), key=lambda a: a.input_start()))
    leg_actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices(model)]
    return FullRobot(
        plant=plant, scene_graph=scene_graph, model=model, appendage_model=appendage,
        base=base_body, root=root, floating_joint=floating[0],
        hinge_joint=plant.GetJointByName(hinge_name, appendage),
        actuator=plant.GetJointActuatorByName(f"{hinge_name}_motor", appendage),
        leg_actuators=leg_actuators,
        shape_joints=tuple(plant.GetJointByName(n, appendage) for n in shape_names),
        actuators=actuators, legs=legs, pose=positions, mount_angle=mount_angle,
        r=float(math.hypot(d[0], d[2])),
        R_LT=R_LT, R_RL=X_RL.rotation().matrix(), p_RL=np.asarray(X_RL.translation()),
        derived=derived, warnings=warnings, R_LB=R_LB, align=align, mount=mount)


def _leads_to(plant, model, body, target) -> bool:
    """``body`` is ``target`` or welded (through welds only) to it further down."""
    if body.index() == target.index():
        return True
    return any(_leads_to(plant, model, plant.get_joint(i).child_body(), target)
               for i in plant.GetJointIndices(model)
               if plant.get_joint(i).parent_body().index() == body.index()
               and isinstance(plant.get_joint(i), WeldJoint))
