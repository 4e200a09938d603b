"""Closed-loop Diagrams of the spatial templates and keyword-only simulation entry points.

* :func:`simulate_cone` - the tail's direction traces a cone n times (phi(t) a rest-to-rest
  quintic from 0 to 2 pi n, or any given phi trajectory), tracked by computed torque
  (:class:`~drake_tail.drake.spatial_systems.ShapeTrackingController`); reports the body's net
  rotation at zero momentum (the geometric phase).
* :func:`simulate_reorientation` - ``wheels3``: a rest-to-rest quintic rotation about a fixed axis
  to a target attitude (:class:`~drake_tail.drake.spatial_systems.So3WheelController`);
  ``tail2``: the cone loops of a :class:`ConeLoop` plan (from
  :mod:`drake_tail.analysis.cone_planner`), tracked in closed loop.
* :func:`simulate_spatial_maneuver` - the planar body-angle maneuver (eq. 19) in 3D:
  :class:`~drake_tail.drake.spatial_systems.PitchYawController` on pitch and yaw.

Every result is a :class:`~drake_tail.drake.spatial_result.SpatialResult`: numpy logs (SI
units) and a ``summary()`` dict. The integrator is Drake's
error-controlled RK5 at accuracy 1e-10 unless a SimulatorConfig is given.

**The user's actuator** (``motor=``, one :class:`~drake_tail.model.actuator.Motor` for every
actuated joint): its gearbox and rotor go into the plant (``drake:gear_ratio``,
``drake:rotor_inertia``: reflected inertia N^2 J_m on each joint,
:mod:`drake_tail.drake.spatial_plant`), and a :class:`~drake_tail.drake.motor.MotorSystem` between
the controller and the plant clips each joint's request to the motor's four-quadrant envelope at
that joint's rate (:func:`drake_tail.model.actuator.clip_torque`). Every run logs the request
(the controller's output) and the applied torque (the plant's ``net_actuation``: after the
envelope and Drake's clamp at ``torque_limit``); the summary reports both peaks per actuator,
``saturated`` (a request beyond ``torque_limit``), ``motor_envelope_exceeded`` (a request beyond
the envelope by more than :data:`~drake_tail.drake.motor.CLIP_REPORT_RTOL` of the joint stall
torque) and ``clipped`` (either), and no run that was clipped reports ``feasible``.
"""

import dataclasses
import math
import time

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource

from drake_tail.drake.motor import (
    MotorSystem,
)
from drake_tail.drake.spatial_plant import make_spatial_plant
from drake_tail.drake.spatial_result import FEASIBLE_ATTITUDE_ERROR, SpatialResult
from drake_tail.drake.spatial_systems import (
    ConeDrive,
    PitchYawController,
    ShapeTrackingController,
    So3WheelController,
    SpatialMomentumMonitor,
)
from drake_tail.drake.step_budget import budget_error, budget_monitor
from drake_tail.model import bounds
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.actuator import Motor
from drake_tail.model.params import ParameterError
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.spatial_params import SpatialParams, paper_spatial_tail, paper_spatial_wheels
from drake_tail.model.trajectories import quintic

__all__ = [
    "GIMBAL_LIMIT",
    "ConeLoop",
    "default_spatial_simulator_config",
    "simulate_cone",
    "simulate_reorientation",
    "simulate_spatial_maneuver",
]


def default_spatial_simulator_config() -> SimulatorConfig:
    """Drake's error-controlled RK5 at accuracy 1e-10 (net rotations reproduce to ~1e-9 rad)."""
    return SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-10,
                           max_step_size=0.01, use_error_control=True)


@dataclasses.dataclass(frozen=True)
class ConeLoop:
    """``cycles`` loops of the tail direction around the cone u(phi) of
    :func:`~drake_tail.model.spatial_kinematics.cone_direction` (half-angle ``cone_angle``, axis
    tilted by ``tilt_pitch`` / ``tilt_yaw`` [rad] from straight back), phi from 0 to 2 pi cycles
    (negative cycles run the loop backwards)."""

    cone_angle: float
    cycles: float = 1.0
    tilt_pitch: float = 0.0
    tilt_yaw: float = 0.0

    def start_shape(self) -> tuple:
        """(psi, q) [rad] at phi = 0 (where the loop starts and ends)."""
        return sk.shape_from_direction(sk.cone_direction(
            self.cone_angle, 0.0, tilt_pitch=self.tilt_pitch, tilt_yaw=self.tilt_yaw))


