"""Parameters -> URDF text -> MultibodyPlant, and read-outs from the plant (paper III.A, Fig. 2).

The shipped URDFs (``urdf/tail.urdf``, ``urdf/reaction_wheel.urdf``, found through the
``package://drake_tail/`` package) carry the paper's defaults. :func:`urdf_text` writes any
:class:`~drake_tail.model.params.TemplateParams` into the model (masses, inertias, hinge origin,
tail CoM, drawn geometry, optional effort limit) before it is parsed, so one file serves every
design.

Plant coordinates of one template, in order: ``[x, z, theta, q]`` (planar base: CoM-of-body
position in the x-z plane and body pitch, nose-up positive; then the hinge angle, same sense), and
the matching velocities. The angular momentum is reported about the system CoM, positive in the
nose-up sense (about the world's -y axis), which is h of eq. (3).

:func:`set_design` writes another design into an already built plant's Context (masses,
inertias, the hinge's position and the appendage's CoM), so a study that flies many designs
builds one plant (the drawn geometry and the URDF effort limit stay as built).
"""

import dataclasses
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from drake_tail.model.params import TemplateParams

__all__ = ["PACKAGE_NAME", "URDF_FILES", "STATE_NAMES", "ModelError", "urdf_directory",
           "package_url", "resolve_package_url", "urdf_text", "TemplateModel", "add_template",
           "make_plant", "set_design"]

PACKAGE_NAME = "drake_tail"
URDF_FILES = {"tail": "tail.urdf", "wheel": "reaction_wheel.urdf"}
STATE_NAMES = ("x", "z", "theta", "q", "xdot", "zdot", "thetadot", "qdot")


class ModelError(RuntimeError):
    """The URDF model could not be found, read or parsed."""


def urdf_directory() -> Path:
    """The folder holding ``package.xml`` and the URDFs (inside the installed package, or the
    top-level ``urdf/`` of a source checkout)."""
    here = Path(__file__).resolve().parents[1]  # drake_tail/
    for candidate in (here / "urdf", here.parent / "urdf"):
        if (candidate / "package.xml").is_file():
            return candidate
    raise ModelError(f"cannot find the drake_tail URDF package (package.xml) near {here}")


def package_url(appendage: str) -> str:
    """``package://drake_tail/<file>.urdf`` for ``"tail"`` or ``"wheel"``."""
    if appendage not in URDF_FILES:
        raise ModelError(f"appendage: unknown appendage {appendage!r}; accepted: 'tail' or 'wheel'")
    return f"package://{PACKAGE_NAME}/{URDF_FILES[appendage]}"


def resolve_package_url(url: str) -> Path:
    """Resolve a ``package://drake_tail/...`` URL with Drake's PackageMap."""
    package_map = PackageMap()
    package_map.AddPackageXml(str(urdf_directory() / "package.xml"))
    prefix = f"package://{PACKAGE_NAME}/"
    if not url.startswith(prefix):
        raise ModelError(f"URL {url!r} is not in package://{PACKAGE_NAME}/")
    return Path(package_map.GetPath(PACKAGE_NAME)) / url[len(prefix):]


def _fmt(value: float) -> str:
    return repr(float(value))


def urdf_text(params: TemplateParams, *, torque_limit: "float | None" = None,
              source: "str | os.PathLike | None" = None) -> str:
    """The URDF of ``params`` as text.

    Args:
        params: the template's parameters (validated again here).
        torque_limit: hinge effort limit [N m] written into the URDF (``None``: unlimited).
            Drake's MultibodyPlant clamps the actuation input to it.
        source: a URDF file to start from; default the shipped model for ``params.appendage``.

    Raises:
        ModelError: the source cannot be read or lacks the expected links and joints.
    """
    params.validate()
    if torque_limit is not None and not (math.isfinite(torque_limit) and torque_limit > 0):
        raise ModelError(f"torque_limit = {torque_limit}: accepted range > 0 N m (or None)")
    path = (Path(source) if source is not None
            else resolve_package_url(package_url(params.appendage)))
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise ModelError(f"cannot read URDF {path}: {err}") from None
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    appendage_link = "tail" if params.appendage == "tail" else "wheel"
    for name, table in (("body", links), (appendage_link, links), ("hinge", joints),
                        ("planar_base", joints)):
        if name not in table:
            raise ModelError(f"URDF {path} has no {name!r} link/joint; it is not a drake_tail "
                             "model")

    def set_inertial(link, mass, ixx, iyy, izz, com_x):
        inertial = link.find("inertial")
        inertial.find("origin").set("xyz", f"{_fmt(com_x)} 0 0")
        inertial.find("mass").set("value", _fmt(mass))
        inertia = inertial.find("inertia")
        for key, value in (("ixx", ixx), ("iyy", iyy), ("izz", izz)):
            inertia.set(key, _fmt(value))

    p = params
    set_inertial(links["body"], p.m0, p.I0, p.I0, p.I0, 0.0)
    box = links["body"].find("visual/geometry/box")
    body_length = max(0.8, 2.0 * p.r)
    box.set("size", f"{_fmt(body_length)} 0.3 0.2")
    links["body"].findall("visual")[1].find("origin").set(
        "xyz", f"{_fmt(body_length / 2 + 0.02)} 0 0")
    hinge = joints["hinge"]
    hinge.find("origin").set("xyz", f"{_fmt(-p.r)} 0 0")
    for old in hinge.findall("limit"):
        hinge.remove(old)
    if torque_limit is not None:
        ET.SubElement(hinge, "limit", effort=_fmt(torque_limit), velocity="1e6")
    link = links[appendage_link]
    if p.appendage == "tail":
        set_inertial(link, p.m1, p.I1, p.I1, p.I1, -p.l)
        rod, ball = link.findall("visual")
        drawn = max(p.l, 0.05)
        rod.find("origin").set("xyz", f"{_fmt(-drawn / 2)} 0 0")
        rod.find("geometry/cylinder").set("length", _fmt(drawn))
        ball.find("origin").set("xyz", f"{_fmt(-p.l)} 0 0")
    else:
        set_inertial(link, p.m1, p.I1 / 2, p.I1, p.I1 / 2, 0.0)
        radius = p.rho if p.rho > 0 else math.sqrt(p.I1 / p.m1)
        disc, spoke = link.findall("visual")
        disc.find("geometry/cylinder").set("radius", _fmt(radius))
        spoke.find("origin").set("xyz", f"{_fmt(-radius / 2)} -0.19 0")
        spoke.find("geometry/box").set("size", f"{_fmt(radius)} 0.012 0.03")
    return ET.tostring(root, encoding="unicode")


