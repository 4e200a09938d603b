"""Spatial templates as URDF -> MultibodyPlant, with read-outs (attitude, shape, momentum).

``urdf/tail2.urdf`` and ``urdf/wheels3.urdf`` (``package://drake_tail/``) carry the defaults of
:class:`~drake_tail.model.spatial_params.SpatialParams`; :func:`spatial_urdf_text` writes any
parameters into them before parsing (as :func:`drake_tail.drake.plant.urdf_text` does for the planar
template). The body has no joint to the world, so Drake gives it a quaternion floating joint named
``body``: positions ``[qw, qx, qy, qz, x, y, z]`` (R_WB and the body CoM), velocities
``[w_WB (in W), v_WB (in W)]``, then the appendage's joints (``tail_yaw``, ``tail_pitch`` or
``wheel_x``, ``wheel_y``, ``wheel_z``), each with an actuator (URDF transmission) of the same order.

The angular momentum is Drake's ``CalcSpatialMomentumInWorldAboutPoint`` about the system CoM
(``CalcCenterOfMassPositionInWorld``), in the world frame.

**Actuator.** With a :class:`~drake_tail.model.actuator.Motor` every transmission's
``<actuator>`` gets its ``drake:gear_ratio`` (N) and ``drake:rotor_inertia`` (J_m), as the planar
:func:`drake_tail.drake.plant.urdf_text` writes the hinge's: the same motor and gearbox at every
actuated joint. Drake then adds the reflected inertia N^2 J_m to each actuated joint's diagonal
entry of the mass matrix (``CalcMassMatrix`` includes it, so the model-based controllers, which
evaluate the plant's own M, know it). The rotor is not a body: it adds nothing to the momentum
read-outs, and since it enters only the joint rows of M vdot + c = B u, the body's rows (the
momentum balance) are unchanged: with no external torque Drake's momentum about the system CoM
stays conserved. The actuation input stays the joint torque (Drake does not scale it by N).
"""

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant

from drake_tail.drake.plant import (
    ModelError,
    add_urdf_model,
    read_urdf,
    resolve_package_url,
    write_transmission,
)
from drake_tail.model.actuator import Motor
from drake_tail.model.spatial_params import SpatialParams

__all__ = [
    "SHAPE_JOINTS",
    "SPATIAL_URDF_FILES",
    "SpatialModel",
    "add_spatial_template",
    "make_spatial_plant",
    "spatial_urdf_text",
]

SPATIAL_URDF_FILES = {"tail2": "tail2.urdf", "wheels3": "wheels3.urdf"}
SHAPE_JOINTS = {"tail2": ("tail_yaw", "tail_pitch"),
                "wheels3": ("wheel_x", "wheel_y", "wheel_z")}


def _fmt(value: float) -> str:
    return repr(float(value))


def _set_inertial(link, mass, ixx, iyy, izz, xyz=(0.0, 0.0, 0.0)):
    inertial = link.find("inertial")
    inertial.find("origin").set("xyz", " ".join(_fmt(v) for v in xyz))
    inertial.find("mass").set("value", _fmt(mass))
    inertia = inertial.find("inertia")
    for key, value in (("ixx", ixx), ("iyy", iyy), ("izz", izz)):
        inertia.set(key, _fmt(value))


