"""The planar quadruped template: the body + appendage template with two legs, collision
geometry and a ground, in a discrete MultibodyPlant with SAP contact (or, for the landing's
flight phase, a continuous plant without the ground).

**Models.** Two URDF documents generated from parameters and parsed into one plant:

* the template of :func:`drake_tail.drake.plant.urdf_text` (planar floating base ``[x, z,
  theta]``, the hinge ``q``, motor and hinge stops as there) with collision geometry added: the
  body's box (``body_length`` x 0.3 x ``body_height``), the tail's tip (a 0.04 m sphere at its
  CoM, where the drawn ball is) or the wheel's rim (a sphere of radius ``rho`` on the hinge: its
  section in the plane is the rim). With ``appendage="none"`` the hinge is a fixed joint and the
  appendage a point mass ``m1`` on it (the lump kept for the comparison, no collision geometry,
  no actuator);
* the legs (:func:`legs_urdf_text`): a massless ``hip_mount`` welded to the body frame, hips
  ``hip_spacing / 2`` ahead of and behind the body's CoM on its x axis, each leg a thigh and a
  shank (thin rods, Drake's ``SpatialInertia.ThinRodWithMass``) on revolute hip and knee joints
  (axis ``0 -1 0``: the pitch sense; position and effort limits from
  :class:`~drake_tail.model.legs.Legs`) and a foot sphere at the shank's end.

**Contact.** The ground is a half-space ``z <= 0`` on the world body. Every collision geometry
carries Drake's proximity properties (:class:`ContactSettings`): Coulomb friction ``mu`` (the
same on both sides, so the pair's combined friction is ``mu``), point-contact stiffness and
Hunt-Crossley dissipation (the SAP "lagged"/"similar" approximations read them; "sap" reads the
relaxation time), and a compliant hydroelastic modulus for the ``hydroelastic_with_fallback``
option (the ground is rigid-hydroelastic). The robot's own geometries never collide with each
other (a collision filter), so every contact Drake reports is a robot-ground contact. The
contact model, the discrete contact approximation and the time step are the scenario's
``MultibodyPlantConfig`` (``AddMultibodyPlant``).

**Legs under implicit PD.** Every leg actuator has Drake's ``PdControllerGains(kp, kd)``: the
plant computes the PD torque implicitly in its discrete step (stable at any stiffness), clamps it
at the URDF effort limit, and reads the targets from its desired-state input port of the legs'
model instance.
"""

import dataclasses
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from drake_tail.drake.plant import TemplateModel, add_urdf_model, params_with_motor, urdf_text
from drake_tail.model.actuator import Motor
from drake_tail.model.constants import APPENDAGE_MODES, DEFAULT_MU
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.legs import LEG_JOINTS, Legs
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["APPENDAGE_MODES", "TAIL_TIP_RADIUS", "ContactSettings", "LeggedModel",
           "legs_urdf_text", "legged_template_urdf_text", "contact_properties", "add_ground",
           "make_legged_plant"]


#: Radius [m] of the tail tip's collision sphere (the drawn ball of ``urdf/tail.urdf``).
TAIL_TIP_RADIUS = 0.04


@dataclass
class ContactSettings:
    """The ground's and the robot's contact material (Drake proximity properties).

    Attributes:
        mu: Coulomb friction coefficient (static = dynamic) of the ground and the robot [1].
        point_stiffness: point-contact stiffness of each robot geometry [N/m] (the ground is
            rigid): a 45 kg robot standing on two feet sinks ~0.2 mm.
        dissipation: Hunt-Crossley dissipation [s/m] (SAP's lagged and similar approximations).
        relaxation_time: SAP's linear dissipation time scale [s] (the ``sap`` approximation).
        hydroelastic_modulus: the robot geometries' compliant hydroelastic modulus [Pa] (used
            by the ``hydroelastic_with_fallback`` contact model).
    """

    mu: float = DEFAULT_MU
    point_stiffness: float = 1e6
    dissipation: float = 5.0
    relaxation_time: float = 0.01
    hydroelastic_modulus: float = 5e7

    def validate(self) -> "ContactSettings":
        for name in ("mu", "point_stiffness", "dissipation", "relaxation_time",
                     "hydroelastic_modulus"):
            value = getattr(self, name)
            zero_ok = name in ("dissipation", "relaxation_time")
            if not (math.isfinite(value) and (value >= 0 if zero_ok else value > 0)):
                raise DrakeTailError(f"contact.{name} = {value}: accepted range "
                                     f"{'>=' if zero_ok else '>'} 0", field=f"contact.{name}")
        if self.mu > 5.0:
            raise DrakeTailError(f"contact.mu = {self.mu:g}: accepted range 0 < mu <= 5",
                                 field="contact.mu")
        return self


