"""Parameters -> URDF text -> MultibodyPlant, and read-outs from the plant (paper III.A, Fig. 2).

The shipped URDFs (``urdf/tail.urdf``, ``urdf/reaction_wheel.urdf``, found through the
``package://drake_tail/`` package) carry the paper's defaults. :func:`urdf_text` writes any
:class:`~drake_tail.model.params.TemplateParams` into the model (masses, inertias, hinge origin,
tail CoM, drawn geometry, optional effort limit) before it is parsed, so one file serves every
design.

**Actuator.** The hinge motor's gearbox and rotor go into the URDF transmission's ``<actuator>``
as ``drake:gear_ratio`` (N) and ``drake:rotor_inertia`` (J_m), so Drake adds the reflected inertia
N^2 J_m to the hinge's diagonal entry of the mass matrix (M22 of eq. 3 with ``params.Jr``); it
leaves out the rotor's coupling of body and hinge, N J_m on M12 (1/N of the reflected inertia,
0.3 .. 0.75 % of an open-loop rotation on the shipped geared robot; see
:mod:`drake_tail.model.actuator`) and J_m on M11. The plant's actuation input stays the *hinge*
torque (Drake does not scale it by the gear ratio; the URDF effort limit also bounds the hinge
torque); the shaft torque is hinge torque / N (:mod:`drake_tail.drake.motor` limits it to the
motor's envelope).

**Hinge stops.** A :class:`~drake_tail.model.robot_hardware.HingeRange` with ``enforce`` turns the
continuous hinge into a revolute joint with position limits ``[q_min, q_max]``. Drake enforces
joint limits only in a discrete-time plant, so such a plant is built with the time step
:data:`HINGE_STOP_TIME_STEP` (unless another one is given).

Plant coordinates of one template, in order: ``[x, z, theta, q]`` (planar base: CoM-of-body
position in the x-z plane and body pitch, nose-up positive; then the hinge angle, same sense), and
the matching velocities. The angular momentum is reported about the system CoM, positive in the
nose-up sense (about the world's -y axis), which is h of eq. (3).

:func:`set_design` writes another design into an already built plant's Context (masses,
inertias, the hinge's position and the appendage's CoM), so a study that flies many designs
builds one plant (the drawn geometry and the URDF effort limit stay as built).
"""

import dataclasses
import functools
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from drake_tail.model.actuator import Motor
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["PACKAGE_NAME", "URDF_FILES", "STATE_NAMES", "HINGE_STOP_TIME_STEP", "ModelError",
           "urdf_directory", "package_url", "resolve_package_url", "read_urdf", "urdf_text",
           "write_transmission",
           "TemplateModel", "add_template", "add_urdf_model", "make_plant", "set_design",
           "params_with_motor"]

PACKAGE_NAME = "drake_tail"
URDF_FILES = {"tail": "tail.urdf", "wheel": "reaction_wheel.urdf"}
STATE_NAMES = ("x", "z", "theta", "q", "xdot", "zdot", "thetadot", "qdot")
#: Time step [s] of the discrete plant that enforces the hinge stops (Drake enforces joint limits
#: only in discrete-time plants): 0.1 ms resolves a 0.1-0.3 s maneuver in 1000+ steps.
HINGE_STOP_TIME_STEP = 1e-4


class ModelError(RuntimeError):
    """The URDF model could not be found, read or parsed."""


@functools.lru_cache(maxsize=1)
def urdf_directory() -> Path:
    """The folder holding ``package.xml`` and the URDFs (inside the installed package, or the
    top-level ``urdf/`` of a source checkout); looked up once per process."""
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


@functools.lru_cache(maxsize=16)
def resolve_package_url(url: str) -> Path:
    """Resolve a ``package://drake_tail/...`` URL with Drake's PackageMap (once per URL and
    process)."""
    package_map = PackageMap()
    package_map.AddPackageXml(str(urdf_directory() / "package.xml"))
    prefix = f"package://{PACKAGE_NAME}/"
    if not url.startswith(prefix):
        raise ModelError(f"URL {url!r} is not in package://{PACKAGE_NAME}/")
    return Path(package_map.GetPath(PACKAGE_NAME)) / url[len(prefix):]


