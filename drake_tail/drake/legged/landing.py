"""One landing: the flight phase and the first stance of the planar quadruped on Drake's discrete
plant with SAP contact (``simulate_landing(*, ...)`` -> :class:`LandingResult`).

**The run.** The robot (:mod:`drake_tail.drake.legged.plant`) leaves the ground like a flight
phase (:class:`~drake_tail.drake.flight_scenario.FlightScenario`: lift-off body rate, its error,
pitch error, hinge angle ``q0``, flight time or ``vz``, noise, delay, motor, hinge range): its
CoM starts at the height it has standing on its feet in the landing pose (body level, hinge at
``q0``), so the parabola brings it back there at the flight time. The legs start in the flight
pose and move to the landing pose (a cubic ``PiecewisePolynomial`` with zero end rates, in
``leg_transition``) under the plant's implicit PD (``PdControllerGains``). The appendage's
body-angle controller of the flight phase (eq. 19,
:class:`~drake_tail.drake.controllers.BodyAngleController`, with the measurement chain and the
motor of :func:`~drake_tail.drake.diagrams.add_controlled_template`) tracks the same quintic as
:func:`~drake_tail.drake.flight.simulate_flight`: from the lift-off pitch and rate to the
touchdown pitch at rest at the flight time. Its model of the body is the body with its legs in
the landing pose as one rigid body (mass and pitch inertia about the body's CoM from Drake's
``CalcSpatialInertia``; the legs' CoM offset below the body is a model error the feedback
absorbs).

**Contact and stance.** From the first robot-ground contact on (Drake's ``ContactResults``,
latched by :class:`~drake_tail.drake.legged.systems.LandingSupervisor`), the hinge follows the
stance policy ``hold`` (the hinge held at its first-contact angle by a PD through the motor), the
legs keep their policy (``body`` or ``world``), and the run continues for ``settle_time``, when
the verdict (:meth:`LandingResult.failure_causes`) is taken.

Up to the first contact nothing but gravity and the robot's own joints acts on it: the run
equals the same robot's flight without a ground (``ground=False``) to the bit, and the angular
momentum about the CoM stays at its lift-off value to the discrete step's error: Drake's
discrete step is first order and drifts with a fast-swinging tail (whose inertia changes with
the hinge angle; a wheel's does not) by up to
:attr:`~drake_tail.drake.legged.result.LandingResult.momentum_drift_bound` (``(I1 + m1 l^2)
max|qdot|^2 dt``; 1.4 % of the paper's tail's peak momentum at 51 rad/s and 1 ms), which ``land``
reports and warns about beyond :data:`MOMENTUM_DRIFT_WARNING` of the flight's momentum scale.
"""

import dataclasses
import time

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.multibody.meshcat import ContactVisualizer
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.diagrams import add_controlled_template
from drake_tail.drake.flight import flight_measurement
from drake_tail.drake.flight_scenario import CONTROLLER_TORQUE_CLAMP, FlightScenario
from drake_tail.drake.legged.plant import LeggedModel, make_legged_plant
from drake_tail.drake.legged.result import LandingResult
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.legged.systems import HOLD_FREQUENCY, LandingSupervisor, LegTargets
from drake_tail.drake.maneuver import plan_maneuver
from drake_tail.drake.motor import CLIP_REPORT_RTOL
from drake_tail.drake.sensing import initialize_measurement
from drake_tail.drake.step_budget import (
    budget_error,
    budget_monitor,
    check_discrete_steps,
    discrete_wall_time,
)
from drake_tail.model.actuator import exceeds_envelope
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import flight_time
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import HINGE_RANGE_TOL, Robot

__all__ = ["LandingError", "MOMENTUM_DRIFT_WARNING", "controller_model", "simulate_landing"]

#: The flight's momentum drift (a fraction of its momentum scale) beyond which ``land`` warns.
MOMENTUM_DRIFT_WARNING = 0.02

#: Longest wait for a first contact, beyond twice the flight time [s].
_CONTACT_WAIT = 0.25
#: Advance step while waiting for the first contact [s].
_CHUNK = 0.005


class LandingError(DrakeTailError):
    """A landing cannot be set up or integrated as asked."""