#: Drake's URDF extension namespace (``drake:`` tags).
DRAKE_NS = "http://drake.mit.edu"
ET.register_namespace("drake", DRAKE_NS)


def _drake(tag: str) -> str:
    return f"{{{DRAKE_NS}}}{tag}"


def _parse(text: str):
    """Parse URDF text whose ``drake:`` tags may lack the namespace declaration."""
    if "xmlns:drake" not in text:
        text = text.replace("<robot ", f'<robot xmlns:drake="{DRAKE_NS}" ', 1)
    return ET.fromstring(text)


def _fmt(value: float) -> str:
    return repr(float(value))


def _proximity(parent, contact: ContactSettings, *, hydro_length: "float | None") -> None:
    """Append ``<drake:proximity_properties>`` to a ``<collision>`` element."""
    props = ET.SubElement(parent, _drake("proximity_properties"))
    for tag, value in (("mu_dynamic", contact.mu), ("mu_static", contact.mu),
                       ("point_contact_stiffness", contact.point_stiffness),
                       ("hunt_crossley_dissipation", contact.dissipation),
                       ("relaxation_time", contact.relaxation_time),
                       ("hydroelastic_modulus", contact.hydroelastic_modulus)):
        ET.SubElement(props, _drake(tag), value=_fmt(value))
    ET.SubElement(props, _drake("compliant_hydroelastic"))
    if hydro_length is not None:
        ET.SubElement(props, _drake("mesh_resolution_hint"), value=_fmt(hydro_length))


def _collision(link, name, xyz, geometry: str, contact: ContactSettings, *, hint, **attrs):
    collision = ET.SubElement(link, "collision", name=name)
    ET.SubElement(collision, "origin", xyz=" ".join(_fmt(v) for v in xyz), rpy="0 0 0")
    ET.SubElement(ET.SubElement(collision, "geometry"), geometry, **attrs)
    _proximity(collision, contact, hydro_length=hint)


def _rod(link, mass: float, length: float) -> None:
    """A thin rod of ``mass`` along the link's -z axis from its origin (Drake's
    ``SpatialInertia.ThinRodWithMass`` about its CoM)."""
    inertia = SpatialInertia.ThinRodWithMass(mass, length, [0.0, 0.0, 1.0])
    moments = inertia.CalcRotationalInertia().get_moments()
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=f"0 0 {_fmt(-length / 2)}", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_fmt(mass))
    ET.SubElement(inertial, "inertia", ixx=_fmt(moments[0]), iyy=_fmt(moments[1]),
                  izz=_fmt(max(moments[2], 1e-9 * moments[0])), ixy="0", ixz="0", iyz="0")
    visual = ET.SubElement(link, "visual")
    ET.SubElement(visual, "origin", xyz=f"0 0 {_fmt(-length / 2)}", rpy="0 0 0")
    ET.SubElement(ET.SubElement(visual, "geometry"), "cylinder", radius="0.015",
                  length=_fmt(length))
    ET.SubElement(ET.SubElement(visual, "material", name="leg_blue"), "color",
                  rgba="0.2 0.3 0.7 1")