def spatial_urdf_text(params: SpatialParams, *, torque_limit: "float | None" = None,
                      motor: "Motor | None" = None) -> str:
    """The URDF of ``params`` as text.

    Args:
        params: the design (validated again here): masses, inertias, hinge / wheel mount, drawn
            lengths.
        torque_limit: effort limit [N m] on every actuated joint (Drake clamps the actuation
            input to it); ``None``: unlimited.
        motor: the motor and gearbox of every actuated joint: ``drake:gear_ratio`` and
            ``drake:rotor_inertia`` in each transmission's ``<actuator>`` (reflected inertia
            N^2 J_m on each joint); ``None``: an ideal actuator.

    Raises:
        ModelError: a bad ``torque_limit``, or the shipped URDF lacks a transmission.
    """
    params.validate()
    if motor is not None:
        motor.validate()
    if torque_limit is not None and not (math.isfinite(torque_limit) and torque_limit > 0):
        raise ModelError(f"torque_limit = {torque_limit}: accepted range > 0 N m (or None)")
    path = resolve_package_url(f"package://drake_tail/{SPATIAL_URDF_FILES[params.appendage]}")
    root, links, joints = read_urdf(path)
    p = params
    _set_inertial(links["body"], p.m0, p.Ix, p.Iy, p.Iz)
    if p.appendage == "tail2":
        joints["tail_pitch"].find("origin").set("xyz", f"{_fmt(-p.r)} 0 0")
        _set_inertial(links["tail_pitch_link"], p.link_mass, 0.0, 0.0, 0.0)
        _set_inertial(links["tail"], p.m1, p.I1, p.I1, p.I1, (-p.l, 0.0, 0.0))
        rod, ball = links["tail"].findall("visual")
        rod.find("origin").set("xyz", f"{_fmt(-p.l / 2)} 0 0")
        rod.find("geometry/cylinder").set("length", _fmt(p.l))
        ball.find("origin").set("xyz", f"{_fmt(-p.l)} 0 0")
    else:
        offset = " ".join(_fmt(v) for v in p.wheel_offset)
        for axis, name in enumerate(SHAPE_JOINTS["wheels3"]):
            joints[name].find("origin").set("xyz", offset)
            diag = [p.Iw / 2.0] * 3
            diag[axis] = p.Iw
            _set_inertial(links[name], p.mw, *diag)
    for name in SHAPE_JOINTS[p.appendage]:
        for old in joints[name].findall("limit"):
            joints[name].remove(old)
        if torque_limit is not None:
            ET.SubElement(joints[name], "limit", effort=_fmt(torque_limit), velocity="1e6")
    for name in SHAPE_JOINTS[p.appendage]:  # the same motor and gearbox at every joint
        gear_ratio, rotor = (1.0, 0.0) if motor is None else (motor.gear_ratio,
                                                              motor.rotor_inertia)
        write_transmission(root, name, gear_ratio, rotor, path)
    return ET.tostring(root, encoding="unicode")


@dataclasses.dataclass
class SpatialModel:
    """Handles to one spatial template in a MultibodyPlant; read-outs take the plant's context."""

    plant: object
    model_instance: object
    params: SpatialParams
    body: object
    shape_joints: tuple
    actuators: tuple
    motor: "Motor | None" = None

    # ------------------------------------------------------------------ indices
    @property
    def num_shape(self) -> int:
        return len(self.shape_joints)

    def shape_position_indices(self) -> np.ndarray:
        return np.array([j.position_start() for j in self.shape_joints])

    def shape_velocity_indices(self) -> np.ndarray:
        return np.array([j.velocity_start() for j in self.shape_joints])

    def shape_rate_state_indices(self) -> np.ndarray:
        """Indices of the shape rates in the plant's full state [positions, velocities]."""
        return self.plant.num_positions() + self.shape_velocity_indices()

    def actuated_rate_state_indices(self) -> np.ndarray:
        """For each entry of the plant's actuation vector, the index of its joint's rate in the
        plant's full state (the actuators' order: the URDF transmissions')."""
        nq = self.plant.num_positions()
        by_input = sorted(self.actuators, key=lambda a: a.input_start())
        return np.array([nq + a.joint().velocity_start() for a in by_input])

    @property
    def reflected_inertia(self) -> float:
        """N^2 J_m [kg m^2] the motor adds to each actuated joint (0 without a motor)."""
        return 0.0 if self.motor is None else self.motor.reflected_inertia

    # ------------------------------------------------------------------ state
    def set_state(self, context, *, R_WB=None, shape=None, shape_rates=None,
                  zero_momentum: bool = True, p_WB=(0.0, 0.0, 0.0)) -> None:
        """Set attitude ``R_WB`` (RotationMatrix, default identity), body CoM ``p_WB`` [m], shape
        angles [rad] and rates [rad/s]; with ``zero_momentum`` the body's angular and linear
        velocities are chosen (by a linear solve on Drake's momentum) so that the angular
        momentum about the system CoM and the CoM velocity are both zero."""
        plant = self.plant
        R_WB = RotationMatrix() if R_WB is None else RotationMatrix(R_WB)
        plant.SetFreeBodyPose(context, self.body, RigidTransform(R_WB, np.asarray(p_WB, float)))
        shape = np.zeros(self.num_shape) if shape is None else np.asarray(shape, float)
        rates = np.zeros(self.num_shape) if shape_rates is None else np.asarray(shape_rates, float)
        for joint, angle, rate in zip(self.shape_joints, shape, rates):
            joint.set_angle(context, float(angle))
            joint.set_angular_rate(context, float(rate))
        plant.SetFreeBodySpatialVelocity(context, self.body, _spatial_velocity(np.zeros(6)))
        if zero_momentum:
            # Momentum and CoM velocity are linear in the base velocity: solve for it.
            base = self.momentum_and_com_velocity(context)
            columns = []
            for k in range(6):
                e = np.zeros(6)
                e[k] = 1.0
                plant.SetFreeBodySpatialVelocity(context, self.body, _spatial_velocity(e))
                columns.append(self.momentum_and_com_velocity(context) - base)
            v = np.linalg.solve(np.array(columns).T, -base)
            plant.SetFreeBodySpatialVelocity(context, self.body, _spatial_velocity(v))

    # ------------------------------------------------------------------ read-outs
    def rotation(self, context) -> np.ndarray:
        """R_WB (3 x 3)."""
        return self.plant.EvalBodyPoseInWorld(context, self.body).rotation().matrix()

    def body_angular_velocity(self, context) -> np.ndarray:
        """omega_B: the body's angular velocity expressed in B [rad/s]."""
        V = self.plant.EvalBodySpatialVelocityInWorld(context, self.body)
        return self.rotation(context).T @ V.rotational()

    def shape(self, context) -> np.ndarray:
        """The appendage's joint angles [rad] (tail2: [psi, q]; wheels3: wheel angles)."""
        return np.array([j.get_angle(context) for j in self.shape_joints])

    def shape_rates(self, context) -> np.ndarray:
        return np.array([j.get_angular_rate(context) for j in self.shape_joints])

    def com_position(self, context) -> np.ndarray:
        return self.plant.CalcCenterOfMassPositionInWorld(context, [self.model_instance])

    def com_velocity(self, context) -> np.ndarray:
        return self.plant.CalcCenterOfMassTranslationalVelocityInWorld(
            context, [self.model_instance])

    def angular_momentum(self, context) -> np.ndarray:
        """Angular momentum about the system CoM, in W [kg m^2/s] (Drake)."""
        momentum = self.plant.CalcSpatialMomentumInWorldAboutPoint(
            context, [self.model_instance], self.com_position(context))
        return np.array(momentum.rotational())

    def momentum_and_com_velocity(self, context) -> np.ndarray:
        return np.concatenate([self.angular_momentum(context), self.com_velocity(context)])


