"""The full robot's landing plant: the user's model with the appendage at the mount
(:func:`~drake_tail.drake.robot_model.full_plant.build_full_plant`) on a discrete SAP plant with
the ground, and how it stands.

**Contact geometry.** The model's own collision geometry: the *feet* are the collision
geometries on its leaf links (links no joint hangs from, the base excepted: the example
robot's foot spheres on the shanks; a foot is named after its collision geometry when that name
ends in ``foot``, else ``<link>_foot``), every other collision geometry of the model is the
*body* (a strike: the trunk's box, a knee). The appendage's URDF has none, so it gets the planar
landing's: a sphere of :data:`~drake_tail.drake.legged.plant.TAIL_TIP_RADIUS` at the tail's CoM
(the drawn ball), or a sphere of the wheel's radius on the hinge. Every robot geometry carries
the scenario's contact material (:class:`~drake_tail.drake.legged.plant.ContactSettings`:
friction ``mu``, point stiffness and Hunt-Crossley dissipation, replacing what the model file
says; :func:`~drake_tail.drake.legged.plant.contact_properties`), the ground is
:func:`~drake_tail.drake.legged.plant.add_ground`'s half-space, and the robot's geometries never
collide with each other (a collision filter), so every contact is robot-ground.

**Standing** (:func:`stand`): the legs at a pose, the body frame level, the hinge at ``q0``, the
base raised until the lowest foot geometry (a sphere or a box) touches ``z = 0``
(:func:`standing_height`).
"""

import dataclasses
import math

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    RoleAssign,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix

from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.legged.plant import (
    TAIL_TIP_RADIUS,
    add_ground,
    contact_properties,
)
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP, FullRobot, build_full_plant
from drake_tail.drake.robot_model.parse import RobotModelError, body_rotation
from drake_tail.model.model_source import ModelSource
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import Robot

__all__ = ["LandingPlant", "build_landing_plant", "set_leg_positions",
           "stand", "standing_height"]


def _leaf_bodies(plant, model, base) -> set:
    """Indices of the model's bodies no joint hangs from (the base excepted)."""
    parents = {plant.get_joint(i).parent_body().index() for i in plant.GetJointIndices(model)}
    return {i for i in plant.GetBodyIndices(model) if i not in parents and i != base.index()}


def _roles(plant, scene_graph, model, appendage, base) -> tuple:
    """``(roles, feet, foot_bodies)``: GeometryId -> role for every robot collision geometry,
    the foot role names in the model's body order and their bodies (module docstring)."""
    inspector = scene_graph.model_inspector()
    leaves = _leaf_bodies(plant, model, base)
    roles, feet, bodies = {}, [], []
    for index in plant.GetBodyIndices(model):
        body = plant.get_body(index)
        geometries = plant.GetCollisionGeometriesForBody(body)
        if index in leaves and geometries:
            names = [inspector.GetName(g).split("::")[-1] for g in geometries]
            named = [n for n in names if n.endswith("foot")]
            role = named[0] if named else f"{body.name()}_foot"
            if role in feet or role in ("body", "appendage"):
                role = f"{body.name()}_foot"
            feet.append(role)
            bodies.append(body)
        else:
            role = "body"
        for g in geometries:
            roles[g] = role
    for index in plant.GetBodyIndices(appendage):
        for g in plant.GetCollisionGeometriesForBody(plant.get_body(index)):
            roles[g] = "appendage"
    if not feet:
        raise RobotModelError("model: no collision geometry on a leaf link (a foot); the full "
                              "robot lands on its model's own feet", field="model")
    return roles, tuple(feet), tuple(bodies)


def standing_height(plant, scene_graph, context, feet_geometries) -> float:
    """The base's height [m] at which the lowest foot geometry just touches ``z = 0`` with the
    robot posed as in ``context`` at base height 0 (spheres and boxes; ``context`` is a plant
    context whose base is at the world origin)."""
    inspector = scene_graph.model_inspector()
    lowest = math.inf
    for g in feet_geometries:
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
        X_WG = plant.EvalBodyPoseInWorld(context, body).multiply(inspector.GetPoseInFrame(g))
        shape = inspector.GetShape(g)
        if isinstance(shape, Sphere):
            lowest = min(lowest, X_WG.translation()[2] - shape.radius())
        elif isinstance(shape, Box):
            half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                for sz in (-1, 1)]) * half
            lowest = min(lowest, float(np.min((X_WG.rotation().matrix() @ corners.T)[2]
                                              + X_WG.translation()[2])))
        else:
            raise RobotModelError(f"model: foot geometry {inspector.GetName(g)!r} is a "
                                  f"{type(shape).__name__}; the standing height is computed for "
                                  "spheres and boxes", field="model")
    return -float(lowest)