def legs_urdf_text(legs: Legs, contact: ContactSettings) -> str:
    """The legs' URDF (see the module docstring): links ``hip_mount``, ``{front,hind}_thigh``,
    ``{front,hind}_shank`` (with the foot sphere ``{front,hind}_foot``), joints and actuators
    ``{front,hind}_{hip,knee}`` in :data:`~drake_tail.model.legs.LEG_JOINTS` order."""
    root = ET.Element("robot", name="legs")
    ET.SubElement(root, "link", name="hip_mount")
    for side, sign in (("front", 1.0), ("hind", -1.0)):
        thigh = ET.SubElement(root, "link", name=f"{side}_thigh")
        _rod(thigh, legs.m_thigh, legs.thigh)
        shank = ET.SubElement(root, "link", name=f"{side}_shank")
        _rod(shank, legs.m_shank, legs.shank)
        _collision(shank, f"{side}_foot", (0.0, 0.0, -legs.shank), "sphere", contact,
                   hint=legs.foot_radius / 2, radius=_fmt(legs.foot_radius))
        visual = ET.SubElement(shank, "visual")
        ET.SubElement(visual, "origin", xyz=f"0 0 {_fmt(-legs.shank)}", rpy="0 0 0")
        ET.SubElement(ET.SubElement(visual, "geometry"), "sphere",
                      radius=_fmt(legs.foot_radius))
        for joint, parent, child, xyz, (low, high), effort in (
                ("hip", "hip_mount", f"{side}_thigh", (sign * legs.hip_spacing / 2, 0.0, 0.0),
                 legs.hip_range, legs.hip_torque_limit),
                ("knee", f"{side}_thigh", f"{side}_shank", (0.0, 0.0, -legs.thigh),
                 legs.knee_range, legs.knee_torque_limit)):
            element = ET.SubElement(root, "joint", name=f"{side}_{joint}", type="revolute")
            ET.SubElement(element, "parent", link=parent)
            ET.SubElement(element, "child", link=child)
            ET.SubElement(element, "origin", xyz=" ".join(_fmt(v) for v in xyz), rpy="0 0 0")
            ET.SubElement(element, "axis", xyz="0 -1 0")
            ET.SubElement(element, "limit", lower=_fmt(low), upper=_fmt(high),
                          effort=_fmt(effort), velocity="1e4")
    for name in LEG_JOINTS:  # actuators in LEG_JOINTS order
        transmission = ET.SubElement(root, "transmission", type="SimpleTransmission",
                                     name=f"{name}_transmission")
        ET.SubElement(transmission, "actuator", name=f"{name}_motor")
        ET.SubElement(transmission, "joint", name=name)
        ET.SubElement(transmission, "mechanicalReduction").text = "1"
    return ET.tostring(root, encoding="unicode")


def legged_template_urdf_text(params: TemplateParams, legs: Legs, contact: ContactSettings, *,
                              appendage: str, torque_limit: "float | None" = None,
                              motor: "Motor | None" = None,
                              hinge: "HingeRange | None" = None) -> str:
    """The template's URDF (:func:`~drake_tail.drake.plant.urdf_text`) with the body's and the
    appendage's collision geometry; with ``appendage="none"`` a fixed hinge and the appendage a
    point mass ``m1`` on it (no actuator, no collision)."""
    if appendage == "none":
        # a point mass on the hinge (I1: a negligible 1e-9 kg m^2, which the template needs)
        lump = TemplateParams.tail(m1=params.m1, l=0.0, I1=1e-9, r=params.r, m0=params.m0,
                                   I0=params.I0)
        text = urdf_text(lump)
    else:
        text = urdf_text(params, torque_limit=torque_limit, motor=motor, hinge=hinge)
    root = _parse(text)
    links = {link.get("name"): link for link in root.findall("link")}
    body = links["body"]
    body.find("visual/geometry/box").set(
        "size", f"{_fmt(legs.body_length)} 0.3 {_fmt(legs.body_height)}")
    body.findall("visual")[1].find("origin").set("xyz", f"{_fmt(legs.body_length / 2)} 0 0")
    _collision(body, "body_box", (0.0, 0.0, 0.0), "box", contact,
               hint=legs.body_height / 2,
               size=f"{_fmt(legs.body_length)} 0.3 {_fmt(legs.body_height)}")
    if appendage == "none":
        joint = next(j for j in root.findall("joint") if j.get("name") == "hinge")
        joint.set("type", "fixed")
        for old in joint.findall("axis") + joint.findall("limit"):
            joint.remove(old)
        for transmission in root.findall("transmission"):
            root.remove(transmission)
    elif params.appendage == "tail":
        _collision(links["tail"], "tail_tip", (-max(params.l, 0.05), 0.0, 0.0), "sphere",
                   contact, hint=TAIL_TIP_RADIUS / 2, radius=_fmt(TAIL_TIP_RADIUS))
    else:
        radius = params.rho if params.rho > 0 else math.sqrt(params.I1 / params.m1)
        _collision(links["wheel"], "wheel_rim", (0.0, 0.0, 0.0), "sphere", contact,
                   hint=radius / 4, radius=_fmt(radius))
    return ET.tostring(root, encoding="unicode")


def contact_properties(contact: ContactSettings) -> ProximityProperties:
    """Drake proximity properties of ``contact``'s material: friction ``mu``, point stiffness,
    Hunt-Crossley dissipation and SAP's relaxation time (the ground's and a robot geometry's are
    the same, so a pair's combined friction is ``mu``)."""
    props = ProximityProperties()
    AddContactMaterial(dissipation=contact.dissipation,
                       point_stiffness=contact.point_stiffness,
                       friction=CoulombFriction(contact.mu, contact.mu), properties=props)
    props.AddProperty("material", "relaxation_time", contact.relaxation_time)
    return props