# ----------------------------------------------------------------------------- helpers
def _check_positive(name, value, unit):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} = {value}: accepted range > 0 {unit}")
    return float(value)


def _check_inputs(params, *, angles=(), **values):
    """The plausibility bounds (:mod:`drake_tail.model.bounds`) of a spatial run's inputs: the
    design (``params``, a :class:`SpatialParams`), each ``values`` entry by its field (``None``
    skipped) and each ``angles`` ``(name, value)`` as a finite angle of at most 100 rad."""
    if not isinstance(params, SpatialParams):
        raise ParameterError(f"params: {params!r} is not a drake_tail.model.spatial_params."
                             "SpatialParams", field="params")
    params.validate()
    bounds.check_spatial(params, error=ParameterError)
    for name, value in values.items():
        if value is not None:
            bounds.check(name, value, error=ParameterError)
    for name, value in angles:
        bounds.check("q0", value, name=name, error=ParameterError)
    return params


def _check_torque_limit(torque_limit):
    if torque_limit is not None and not (math.isfinite(torque_limit) and torque_limit > 0):
        raise ParameterError(f"torque_limit = {torque_limit}: accepted range > 0 N m (or None)",
                             field="torque_limit")
    return torque_limit


def _check_hinge(hinge, params):
    if hinge is None:
        return None
    if not isinstance(hinge, HingeRange):
        raise ParameterError(f"hinge: {hinge!r} is not a "
                             "drake_tail.model.robot_hardware.HingeRange", field="hinge")
    if params.appendage != "tail2":
        raise ParameterError("hinge: the wheels turn freely (a hinge range is the tail's)",
                             field="hinge")
    if hinge.enforce:
        raise ParameterError("hinge.enforce: the spatial plant has no hinge stops; the range is "
                             "checked and reported, not enforced", field="hinge")
    return hinge


def _check_motor(motor):
    if motor is not None and not isinstance(motor, Motor):
        raise ParameterError(f"motor: {motor!r} is not a drake_tail.model.actuator.Motor",
                             field="motor")
    return None if motor is None else bounds.check_motor(motor.validate(), error=ParameterError)


def _run(builder, plant, model, controller_torque, *, t_final, set_state, simulator_config,
         meshcat, scene_graph, log_period, kind, params, target=None, info=None,
         camera=None, torque_limit=None):
    """Wire controller -> (MotorSystem, with ``model.motor``) -> plant, log the state, the request,
    the applied torque, the momentum (and the motor's state), simulate to ``t_final`` [s] and
    return the :class:`SpatialResult`."""
    monitor = builder.AddSystem(SpatialMomentumMonitor(model))
    builder.Connect(plant.get_state_output_port(), monitor.plant_state_input)
    torque = controller_torque
    motor_log = None
    if model.motor is not None:
        motor_system = builder.AddSystem(MotorSystem(
            model.motor, state_size=plant.num_multibody_states(),
            rate_indices=model.actuated_rate_state_indices()))
        motor_system.set_name("joint_motors")
        builder.Connect(controller_torque, motor_system.torque_request_input)
        builder.Connect(plant.get_state_output_port(), motor_system.plant_state_input)
        torque = motor_system.torque_output
        motor_log = LogVectorOutput(motor_system.motor_state_output, builder, log_period)
    builder.Connect(torque, plant.get_actuation_input_port())
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, log_period)
    request_log = LogVectorOutput(controller_torque, builder, log_period)
    torque_log = LogVectorOutput(plant.get_net_actuation_output_port(), builder, log_period)
    momentum_log = LogVectorOutput(monitor.momentum_output, builder, log_period)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or default_spatial_simulator_config(), simulator)
    root = simulator.get_mutable_context()
    set_state(plant.GetMyMutableContextFromRoot(root))
    if visualizer is not None:
        meshcat.Delete()
        if camera is not None:
            meshcat.SetCameraPose(camera_in_world=camera[0], target_in_world=camera[1])
        visualizer.StartRecording()
    budget = {}
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=t_final,
                                         log_period=log_period, record=budget))
    simulator.Initialize()
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(t_final)
    except RuntimeError:
        if budget.get("over"):
            raise budget_error(budget, t=simulator.get_context().get_time(), t_final=t_final,
                               motor=model.motor) from None
        raise
    wall = time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    states = state_log.FindLog(root).data().T
    nq = plant.num_positions()
    qi, vi = model.shape_position_indices(), model.shape_velocity_indices()
    momentum = momentum_log.FindLog(root).data().T
    return SpatialResult(
        kind=kind, params=params, time=state_log.FindLog(root).sample_times().copy(),
        quaternion=states[:, :4], shape=states[:, qi], shape_rate=states[:, nq + vi],
        torque=torque_log.FindLog(root).data().T, momentum=momentum[:, :3], com=momentum[:, 3:],
        target=target, info=info or {}, wall_time=wall,
        commanded_torque=request_log.FindLog(root).data().T, torque_limit=torque_limit,
        motor=model.motor,
        motor_state=None if motor_log is None else motor_log.FindLog(root).data().T.copy())


