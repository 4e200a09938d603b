"""A flight of the full multibody robot (the user's model with the appendage attached,
:mod:`~drake_tail.drake.robot_model.full_plant`) beside the template's prediction.

The scenario is the template flight's (:class:`~drake_tail.drake.flight_scenario.FlightScenario`
of the robot file: its design, motor, hinge range, lift-off state and plan), and so is the loop:
the same quintic plan, the same body-angle controller (eq. 19) with the template's reduced model
(the robot file's ``m0``, ``I0``, ``r`` and appendage), the same measurement chain, estimator
(:func:`~drake_tail.drake.estimator.add_estimator`: the low-pass filter or the Kalman filter on
the template's linearization, as a real robot's filter keeps its reduced model) and motor. The
controller reads the full robot through
:class:`~drake_tail.drake.robot_model.template_view.TemplateView`; its torque drives the hinge
actuator. The legs are held at the flight pose (PD),
welded, or free (``legs``).

Lift-off: the legs at the flight pose at rest, the hinge at ``q0`` at rest, the template's pitch
``theta0`` (the base pitched ``theta0 - mount_angle``), no roll or yaw, the whole robot turning
at the lift-off body rate about the world's -y, its system CoM at ``(0, 0, com_height)`` moving
at ``(vx, 0, vz)``. The flight ends at the parabola's touchdown time.

:func:`simulate_full_flight` returns the full robot's
:class:`~drake_tail.drake.flight.FlightResult` (the template's coordinates of the full robot;
``momentum`` is the nose-up component of Drake's angular momentum about the system CoM, every
body of both model instances) with what only the full robot has, and the template's own flight.
"""

import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource

from drake_tail.drake.controllers import BodyAngleController, gains_for_duration
from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.estimator import add_estimator
from drake_tail.drake.flight import (
    DIVERGED_RATE,
    FlightResult,
    flight_measurement,
    simulate_flight,
)
from drake_tail.drake.flight_scenario import (
    CONTROLLER_TORQUE_CLAMP,
    DEFAULT_RATE_TOLERANCE,
    FlightScenario,
)
from drake_tail.drake.maneuver import plan_maneuver
from drake_tail.drake.motor import MotorSystem
from drake_tail.drake.robot_model.full_plant import (
    FULL_PLANT_TIME_STEP,
    LEG_KD,
    LEG_KP,
    FullRobot,
    build_full_plant,
)
from drake_tail.drake.robot_model.parse import RobotModelError
from drake_tail.drake.robot_model.template_view import TemplateView, template_state
from drake_tail.drake.sensing import add_measurement_chain, add_torque_hold, initialize_measurement
from drake_tail.drake.step_budget import (
    budget_error,
    check_discrete_steps,
    error_line,
    guard_simulation,
)
from drake_tail.model.flight_phase import DEFAULT_TOLERANCE, FlightError, flight_time
from drake_tail.model.model_source import ModelSource
from drake_tail.model.robot import Robot

__all__ = ["FULL_UNITS", "FullFlight", "set_liftoff_state", "simulate_full_flight"]

#: Units of the ``full_robot`` and ``template_error`` blocks of :meth:`FullFlight.summary`.
FULL_UNITS = {
    "touchdown_roll": "rad", "touchdown_yaw": "rad", "touchdown_base_pitch": "rad",
    "momentum_drift_3d": "kg m^2/s", "initial_momentum_3d": "kg m^2/s",
    "peak_leg_torque": "N m", "leg_deviation": "rad", "mount_angle": "rad", "time_step": "s",
    "leg_kp": "N m/rad", "leg_kd": "N m s/rad", "touchdown_pitch": "rad",
    "touchdown_body_rate": "rad/s", "peak_torque": "N m", "touchdown_hinge_angle": "rad",
    "momentum_drift": "kg m^2/s", "touchdown_pitch_error": "rad",
}

_COMPARED = ("touchdown_pitch", "touchdown_pitch_error", "touchdown_body_rate",
             "touchdown_hinge_angle", "peak_torque", "momentum_drift", "success")