def add_ground(plant, contact: ContactSettings, *, hydroelastic: bool = False):
    """Register the ground, the half-space ``z <= 0`` with friction ``contact.mu`` (rigid
    hydroelastic with ``hydroelastic``), on the world body, and a drawn slab; returns its
    GeometryId."""
    props = contact_properties(contact)
    if hydroelastic:
        AddRigidHydroelasticProperties(properties=props)
    X = HalfSpace.MakePose(np.array([0.0, 0.0, 1.0]), np.zeros(3))
    ground = plant.RegisterCollisionGeometry(plant.world_body(), X, HalfSpace(), "ground", props)
    plant.RegisterVisualGeometry(plant.world_body(), RigidTransform([0.0, 0.0, -0.01]),
                                 Box(40.0, 2.0, 0.02), "ground_visual",
                                 np.array([0.55, 0.5, 0.45, 1.0]))
    return ground


@dataclass
class LeggedModel:
    """Handles to the planar quadruped in its plant (all read-outs take the plant's context).

    ``template`` is the :class:`~drake_tail.drake.plant.TemplateModel` of the body and the
    actuated appendage (``None`` with ``appendage="none"``); ``base_joint`` the planar base;
    ``leg_joints`` / ``leg_actuators`` in :data:`~drake_tail.model.legs.LEG_JOINTS` order;
    ``geometry_roles`` maps each robot collision GeometryId to ``"front_foot"``,
    ``"hind_foot"``, ``"body"`` or ``"appendage"`` (empty for a plant without collision
    geometry).
    """

    plant: object
    params: TemplateParams
    legs: Legs
    appendage: str
    template: "TemplateModel | None"
    template_instance: object
    legs_instance: object
    base_joint: object
    body: object
    leg_joints: tuple
    leg_actuators: tuple
    shanks: tuple
    geometry_roles: dict
    ground: object
    contact: ContactSettings

    def state_indices(self) -> np.ndarray:
        """Indices of the template's ``[x, z, theta, q, xdot, zdot, thetadot, qdot]`` in the
        plant state (``q``, ``qdot`` are -1 without an actuated appendage)."""
        if self.template is not None:
            return self.template.state_indices()
        nq = self.plant.num_positions()
        q0, v0 = self.base_joint.position_start(), self.base_joint.velocity_start()
        return np.array([q0, q0 + 1, q0 + 2, -1, nq + v0, nq + v0 + 1, nq + v0 + 2, -1])

    def leg_state_indices(self) -> tuple:
        """``(positions, velocities)`` indices of the leg joints in the plant state."""
        nq = self.plant.num_positions()
        return (np.array([j.position_start() for j in self.leg_joints]),
                np.array([nq + j.velocity_start() for j in self.leg_joints]))

    @property
    def total_mass(self) -> float:
        return float(self.params.m0 + self.params.m1 + self.legs.mass)

    def set_legs(self, context, pose, rates=(0.0, 0.0, 0.0, 0.0)) -> None:
        """Set the leg joints to ``pose`` [rad] and ``rates`` [rad/s]."""
        for joint, angle, rate in zip(self.leg_joints, pose, rates):
            joint.set_angle(context, float(angle))
            joint.set_angular_rate(context, float(rate))

    def com_position(self, context) -> np.ndarray:
        """The whole robot's CoM ``[x, z]`` [m] (Drake's CalcCenterOfMassPositionInWorld)."""
        p = self.plant.CalcCenterOfMassPositionInWorld(context)
        return np.array([p[0], p[2]])

    def com_velocity(self, context) -> np.ndarray:
        v = self.plant.CalcCenterOfMassTranslationalVelocityInWorld(context)
        return np.array([v[0], v[2]])

    def angular_momentum(self, context, p_WScm=None) -> float:
        """The whole robot's angular momentum about its CoM [kg m^2/s], nose-up positive
        (Drake's CalcSpatialMomentumInWorldAboutPoint); ``p_WScm`` is the CoM in the world
        (3-vector, [m]) if the caller has it already (Drake's CalcCenterOfMassPositionInWorld
        of the same context)."""
        p = self.plant.CalcCenterOfMassPositionInWorld(context) if p_WScm is None else p_WScm
        return -float(self.plant.CalcSpatialMomentumInWorldAboutPoint(context, p)
                      .rotational()[1])

    def mechanical_energy(self, context) -> float:
        """Kinetic + gravitational potential energy [J] (Drake's CalcKineticEnergy and
        CalcPotentialEnergy; the ground's contact springs are not included)."""
        return float(self.plant.CalcKineticEnergy(context)
                     + self.plant.CalcPotentialEnergy(context))

    def foot_points(self, context) -> np.ndarray:
        """The foot centres ``[[x, z] front, [x, z] hind]`` in the world [m]."""
        out = np.empty((2, 2))
        for k, shank in enumerate(self.shanks):
            p = self.plant.CalcPointsPositions(context, shank.body_frame(),
                                               [0.0, 0.0, -self.legs.shank],
                                               self.plant.world_frame())
            out[k] = p[0, 0], p[2, 0]
        return out

    def lowest_point(self, context) -> float:
        """Height [m] of the lowest foot's bottom (foot centre z - foot radius)."""
        return float(np.min(self.foot_points(context)[:, 1]) - self.legs.foot_radius)

    def standing_inertia(self, context) -> "tuple[float, float]":
        """``(mass, Iyy)`` of the body with its legs about the body frame's origin in the
        legs' current pose (Drake's CalcSpatialInertia over the body and leg bodies) [kg],
        [kg m^2]: the rigid body the appendage controller's model takes for the body."""
        bodies = [self.body.index()] + [b for b in self.plant.GetBodyIndices(self.legs_instance)]
        inertia = self.plant.CalcSpatialInertia(context, self.body.body_frame(), bodies)
        return float(inertia.get_mass()), float(inertia.CalcRotationalInertia()
                                                .get_moments()[1])