def controller_model(model: LeggedModel, context, params: TemplateParams) -> TemplateParams:
    """The appendage controller's model: ``params`` with the body replaced by the body and its
    legs in the landing pose as one rigid body (Drake's ``CalcSpatialInertia`` about the body's
    CoM; ``context`` is a scratch plant context, changed here)."""
    model.set_legs(context, model.legs.landing_pose)
    mass, inertia = model.standing_inertia(context)
    return params.replace(m0=mass, I0=inertia)


def _leg_trajectory(legs, transition: float) -> PiecewisePolynomial:
    flight, landing = np.array(legs.flight_pose), np.array(legs.landing_pose)
    samples = np.column_stack([flight, landing, landing])
    return PiecewisePolynomial.CubicHermite([0.0, transition, transition + 1e3], samples,
                                            np.zeros((4, 3)))


def _standing_com_height(model: LeggedModel, context, q0: float) -> float:
    """The CoM height [m] of the robot standing level on its feet in the landing pose."""
    model.set_legs(context, model.legs.landing_pose)
    model.base_joint.set_translation(context, [0.0, model.legs.standing_height()])
    model.base_joint.set_rotation(context, 0.0)
    if model.template is not None:
        model.template.hinge_joint.set_angle(context, q0)
    return float(model.com_position(context)[1])