@dataclass
class FullFlight:
    """The full robot's flight and the template's, with what only the full robot has."""

    full: FlightResult
    template: FlightResult
    robot: FullRobot
    momentum_3d: np.ndarray  # (N, 3) angular momentum about the system CoM, world frame
    touchdown_rpy: np.ndarray  # the template frame's roll, pitch, yaw at touchdown [rad]
    leg_torque: "np.ndarray | None"  # (N, n) the leg actuators' applied torque [N m]
    leg_deviation: float  # max |leg joint - pose| over the flight [rad]
    kp: float
    kd: float

    def summary(self, tolerance: float = DEFAULT_TOLERANCE,
                rate_tolerance: float = DEFAULT_RATE_TOLERANCE) -> dict:
        """The full robot's :meth:`FlightResult.summary` (its checks decide ``success``) with
        ``plant``, ``legs``, ``template`` (the template's prediction), ``template_error`` (full
        minus template), ``full_robot`` (roll, yaw, 3D momentum drift, leg torques and limits)
        and ``warnings``."""
        full = self.full.summary(tolerance, rate_tolerance)
        template = self.template.summary(tolerance, rate_tolerance)
        robot = self.robot
        limits = [a.effort_limit() for a in robot.leg_actuators]
        peak = None if self.leg_torque is None or not self.leg_torque.size else \
            np.max(np.abs(self.leg_torque), axis=0)
        hit = [] if peak is None else [
            a.joint().name() for a, p, lim in zip(robot.leg_actuators, peak, limits)
            if math.isfinite(lim) and p >= lim * (1 - 1e-9)]
        drift3 = float(np.max(np.linalg.norm(self.momentum_3d - self.momentum_3d[0], axis=1)))
        roll, _, yaw = (float(v) for v in self.touchdown_rpy)
        warnings = list(robot.warnings)
        if hit:
            warnings.append(f"legs: the PD torque reached the effort limit at {', '.join(hit)}")
        if abs(roll) > 1e-3 or abs(yaw) > 1e-3:
            warnings.append(f"the full robot rolled {roll:.3g} rad and yawed {yaw:.3g} rad "
                            "by touchdown (the planar template has neither)")
        full.update(
            plant="full", legs=robot.legs,
            template={k: template[k] for k in _COMPARED},
            template_error={k: full[k] - template[k] for k in _COMPARED if k != "success"},
            full_robot={
                "touchdown_roll": roll, "touchdown_yaw": yaw,
                "touchdown_base_pitch": full["touchdown_pitch"] - robot.mount_angle,
                "mount_angle": robot.mount_angle,
                "initial_momentum_3d": [float(v) for v in self.momentum_3d[0]],
                "momentum_drift_3d": drift3,
                "peak_leg_torque": None if peak is None else float(np.max(peak)),
                "leg_effort_limit_hit": hit, "leg_deviation": self.leg_deviation,
                "leg_kp": self.kp if robot.legs == "pd" else None,
                "leg_kd": self.kd if robot.legs == "pd" else None,
                "time_step": float(robot.plant.time_step()),
                "pd": ("Drake's implicit PD (JointActuator.set_controller_gains) on a discrete "
                       "SAP plant" if robot.legs == "pd" else None)},
            warnings=warnings)
        full["units"] = {**full["units"], **FULL_UNITS}
        return full


def set_liftoff_state(robot: FullRobot, context, *, theta0: float, q0: float, body_rate: float,
                      com_height: float, com_velocity=(0.0, 0.0, 0.0), joint_rates=None) -> None:
    """Write the lift-off state of the module docstring into the plant ``context``
    (``joint_rates``: leg joint name -> rate [rad/s], default 0)."""
    plant = robot.plant
    q = plant.GetPositions(context)
    v = np.zeros(plant.num_velocities())
    for name, value in robot.pose.items():
        if plant.HasJointNamed(name, robot.model):
            joint = plant.GetJointByName(name, robot.model)
            q[joint.position_start()] = value
            v[joint.velocity_start()] = (joint_rates or {}).get(name, 0.0)
    q[robot.hinge_joint.position_start()] = q0
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    R_WT = RotationMatrix.MakeYRotation(-theta0)
    R_RT = RotationMatrix(robot.R_RL @ robot.R_LT)
    X_WR = RigidTransform(R_WT @ R_RT.inverse(), [0.0, 0.0, 0.0])
    plant.SetFreeBodyPose(context, robot.root, X_WR)
    instances = [robot.model, robot.appendage_model]
    com = plant.CalcCenterOfMassPositionInWorld(context, instances)
    plant.SetFreeBodyPose(context, robot.root, RigidTransform(
        X_WR.rotation(), np.array([0.0, 0.0, com_height]) - com))
    omega = np.array([0.0, -body_rate, 0.0])
    plant.SetFreeBodySpatialVelocity(context, robot.root, SpatialVelocity(omega, np.zeros(3)))
    v_com = plant.CalcCenterOfMassTranslationalVelocityInWorld(context, instances)
    plant.SetFreeBodySpatialVelocity(
        context, robot.root, SpatialVelocity(omega, np.asarray(com_velocity) - v_com))