#: The last robots' URDF texts (a landing builds its flight and stance plants from the same).
_TEXTS: dict = {}


def _without_collision(text: str) -> str:
    """``text`` (a URDF document) with every link's ``<collision>`` elements removed."""
    root = _parse(text)
    for link in root.findall("link"):
        for element in link.findall("collision"):
            link.remove(element)
    return ET.tostring(root, encoding="unicode")


def _point_contact_only(text: str) -> str:
    """``text`` (a URDF document) without the compliant-hydroelastic declarations of its
    collision geometry: SceneGraph builds a hydroelastic mesh for each declared geometry when it
    is registered, which a point-contact plant never uses."""
    root = _parse(text)
    for props in root.iter(_drake("proximity_properties")):
        for tag in ("compliant_hydroelastic", "mesh_resolution_hint"):
            for element in props.findall(_drake(tag)):
                props.remove(element)
    return ET.tostring(root, encoding="unicode")


def _urdf_texts(params, legs, contact, appendage, torque_limit, motor, hinge,
                collision: bool = True, hydroelastic: bool = True) -> tuple:
    """The template's and the legs' URDF texts (without collision geometry unless
    ``collision``; without the hydroelastic representation unless ``hydroelastic``), kept for
    the last few robots (the texts are functions of the dataclass inputs, so their ``repr`` is
    the key)."""
    key = repr((params, legs, contact, appendage, torque_limit, motor, hinge, collision,
                hydroelastic))
    texts = _TEXTS.get(key)
    if texts is None:
        texts = (legged_template_urdf_text(params, legs, contact, appendage=appendage,
                                           torque_limit=torque_limit, motor=motor, hinge=hinge),
                 legs_urdf_text(legs, contact))
        if not collision:
            texts = tuple(_without_collision(text) for text in texts)
        elif not hydroelastic:
            texts = tuple(_point_contact_only(text) for text in texts)
        if len(_TEXTS) >= 8:
            _TEXTS.pop(next(iter(_TEXTS)))
        _TEXTS[key] = texts
    return texts


