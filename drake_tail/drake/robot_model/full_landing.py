"""One landing of the full robot in 3D: the user's model with the appendage at the mount
(:func:`~drake_tail.drake.robot_model.full_plant.build_full_plant`, floating base, legs under
Drake's implicit PD) flies, touches down and takes its first stance on a ground, on Drake's
discrete plant with SAP contact, judged by the planar landing's verdict
(:class:`~drake_tail.drake.legged.result.LandingResult`).

The plant, its contact geometry (the model's own feet) and the standing pose:
:mod:`~drake_tail.drake.robot_model.landing_plant`. Point contact only (a hydroelastic option
needs compliant meshes of the user's geometry: refused).

**The run** follows the planar landing (:mod:`drake_tail.drake.legged.landing`). Lift-off as
:func:`~drake_tail.drake.robot_model.full_flight.set_liftoff_state`: the legs at rest in the
flight pose, the hinge at ``q0`` (default the landing's rule,
:data:`~drake_tail.model.hinge_start.LANDING_Q0_RULE`, the tail's tip checked on Drake's geometry
of the robot standing in its landing pose), no roll or yaw, the body turning
about the world's -y; the CoM starts at the height it has standing level on its feet in the
landing pose, so the parabola brings it back there at the flight time. **Pitch is the trunk's**
(the model's forward axis; 0 = level, the ground's upright): a lift-off pitch error ``theta0``
is the trunk's, and the loop, which works in the template's frame (its pitch = the trunk's +
``mount_angle``), is asked for ``theta0 + mount_angle`` to ``touchdown_pitch + mount_angle``.
The loop is ``flight --plant full``'s: the same quintic plan, body-angle controller (eq. 19)
with the robot file's template as its model, measurement chain and motor, reading the full
robot through :class:`~drake_tail.drake.robot_model.template_view.TemplateView`. The legs move
from the flight pose to the landing pose (a cubic ``PiecewisePolynomial``, zero end rates)
under the plant's PD. :class:`~drake_tail.drake.legged.systems.LandingSupervisor` latches the
first contact from Drake's ``ContactResults``; from then on the hinge follows the scenario's
stance policy (``hold`` or ``stabilize``, the planar landing's); the run ends ``settle_time``
later. ``appendage="none"``: the appendage's mass ``m1``
a point on the hinge, the hinge locked (Drake's ``Joint.Lock``), no collision geometry.

**Read-outs for the verdict** (one row per plant step): ``theta`` and ``thetadot`` the trunk's
pitch and pitch rate (``-omega_y``, world frame), ``roll`` and ``roll_rate`` (``omega_x``),
``x``, ``z`` the trunk frame's origin, ``com`` the system CoM's x and z, ``momentum`` the
nose-up component of the angular momentum about the system CoM, ``energy`` the plant's kinetic
+ potential energy, foot slip the horizontal speed of the foot's material point at Drake's
contact point integrated while in contact, leg torques the plant's net actuation (after the
clamp at the effort limit).
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.geometry import (
    MeshcatVisualizer,
)
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.multibody.meshcat import ContactVisualizer
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource

from drake_tail.drake.controllers import BodyAngleController, gains_for_duration
from drake_tail.drake.flight import flight_measurement
from drake_tail.drake.flight_scenario import CONTROLLER_TORQUE_CLAMP, FlightScenario
from drake_tail.drake.legged.landing import LandingError, leg_trajectory
from drake_tail.drake.legged.result import LandingResult, appendage_limits
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.legged.systems import LandingSupervisor, contact_columns, hold_gains
from drake_tail.drake.maneuver import plan_maneuver
from drake_tail.drake.motor import MotorSystem
from drake_tail.drake.robot_model.full_flight import set_liftoff_state
from drake_tail.drake.robot_model.full_plant import LEG_KD, LEG_KP, FullRobot
from drake_tail.drake.robot_model.landing_plant import (
    build_landing_plant,
    stand,
    standing_height,
)
from drake_tail.drake.robot_model.parse import RobotModelError, body_rotation, pose_positions
from drake_tail.drake.robot_model.template_view import TemplateView
from drake_tail.drake.sensing import add_measurement_chain, add_torque_hold, initialize_measurement
from drake_tail.drake.step_budget import budget_error, error_line, guard_simulation
from drake_tail.model.flight_phase import flight_time
from drake_tail.model.hinge_start import default_q0
from drake_tail.model.model_source import ModelSource
from drake_tail.model.robot import Robot

__all__ = ["FullLanding", "simulate_full_landing"]

#: Longest wait for a first contact beyond twice the flight time [s] (as the planar landing).
_CONTACT_WAIT = 0.25
#: Advance step while waiting for the first contact [s].
_CHUNK = 0.005


@dataclasses.dataclass
class FullLanding:
    """A full-robot landing: the verdict's record and what only the full robot has."""

    result: LandingResult
    robot: FullRobot
    mount_angle: float  # [rad] template pitch - trunk pitch
    template_pitch: np.ndarray  # the loop's pitch (the template frame's), per row [rad]
    yaw: np.ndarray  # the trunk's yaw [rad]
    y: np.ndarray  # the trunk origin's lateral position [m]
    warnings: list
    q0: float = 0.0  # the hinge's lift-off angle [rad] (given, or the landing's rule)