@dataclasses.dataclass
class TemplateModel:
    """Handles to one template added to a MultibodyPlant, with read-outs.

    All read-outs take the *plant's* context.
    """

    plant: object
    model_instance: object
    params: TemplateParams
    base_joint: object
    hinge_joint: object
    body: object
    appendage_body: object
    actuator: object
    torque_limit: "float | None" = None

    # ------------------------------------------------------------------ state
    def state_indices(self) -> np.ndarray:
        """Indices of ``[x, z, theta, q, xdot, zdot, thetadot, qdot]`` in the plant's full state."""
        nq = self.plant.num_positions()
        q0 = self.base_joint.position_start()
        qh = self.hinge_joint.position_start()
        v0 = self.base_joint.velocity_start()
        vh = self.hinge_joint.velocity_start()
        return np.array([q0, q0 + 1, q0 + 2, qh, nq + v0, nq + v0 + 1, nq + v0 + 2, nq + vh])

    def set_state(self, context, *, theta=0.0, q=0.0, thetadot=0.0, qdot=0.0, x=0.0, z=0.0,
                  xdot=0.0, zdot=0.0) -> None:
        """Set this template's coordinates (body CoM position x, z [m]; pitch theta, hinge q
        [rad])."""
        self.base_joint.set_translation(context, [x, z])
        self.base_joint.set_rotation(context, theta)
        self.base_joint.set_translational_velocity(context, [xdot, zdot])
        self.base_joint.set_angular_velocity(context, thetadot)
        self.hinge_joint.set_angle(context, q)
        self.hinge_joint.set_angular_rate(context, qdot)

    def set_state_with_momentum(self, context, *, theta=0.0, q=0.0, qdot=0.0, h0=0.0,
                                com_velocity=(0.0, 0.0), x=0.0, z=0.0,
                                params: "TemplateParams | None" = None) -> None:
        """Set the configuration and choose thetadot so that the momentum about the system CoM is
        ``h0`` (eq. 3) and the system CoM moves at ``com_velocity`` [m/s]. ``params`` is the design
        in ``context`` (default: the one the plant was built with, see :func:`set_design`)."""
        p = params or self.params
        thetadot = (h0 - p.M12(q) * qdot) / p.M11(q)
        self.set_state(context, theta=theta, q=q, thetadot=thetadot, qdot=qdot, x=x, z=z)
        # Shift the base velocity so that the system CoM moves as asked.
        v_com = self.com_velocity(context)
        self.base_joint.set_translational_velocity(
            context, [com_velocity[0] - v_com[0], com_velocity[1] - v_com[1]])

    def state(self, context) -> np.ndarray:
        """``[x, z, theta, q, xdot, zdot, thetadot, qdot]`` of this template."""
        return self.plant.GetPositionsAndVelocities(context)[self.state_indices()]

    # ------------------------------------------------------------------ read-outs
    def body_angle(self, context) -> float:
        """Body pitch theta [rad], nose-up positive (unwrapped joint coordinate)."""
        return float(self.base_joint.get_rotation(context))

    def body_rate(self, context) -> float:
        return float(self.base_joint.get_angular_velocity(context))

    def hinge_angle(self, context) -> float:
        """Hinge angle q [rad]: 0 straight back, +pi/2 straight down (body frame)."""
        return float(self.hinge_joint.get_angle(context))

    def hinge_rate(self, context) -> float:
        return float(self.hinge_joint.get_angular_rate(context))

    def com_position(self, context) -> np.ndarray:
        """System CoM ``[x, z]`` in the world [m] (Drake's CalcCenterOfMassPositionInWorld)."""
        p = self.plant.CalcCenterOfMassPositionInWorld(context, [self.model_instance])
        return np.array([p[0], p[2]])

    def com_velocity(self, context) -> np.ndarray:
        v = self.plant.CalcCenterOfMassTranslationalVelocityInWorld(context, [self.model_instance])
        return np.array([v[0], v[2]])

    def angular_momentum(self, context) -> float:
        """Angular momentum about the system CoM [kg m^2/s], nose-up positive: h of eq. (3),
        computed by Drake (CalcSpatialMomentumInWorldAboutPoint about the CoM)."""
        p_com = self.plant.CalcCenterOfMassPositionInWorld(context, [self.model_instance])
        momentum = self.plant.CalcSpatialMomentumInWorldAboutPoint(
            context, [self.model_instance], p_com)
        return -float(momentum.rotational()[1])

    def applied_torque_limit(self) -> float:
        """The effort limit Drake clamps the hinge actuation to (inf when unlimited)."""
        return float(self.actuator.effort_limit())