def make_legged_plant(params: TemplateParams, legs: Legs, *, appendage: str,
                      plant_config: MultibodyPlantConfig, contact: ContactSettings,
                      torque_limit: "float | None" = None, motor: "Motor | None" = None,
                      hinge: "HingeRange | None" = None, builder=None, ground: bool = True,
                      collision: bool = True):
    """A finalized discrete MultibodyPlant holding the planar quadruped and the ground.

    Args:
        params: the template's design (``params.Jr`` set from ``motor`` here).
        legs: the resolved legs.
        appendage: ``"tail"``/``"wheel"`` (must match ``params.appendage``) or ``"none"``.
        plant_config: Drake's MultibodyPlantConfig (time step > 0, contact model,
            discrete contact approximation; or time step 0, a continuous plant, with
            ``ground=False``: the landing's flight phase).
        contact: friction and contact stiffness (:class:`ContactSettings`).
        torque_limit, motor, hinge: the hinge's effort limit, motor and range (as
            :func:`~drake_tail.drake.plant.make_plant`).
        builder: a DiagramBuilder (default: a new one, whose plant is returned alone).
        ground: register the ground (``False``: the same robot in free flight).
        collision: register the robot's collision geometry (``False`` with ``ground=False``:
            a plant that never computes contact, so a continuous plant's derivatives skip
            Drake's geometry queries; its bodies, joints and inertias are the same).

    Returns:
        ``(plant, scene_graph, model)`` with ``model`` a :class:`LeggedModel`.

    Raises:
        DrakeTailError: a continuous plant with a ground, an unknown appendage mode, or a mode
            that is not the design's appendage.
    """
    if appendage not in APPENDAGE_MODES:
        raise DrakeTailError(f"appendage: {appendage!r}; accepted: "
                             f"{', '.join(APPENDAGE_MODES)}", field="appendage")
    if appendage != "none" and appendage != params.appendage:
        raise DrakeTailError(f"appendage: the design is a {params.appendage}, not a "
                             f"{appendage}", field="appendage")
    if ground and not collision:
        raise DrakeTailError("collision=False needs ground=False (a robot without collision "
                             "geometry cannot touch the ground)", field="collision")
    if not (plant_config.time_step > 0 or (plant_config.time_step == 0 and not ground)):
        raise DrakeTailError(f"plant.time_step = {plant_config.time_step}: the landing needs a "
                             "discrete plant (time_step > 0 s) for SAP contact (a continuous "
                             "plant, time_step 0, flies without a ground)",
                             field="plant.time_step")
    contact.validate()
    builder = builder or DiagramBuilder()
    params = params_with_motor(params, motor if appendage != "none" else None)
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    hydroelastic = plant_config.contact_model != "point"
    text, legs_text = _urdf_texts(params, legs, contact, appendage, torque_limit, motor, hinge,
                                  collision, hydroelastic)
    template_instance = add_urdf_model(plant, text, model_name="quadruped", what="legged")
    legs_instance = add_urdf_model(plant, legs_text, model_name="legs", what="legs")
    body = plant.GetBodyByName("body", template_instance)
    plant.WeldFrames(body.body_frame(), plant.GetFrameByName("hip_mount", legs_instance),
                     RigidTransform())
    actuators = tuple(plant.GetJointActuatorByName(f"{name}_motor", legs_instance)
                      for name in LEG_JOINTS)
    for actuator in actuators:
        actuator.set_controller_gains(PdControllerGains(p=legs.kp, d=legs.kd))
    ground_id = add_ground(plant, contact, hydroelastic=hydroelastic) if ground else None
    template = None
    if appendage != "none":
        link = "tail" if params.appendage == "tail" else "wheel"
        template = TemplateModel(
            plant=plant, model_instance=template_instance, params=params,
            base_joint=plant.GetJointByName("planar_base", template_instance),
            hinge_joint=plant.GetJointByName("hinge", template_instance), body=body,
            appendage_body=plant.GetBodyByName(link, template_instance),
            actuator=plant.GetJointActuatorByName("hinge_motor", template_instance),
            torque_limit=torque_limit)
    # No self-collision: every contact is with the ground.
    robot_geometries = []
    roles = {}
    for instance in (template_instance, legs_instance):
        for index in plant.GetBodyIndices(instance):
            b = plant.get_body(index)
            for gid in plant.GetCollisionGeometriesForBody(b):
                robot_geometries.append(gid)
                name = b.name()
                roles[gid] = ("front_foot" if name == "front_shank" else
                              "hind_foot" if name == "hind_shank" else
                              "body" if name == "body" else "appendage")
    plant.Finalize()
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(GeometrySet(robot_geometries)))
    model = LeggedModel(
        plant=plant, params=params, legs=legs, appendage=appendage, template=template,
        template_instance=template_instance, legs_instance=legs_instance,
        base_joint=plant.GetJointByName("planar_base", template_instance), body=body,
        leg_joints=tuple(plant.GetJointByName(name, legs_instance) for name in LEG_JOINTS),
        leg_actuators=actuators,
        shanks=(plant.GetBodyByName("front_shank", legs_instance),
                plant.GetBodyByName("hind_shank", legs_instance)),
        geometry_roles=roles, ground=ground_id, contact=dataclasses.replace(contact))
    return plant, scene_graph, model