def simulate_full_flight(robot: Robot, source: ModelSource, *, legs: str = "pd",
                         kp: float = LEG_KP, kd: float = LEG_KD,
                         time_step: "float | None" = None, meshcat=None,
                         simulator_config=None, template: "FlightResult | None" = None,
                         **fields) -> FullFlight:
    """Fly the full robot and the template on the same scenario.

    Args:
        robot: the robot file's record; it must have a ``model:`` section.
        source: its model, prepared (:func:`drake_tail.io.model_import.prepare_model`).
        legs: ``"pd"`` (held at the flight pose), ``"weld"`` or ``"free"``.
        kp, kd: the leg PD gains [N m/rad], [N m s/rad].
        time_step: the plant's step [s] (default: 0.1 ms with PD legs, else continuous).
        meshcat: a Meshcat to record the full robot's flight on.
        simulator_config: Drake SimulatorConfig (default RK5 at accuracy 1e-10).
        template: the template's flight of the same scenario, when already flown (else it is
            flown here); its scenario must equal this one.
        **fields: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields.

    Raises:
        RobotModelError: the robot has no model, or the model cannot carry the appendage.
        FlightError: bad flight inputs.
    """
    if robot.model is None:
        raise RobotModelError("plant: --plant full needs a robot file with a model: section "
                              "(drake-tail import-robot MODEL ... --out robot.yaml)",
                              field="plant")
    if robot.spatial is not None and robot.spatial.appendage == "wheels3":
        raise RobotModelError("spatial.appendage: wheels3: the full robot's planar flight "
                              "carries one planar tail or wheel at the hinge, not the three "
                              "wheels (fly them with drake-tail spatial reorient --plant full, "
                              "or import the model with --appendage wheel for flight --plant "
                              "full); the template flight (--plant template) flies the wheels' "
                              "planar projection", field="spatial.appendage")
    s = FlightScenario.from_robot(robot, **fields).resolved()
    if s.touchdown_detection != "exact":
        raise FlightError("touchdown_detection: the full robot lands at the parabola's time "
                          "('exact')", field="touchdown_detection")
    if legs == "pd" or time_step:  # a discrete plant: its steps counted before any work
        check_discrete_steps(flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height),
                             time_step or FULL_PLANT_TIME_STEP, field="time_of_flight",
                             what="the full robot's flight")
    if template is None:
        template = simulate_flight(s)
    elif template.scenario != s:
        raise RobotModelError("template: its flight has another scenario than this one",
                              field="template")
    spec = robot.model
    builder = DiagramBuilder()
    full = build_full_plant(source, s.params, mount=spec.mount, base=spec.base,
                            forward=spec.forward, pose=spec.flight_pose, legs=legs,
                            torque_limit=s.torque_limit, motor=s.motor,
                            hinge=s.hinge if s.hinge_enforce else None, kp=kp, kd=kd,
                            time_step=time_step, builder=builder)
    plant = full.plant
    n = plant.num_multibody_states()
    indices = full.template_indices()
    R_RT = full.R_RL @ full.R_LT
    view = builder.AddSystem(TemplateView(n, indices, R_RT))
    builder.Connect(plant.get_state_output_port(), view.plant_state_input)

    # the template flight's plan and loop (as simulate_flight builds them)
    t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
    gains = s.gains or gains_for_duration(s.maneuver_time)
    plan = plan_maneuver(s.params, controller="body-angle", dtheta=s.touchdown_pitch - s.theta0,
                         duration=s.maneuver_time, q0=s.q0, theta0=s.theta0,
                         body_rate=s.body_rate, gains=gains, model_params=s.controller_params,
                         hold=max(t_td - s.maneuver_time, 0.0))
    log_period = s.log_period or t_td / 2000.0
    controller = builder.AddSystem(BodyAngleController(
        s.controller_params, gains=gains, state_size=8, state_indices=tuple(range(8)),
        singular_torque=CONTROLLER_TORQUE_CLAMP))
    measurement = flight_measurement(s)
    measured, chain = add_measurement_chain(builder, view.template_state_output, measurement,
                                            state_indices=tuple(range(8)), state_size=8)
    measured, chain.estimator = add_estimator(
        builder, measured, controller.torque_output, measurement.estimator,
        control_period=measurement.control_period, noise_std=measurement.noise_std,
        state_indices=tuple(range(8)), state_size=8)
    builder.Connect(measured, controller.plant_state_input)
    plan_source = builder.AddSystem(TrajectorySource(plan.trajectory, output_derivative_order=2))
    builder.Connect(plan_source.get_output_port(), controller.desired_input)
    torque = requested = add_torque_hold(builder, controller.torque_output, measurement, chain)
    motor_logger = None
    if s.motor is not None:
        motor_system = builder.AddSystem(MotorSystem(s.motor, state_size=n,
                                                     rate_indices=[indices["qdot"]]))
        builder.Connect(torque, motor_system.torque_request_input)
        builder.Connect(plant.get_state_output_port(), motor_system.plant_state_input)
        torque = motor_system.torque_output
        motor_logger = LogVectorOutput(motor_system.motor_state_output, builder, log_period)
    builder.Connect(torque, plant.get_actuation_input_port(full.appendage_model))
    nu = plant.num_actuated_dofs(full.model)
    leg_logger = None
    if nu:
        zeros = builder.AddSystem(ConstantVectorSource(np.zeros(nu)))
        builder.Connect(zeros.get_output_port(), plant.get_actuation_input_port(full.model))
        leg_logger = LogVectorOutput(plant.get_net_actuation_output_port(full.model), builder,
                                     log_period)
    if legs == "pd":
        desired = np.concatenate([[full.pose[a.joint().name()] for a in full.leg_actuators],
                                  np.zeros(len(full.leg_actuators))])
        source_pd = builder.AddSystem(ConstantVectorSource(desired))
        builder.Connect(source_pd.get_output_port(),
                        plant.get_desired_state_input_port(full.model))
    state_logger = LogVectorOutput(plant.get_state_output_port(), builder, log_period)
    requested_logger = LogVectorOutput(requested, builder, log_period)
    applied_logger = LogVectorOutput(plant.get_net_actuation_output_port(full.appendage_model),
                                     builder, log_period)
    desired_logger = LogVectorOutput(plan_source.get_output_port(), builder, log_period)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, full.scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("drake_tail_full_flight")

    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    root = simulator.get_mutable_context()
    context = plant.GetMyMutableContextFromRoot(root)
    rate = s.body_rate * (1.0 + s.liftoff_rate_error) + s.liftoff_rate_offset
    set_liftoff_state(full, context, theta0=s.theta0, q0=s.q0, body_rate=rate,
                      com_height=s.com_height, com_velocity=(s.vx, 0.0, s.vz))
    initialize_measurement(chain, root, seed=s.seed,
                           state=view.template_state_output.Eval(
                               view.GetMyContextFromRoot(root)),
                           torque_port=controller.torque_output, torque_system=controller)
    instances = [full.model, full.appendage_model]
    if visualizer is not None:
        visualizer.StartRecording()
    diverged = {}

    def monitor(root_context):  # a runaway loop stops (as the template's flight does)
        x = template_state(plant.GetPositionsAndVelocities(
            plant.GetMyContextFromRoot(root_context)), indices, R_RT)
        for name, rate in (("thetadot", x[6]), ("qdot", x[7])):
            if not abs(rate) <= DIVERGED_RATE:
                diverged.update(name=name, rate=abs(float(rate)))
                return EventStatus.Failed(diagram, "diverged")
        return EventStatus.Succeeded()

    budget = {}
    wall_guard = guard_simulation(simulator, diagram, t_final=t_td,
                                  time_step=float(plant.time_step()), field="time_of_flight",
                                  what="the full robot's flight", record=budget,
                                  log_period=log_period, inner=monitor)
    simulator.Initialize()
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(t_td)
    except RuntimeError as err:
        t = simulator.get_context().get_time()
        if budget.get("over"):
            raise budget_error(budget, t=t, t_final=t_td, wall_time=wall_guard,
                               blame=("time_of_flight", "the full robot's flight")) from None
        if diverged:
            raise FlightError(f"the full robot's closed loop diverged: |{diverged['name']}| = "
                              f"{diverged['rate']:.6g} rad/s > {DIVERGED_RATE:g} rad/s at "
                              f"t = {t:.6g} s") from None
        first = error_line(err)
        raise FlightError(f"the full robot's flight could not be integrated at t = {t:.6g} s: "
                          f"{first}") from None
    wall = time.perf_counter() - start
    diagram.ForcedPublish(root)
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()

    def log(logger):
        return logger.FindLog(root)
    times = log(state_logger).sample_times().copy()
    states = log(state_logger).data().T.copy()
    keep = np.concatenate([np.diff(times) > 0, [True]])
    times, states = times[keep], states[keep]
    coords = np.array([template_state(x, indices, R_RT) for x in states])
    scratch = plant.CreateDefaultContext()
    com, com_v, h3 = (np.empty((len(states), 3)) for _ in range(3))
    for k, x in enumerate(states):
        plant.SetPositionsAndVelocities(scratch, x)
        com[k] = plant.CalcCenterOfMassPositionInWorld(scratch, instances)
        com_v[k] = plant.CalcCenterOfMassTranslationalVelocityInWorld(scratch, instances)
        h3[k] = plant.CalcSpatialMomentumInWorldAboutPoint(scratch, instances,
                                                            com[k]).rotational()
    td = template_state(plant.GetPositionsAndVelocities(context), indices, R_RT)
    com_td = plant.CalcCenterOfMassPositionInWorld(context, instances)
    vcom_td = plant.CalcCenterOfMassTranslationalVelocityInWorld(context, instances)
    rpy = RollPitchYaw(RotationMatrix(plant.EvalBodyPoseInWorld(context, full.base)
                                      .rotation().matrix() @ full.R_LT))
    leg_q = [plant.GetJointByName(name, full.model) for name in full.pose
             if plant.HasJointNamed(name, full.model)]
    deviation = 0.0
    for joint in leg_q:
        deviation = max(deviation, float(np.max(np.abs(
            states[:, joint.position_start()] - full.pose[joint.name()]))))
    motor_state = None if motor_logger is None else log(motor_logger).data().T[keep]
    result = FlightResult(
        scenario=s, flight_time=t_td, touchdown_time=float(root.get_time()),
        h0=float(-h3[0, 1]), time=times, theta=coords[:, 2], q=coords[:, 3],
        thetadot=coords[:, 6], qdot=coords[:, 7], com=com[:, [0, 2]],
        com_velocity=com_v[:, [0, 2]], momentum=-h3[:, 1],
        theta_desired=log(desired_logger).data()[0][keep],
        commanded_torque=log(requested_logger).data()[0][keep],
        applied_torque=log(applied_logger).data()[0][keep],
        touchdown_state={"theta": float(td[2]), "q": float(td[3]), "thetadot": float(td[6]),
                         "qdot": float(td[7]), "com_x": float(com_td[0]),
                         "com_z": float(com_td[2]), "com_xdot": float(vcom_td[0]),
                         "com_zdot": float(vcom_td[2])},
        liftoff_com=com[0, [0, 2]], liftoff_com_velocity=com_v[0, [0, 2]], wall_time=wall,
        motor_state=motor_state)
    leg_torque = None if leg_logger is None else log(leg_logger).data().T[keep]
    return FullFlight(full=result, template=template, robot=full, momentum_3d=h3,
                      touchdown_rpy=np.array([rpy.roll_angle(), 0.0, rpy.yaw_angle()]),
                      leg_torque=leg_torque, leg_deviation=deviation, kp=kp, kd=kd)