def simulate_full_landing(*, robot: Robot, source: ModelSource, appendage: "str | None" = None,
                          scenario: "LandingScenario | None" = None, ground: bool = True,
                          kp: float = LEG_KP, kd: float = LEG_KD, meshcat=None,
                          **flight) -> FullLanding:
    """Fly and land the full robot of ``robot``'s ``model:`` section (module docstring).

    Args:
        robot: the robot file's record (design, motor, hinge range, ``model:`` with the flight
            and landing poses).
        source: its model, prepared (:func:`drake_tail.io.model_import.prepare_model`).
        appendage: ``"tail"``/``"wheel"`` (the robot's, default) or ``"none"``.
        scenario: the landing's settings
            (:class:`~drake_tail.drake.legged.scenario.LandingScenario`; point contact, leg
            policy ``body``).
        ground: ``False`` flies the same plant with no ground.
        kp, kd: the leg PD gains [N m/rad], [N m s/rad].
        meshcat: a Meshcat to record the landing on (with Drake's contact forces).
        **flight: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields (``theta0``
            and ``touchdown_pitch`` the trunk's).

    Returns:
        :class:`FullLanding` (its ``result`` the verdict's record).

    Raises:
        LandingError, RobotModelError, DrakeTailError: a bad input (``field`` names it) or a run
            Drake could not integrate.
    """
    s = (scenario or LandingScenario()).validate()
    if robot.model is None:
        raise RobotModelError("plant: the full robot's landing needs a robot file with a model: "
                              "section", field="plant")
    if s.plant.contact_model != "point":
        raise LandingError(f"plant.contact_model: {s.plant.contact_model!r}; the full robot "
                           "lands with point contact only", field="plant.contact_model")
    if s.leg_policy != "body":
        raise LandingError(f"leg_policy: {s.leg_policy!r}; the full robot's legs hold the "
                           "landing pose in the body frame (body) only", field="leg_policy")
    spec = robot.model
    warnings = []
    landing_pose = dict(spec.landing_pose)
    if not landing_pose:
        landing_pose = dict(spec.flight_pose)
        warnings.append("model.landing_pose: none in the robot file; the legs land in the "
                        "flight pose")
    q0_given = flight.get("q0") is not None
    flight.setdefault("vx", 0.0)
    fs = FlightScenario.from_robot(robot, **flight).resolved()
    mode = appendage or fs.params.appendage
    if mode not in ("tail", "wheel", "none") or (mode != "none" and mode != fs.params.appendage):
        raise LandingError(f"appendage: {mode!r}; accepted: {fs.params.appendage}, none",
                           field="appendage")
    dt = float(s.plant.time_step)
    builder = DiagramBuilder()
    lp = build_landing_plant(robot=robot, source=source, appendage=mode, scenario=s, fs=fs,
                             builder=builder, ground=ground, kp=kp, kd=kd)
    full, params, roles, feet, foot_bodies = lp.full, lp.params, lp.roles, lp.feet, lp.bodies
    plant, scene_graph = full.plant, full.scene_graph
    warnings += lp.warnings
    scratch = plant.CreateDefaultContext()
    leg_names = [a.joint().name() for a in full.leg_actuators]
    # the landing pose's names, values and joint limits checked as the flight pose's are
    pose_positions(plant, full.model, landing_pose, field="landing_pose")
    landing = [_pose_value(full, landing_pose, name) for name in leg_names]
    flight_q = [full.pose[name] for name in leg_names]
    trunk_standing, z_com = stand(lp, scratch, dict(zip(leg_names, landing)), fs.q0)
    tip = [g for g, role in roles.items() if role == "appendage"]
    if not q0_given and mode == "tail" and tip and standing_height(
            plant, scene_graph, scratch, tip) >= 0.0:  # the rule's tail starts in the ground
        fs = fs.replace(q0=default_q0("wheel", 0.0, fs.q_min, fs.q_max)).resolved()
        trunk_standing, z_com = stand(lp, scratch, dict(zip(leg_names, landing)), fs.q0)
    fs = fs.replace(com_height=z_com, touchdown_height=z_com,
                    theta0=fs.theta0 + full.mount_angle,
                    touchdown_pitch=fs.touchdown_pitch + full.mount_angle).resolved()
    t_td = flight_time(fs.vz, z0=z_com, z_td=z_com)
    transition = s.leg_transition if s.leg_transition is not None else min(t_td / 2, 0.1)
    horizon = 2 * t_td + _CONTACT_WAIT + s.settle_time
    n = plant.num_multibody_states()
    indices = full.template_indices()
    R_RT = full.R_RL @ full.R_LT
    hinge_q, hinge_v = int(indices["q"]), int(indices["qdot"])

    supervisor = builder.AddSystem(LandingSupervisor(
        roles=roles, state_size=n, period=dt,
        hinge_indices=None if mode == "none" else (hinge_q, hinge_v),
        hold_gains=hold_gains(params) if mode != "none" else (0.0, 0.0),
        stance_policy=s.stance_policy, role_names=(*feet, "body", "appendage"), feet=feet,
        axes="xyz"))
    builder.Connect(plant.get_contact_results_output_port(), supervisor.contact_input)
    builder.Connect(plant.get_state_output_port(), supervisor.plant_state_input)

    loop = None
    if mode != "none":
        loop = _add_flight_loop(builder, full, fs, supervisor, horizon, dt, indices, R_RT)
    else:
        builder.Connect(builder.AddSystem(ConstantVectorSource([0.0])).get_output_port(),
                        plant.get_actuation_input_port(full.appendage_model))
    nominal = builder.AddSystem(TrajectorySource(
        leg_trajectory(flight_q, landing, transition), output_derivative_order=1))
    builder.Connect(nominal.get_output_port(), plant.get_desired_state_input_port(full.model))
    nu = plant.num_actuated_dofs(full.model)
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(nu))).get_output_port(),
                    plant.get_actuation_input_port(full.model))
    state_logger = LogVectorOutput(plant.get_state_output_port(), builder, dt)
    contact_logger = LogVectorOutput(supervisor.summary_output, builder, dt)
    leg_logger = LogVectorOutput(plant.get_net_actuation_output_port(full.model), builder, dt)
    desired_logger = LogVectorOutput(nominal.get_output_port(), builder, dt)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        ContactVisualizer.AddToBuilder(builder, plant, meshcat)
    diagram = builder.Build()
    diagram.set_name("drake_tail_full_landing")

    simulator = Simulator(diagram)
    ApplySimulatorConfig(s.simulator, simulator)
    root = simulator.get_mutable_context()
    context = plant.GetMyMutableContextFromRoot(root)
    true_rate = fs.body_rate * (1.0 + fs.liftoff_rate_error) + fs.liftoff_rate_offset
    set_liftoff_state(full, context, theta0=fs.theta0, q0=fs.q0, body_rate=true_rate,
                      com_height=z_com, com_velocity=(fs.vx, 0.0, fs.vz))
    if mode == "none":
        full.hinge_joint.Lock(context)
    if loop is not None:
        view = loop["view"]
        initialize_measurement(loop["chain"], root, seed=fs.seed,
                               state=view.template_state_output.Eval(
                                   view.GetMyContextFromRoot(root)),
                               torque_port=loop["controller"].torque_output,
                               torque_system=loop["controller"])
    if visualizer is not None:
        visualizer.StartRecording()
    supervisor_context = supervisor.GetMyContextFromRoot(root)
    budget = {}
    wall_guard = guard_simulation(simulator, diagram, t_final=horizon, time_step=dt,
                                  field="time_step", what="the flight, its wait for a contact "
                                  "and the settle time", record=budget)
    simulator.Initialize()
    start = time.perf_counter()
    try:
        limit = 2 * t_td + _CONTACT_WAIT
        while supervisor.first_contact(supervisor_context) is None and root.get_time() < limit:
            simulator.AdvanceTo(min(root.get_time() + _CHUNK, limit))
        first = supervisor.first_contact(supervisor_context)
        if first is not None:
            simulator.AdvanceTo(first + s.settle_time)
    except RuntimeError as err:
        if budget.get("over"):
            raise budget_error(budget, t=root.get_time(), t_final=horizon, wall_time=wall_guard,
                               blame=("time_step", f"{horizon / dt:.0f} SAP steps of {dt:g} s")
                               ) from None
        detail = error_line(err)
        raise LandingError(f"the full robot's landing could not be integrated at t = "
                           f"{root.get_time():.6g} s: {detail}") from None
    wall = time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    logs = {name: logger.FindLog(root) for name, logger in (
        ("state", state_logger), ("contact", contact_logger), ("leg", leg_logger),
        ("desired", desired_logger))}
    if loop is not None:
        logs["request"] = loop["request_logger"].FindLog(root)
        logs["applied"] = loop["applied_logger"].FindLog(root)
    return _collect(full, s, fs, mode, params, feet, foot_bodies, spec.forward, t_td, first,
                    wall, logs, trunk_standing, warnings)