def _spatial_velocity(v):
    return SpatialVelocity(w=np.asarray(v[:3], float), v=np.asarray(v[3:], float))


def add_spatial_template(plant, params: SpatialParams, *, torque_limit: "float | None" = None,
                         motor: "Motor | None" = None,
                         model_name: "str | None" = None) -> SpatialModel:
    """Parse the spatial template with ``params`` (and ``motor`` at every actuated joint, see
    :func:`spatial_urdf_text`) into a not yet finalized ``plant``."""
    text = spatial_urdf_text(params, torque_limit=torque_limit, motor=motor)
    model = add_urdf_model(plant, text, model_name=model_name, what="spatial")
    names = SHAPE_JOINTS[params.appendage]
    return SpatialModel(
        plant=plant, model_instance=model, params=params,
        body=plant.GetBodyByName("body", model),
        shape_joints=tuple(plant.GetJointByName(n, model) for n in names),
        actuators=tuple(plant.GetJointActuatorByName(f"{n}_motor", model) for n in names),
        motor=motor)


def make_spatial_plant(params: SpatialParams, *, torque_limit: "float | None" = None,
                       motor: "Motor | None" = None, gravity: bool = False, builder=None):
    """A finalized continuous-time MultibodyPlant holding one spatial template.

    Args:
        params: the design.
        torque_limit: effort limit [N m] of every actuator (``None``: unlimited).
        motor: the motor and gearbox of every actuated joint (gear ratio and rotor inertia in
            the URDF transmissions; ``None``: an ideal actuator).
        gravity: keep Drake's default gravity (it only moves the CoM on a parabola; default off).
        builder: a DiagramBuilder to add the plant and a SceneGraph to; ``None`` for a bare plant.

    Returns:
        ``(plant, model, scene_graph)``; ``scene_graph`` is None without a builder.
    """
    if builder is None:
        plant, scene_graph = MultibodyPlant(0.0), None
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    model = add_spatial_template(plant, params, torque_limit=torque_limit, motor=motor)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant, model, scene_graph