def read_urdf(path) -> tuple:
    """Parse the URDF file ``path``: ``(root, links, joints)``, the root element and its
    ``<link>`` and ``<joint>`` elements by name (to edit in place).

    Raises:
        ModelError: the file cannot be read or is not XML.
    """
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise ModelError(f"cannot read URDF {path}: {err}") from None
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    return root, links, joints


def _fmt(value: float) -> str:
    return repr(float(value))


def write_transmission(root, joint: str, gear_ratio: float, rotor_inertia: float,
                       path) -> None:
    """Write ``drake:gear_ratio`` and ``drake:rotor_inertia`` [kg m^2, at the motor shaft] into
    the ``<actuator>`` of ``joint``'s transmission in the URDF tree ``root`` (replacing any
    there; none at all for a unit reduction without rotor). Drake then adds the reflected
    inertia gear_ratio^2 x rotor_inertia to the joint's diagonal of the mass matrix.

    Raises:
        ModelError: the URDF ``path`` has no transmission with an actuator for ``joint``.
    """
    transmission = next((t for t in root.findall("transmission")
                         if t.find("joint") is not None
                         and t.find("joint").get("name") == joint), None)
    if transmission is None or transmission.find("actuator") is None:
        raise ModelError(f"URDF {path} has no transmission with an actuator for {joint!r}")
    element = transmission.find("actuator")
    for tag in ("drake:gear_ratio", "drake:rotor_inertia"):
        for old in element.findall(tag):
            element.remove(old)
    if gear_ratio != 1.0 or rotor_inertia != 0.0:
        ET.SubElement(element, "drake:gear_ratio", value=_fmt(gear_ratio))
        ET.SubElement(element, "drake:rotor_inertia", value=_fmt(rotor_inertia))


def params_with_motor(params: TemplateParams, motor: "Motor | None") -> TemplateParams:
    """``params`` with ``Jr`` = the motor's reflected inertia N^2 J_m (``params`` itself without
    a motor): the design the plant of :func:`make_plant` with ``motor`` has."""
    if motor is None:
        return params
    return params.replace(Jr=motor.reflected_inertia)


def _transmission(params: TemplateParams, motor: "Motor | None") -> tuple:
    """``(gear_ratio, rotor_inertia)`` for the URDF/plant: the motor's, or (1, Jr) without one.

    Raises:
        ModelError: ``params.Jr`` differs from the motor's reflected inertia.
    """
    if motor is None:
        return 1.0, float(params.Jr)
    if not math.isclose(params.Jr, motor.reflected_inertia, rel_tol=1e-12, abs_tol=1e-300):
        raise ModelError(f"Jr = {params.Jr:g} kg m^2 differs from the motor's reflected inertia "
                         f"gear_ratio^2 x rotor_inertia = {motor.reflected_inertia:g} kg m^2 "
                         "(use params_with_motor)")
    return float(motor.gear_ratio), float(motor.rotor_inertia)