def simulate_landing(*, robot: Robot, appendage: "str | None" = None,
                     scenario: "LandingScenario | None" = None, ground: bool = True,
                     controller_params: "TemplateParams | None" = None, meshcat=None,
                     **flight) -> LandingResult:
    """Fly and land ``robot`` (see the module docstring).

    Args:
        robot: the robot (design, motor, hinge range, legs: :meth:`Robot.legs_model`).
        appendage: ``"tail"``/``"wheel"`` (the robot's) or ``"none"`` (its mass a lump on the
            hinge); default the robot's appendage.
        scenario: the landing's settings (default :class:`LandingScenario`).
        ground: ``False`` flies the same robot with no ground (the flight phase alone).
        controller_params: the appendage controller's model (default :func:`controller_model`),
            or a callable mapping that default to the model (e.g. a perturbed one).
        meshcat: a Meshcat instance: records the landing (and Drake's contact forces).
        **flight: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields (lift-off
            state, flight time, control loop, noise, seed, rate errors).

    Returns:
        :class:`~drake_tail.drake.legged.result.LandingResult`.

    Raises:
        LandingError, DrakeTailError: a bad input (``field`` names it) or a run Drake could not
            integrate.
    """
    s = (scenario or LandingScenario()).validate()
    legs = robot.legs_model()
    flight.setdefault("q0", 0.0)
    flight.setdefault("vx", 0.0)
    fs = FlightScenario.from_robot(robot, **flight).resolved()
    mode = appendage or fs.params.appendage
    dt = float(s.plant.time_step)
    builder = DiagramBuilder()
    hinge = fs.hinge if fs.hinge_enforce else None
    plant, scene_graph, model = make_legged_plant(
        fs.params, legs, appendage=mode, plant_config=s.plant, contact=s.contact,
        torque_limit=fs.torque_limit, motor=fs.motor, hinge=hinge, builder=builder,
        ground=ground)
    scratch = plant.CreateDefaultContext()
    z0 = _standing_com_height(model, scratch, fs.q0)
    fs = fs.replace(com_height=z0, touchdown_height=z0).resolved()
    t_td = flight_time(fs.vz, z0=z0, z_td=z0)
    transition = s.leg_transition if s.leg_transition is not None else min(t_td / 2, 0.1)
    horizon = 2 * t_td + _CONTACT_WAIT + s.settle_time
    steps = check_discrete_steps(horizon, dt, field="time_step", what="the landing's horizon "
                                 "(2 x flight time + 0.25 s + settle_time)")
    state_size = plant.num_multibody_states()
    indices = model.state_indices()

    supervisor = builder.AddSystem(LandingSupervisor(
        roles=model.geometry_roles, state_size=state_size, period=dt,
        hinge_indices=None if mode == "none" else (int(indices[3]), int(indices[7])),
        hold_gains=_hold_gains(fs.params) if mode != "none" else (0.0, 0.0)))
    builder.Connect(plant.get_contact_results_output_port(), supervisor.contact_input)
    builder.Connect(plant.get_state_output_port(), supervisor.plant_state_input)

    controlled = plan = None
    if mode != "none":
        lumped = controller_model(model, scratch, fs.params)
        ctrl = (controller_params(lumped) if callable(controller_params)
                else controller_params or lumped)
        gains = fs.gains or gains_for_duration(fs.maneuver_time)
        plan = plan_maneuver(lumped, controller="body-angle",
                             dtheta=fs.touchdown_pitch - fs.theta0, duration=fs.maneuver_time,
                             q0=fs.q0, theta0=fs.theta0, body_rate=fs.body_rate, gains=gains,
                             model_params=ctrl, hold=horizon)
        measurement = dataclasses.replace(flight_measurement(fs), noise_duration=horizon)

        def through_supervisor(b, port):
            b.Connect(port, supervisor.flight_torque_input)
            return supervisor.hinge_output

        controlled = add_controlled_template(
            builder, plant, model.template, controller="body-angle", gains=gains,
            trajectory=plan.trajectory, model_params=ctrl, log_period=dt,
            measurement=measurement, per_instance=True, singular_torque=CONTROLLER_TORQUE_CLAMP,
            motor=fs.motor, torque_filter=through_supervisor, diagnostic_logs=False)
    nominal = builder.AddSystem(TrajectorySource(_leg_trajectory(legs, transition),
                                                 output_derivative_order=1))
    desired = nominal.get_output_port()
    if s.leg_policy != "body":  # the body policy's targets are the nominal itself
        targets = builder.AddSystem(LegTargets(state_size=state_size,
                                               pitch_index=int(indices[2]),
                                               pitch_rate_index=int(indices[6]),
                                               policy=s.leg_policy))
        builder.Connect(nominal.get_output_port(), targets.nominal_input)
        builder.Connect(plant.get_state_output_port(), targets.plant_state_input)
        desired = targets.desired_output
    builder.Connect(desired, plant.get_desired_state_input_port(model.legs_instance))
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(4))).get_output_port(),
                    plant.get_actuation_input_port(model.legs_instance))
    state_logger = (controlled.state_logger if controlled is not None else
                    LogVectorOutput(plant.get_state_output_port(), builder, dt))
    contact_logger = LogVectorOutput(supervisor.summary_output, builder, dt)
    leg_logger = LogVectorOutput(plant.get_net_actuation_output_port(model.legs_instance),
                                 builder, dt)
    desired_logger = LogVectorOutput(desired, builder, dt)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        ContactVisualizer.AddToBuilder(builder, plant, meshcat)
    diagram = builder.Build()
    diagram.set_name("drake_tail_landing")

    simulator = Simulator(diagram)
    ApplySimulatorConfig(s.simulator, simulator)
    root = simulator.get_mutable_context()
    context = plant.GetMyMutableContextFromRoot(root)
    true_rate = fs.body_rate * (1.0 + fs.liftoff_rate_error) + fs.liftoff_rate_offset
    model.set_legs(context, legs.flight_pose)
    model.base_joint.set_rotation(context, fs.theta0)
    model.base_joint.set_angular_velocity(context, true_rate)
    if model.template is not None:
        model.template.hinge_joint.set_angle(context, fs.q0)
        model.template.hinge_joint.set_angular_rate(context, 0.0)
    model.base_joint.set_translation(context, [0.0, 0.0])
    model.base_joint.set_translational_velocity(context, [0.0, 0.0])
    p, v = model.com_position(context), model.com_velocity(context)
    model.base_joint.set_translation(context, [-p[0], z0 - p[1]])
    model.base_joint.set_translational_velocity(context, [fs.vx - v[0], fs.vz - v[1]])
    if controlled is not None:
        from_state = plant.GetPositionsAndVelocities(context)
        initialize_measurement(controlled.chain, root, seed=fs.seed, state=from_state,
                               torque_port=controlled.controller.torque_output,
                               torque_system=controlled.controller)
    if visualizer is not None:
        visualizer.StartRecording()
    supervisor_context = supervisor.GetMyContextFromRoot(root)
    budget, wall_guard = {}, discrete_wall_time(steps)
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=horizon,
                                         wall_time=wall_guard, record=budget))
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
                               blame=("time_step", f"{steps} SAP steps of {dt:g} s")) from None
        detail = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise LandingError(f"the landing could not be integrated at t = {root.get_time():.6g} "
                           f"s: {detail}") from None
    wall = time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    return _collect(model, scratch, s, fs, mode, t_td, first, wall, root, state_logger,
                    contact_logger, leg_logger, desired_logger, controlled)


