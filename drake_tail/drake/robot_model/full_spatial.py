"""The spatial maneuvers on the full multibody robot: the 2-DOF tail (``tail2``) or the three
reaction wheels (``wheels3``) attached to the user's model at the mount, beside the spatial
template's run.

The template is :class:`~drake_tail.model.spatial_params.SpatialParams` with the body the model
gives (:func:`spatial_template`: the mass, the principal-axis-free diagonal ``Ix, Iy, Iz`` of the
model's inertia about its CoM in the template's body frame, and the mount); the products it
drops are what the full robot adds. The template's body frame is

* for ``tail2``: T, the body frame B pitched by the mount angle (its x axis runs from the hinge
  through the CoM, as the planar template's), the hinge ``r`` behind the CoM along it;
* for ``wheels3``: B itself (the wheels spin about the robot's own x, y and z axes), the wheels'
  centres at the mount (``wheel_offset`` = mount - CoM in B).

As in the planar flight, the controller
(:class:`~drake_tail.drake.spatial_systems.PitchYawController` for the pitch/yaw maneuver,
:class:`~drake_tail.drake.spatial_systems.ShapeTrackingController` for the cone,
:class:`~drake_tail.drake.spatial_systems.So3WheelController` for the wheels' reorientation)
keeps the *template's* plant or locked inertia as its model and reads the full robot through
:class:`SpatialView`; its torques drive the full robot's appendage joints (through the motor's
envelope when there is one). Both start at rest with zero momentum, the template frame level,
gravity off (as the spatial templates).
"""

import inspect
import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource

from drake_tail.drake.motor import MotorSystem
from drake_tail.drake.robot_model.derivation import template_frame_inertia
from drake_tail.drake.robot_model.full_plant import (
    LEG_KD,
    LEG_KP,
    FullRobot,
    build_full_plant,
    strip_template_body,
)
from drake_tail.drake.robot_model.parse import RobotModelError
from drake_tail.drake.robot_model.template_view import quaternion_matrix
from drake_tail.drake.spatial_plant import SHAPE_JOINTS, make_spatial_plant, spatial_urdf_text
from drake_tail.drake.spatial_result import (
    FEASIBLE_ATTITUDE_ERROR,
    SpatialResult,
    rotation_vector,
)
from drake_tail.drake.spatial_sim import (
    ConeLoop,
    default_spatial_simulator_config,
    simulate_cone,
    simulate_reorientation,
    simulate_spatial_maneuver,
)
from drake_tail.drake.spatial_systems import (
    ConeDrive,
    PitchYawController,
    ShapeTrackingController,
    So3WheelController,
)
from drake_tail.drake.step_budget import (
    budget_error,
    check_discrete_steps,
    error_line,
    guard_simulation,
)
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.actuator import Motor
from drake_tail.model.model_source import ModelSource
from drake_tail.model.robot_3d import ModelSpec
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.spatial_params import SpatialParams
from drake_tail.model.trajectories import quintic

__all__ = ["COMPARED", "FULL_SPATIAL_KINDS", "SpatialView", "FullSpatial", "spatial_template",
           "simulate_full_spatial"]

#: The spatial runs the full robot flies, and the appendages each takes.
FULL_SPATIAL_KINDS = {"maneuver": ("tail2",), "cone": ("tail2",),
                      "reorient": ("wheels3", "tail2")}
#: The keys compared between the full robot and the template (those a run has).
COMPARED = ("net_rotation_deg", "final_attitude_error", "peak_torque", "momentum_drift",
            "peak_hinge_rate")