# the tail stays >= 2 deg away from the psi = +-90 deg singularity (the cone_angle bound)
GIMBAL_LIMIT = bounds.BOUNDS["cone_angle"].high
DEFAULT_CAMERA = ([-1.6, -2.2, 1.2], [0.0, 0.0, 0.0])  # perspective from behind-left-above


def _add_cone(builder, plant, model, loop: ConeLoop, *, phi_trajectory, kp, kv):
    source = builder.AddSystem(TrajectorySource(phi_trajectory, output_derivative_order=2))
    source.set_name("phi_plan")
    drive = builder.AddSystem(ConeDrive(loop.cone_angle, tilt_pitch=loop.tilt_pitch,
                                        tilt_yaw=loop.tilt_yaw))
    controller = builder.AddSystem(ShapeTrackingController(
        plant, model.shape_position_indices(), model.shape_velocity_indices(), kp=kp, kv=kv))
    builder.Connect(source.get_output_port(), drive.phi_input)
    builder.Connect(drive.desired_shape_output, controller.desired_shape_input)
    builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
    return controller


# ----------------------------------------------------------------------------- cone
def simulate_cone(*, params: "SpatialParams | None" = None, cone_angle: float = math.radians(30),
                  cycles: float = 1.0, period: float = 1.0, tilt_pitch: float = 0.0,
                  tilt_yaw: float = 0.0, phi_trajectory=None, settle_time: "float | None" = None,
                  torque_limit: "float | None" = None, simulator_config=None,
                  log_period: "float | None" = None, meshcat=None, target=None,
                  kind: str = "cone", motor: "Motor | None" = None,
                  hinge: "HingeRange | None" = None) -> SpatialResult:
    """Drive the tail around a cone ``cycles`` times starting at rest, zero momentum, body level.

    Args:
        params: a ``tail2`` design (default :func:`paper_spatial_tail`).
        cone_angle: half-angle a [rad], in (0, 88 deg]: the loop must stay >= 2 deg away from
            the gimbal singularity (tail along +-y, psi = +-90 deg).
        cycles: number of loops n (non-zero; n > 0 runs phi upwards: u starts low behind the
            body, (-cos a, 0, -sin a), and swings to the right, (-cos a, -sin a, 0) at
            phi = 90 deg; n < 0 runs the other way).
        period: time per loop [s]; phi(t) = quintic from 0 to 2 pi n in n * period (at rest at
            both ends, so the tail starts and stops smoothly).
        tilt_pitch, tilt_yaw: tilt of the cone's axis [rad] (:class:`ConeLoop`).
        phi_trajectory: any PiecewisePolynomial phi(t) [rad] instead of the quintic (starting at
            0 at rest); the net rotation depends on its path only.
        settle_time: simulated time after phi stops [s] (default 0.1 period).
        torque_limit: effort limit of both tail motors [N m] (None: unlimited).
        motor: the motor and gearbox of both tail joints (module docstring; None: ideal).
        hinge: the robot's hinge range for the tail's pitch joint, checked and reported
            (``hinge_range_exceeded``), not enforced (None: unlimited).
        target: optional R_WB to report ``final_attitude_error`` against.
        meshcat: record the run into this Meshcat.
        kind: the label of the result (``"cone"``; ``"reorientation"`` when a plan is tracked).

    Returns:
        :class:`SpatialResult` (``summary()["net_rotation_vector"]`` is the geometric phase).
    """
    params = _check_inputs(params or paper_spatial_tail(), period=period, settle_time=settle_time,
                           torque_limit=torque_limit, cone_angle=cone_angle,
                           angles=(("tilt_pitch", tilt_pitch), ("tilt_yaw", tilt_yaw)))
    torque_limit, motor = _check_torque_limit(torque_limit), _check_motor(motor)
    if params.appendage != "tail2":
        raise ParameterError("appendage: cone loops need appendage 'tail2'")
    hinge = _check_hinge(hinge, params)
    if not (math.isfinite(cone_angle) and 0 < cone_angle <= GIMBAL_LIMIT):
        raise ParameterError(f"cone_angle = {cone_angle}: accepted range 0 < a <= "
                             f"{GIMBAL_LIMIT:.4f} rad (88 deg)")
    if not (math.isfinite(cycles) and cycles != 0):
        raise ParameterError(f"cycles = {cycles}: accepted: a finite non-zero number of loops",
                             field="cycles")
    period = _check_positive("period", period, "s")
    total = bounds.BOUNDS["duration"]
    if not total.contains(abs(cycles) * period):
        raise ParameterError(f"cycles = {cycles:g}: {abs(cycles):g} loops of {period:g} s last "
                             f"{abs(cycles) * period:g} s; accepted total {total.accepted()}",
                             field="cycles")
    for name, value in (("tilt_pitch", tilt_pitch), ("tilt_yaw", tilt_yaw)):
        if not math.isfinite(value):
            raise ParameterError(f"{name} = {value}: must be finite [rad]")
    closest = min(math.acos(min(1.0, abs(sk.cone_direction(
        cone_angle, phi, tilt_pitch=tilt_pitch, tilt_yaw=tilt_yaw)[1])))
        for phi in np.linspace(0.0, 2 * math.pi, 721))
    if closest < math.pi / 2 - GIMBAL_LIMIT - 1e-9:  # 88 deg itself is accepted (rounding)
        raise ParameterError(
            f"tilt_yaw = {tilt_yaw:g}: with cone_angle = {cone_angle:g} the tail passes within "
            f"{math.degrees(closest):.2f} deg of the gimbal singularity (tail along +-y); "
            "accepted: cone_angle + |tilt_yaw| <= 88 deg")
    loop = ConeLoop(cone_angle=cone_angle, cycles=cycles, tilt_pitch=tilt_pitch,
                    tilt_yaw=tilt_yaw)
    if phi_trajectory is None:
        phi_trajectory = quintic(0.0, 2 * math.pi * cycles, abs(cycles) * period)
    t_move = phi_trajectory.end_time()
    settle_time = 0.1 * period if settle_time is None else settle_time
    builder = DiagramBuilder()
    plant, model, scene_graph = make_spatial_plant(params, torque_limit=torque_limit,
                                                   motor=motor, builder=builder)
    wn = 20.0 / period
    controller = _add_cone(builder, plant, model, loop, phi_trajectory=phi_trajectory,
                           kp=wn ** 2, kv=2 * wn)
    start = loop.start_shape()
    t_final = t_move + settle_time
    result = _run(builder, plant, model, controller.torque_output, t_final=t_final,
                  set_state=lambda ctx: model.set_state(ctx, shape=start),
                  simulator_config=simulator_config, meshcat=meshcat, scene_graph=scene_graph,
                  log_period=log_period if log_period is not None else t_final / 500,
                  kind=kind, params=params, target=target, camera=DEFAULT_CAMERA,
                  torque_limit=torque_limit,
                  info={"cone_angle": cone_angle, "cycles": cycles, "period": period,
                        "tilt_pitch": tilt_pitch, "tilt_yaw": tilt_yaw})
    result.hinge = hinge
    return result