def _hold_gains(params: TemplateParams) -> tuple:
    """Critically damped PD gains at :data:`HOLD_FREQUENCY` on the appendage's inertia about
    the hinge (with the motor's reflected inertia)."""
    inertia = params.I1 + params.m1 * params.l ** 2 + params.Jr
    w = HOLD_FREQUENCY
    return (w * w * inertia, 2.0 * w * inertia)


def _collect(model, scratch, s, fs, mode, t_td, first, wall, root, state_logger,
             contact_logger, leg_logger, desired_logger, controlled) -> LandingResult:
    plant = model.plant
    states = state_logger.FindLog(root).data().T.copy()
    times = state_logger.FindLog(root).sample_times().copy()
    contact = contact_logger.FindLog(root).data().T.copy()
    leg_torque = leg_logger.FindLog(root).data().T.copy()
    leg_desired = desired_logger.FindLog(root).data().T.copy()
    idx = model.state_indices()
    qi, vi = model.leg_state_indices()
    n = len(times)
    com = np.empty((n, 2))
    momentum, energy = np.empty(n), np.empty(n)
    slip_speed = np.zeros((n, 2))
    for k, x in enumerate(states):
        plant.SetPositionsAndVelocities(scratch, x)
        com[k] = model.com_position(scratch)
        momentum[k] = model.angular_momentum(scratch)
        energy[k] = model.mechanical_energy(scratch)
        for foot, shank in enumerate(model.shanks):
            if contact[k, 3 * foot] > 0:
                pose = plant.EvalBodyPoseInWorld(scratch, shank)
                velocity = plant.EvalBodySpatialVelocityInWorld(scratch, shank)
                point = np.array([contact[k, 12 + 2 * foot], 0.0, contact[k, 13 + 2 * foot]])
                # x of v + w x r in the x-z plane (w along y): v_x + w_y r_z
                r = point - pose.translation()
                slip_speed[k, foot] = abs(velocity.translational()[0]
                                          + velocity.rotational()[1] * r[2])
    dts = np.diff(times, prepend=times[0])
    slip = tuple(float(np.sum(slip_speed[:, j] * dts)) for j in range(2))
    # Work of each step: the torque applied over the step times the joint's displacement.
    leg_work = np.sum(leg_torque[:-1] * np.diff(states[:, qi], axis=0), axis=1)
    hinge_request = np.zeros(n)
    hinge_torque = np.zeros(n)
    envelope = False
    in_range = True
    step_work = leg_work
    if controlled is not None:
        hinge_request = controlled.commanded_torque_logger.FindLog(root).data()[0].copy()
        hinge_torque = controlled.applied_torque_logger.FindLog(root).data()[0].copy()
        qdot = states[:, idx[7]]
        if fs.motor is not None:
            envelope = bool(np.any(exceeds_envelope(fs.motor, hinge_request, qdot,
                                                    rtol=CLIP_REPORT_RTOL)))
        if fs.torque_limit is not None:
            envelope = envelope or bool(np.any(np.abs(hinge_request)
                                               > fs.torque_limit * (1 + 1e-12)))
        tol = HINGE_RANGE_TOL if fs.hinge_enforce else 0.0
        q = states[:, idx[3]]
        in_range = bool(np.all(q >= fs.q_min - tol) and np.all(q <= fs.q_max + tol))
        step_work = leg_work + hinge_torque[:-1] * np.diff(q)
    work = np.concatenate([[0.0], np.cumsum(step_work)])
    zeros = np.zeros(n)
    return LandingResult(
        scenario=s, appendage=mode, robot_mass=model.total_mass,
        standing_height=model.legs.standing_height(), flight_time=t_td,
        first_contact_time=first, time=times, x=states[:, idx[0]], z=states[:, idx[1]],
        theta=states[:, idx[2]], thetadot=states[:, idx[6]],
        q=states[:, idx[3]] if controlled is not None else zeros,
        qdot=states[:, idx[7]] if controlled is not None else zeros,
        leg_q=states[:, qi], leg_v=states[:, vi], com=com, momentum=momentum, energy=energy,
        actuator_work=work, contact=contact, leg_torque=leg_torque, leg_desired=leg_desired,
        hinge_request=hinge_request, hinge_torque=hinge_torque, foot_slip=slip,
        torque_limits=model.legs.torque_limits, motor_envelope_exceeded=envelope,
        hinge_in_range=in_range, wall_time=wall,
        hinge_inertia=(fs.params.I1 + fs.params.m1 * fs.params.l ** 2
                       if controlled is not None else 0.0))