@dataclasses.dataclass
class LandingPlant:
    """The full robot's landing plant (:func:`build_landing_plant`)."""

    full: FullRobot
    params: TemplateParams  # the appendage as built (``none``: a point mass on the hinge)
    roles: dict  # GeometryId -> role
    feet: tuple  # the foot roles
    bodies: tuple  # their bodies
    forward: str
    warnings: list


def build_landing_plant(*, robot: Robot, source: ModelSource, appendage: str,
                        scenario: LandingScenario, fs: FlightScenario, builder,
                        ground: bool = True, kp: float = LEG_KP,
                        kd: float = LEG_KD) -> LandingPlant:
    """The full robot's finalized discrete plant with the ground, the appendage's collision
    geometry, the scenario's contact material on every robot geometry and no robot-robot
    collisions (module docstring), in ``builder``; ``fs`` a resolved flight scenario (design,
    motor, hinge range).

    Raises:
        RobotModelError: a model without feet or that cannot carry the appendage.
    """
    spec, s, mode = robot.model, scenario, appendage
    params = fs.params
    if mode == "none":  # the appendage's mass a point on the hinge (its hinge locked)
        params = TemplateParams.tail(m1=params.m1, l=0.0, I1=1e-9, r=params.r, m0=params.m0,
                                     I0=params.I0)
    props = contact_properties(s.contact)

    def before_finalize(plant, scene_graph, model, appendage_instance):
        if ground:
            add_ground(plant, s.contact)
        if mode == "tail":
            plant.RegisterCollisionGeometry(
                plant.GetBodyByName("tail", appendage_instance),
                RigidTransform([-max(params.l, 0.05), 0.0, 0.0]), Sphere(TAIL_TIP_RADIUS),
                "tail_tip", props)
        elif mode == "wheel":
            radius = params.rho if params.rho > 0 else math.sqrt(params.I1 / params.m1)
            plant.RegisterCollisionGeometry(plant.GetBodyByName("wheel", appendage_instance),
                                            RigidTransform(), Sphere(radius), "wheel_rim", props)
        for index in plant.GetBodyIndices(model):
            for g in plant.GetCollisionGeometriesForBody(plant.get_body(index)):
                scene_graph.AssignRole(plant.get_source_id(), g, props, RoleAssign.kReplace)

    full = build_full_plant(
        source, params, mount=spec.mount, base=spec.base, forward=spec.forward,
        pose=spec.flight_pose, legs="pd",
        torque_limit=fs.torque_limit if mode != "none" else None,
        motor=fs.motor if mode != "none" else None,
        hinge=fs.hinge if fs.hinge_enforce and mode != "none" else None, kp=kp, kd=kd,
        builder=builder, plant_config=s.plant, before_finalize=before_finalize)
    roles, feet, bodies = _roles(full.plant, full.scene_graph, full.model,
                                 full.appendage_model, full.base)
    full.scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(GeometrySet(list(roles))))
    return LandingPlant(full=full, params=params, roles=roles, feet=feet, bodies=bodies,
                        forward=spec.forward, warnings=list(full.warnings))


def stand(lp: LandingPlant, context, pose: dict, q0: float) -> tuple:
    """Pose the robot in the plant ``context`` standing level on its lowest feet (leg joints
    at ``pose``, hinge at ``q0``, at rest) and return ``(trunk height, CoM height)`` [m]."""
    full = lp.full
    plant = full.plant
    set_leg_positions(plant, full, context, pose, q0)
    plant.SetVelocities(context, np.zeros(plant.num_velocities()))
    R_WL = RotationMatrix(body_rotation(lp.forward).matrix().T)  # the body frame level
    X_WR = RigidTransform(R_WL.multiply(RotationMatrix(full.R_RL).inverse()), [0.0, 0.0, 0.0])
    plant.SetFreeBodyPose(context, full.root, X_WR)
    feet = [g for g, role in lp.roles.items() if role in lp.feet]
    height = standing_height(plant, full.scene_graph, context, feet)
    plant.SetFreeBodyPose(context, full.root, RigidTransform(X_WR.rotation(),
                                                             [0.0, 0.0, height]))
    instances = [full.model, full.appendage_model]
    return (float(plant.EvalBodyPoseInWorld(context, full.base).translation()[2]),
            float(plant.CalcCenterOfMassPositionInWorld(context, instances)[2]))


def set_leg_positions(plant, full, context, pose: dict, q0: float) -> None:
    """Set the joints named in ``pose`` [rad or m] and the hinge to ``q0`` [rad] in the plant
    ``context``."""
    q = plant.GetPositions(context)
    for name, value in pose.items():
        q[plant.GetJointByName(name, full.model).position_start()] = value
    q[full.hinge_joint.position_start()] = q0
    plant.SetPositions(context, q)