# ----------------------------------------------------------------------------- reorientation
def _target_rotation(target) -> np.ndarray:
    if isinstance(target, RollPitchYaw):
        return RotationMatrix(target).matrix()
    if isinstance(target, RotationMatrix):
        return target.matrix()
    target = np.asarray(target, dtype=float)
    if target.shape == (3,):
        return RotationMatrix(RollPitchYaw(target)).matrix()
    if target.shape == (3, 3):
        return RotationMatrix(target).matrix()
    raise ParameterError("target: accepted: roll-pitch-yaw [rad] (3), a 3 x 3 rotation matrix, "
                         "RollPitchYaw or RotationMatrix")


def simulate_reorientation(*, params: "SpatialParams | None" = None, target=(0.0, 0.0, 0.0),
                           duration: float = 0.5, cone_plan: "ConeLoop | None" = None,
                           settle_time: "float | None" = None,
                           torque_limit: "float | None" = None, bandwidth: float = 10.0,
                           simulator_config=None, log_period: "float | None" = None,
                           meshcat=None, motor: "Motor | None" = None,
                           hinge: "HingeRange | None" = None) -> SpatialResult:
    """Rest-to-rest reorientation from level to ``target`` at zero momentum.

    Args:
        params: ``wheels3`` (default :func:`paper_spatial_wheels`) or ``tail2``.
        target: final R_WB: roll-pitch-yaw [rad] (Drake's RollPitchYaw, R = Rz Ry Rx), a 3 x 3
            matrix, RollPitchYaw or RotationMatrix.
        duration: maneuver time T [s] (wheels3: the quintic's time; tail2: the whole loop plan).
        cone_plan: tail2 only, the loops that reach ``target``
            (:func:`drake_tail.analysis.cone_planner.plan_cone_reorientation`).
        settle_time: simulated time after the plan [s] (default T / 4).
        torque_limit: effort limit of every actuator [N m] (Drake clamps to it).
        bandwidth: wn T of the feedback (wheels3: kR = wn^2, kw = 2 wn).
        motor: the motor and gearbox of every actuated joint (module docstring; None: ideal).
            The wheel controller's model gets its reflected inertia.
        hinge: tail2 only: the robot's hinge range for the tail's pitch joint, checked and
            reported, not enforced (None: unlimited).

    Returns:
        :class:`SpatialResult`; summary has ``final_attitude_error`` [rad], ``peak_torques``,
        ``feasible`` (and for tail2 ``final_tail_direction_error``): the target reached within
        :data:`FEASIBLE_ATTITUDE_ERROR` (the tail back at its start direction within it) and no
        request clipped (``clipped``: beyond ``torque_limit`` or the motor's envelope) and the
        hinge in its range, so the run is the plan as asked, not a clipped one that happened to
        end close.
    """
    params = _check_inputs(params or paper_spatial_wheels(), duration=duration,
                           settle_time=settle_time, torque_limit=torque_limit)
    torque_limit, motor = _check_torque_limit(torque_limit), _check_motor(motor)
    hinge = _check_hinge(hinge, params)
    duration = _check_positive("duration", duration, "s")
    R_target = _target_rotation(target)
    settle_time = duration / 4 if settle_time is None else settle_time
    if params.appendage == "tail2":
        if cone_plan is None:
            raise ParameterError("cone_plan: a tail2 reorientation needs a ConeLoop plan "
                                 "(drake_tail.analysis.cone_planner.plan_cone_reorientation)")
        result = simulate_cone(params=params, cone_angle=cone_plan.cone_angle,
                               cycles=cone_plan.cycles, period=duration / abs(cone_plan.cycles),
                               tilt_pitch=cone_plan.tilt_pitch, tilt_yaw=cone_plan.tilt_yaw,
                               settle_time=settle_time, torque_limit=torque_limit,
                               simulator_config=simulator_config, log_period=log_period,
                               meshcat=meshcat, target=R_target, kind="reorientation",
                               motor=motor, hinge=hinge)
    else:
        angle_axis = RotationMatrix(R_target).ToAngleAxis()
        angle, axis = angle_axis.angle(), np.asarray(angle_axis.axis())
        builder = DiagramBuilder()
        plant, model, scene_graph = make_spatial_plant(params, torque_limit=torque_limit,
                                                       motor=motor, builder=builder)
        source = builder.AddSystem(TrajectorySource(quintic(0.0, angle, duration),
                                                    output_derivative_order=2))
        source.set_name("rotation_angle_plan")
        wn = bandwidth / duration
        controller = builder.AddSystem(So3WheelController(
            state_size=plant.num_multibody_states(),
            wheel_velocity_indices=model.shape_velocity_indices(),
            num_positions=plant.num_positions(), locked_inertia=sk.wheels_locked_inertia(params),
            Iw=params.Iw, axis=axis, kR=wn ** 2, kw=2 * wn,
            reflected_inertia=model.reflected_inertia))
        builder.Connect(source.get_output_port(), controller.plan_input)
        builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
        t_final = duration + settle_time
        result = _run(builder, plant, model, controller.torque_output, t_final=t_final,
                      set_state=lambda ctx: model.set_state(ctx),
                      simulator_config=simulator_config, meshcat=meshcat,
                      scene_graph=scene_graph,
                      log_period=log_period if log_period is not None else t_final / 500,
                      kind="reorientation", params=params, target=R_target,
                      camera=DEFAULT_CAMERA, torque_limit=torque_limit,
                      info={"rotation_angle": angle, "rotation_axis": axis.tolist(),
                            "duration": duration})
    summary = result.summary()
    feasible = (summary["final_attitude_error"] < FEASIBLE_ATTITUDE_ERROR
                and not (result.clipped or result.hinge_range_exceeded))
    if params.appendage == "tail2":
        feasible = feasible and summary["final_tail_direction_error"] < FEASIBLE_ATTITUDE_ERROR
    result.info["feasible"] = bool(feasible)
    return result