def spatial_template(params: SpatialParams, derived: tuple, mount_angle: float,
                     r: float, *, mount=None) -> SpatialParams:
    """``params`` with the body the model gives: ``derived = (mass, com, inertia)`` in the body
    frame B (:func:`~drake_tail.drake.robot_model.derivation.composite_inertia`).

    ``tail2``: the inertia's diagonal in T (B pitched ``mount_angle`` nose-up) and the hinge
    ``r`` [m]. ``wheels3``: the diagonal in B and the wheels' centre at ``mount`` (in B [m]):
    ``wheel_offset`` = mount - CoM."""
    if params.appendage == "wheels3":
        inertia = np.asarray(derived[2])
        offset = np.asarray(mount, dtype=float) - np.asarray(derived[1])
        return params.replace(m0=float(derived[0]), Ix=float(inertia[0, 0]),
                              Iy=float(inertia[1, 1]), Iz=float(inertia[2, 2]),
                              wheel_offset=tuple(float(v) for v in offset))
    inertia_T = template_frame_inertia(derived[2], mount_angle)
    return params.replace(m0=float(derived[0]), Ix=float(inertia_T[0, 0]),
                          Iy=float(inertia_T[1, 1]), Iz=float(inertia_T[2, 2]), r=float(r))


class SpatialView(LeafSystem):
    """The full robot as the spatial template's plant sees it: input ``plant_state`` (the full
    plant's), output ``template_state`` (the template plant's state vector): the template frame's
    quaternion, the model's CoM (at the pose, fixed in the base) and its velocity, the
    appendage's joints."""

    def __init__(self, full: FullRobot, template_plant, template_model):
        super().__init__()
        plant = full.plant
        self._nq, self._n = plant.num_positions(), plant.num_multibody_states()
        i = full.template_indices()
        self._quaternion, self._position = i["quaternion"], i["position"]
        self._omega, self._velocity = i["angular_velocity"], i["velocity"]
        self._R_RT = full.R_RL @ full.R_LT
        self._p_Rc = full.p_RL + full.R_RL @ (full.R_LB @ np.asarray(full.derived[1]))
        self._tq = template_plant.num_positions()
        self._template_size = template_plant.num_multibody_states()
        body_joint = template_model.body.index()
        floating = [template_plant.get_joint(j) for j in template_plant.GetJointIndices(
            template_model.model_instance) if template_plant.get_joint(j).child_body().index()
            == body_joint and template_plant.get_joint(j).num_velocities() == 6][0]
        self._tq0, self._tv0 = floating.position_start(), floating.velocity_start()
        self._shape = [(template.position_start(), template.velocity_start(),
                        plant.GetJointByName(template.name(), full.appendage_model))
                       for template in template_model.shape_joints]
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", self._n)
        self.template_state_output = self.DeclareVectorOutputPort(
            "template_state", self._template_size, self.CalcTemplateState)

    def template_state(self, x) -> np.ndarray:
        """The template plant's state of one full-plant state ``x``."""
        x = np.asarray(x)
        R_WR = quaternion_matrix(x[self._quaternion:self._quaternion + 4])
        p_WR = x[self._position:self._position + 3]
        omega = x[self._omega:self._omega + 3]
        v_WR = x[self._velocity:self._velocity + 3]
        offset = R_WR @ self._p_Rc
        out = np.zeros(self._template_size)
        out[self._tq0:self._tq0 + 4] = RotationMatrix(R_WR @ self._R_RT).ToQuaternion().wxyz()
        out[self._tq0 + 4:self._tq0 + 7] = p_WR + offset
        out[self._tq + self._tv0:self._tq + self._tv0 + 3] = omega
        out[self._tq + self._tv0 + 3:self._tq + self._tv0 + 6] = v_WR + np.cross(omega, offset)
        for q_index, v_index, joint in self._shape:
            out[q_index] = x[joint.position_start()]
            out[self._tq + v_index] = x[self._nq + joint.velocity_start()]
        return out

    def CalcTemplateState(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        output.SetFromVector(self.template_state(self.plant_state_input.Eval(context)))


def _zero_momentum(full: FullRobot, context, shape: dict) -> None:
    """Legs at the pose, the tail joints at ``shape`` (name -> rad), all at rest but the root,
    whose velocity zeroes the angular momentum about the system CoM and the CoM's velocity."""
    plant = full.plant
    q = plant.GetPositions(context)
    for name, value in full.pose.items():
        if plant.HasJointNamed(name, full.model):
            q[plant.GetJointByName(name, full.model).position_start()] = value
    for joint in full.shape_joints:
        q[joint.position_start()] = shape.get(joint.name(), 0.0)
    plant.SetPositions(context, q)
    plant.SetVelocities(context, np.zeros(plant.num_velocities()))
    R_RT = RotationMatrix(full.R_RL @ full.R_LT)
    plant.SetFreeBodyPose(context, full.root, RigidTransform(R_RT.inverse(), [0.0, 0.0, 0.0]))
    instances = [full.model, full.appendage_model]

    def reading():
        com = plant.CalcCenterOfMassPositionInWorld(context, instances)
        h = plant.CalcSpatialMomentumInWorldAboutPoint(context, instances, com).rotational()
        return np.concatenate([h, plant.CalcCenterOfMassTranslationalVelocityInWorld(
            context, instances)])

    def set_root(v):
        plant.SetFreeBodySpatialVelocity(context, full.root, SpatialVelocity(v[:3], v[3:]))

    set_root(np.zeros(6))
    base = reading()  # 0: everything at rest
    columns = []
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1.0
        set_root(e)
        columns.append(reading() - base)
    set_root(np.linalg.solve(np.array(columns).T, -base))


@dataclass
class FullSpatial:
    """The full robot's spatial run and the template's."""

    full: SpatialResult
    template: SpatialResult
    robot: FullRobot
    template_params: SpatialParams

    @property
    def final_attitude_difference(self) -> float:
        """The angle [rad] between the full robot's and the template's final attitudes."""
        R = self.template.rotation(-1).T @ self.full.rotation(-1)
        return float(np.linalg.norm(rotation_vector(R)))

    def summary(self) -> dict:
        """The full robot's summary with ``plant``, ``legs``, ``template``, ``template_error``
        (full minus template of the :data:`COMPARED` keys the run has, and
        ``final_attitude_difference``: the angle between the two final attitudes [rad]),
        ``template_params`` and ``warnings``."""
        full, template = self.full.summary(), self.template.summary()
        keys = [k for k in COMPARED if k in full and k in template]
        names = ("m0", "Ix", "Iy", "Iz") + (
            ("r", "m1", "l", "I1") if self.template_params.appendage == "tail2" else
            ("Iw", "mw", "wheel_offset"))
        params = {k: getattr(self.template_params, k) for k in names}
        if "wheel_offset" in params:
            params["wheel_offset"] = list(params["wheel_offset"])
        full.update(plant="full", legs=self.robot.legs,
                    template={k: template[k] for k in keys},
                    template_error={**{k: full[k] - template[k] for k in keys},
                                    "final_attitude_difference": self.final_attitude_difference},
                    template_params=params,
                    mount_angle=self.robot.mount_angle, warnings=list(self.robot.warnings))
        full["units"] = {**full["units"], "mount_angle": "rad", "template_params": "SI"}
        return full


def _target_rotation(target) -> np.ndarray:
    target = np.asarray(target, dtype=float)
    if target.shape == (3, 3):
        return RotationMatrix(target).matrix()
    if target.shape != (3,):
        raise RobotModelError("target: accepted: roll-pitch-yaw [rad] (3) or a 3 x 3 rotation "
                              "matrix", field="target")
    return RotationMatrix(RollPitchYaw(target)).matrix()


def _input(inputs: dict, name: str, template_simulator):
    """``inputs[name]``, else the template simulator's own default for it (one default for
    both robots)."""
    if name in inputs:
        return inputs[name]
    return inspect.signature(template_simulator).parameters[name].default


def simulate_full_spatial(kind: str, params: SpatialParams, spec: ModelSource, model: ModelSpec,
                          *, legs: str = "pd", kp: float = LEG_KP, kd: float = LEG_KD,
                          motor: "Motor | None" = None, torque_limit: "float | None" = None,
                          hinge: "HingeRange | None" = None, meshcat=None,
                          simulator_config=None, **inputs) -> FullSpatial:
    """A spatial run on the full robot beside the template's.

    Args:
        kind: ``"maneuver"`` (``pitch``, ``yaw``, ``duration``, ``q0`` in ``inputs``, as
            :func:`~drake_tail.drake.spatial_sim.simulate_spatial_maneuver`), ``"cone"``
            (``cone_angle``, ``cycles``, ``period``, as
            :func:`~drake_tail.drake.spatial_sim.simulate_cone`), both with a ``tail2`` design,
            or ``"reorient"`` (``target``: roll-pitch-yaw [rad] of the template's body frame
            or a 3 x 3 R_WB; ``duration`` [s], ``settle_time``, ``bandwidth``, as
            :func:`~drake_tail.drake.spatial_sim.simulate_reorientation`) with ``wheels3``, or
            with ``tail2`` and a ``planner``: a function of the template's design (the body the
            model gives) returning the :class:`~drake_tail.drake.spatial_sim.ConeLoop` that
            reaches ``target`` (``drake_tail.analysis.cone_planner``), flown by both.
        params: the design (its body is replaced by the model's, :func:`spatial_template`).
        spec: the prepared model; model: the robot file's ``model:`` section.
        legs, kp, kd: the legs (``"pd"`` or ``"weld"``) and their PD gains.
        motor, torque_limit, hinge: as the spatial simulations (``hinge``: tail2 only).

    Raises:
        RobotModelError: a kind other than those of :data:`FULL_SPATIAL_KINDS`, or a design
            with another appendage than the kind's.
    """
    if kind not in FULL_SPATIAL_KINDS:
        raise RobotModelError(f"kind: {kind!r}; accepted: {', '.join(FULL_SPATIAL_KINDS)}",
                              field="kind")
    if params.appendage not in FULL_SPATIAL_KINDS[kind]:
        raise RobotModelError(f"appendage: the full robot's {kind} carries "
                              f"{' or '.join(FULL_SPATIAL_KINDS[kind])} (the design has "
                              f"{params.appendage})", field="appendage")
    wheels = params.appendage == "wheels3"
    planner = inputs.pop("planner", None)
    if kind == "reorient" and not wheels and planner is None:
        raise RobotModelError("planner: tail2's reorientation needs a cone-loop planner (the "
                              "template's design -> a ConeLoop, e.g. drake_tail.analysis."
                              "cone_planner.plan_cone_reorientation)", field="planner")
    names = SHAPE_JOINTS[params.appendage]
    text = strip_template_body(spatial_urdf_text(params, torque_limit=torque_limit, motor=motor),
                               names if wheels else "tail_pitch")
    builder = DiagramBuilder()
    full = build_full_plant(spec, None, mount=model.mount, base=model.base,
                            forward=model.forward, pose=model.flight_pose, legs=legs, kp=kp,
                            kd=kd, gravity=False, builder=builder, appendage_text=text,
                            shape_names=names, hinge_name=names[-1] if wheels else "tail_pitch",
                            align="body" if wheels else "axis")
    template_params = spatial_template(params, full.derived, full.mount_angle, full.r,
                                       mount=full.mount_in_body)
    field = "period" if kind == "cone" else "duration"
    if full.plant.time_step() > 0:  # refuse a run too long for the discrete plant up front,
        # before the template flies it: the run lasts at least the maneuver itself
        if kind == "cone":
            least = (_input(inputs, "period", simulate_cone)
                     * abs(_input(inputs, "cycles", simulate_cone)))
        else:
            least = _input(inputs, "duration", simulate_spatial_maneuver if kind == "maneuver"
                           else simulate_reorientation)
        check_discrete_steps(least, float(full.plant.time_step()), field=field,
                             what=f"the full robot's {kind} (its {field} alone)")
    options = dict(params=template_params, motor=motor, torque_limit=torque_limit,
                   simulator_config=simulator_config)
    if not wheels:
        options["hinge"] = hinge
    if kind == "maneuver":
        template = simulate_spatial_maneuver(**options, **inputs)
    elif kind == "cone":
        template = simulate_cone(**options, **inputs)
    else:
        inputs = dict(inputs, target=_target_rotation(inputs.get("target", (0.0, 0.0, 0.0))))
        if not wheels:  # the loops planned on the template's body, flown by both
            inputs["cone_plan"] = planner(template_params)
        template = simulate_reorientation(**options, **inputs)
    template_plant, template_model, _ = make_spatial_plant(template_params,
                                                           torque_limit=torque_limit,
                                                           motor=motor)
    plant = full.plant
    view = builder.AddSystem(SpatialView(full, template_plant, template_model))
    builder.Connect(plant.get_state_output_port(), view.plant_state_input)
    t_final = float(template.time[-1])
    if kind == "maneuver":
        duration = _input(inputs, "duration", simulate_spatial_maneuver)
        wn = inputs.get("bandwidth", 10.0) / duration
        controller = builder.AddSystem(PitchYawController(template_plant, kp=wn ** 2,
                                                          kv=2 * wn))
        for value, port in ((inputs.get("pitch", math.radians(10.0)),
                             controller.pitch_plan_input),
                            (inputs.get("yaw", 0.0), controller.yaw_plan_input)):
            source = builder.AddSystem(TrajectorySource(quintic(0.0, value, duration),
                                                        output_derivative_order=2))
            builder.Connect(source.get_output_port(), port)
        start = {"tail_yaw": 0.0, "tail_pitch": inputs.get("q0", math.radians(90.0))}
    elif kind == "cone" or not wheels:  # a cone loop, or tail2's planned reorientation
        if kind == "cone":
            loop = ConeLoop(cone_angle=inputs.get("cone_angle", math.radians(30)),
                            cycles=_input(inputs, "cycles", simulate_cone),
                            tilt_pitch=inputs.get("tilt_pitch", 0.0),
                            tilt_yaw=inputs.get("tilt_yaw", 0.0))
            period = _input(inputs, "period", simulate_cone)
        else:  # as simulate_reorientation flies the plan
            loop = inputs["cone_plan"]
            period = _input(inputs, "duration", simulate_reorientation) / abs(loop.cycles)
        phi = quintic(0.0, 2 * math.pi * loop.cycles, abs(loop.cycles) * period)
        source = builder.AddSystem(TrajectorySource(phi, output_derivative_order=2))
        drive = builder.AddSystem(ConeDrive(loop.cone_angle, tilt_pitch=loop.tilt_pitch,
                                            tilt_yaw=loop.tilt_yaw))
        wn = 20.0 / period
        controller = builder.AddSystem(ShapeTrackingController(
            template_plant, template_model.shape_position_indices(),
            template_model.shape_velocity_indices(), kp=wn ** 2, kv=2 * wn))
        builder.Connect(source.get_output_port(), drive.phi_input)
        builder.Connect(drive.desired_shape_output, controller.desired_shape_input)
        psi, q = loop.start_shape()
        start = {"tail_yaw": psi, "tail_pitch": q}
    else:  # the template's SO(3) wheel controller, its locked inertia the template's
        duration = _input(inputs, "duration", simulate_reorientation)
        angle_axis = RotationMatrix(inputs["target"]).ToAngleAxis()
        source = builder.AddSystem(TrajectorySource(quintic(0.0, angle_axis.angle(), duration),
                                                    output_derivative_order=2))
        wn = inputs.get("bandwidth", 10.0) / duration
        controller = builder.AddSystem(So3WheelController(
            state_size=template_plant.num_multibody_states(),
            wheel_velocity_indices=template_model.shape_velocity_indices(),
            num_positions=template_plant.num_positions(),
            locked_inertia=sk.wheels_locked_inertia(template_params), Iw=template_params.Iw,
            axis=np.asarray(angle_axis.axis()), kR=wn ** 2, kw=2 * wn,
            reflected_inertia=template_model.reflected_inertia))
        builder.Connect(source.get_output_port(), controller.plan_input)
        start = {}
    builder.Connect(view.template_state_output, controller.plant_state_input)
    torque = controller.torque_output
    log_period = float(np.min(np.diff(template.time)))
    motor_logger = None
    if motor is not None:
        nq = plant.num_positions()
        motors = builder.AddSystem(MotorSystem(
            motor, state_size=plant.num_multibody_states(),
            rate_indices=[nq + a.joint().velocity_start() for a in full.actuators]))
        builder.Connect(torque, motors.torque_request_input)
        builder.Connect(plant.get_state_output_port(), motors.plant_state_input)
        torque = motors.torque_output
        motor_logger = LogVectorOutput(motors.motor_state_output, builder, log_period)
    builder.Connect(torque, plant.get_actuation_input_port(full.appendage_model))
    nu = plant.num_actuated_dofs(full.model)
    if nu:
        zeros = builder.AddSystem(ConstantVectorSource(np.zeros(nu)))
        builder.Connect(zeros.get_output_port(), plant.get_actuation_input_port(full.model))
    if legs == "pd":
        desired = np.concatenate([[full.pose[a.joint().name()] for a in full.leg_actuators],
                                  np.zeros(len(full.leg_actuators))])
        pd = builder.AddSystem(ConstantVectorSource(desired))
        builder.Connect(pd.get_output_port(), plant.get_desired_state_input_port(full.model))
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, log_period)
    request_log = LogVectorOutput(controller.torque_output, builder, log_period)
    torque_log = LogVectorOutput(plant.get_net_actuation_output_port(full.appendage_model),
                                 builder, log_period)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, full.scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or default_spatial_simulator_config(), simulator)
    root = simulator.get_mutable_context()
    _zero_momentum(full, plant.GetMyMutableContextFromRoot(root), start)
    if visualizer is not None:
        visualizer.StartRecording()
    budget = {}
    wall_guard = guard_simulation(simulator, diagram, t_final=t_final,
                                  time_step=float(plant.time_step()), field=field,
                                  what=f"the full robot's {kind}", record=budget,
                                  log_period=log_period)
    simulator.Initialize()
    begin = time.perf_counter()
    try:
        simulator.AdvanceTo(t_final)
    except RuntimeError as err:
        t = simulator.get_context().get_time()
        if budget.get("over"):
            raise budget_error(budget, t=t, t_final=t_final, wall_time=wall_guard,
                               blame=(field, f"the full robot's {kind}")) from None
        first = error_line(err)
        raise RobotModelError(f"the full robot's {kind} could not be integrated at t = {t:.6g} "
                              f"s: {first}", field=field) from None
    wall = time.perf_counter() - begin
    diagram.ForcedPublish(root)
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    times = state_log.FindLog(root).sample_times()
    keep = np.concatenate([np.diff(times) > 0, [True]])
    states = state_log.FindLog(root).data().T[keep]
    mapped = np.array([view.template_state(x) for x in states])
    instances = [full.model, full.appendage_model]
    scratch = plant.CreateDefaultContext()
    momentum, com = np.empty((len(states), 3)), np.empty((len(states), 3))
    for k, x in enumerate(states):
        plant.SetPositionsAndVelocities(scratch, x)
        com[k] = plant.CalcCenterOfMassPositionInWorld(scratch, instances)
        momentum[k] = plant.CalcSpatialMomentumInWorldAboutPoint(scratch, instances,
                                                                 com[k]).rotational()
    tq = template_plant.num_positions()
    qi = template_model.shape_position_indices()
    vi = template_model.shape_velocity_indices()
    result = SpatialResult(
        kind=template.kind, params=template_params, time=times[keep],
        quaternion=mapped[:, :4], shape=mapped[:, qi], shape_rate=mapped[:, tq + vi],
        torque=torque_log.FindLog(root).data().T[keep], momentum=momentum, com=com,
        target=template.target, info=dict(template.info), wall_time=wall,
        commanded_torque=request_log.FindLog(root).data().T[keep], torque_limit=torque_limit,
        motor=motor,
        motor_state=None if motor_logger is None else motor_logger.FindLog(root).data().T[keep])
    result.hinge = template.hinge
    if "feasible" in template.info:
        from_summary = result.summary()
        result.info["feasible"] = bool(
            from_summary["final_attitude_error"] < FEASIBLE_ATTITUDE_ERROR
            and not (result.clipped or result.hinge_range_exceeded)
            and (kind != "reorient" or wheels
                 or from_summary["final_tail_direction_error"] < FEASIBLE_ATTITUDE_ERROR))
    return FullSpatial(full=result, template=template, robot=full,
                       template_params=template_params)