def urdf_text(params: TemplateParams, *, torque_limit: "float | None" = None,
              motor: "Motor | None" = None, hinge: "HingeRange | None" = None,
              source: "str | os.PathLike | None" = None) -> str:
    """The URDF of ``params`` as text.

    Args:
        params: the template's parameters (validated again here). ``params.Jr`` must be the
            motor's reflected inertia (:func:`params_with_motor`).
        torque_limit: hinge effort limit [N m] written into the URDF (``None``: unlimited).
            Drake's MultibodyPlant clamps the actuation input (the hinge torque) to it.
        motor: the hinge motor: its gear ratio and rotor inertia go into the transmission's
            ``<actuator>`` (``drake:gear_ratio``, ``drake:rotor_inertia``). Without one a
            nonzero ``params.Jr`` is written as the rotor inertia at gear ratio 1.
        hinge: with ``hinge.enforce`` (and a finite range), the hinge becomes a revolute joint
            with position limits ``[q_min, q_max]`` [rad] (enforced by a discrete plant only).
        source: a URDF file to start from; default the shipped model for ``params.appendage``.

    Raises:
        ModelError: the source cannot be read or lacks the expected links and joints, or
            ``params.Jr`` does not match the motor.
    """
    params.validate()
    gear_ratio, rotor_inertia = _transmission(params, motor)
    stops = hinge if hinge is not None else HingeRange()
    enforce_stops = stops.enforce and stops.limited
    if enforce_stops and not (math.isfinite(stops.q_min) and math.isfinite(stops.q_max)):
        raise ModelError("hinge: enforced stops need a finite q_min and q_max")
    if torque_limit is not None and not (math.isfinite(torque_limit) and torque_limit > 0):
        raise ModelError(f"torque_limit = {torque_limit}: accepted range > 0 N m (or None)")
    path = (Path(source) if source is not None
            else resolve_package_url(package_url(params.appendage)))
    root, links, joints = read_urdf(path)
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
    limit = {}
    if torque_limit is not None:
        limit.update(effort=_fmt(torque_limit), velocity="1e6")
    if enforce_stops:
        hinge.set("type", "revolute")
        limit.update(lower=_fmt(stops.q_min), upper=_fmt(stops.q_max))
    if limit:
        ET.SubElement(hinge, "limit", **limit)
    write_transmission(root, "hinge", gear_ratio, rotor_inertia, path)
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
        [rad]) and rates.

        Raises:
            DrakeTailError: a non-finite value, named (Drake would abort the process on a
                non-finite angle rather than raise).
        """
        for name, value in (("x", x), ("z", z), ("theta", theta), ("q", q), ("xdot", xdot),
                            ("zdot", zdot), ("thetadot", thetadot), ("qdot", qdot)):
            if not math.isfinite(float(value)):
                raise DrakeTailError(f"{name} = {value}: the template's state must be finite",
                                     field=name)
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

    def readouts(self, context, states) -> np.ndarray:
        """Drake's read-outs of logged states, one row per state: ``[h about the system CoM
        (nose-up positive) [kg m^2/s], CoM x, CoM z [m], CoM xdot, CoM zdot [m/s]]``
        (CalcSpatialMomentumInWorldAboutPoint, CalcCenterOfMassPositionInWorld,
        CalcCenterOfMassTranslationalVelocityInWorld).

        Args:
            context: a Context of the plant carrying the design (its state is not changed).
            states: (N, n) rows of the plant's full state vector (positions and velocities).
        """
        scratch = self.plant.CreateDefaultContext()
        scratch.SetTimeStateAndParametersFrom(context)
        out = np.empty((len(states), 5))
        for k, x in enumerate(states):
            self.plant.SetPositionsAndVelocities(scratch, x)
            out[k] = (self.angular_momentum(scratch), *self.com_position(scratch),
                      *self.com_velocity(scratch))
        return out

    def applied_torque_limit(self) -> float:
        """The effort limit Drake clamps the hinge actuation to (inf when unlimited)."""
        return float(self.actuator.effort_limit())


def add_template(plant, params: TemplateParams, *, torque_limit: "float | None" = None,
                 motor: "Motor | None" = None, hinge: "HingeRange | None" = None,
                 model_name: "str | None" = None, source=None) -> TemplateModel:
    """Parse the template with ``params`` into an existing (not yet finalized) ``plant``.

    Args:
        plant: a MultibodyPlant (continuous or discrete), not finalized.
        params: the design (``params.Jr`` = the motor's reflected inertia).
        torque_limit: hinge effort limit [N m] written into the URDF, ``None`` for unlimited.
        motor: the hinge motor (gear ratio and rotor inertia in the URDF transmission).
        hinge: the hinge range; with ``enforce`` a joint limit (see :func:`urdf_text`).
        model_name: model-instance name (to add several templates to one plant).
        source: optional URDF file to start from (default: the shipped model).
    """
    text = urdf_text(params, torque_limit=torque_limit, motor=motor, hinge=hinge, source=source)
    model = add_urdf_model(plant, text, model_name=model_name, what="template")
    appendage_link = "tail" if params.appendage == "tail" else "wheel"
    return TemplateModel(
        plant=plant, model_instance=model, params=params,
        base_joint=plant.GetJointByName("planar_base", model),
        hinge_joint=plant.GetJointByName("hinge", model),
        body=plant.GetBodyByName("body", model),
        appendage_body=plant.GetBodyByName(appendage_link, model),
        actuator=plant.GetJointActuatorByName("hinge_motor", model),
        torque_limit=torque_limit)


def add_urdf_model(plant, text: str, *, model_name: "str | None" = None, what: str):
    """Parse the URDF ``text`` (one model, its meshes in the package's ``package://`` folder)
    into the not yet finalized ``plant``, renamed ``model_name`` when given.

    Args:
        plant: a MultibodyPlant, not finalized.
        text: the URDF document.
        model_name: model-instance name (to add several models to one plant), or None.
        what: the model's kind in the error message (``"template"``, ``"spatial"``).

    Returns:
        The ModelInstanceIndex of the added model.

    Raises:
        ModelError: Drake cannot parse the document.
    """
    if model_name is not None:
        root = ET.fromstring(text)
        root.set("name", model_name)
        text = ET.tostring(root, encoding="unicode")
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(urdf_directory() / "package.xml"))
    try:
        (model,) = parser.AddModelsFromString(text, "urdf")
    except RuntimeError as err:
        raise ModelError(f"Drake could not parse the {what} URDF: {err}") from None
    return model


def make_plant(params: TemplateParams, *, torque_limit: "float | None" = None,
               motor: "Motor | None" = None, hinge: "HingeRange | None" = None,
               gravity: bool = True, builder=None, time_step: "float | None" = None,
               source=None):
    """A finalized MultibodyPlant holding one template.

    Args:
        params: the design (``params.Jr`` = the motor's reflected inertia,
            :func:`params_with_motor`).
        torque_limit: hinge effort limit [N m] (``None``: unlimited).
        motor: the hinge motor (gear ratio and rotor inertia in the URDF transmission).
        hinge: the hinge range; with ``enforce`` the hinge has joint limits and the plant is
            discrete.
        gravity: keep Drake's default gravity (-9.81 m/s^2 along z) when True, zero it otherwise.
        builder: a DiagramBuilder to add the plant and a SceneGraph to; ``None`` for a bare plant.
        time_step: the plant's time step [s]; default 0 (continuous; the template has no
            contact), or :data:`HINGE_STOP_TIME_STEP` when enforced hinge stops need a discrete
            plant.
        source: optional URDF file to start from.

    Returns:
        ``(plant, model, scene_graph)``; ``scene_graph`` is None without a builder.

    Raises:
        ModelError: enforced stops with ``time_step = 0`` (a continuous plant ignores them).
    """
    enforce = hinge is not None and hinge.enforce and hinge.limited
    if time_step is None:
        time_step = HINGE_STOP_TIME_STEP if enforce else 0.0
    if enforce and not time_step > 0:
        raise ModelError("time_step: enforced hinge stops need a discrete plant (time_step > 0 "
                         "s); Drake ignores joint limits in a continuous one")
    if builder is None:
        plant, scene_graph = MultibodyPlant(time_step), None
    else:
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step)
    model = add_template(plant, params, torque_limit=torque_limit, motor=motor, hinge=hinge,
                         source=source)
    if not gravity:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant, model, scene_graph


def set_design(model: TemplateModel, context, params: TemplateParams,
               motor: "Motor | None" = None) -> None:
    """Write the design ``params`` into ``context`` (a Context of ``model.plant``) as the URDF
    would (:func:`urdf_text`): body mass m0 and inertia I0 about its CoM; appendage mass m1 with
    its CoM l behind the hinge and inertia I1 (a wheel: I1 about its axle, I1/2 about the others);
    the hinge r behind the body CoM; the actuator's gear ratio and rotor inertia (``motor``'s, or
    1 and ``params.Jr`` without one).

    Raises:
        ModelError: ``params`` is another appendage than the plant's, or ``params.Jr`` does not
            match the motor.
    """
    params.validate()
    gear_ratio, rotor_inertia = _transmission(params, motor)
    model.actuator.SetGearRatio(context, gear_ratio)
    model.actuator.SetRotorInertia(context, rotor_inertia)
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