# ----------------------------------------------------------------------------- pitch maneuver
def simulate_spatial_maneuver(*, params: "SpatialParams | None" = None,
                              pitch: float = math.radians(10.0), yaw: float = 0.0,
                              duration: float = 0.2, q0: float = math.radians(90.0),
                              settle_time: "float | None" = None, bandwidth: float = 10.0,
                              torque_limit: "float | None" = None, simulator_config=None,
                              log_period: "float | None" = None, meshcat=None,
                              motor: "Motor | None" = None,
                              hinge: "HingeRange | None" = None) -> SpatialResult:
    """The planar body-angle maneuver in 3D: a rest-to-rest quintic in body pitch (and yaw) in
    ``duration`` [s] from level, tail at rest at (psi, q) = (0, q0), by the
    :class:`~drake_tail.drake.spatial_systems.PitchYawController` (eq. 19 generalized; gains
    kp = wn^2, kv = 2 wn, wn = bandwidth / T as in the planar package).

    Args:
        torque_limit: effort limit of both tail joints [N m] (None: unlimited).
        motor: the motor and gearbox of both tail joints (module docstring; None: ideal). The
            controller evaluates the plant's mass matrix, which carries the reflected inertia.
        hinge: the robot's hinge range for the tail's pitch joint, checked and reported
            (``hinge_range_exceeded``), not enforced (None: unlimited).

    Returns:
        :class:`SpatialResult` with ``peak_torque``, ``peak_hinge_rate`` (tail_pitch),
        ``final_attitude_error`` and ``feasible`` (within :data:`FEASIBLE_ATTITUDE_ERROR` of the
        target, not ``clipped``, the hinge in its range) in its summary.
    """
    params = _check_inputs(params or paper_spatial_tail(), duration=duration,
                           settle_time=settle_time, torque_limit=torque_limit,
                           angles=(("pitch", pitch), ("yaw", yaw), ("q0", q0)))
    torque_limit, motor = _check_torque_limit(torque_limit), _check_motor(motor)
    if params.appendage != "tail2":
        raise ParameterError("appendage: the pitch/yaw maneuver needs appendage 'tail2'")
    hinge = _check_hinge(hinge, params)
    duration = _check_positive("duration", duration, "s")
    for name, value in (("pitch", pitch), ("yaw", yaw), ("q0", q0)):
        if not math.isfinite(value):
            raise ParameterError(f"{name} = {value}: must be finite [rad]")
    settle_time = duration / 4 if settle_time is None else settle_time
    builder = DiagramBuilder()
    plant, model, scene_graph = make_spatial_plant(params, torque_limit=torque_limit,
                                                   motor=motor, builder=builder)
    wn = bandwidth / duration
    controller = builder.AddSystem(PitchYawController(plant, kp=wn ** 2, kv=2 * wn))
    for value, port, name in ((pitch, controller.pitch_plan_input, "pitch_plan"),
                              (yaw, controller.yaw_plan_input, "yaw_plan")):
        source = builder.AddSystem(TrajectorySource(quintic(0.0, value, duration),
                                                    output_derivative_order=2))
        source.set_name(name)
        builder.Connect(source.get_output_port(), port)
    builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
    R_target = sk.rot_z(yaw) @ sk.rot_y(-pitch)
    t_final = duration + settle_time
    result = _run(builder, plant, model, controller.torque_output, t_final=t_final,
                  set_state=lambda ctx: model.set_state(ctx, shape=(0.0, q0)),
                  simulator_config=simulator_config, meshcat=meshcat, scene_graph=scene_graph,
                  log_period=log_period if log_period is not None else min(1e-3, t_final / 200),
                  kind="maneuver", params=params, target=R_target, camera=DEFAULT_CAMERA,
                  torque_limit=torque_limit,
                  info={"pitch": pitch, "yaw": yaw, "duration": duration, "q0": q0})
    error = result.summary()["final_attitude_error"]
    result.hinge = hinge
    result.info["feasible"] = bool(error < FEASIBLE_ATTITUDE_ERROR
                                   and not (result.clipped or result.hinge_range_exceeded))
    return result