def add_template(plant, params: TemplateParams, *, torque_limit: "float | None" = None,
                 model_name: "str | None" = None, source=None) -> TemplateModel:
    """Parse the template with ``params`` into an existing (not yet finalized) ``plant``.

    Args:
        plant: a MultibodyPlant (continuous or discrete), not finalized.
        params: the design.
        torque_limit: hinge effort limit [N m] written into the URDF, ``None`` for unlimited.
        model_name: model-instance name (to add several templates to one plant).
        source: optional URDF file to start from (default: the shipped model).
    """
    text = urdf_text(params, torque_limit=torque_limit, source=source)
    if model_name is not None:
        root = ET.fromstring(text)
        root.set("name", model_name)
        text = ET.tostring(root, encoding="unicode")
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(urdf_directory() / "package.xml"))
    try:
        (model,) = parser.AddModelsFromString(text, "urdf")
    except RuntimeError as err:
        raise ModelError(f"Drake could not parse the template URDF: {err}") from None
    appendage_link = "tail" if params.appendage == "tail" else "wheel"
    return TemplateModel(
        plant=plant, model_instance=model, params=params,
        base_joint=plant.GetJointByName("planar_base", model),
        hinge_joint=plant.GetJointByName("hinge", model),
        body=plant.GetBodyByName("body", model),
        appendage_body=plant.GetBodyByName(appendage_link, model),
        actuator=plant.GetJointActuatorByName("hinge_motor", model),
        torque_limit=torque_limit)


def make_plant(params: TemplateParams, *, torque_limit: "float | None" = None,
               gravity: bool = True, builder=None, time_step: float = 0.0, source=None):
    """A finalized continuous-time MultibodyPlant holding one template.

    Args:
        params: the design.
        torque_limit: hinge effort limit [N m] (``None``: unlimited).
        gravity: keep Drake's default gravity (-9.81 m/s^2 along z) when True, zero it otherwise.
        builder: a DiagramBuilder to add the plant and a SceneGraph to; ``None`` for a bare plant.
        time_step: 0 for a continuous plant (the default; the template has no contact).
        source: optional URDF file to start from.

    Returns:
        ``(plant, model, scene_graph)``; ``scene_graph`` is None without a builder.
    """
    if builder is None:
        plant, scene_graph = MultibodyPlant(time_step), None
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    model = add_template(plant, params, torque_limit=torque_limit, source=source)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant, model, scene_graph


def set_design(model: TemplateModel, context, params: TemplateParams) -> None:
    """Write the design ``params`` into ``context`` (a Context of ``model.plant``) as the URDF
    would (:func:`urdf_text`): body mass m0 and inertia I0 about its CoM; appendage mass m1 with
    its CoM l behind the hinge and inertia I1 (a wheel: I1 about its axle, I1/2 about the others);
    the hinge r behind the body CoM.

    Raises:
        ModelError: ``params`` is another appendage than the plant's.
    """
    params.validate()
    if params.appendage != model.params.appendage:
        raise ModelError(f"appendage: the plant holds a {model.params.appendage}, not a "
                         f"{params.appendage}")
    p = params
    model.body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
        p.m0, [0.0, 0.0, 0.0], RotationalInertia(p.I0, p.I0, p.I0)))
    if p.appendage == "tail":
        appendage = SpatialInertia.MakeFromCentralInertia(
            p.m1, [-p.l, 0.0, 0.0], RotationalInertia(p.I1, p.I1, p.I1))
    else:
        appendage = SpatialInertia.MakeFromCentralInertia(
            p.m1, [0.0, 0.0, 0.0], RotationalInertia(p.I1 / 2, p.I1, p.I1 / 2))
    model.appendage_body.SetSpatialInertiaInBodyFrame(context, appendage)
    model.hinge_joint.frame_on_parent().SetPoseInParentFrame(context,
                                                            RigidTransform([-p.r, 0.0, 0.0]))