def _pose_value(full, pose: dict, name: str) -> float:
    if name in pose:
        return float(pose[name])
    return float(full.pose.get(name, 0.0))


def _add_flight_loop(builder, full, fs, supervisor, horizon, dt, indices, R_RT) -> dict:
    """``flight --plant full``'s loop (the template view, plan, body-angle controller,
    measurement chain, motor), its torque through the supervisor's hand-over."""
    plant = full.plant
    n = plant.num_multibody_states()
    view = builder.AddSystem(TemplateView(n, indices, R_RT))
    builder.Connect(plant.get_state_output_port(), view.plant_state_input)
    gains = fs.gains or gains_for_duration(fs.maneuver_time)
    plan = plan_maneuver(fs.params, controller="body-angle",
                         dtheta=fs.touchdown_pitch - fs.theta0, duration=fs.maneuver_time,
                         q0=fs.q0, theta0=fs.theta0, body_rate=fs.body_rate, gains=gains,
                         model_params=fs.controller_params, hold=horizon)
    controller = builder.AddSystem(BodyAngleController(
        fs.controller_params, gains=gains, state_size=8, state_indices=tuple(range(8)),
        singular_torque=CONTROLLER_TORQUE_CLAMP))
    measurement = dataclasses.replace(flight_measurement(fs), noise_duration=horizon)
    measured, chain = add_measurement_chain(builder, view.template_state_output, measurement,
                                            state_indices=tuple(range(8)), state_size=8)
    builder.Connect(measured, controller.plant_state_input)
    plan_source = builder.AddSystem(TrajectorySource(plan.trajectory, output_derivative_order=2))
    builder.Connect(plan_source.get_output_port(), controller.desired_input)
    requested = add_torque_hold(builder, controller.torque_output, measurement, chain)
    builder.Connect(requested, supervisor.flight_torque_input)
    torque = supervisor.hinge_output
    if fs.motor is not None:
        motor = builder.AddSystem(MotorSystem(fs.motor, state_size=n,
                                              rate_indices=[indices["qdot"]]))
        builder.Connect(torque, motor.torque_request_input)
        builder.Connect(plant.get_state_output_port(), motor.plant_state_input)
        torque = motor.torque_output
    builder.Connect(torque, plant.get_actuation_input_port(full.appendage_model))
    return {"view": view, "controller": controller, "chain": chain,
            "request_logger": LogVectorOutput(supervisor.hinge_output, builder, dt),
            "applied_logger": LogVectorOutput(
                plant.get_net_actuation_output_port(full.appendage_model), builder, dt)}


def _collect(full, s, fs, mode, params, feet, foot_bodies, forward, t_td, first, wall, logs,
             trunk_standing, warnings) -> FullLanding:
    plant = full.plant
    times = logs["state"].sample_times().copy()
    states = logs["state"].data().T.copy()
    contact = logs["contact"].data().T.copy()
    leg_torque = logs["leg"].data().T.copy()
    leg_desired = logs["desired"].data().T.copy()
    columns = contact_columns((*feet, "body", "appendage"), feet, "xyz")
    n = len(times)
    instances = [full.model, full.appendage_model]
    R_LB = body_rotation(forward).matrix()
    scratch = plant.CreateDefaultContext()
    theta, thetadot, roll, roll_rate, yaw = (np.empty(n) for _ in range(5))
    template_pitch = np.empty(n)
    x, y, z = (np.empty(n) for _ in range(3))
    com, momentum, energy = np.empty((n, 2)), np.empty(n), np.empty(n)
    slip_speed = np.zeros((n, len(feet)))
    nr = len(feet) + 2
    for k, state in enumerate(states):
        plant.SetPositionsAndVelocities(scratch, state)
        X_WL = plant.EvalBodyPoseInWorld(scratch, full.base)
        R_WB = X_WL.rotation().matrix() @ R_LB
        rpy = RollPitchYaw(RotationMatrix(R_WB))
        roll[k], theta[k], yaw[k] = rpy.roll_angle(), -rpy.pitch_angle(), rpy.yaw_angle()
        rpy_t = RollPitchYaw(RotationMatrix(X_WL.rotation().matrix() @ full.R_LT))
        template_pitch[k] = -rpy_t.pitch_angle()
        w = plant.EvalBodySpatialVelocityInWorld(scratch, full.base).rotational()
        thetadot[k], roll_rate[k] = -w[1], w[0]
        x[k], y[k], z[k] = X_WL.translation()
        c = plant.CalcCenterOfMassPositionInWorld(scratch, instances)
        com[k] = c[0], c[2]
        momentum[k] = -plant.CalcSpatialMomentumInWorldAboutPoint(
            scratch, instances, c).rotational()[1]
        energy[k] = plant.CalcKineticEnergy(scratch) + plant.CalcPotentialEnergy(scratch)
        for j, body in enumerate(foot_bodies):
            if contact[k, 3 * j] > 0:
                point = contact[k, 3 * nr + 3 * j: 3 * nr + 3 * j + 3]
                X = plant.EvalBodyPoseInWorld(scratch, body)
                V = plant.EvalBodySpatialVelocityInWorld(scratch, body)
                v = V.translational() + np.cross(V.rotational(), point - X.translation())
                slip_speed[k, j] = math.hypot(v[0], v[1])
    dts = np.diff(times, prepend=times[0])
    slip = tuple(float(np.sum(slip_speed[:, j] * dts)) for j in range(len(feet)))
    joints = [a.joint() for a in full.leg_actuators]
    qi = [j.position_start() for j in joints]
    vi = [plant.num_positions() + j.velocity_start() for j in joints]
    step_work = np.sum(leg_torque[:-1] * np.diff(states[:, qi], axis=0), axis=1)
    hinge_request, hinge_torque = np.zeros(n), np.zeros(n)
    envelope, in_range = False, True
    q = states[:, full.hinge_joint.position_start()]
    qdot = states[:, plant.num_positions() + full.hinge_joint.velocity_start()]
    if mode != "none":
        hinge_request = logs["request"].data()[0].copy()
        hinge_torque = logs["applied"].data()[0].copy()
        envelope, in_range = appendage_limits(fs, hinge_request, q, qdot)
        step_work = step_work + hinge_torque[:-1] * np.diff(q)
    work = np.concatenate([[0.0], np.cumsum(step_work)])
    zeros = np.zeros(n)
    limits = tuple(float(a.effort_limit()) for a in full.leg_actuators)
    result = LandingResult(
        scenario=s, appendage=mode, robot_mass=float(plant.CalcTotalMass(scratch, instances)),
        standing_height=trunk_standing, flight_time=t_td, first_contact_time=first, time=times,
        x=x, z=z, theta=theta, thetadot=thetadot,
        q=q if mode != "none" else zeros, qdot=qdot if mode != "none" else zeros,
        leg_q=states[:, qi], leg_v=states[:, vi], com=com, momentum=momentum, energy=energy,
        actuator_work=work, contact=contact, leg_torque=leg_torque, leg_desired=leg_desired,
        hinge_request=hinge_request, hinge_torque=hinge_torque, foot_slip=slip,
        torque_limits=limits, motor_envelope_exceeded=envelope, hinge_in_range=in_range,
        wall_time=wall,
        hinge_inertia=(params.I1 + params.m1 * params.l ** 2 if mode != "none" else 0.0),
        feet=feet, joint_names=tuple(j.name() for j in joints), contact_columns=columns,
        roll=roll, roll_rate=roll_rate)
    return FullLanding(result=result, robot=full, mount_angle=full.mount_angle,
                       template_pitch=template_pitch, yaw=yaw, y=y, warnings=warnings,
                       q0=float(fs.q0))
