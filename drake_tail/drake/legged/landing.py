"""One landing: the flight phase on a continuous plant and the first stance on Drake's discrete
plant with SAP contact (``simulate_landing(*, ...)`` -> :class:`LandingResult`).

**The run.** The robot (:mod:`drake_tail.drake.legged.plant`) leaves the ground like a flight
phase (:class:`~drake_tail.drake.flight_scenario.FlightScenario`: lift-off body rate, its error,
pitch error, hinge angle ``q0`` (default :func:`landing_start`), flight time or ``vz``, noise,
delay, motor, hinge range): its CoM starts at the height it has standing on its feet in the
landing pose (body level, hinge at ``q0``), so the parabola brings it back there at the flight
time. The legs start in the flight pose and move to the landing pose (a cubic
``PiecewisePolynomial`` with zero end rates, in ``leg_transition``) under the plant's PD
(``PdControllerGains``). The appendage's body-angle controller of the flight phase (eq. 19,
:class:`~drake_tail.drake.controllers.BodyAngleController`, with the measurement chain and the
motor of :func:`~drake_tail.drake.diagrams.add_controlled_template`) tracks the same quintic as
:func:`~drake_tail.drake.flight.simulate_flight`: from the lift-off pitch and rate to the
touchdown pitch at rest at the flight time. Its model of the body is the body with its legs in
the landing pose as one rigid body (mass and pitch inertia about the body's CoM from Drake's
``CalcSpatialInertia``; the legs' CoM offset below the body is a model error the feedback
absorbs).

**Flight: a continuous plant.** Up to the first contact nothing but gravity and the robot's own
joints acts on it, so the flight runs on a continuous MultibodyPlant of the same URDF (no ground
and no collision geometry, :func:`flight_plant_config`: its derivatives never query the
geometry) in a Diagram with the same controller systems, integrated by the
scenario's error-controlled integrator (RK3 at 1e-4): the angular momentum about the CoM stays at
its lift-off value to the integrator's accuracy (Drake's first-order discrete step would drift it
with a fast-swinging tail, whose inertia changes with the hinge angle). The flight advances a
few plant steps (``time_step``) at a time, keeping each stretch's starting state, and checks the
lowest collision point's height (:class:`~drake_tail.drake.legged.systems.GroundClearance`,
from the stance plant's collision geometry on the flight plant's body poses); a
stretch that ends below the ground is flown again one plant step at a time. When it
reached the ground within a step ``[t_k, t_k + dt]``, the flight goes back to ``t_k``, hands its
state to the stance Diagram (``_hand_over``: time, positions and velocities, every other
system's state and parameters) and flies that step again with the clearance witness armed, which
stops it at the contact: the first contact time and the touchdown state
(:attr:`~drake_tail.drake.legged.result.LandingResult.touchdown_state`) are that instant's.
``ground=False`` flies on to twice the flight time and 0.25 s more.

**Contact and stance.** The discrete plant with the ground and SAP contact carries on from
``t_k``. From the first robot-ground contact it reports (Drake's ``ContactResults``, latched by
:class:`~drake_tail.drake.legged.systems.LandingSupervisor`) the hinge follows the stance policy
(``hold``: the hinge held at its first-contact angle by a PD through the motor; ``stabilize``:
the flight's controller kept on), the legs keep their policy (``body`` or ``world``, under the
plant's implicit PD), and the run continues to ``settle_time`` after the first contact, when the
verdict (:meth:`~drake_tail.drake.legged.result.LandingResult.failure_causes`) is taken.
"""

import copy
import dataclasses
import threading
import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.multibody.meshcat import ContactVisualizer
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.diagrams import add_controlled_template
from drake_tail.drake.flight import flight_measurement
from drake_tail.drake.flight_scenario import CONTROLLER_TORQUE_CLAMP, FlightScenario
from drake_tail.drake.legged.plant import TAIL_TIP_RADIUS, LeggedModel, make_legged_plant
from drake_tail.drake.legged.result import LandingResult, appendage_limits
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.legged.systems import (
    CONTACT_COLUMNS,
    GroundClearance,
    LandingSupervisor,
    LegTargets,
    hold_gains,
)
from drake_tail.drake.maneuver import plan_maneuver
from drake_tail.drake.sensing import initialize_measurement
from drake_tail.drake.step_budget import (
    budget_error,
    budget_monitor,
    check_discrete_steps,
    discrete_wall_time,
    error_line,
)
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.flight_phase import flight_time
from drake_tail.model.hinge_start import landing_q0
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import Robot

__all__ = ["LandingError", "MOMENTUM_DRIFT_WARNING", "controller_model", "flight_plant_config",
           "landing_start", "leg_trajectory", "clear_diagram_cache", "simulate_landing"]

#: The flight's momentum drift (a fraction of its momentum scale) beyond which ``land`` warns:
#: the continuous flight keeps it to ~1e-7 at the default accuracy.
MOMENTUM_DRIFT_WARNING = 1e-6

#: Landings whose two Diagrams a process keeps (per thread and structure: robot, appendage,
#: scenario, measurement chain, flight time): a study's landings differ only in what lives in a
#: Context (the lift-off state, the controller's model, the noise) and in the plan, which
#: Drake's TrajectorySource keeps in the System and each landing writes before it runs.
_CACHED_LANDINGS = 4
_DIAGRAMS: dict = {}

#: Longest wait for a first contact, beyond twice the flight time [s].
_CONTACT_WAIT = 0.25

#: Plant steps the flight advances between two ground checks: a stretch that ends below the
#: ground is flown again one step at a time, so the hand-over happens at the start of the plant
#: step in which the contact is (every step's end is an event time of the loggers, so the
#: integrator's steps are the same either way).
_CHECK_STEPS = 16


def clear_diagram_cache() -> None:
    """Forget the kept landing Diagrams (the next landing builds its own)."""
    _DIAGRAMS.clear()


class LandingError(DrakeTailError):
    """A landing cannot be set up or integrated as asked."""


def controller_model(model: LeggedModel, context, params: TemplateParams) -> TemplateParams:
    """The appendage controller's model: ``params`` with the body replaced by the body and its
    legs in the landing pose as one rigid body (Drake's ``CalcSpatialInertia`` about the body's
    CoM; ``context`` is a scratch plant context, changed here)."""
    model.set_legs(context, model.legs.landing_pose)
    mass, inertia = model.standing_inertia(context)
    return params.replace(m0=mass, I0=inertia)


def landing_start(fs: FlightScenario, legs) -> float:
    """The landing's default hinge angle [rad]: :func:`~drake_tail.model.hinge_start.landing_q0`
    of the one rule's angle ``fs.q0`` (a resolved scenario without a given ``q0``), the hinge at
    the standing height of ``legs`` and a tail's reach ``max(l, 0.05)`` plus the tip sphere's
    radius (:data:`~drake_tail.drake.legged.plant.TAIL_TIP_RADIUS`)."""
    p = fs.params
    reach = max(p.l, 0.05) + TAIL_TIP_RADIUS if p.appendage == "tail" else 0.0
    return landing_q0(fs.q0, appendage=p.appendage, hinge_height=legs.standing_height(),
                      reach=reach, q_min=fs.q_min, q_max=fs.q_max)


def leg_trajectory(flight_pose, landing_pose, transition: float) -> PiecewisePolynomial:
    """The legs' nominal ``[q, qdot]``: a cubic with zero end rates from ``flight_pose`` to
    ``landing_pose`` [rad] in ``transition`` s, then held (the plant's PD targets, through
    Drake's ``TrajectorySource``)."""
    flight, landing = np.asarray(flight_pose, float), np.asarray(landing_pose, float)
    samples = np.column_stack([flight, landing, landing])
    return PiecewisePolynomial.CubicHermite([0.0, transition, transition + 1e3], samples,
                                            np.zeros((len(flight), 3)))


def _standing_com_height(model: LeggedModel, context, q0: float) -> float:
    """The CoM height [m] of the robot standing level on its feet in the landing pose."""
    model.set_legs(context, model.legs.landing_pose)
    model.base_joint.set_translation(context, [0.0, model.legs.standing_height()])
    model.base_joint.set_rotation(context, 0.0)
    if model.template is not None:
        model.template.hinge_joint.set_angle(context, q0)
    return float(model.com_position(context)[1])


@dataclass
class _Phase:
    """One phase's Diagram and handles: the continuous flight or the discrete stance."""

    diagram: object
    plant: object
    model: LeggedModel
    controlled: object
    supervisor: "LandingSupervisor | None"
    clearance: "GroundClearance | None"
    state_logger: object
    contact_logger: object
    leg_logger: object
    desired_logger: object
    visualizer: object


def flight_plant_config(config: MultibodyPlantConfig) -> MultibodyPlantConfig:
    """The flight phase's plant: ``config`` made continuous (``time_step = 0``; no contact is
    computed in flight, so point contact and no discrete approximation)."""
    flight = copy.copy(config)
    flight.time_step = 0.0
    flight.contact_model = "point"
    flight.discrete_contact_approximation = ""
    return flight


def _phase_plant(*, fs, s, legs, mode, stance: bool) -> tuple:
    """``(builder, plant, scene_graph, model)``: a phase's plant in a new DiagramBuilder (the
    flight's continuous, without ground and without collision geometry, so that its
    derivatives never query the geometry; the stance's discrete with the ground)."""
    builder = DiagramBuilder()
    hinge = fs.hinge if fs.hinge_enforce else None
    plant, scene_graph, model = make_legged_plant(
        fs.params, legs, appendage=mode,
        plant_config=s.plant if stance else flight_plant_config(s.plant), contact=s.contact,
        torque_limit=fs.torque_limit, motor=fs.motor, hinge=hinge, builder=builder,
        ground=stance, collision=stance)
    return builder, plant, scene_graph, model


def _build_phase(*, parts, fs, s, legs, mode, stance: bool, ctrl, plan, gains, horizon,
                 transition, meshcat, geometry=None) -> _Phase:
    """The Diagram of one phase around its plant ``parts`` (``_phase_plant``). Both phases
    add the same controller, measurement, leg and logging systems in the same order (the
    hand-over pairs them by type and order, ``_hand_over``); the stance adds the supervisor,
    and a flight towards the ground the
    :class:`~drake_tail.drake.legged.systems.GroundClearance` witness of the collision
    geometry of ``geometry`` (the stance's plant ``parts``)."""
    dt = float(s.plant.time_step)
    builder, plant, scene_graph, model = parts
    state_size = plant.num_multibody_states()
    indices = model.state_indices()
    supervisor = None
    if stance:
        supervisor = builder.AddSystem(LandingSupervisor(
            roles=model.geometry_roles, state_size=state_size, period=dt,
            hinge_indices=None if mode == "none" else (int(indices[3]), int(indices[7])),
            hold_gains=hold_gains(fs.params) if mode != "none" else (0.0, 0.0),
            stance_policy=s.stance_policy))
        builder.Connect(plant.get_contact_results_output_port(), supervisor.contact_input)
        builder.Connect(plant.get_state_output_port(), supervisor.plant_state_input)
    controlled = None
    if mode != "none":
        measurement = dataclasses.replace(flight_measurement(fs), noise_duration=horizon)

        def through_supervisor(b, port):
            b.Connect(port, supervisor.flight_torque_input)
            return supervisor.hinge_output

        controlled = add_controlled_template(
            builder, plant, model.template, controller="body-angle", gains=gains,
            trajectory=plan.trajectory, model_params=ctrl, log_period=dt,
            measurement=measurement, per_instance=True, singular_torque=CONTROLLER_TORQUE_CLAMP,
            motor=fs.motor, torque_filter=through_supervisor if stance else None,
            diagnostic_logs=False)
    nominal = builder.AddSystem(TrajectorySource(leg_trajectory(legs.flight_pose, legs.landing_pose,
                                                                transition),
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
    contact_logger = (LogVectorOutput(supervisor.summary_output, builder, dt) if stance
                      else None)
    leg_logger = LogVectorOutput(plant.get_net_actuation_output_port(model.legs_instance),
                                 builder, dt)
    desired_logger = LogVectorOutput(desired, builder, dt)
    clearance = None
    if not stance and geometry is not None:
        _, collision_plant, collision_scene, collision_model = geometry
        clearance = builder.AddSystem(GroundClearance(
            plant=collision_plant, inspector=collision_scene.model_inspector(),
            geometries=list(collision_model.geometry_roles), poses_plant=plant))
        builder.Connect(plant.get_body_poses_output_port(), clearance.body_poses_input)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        if stance:
            ContactVisualizer.AddToBuilder(builder, plant, meshcat)
    diagram = builder.Build()
    diagram.set_name("drake_tail_landing_" + ("stance" if stance else "flight"))
    return _Phase(diagram=diagram, plant=plant, model=model, controlled=controlled,
                  supervisor=supervisor, clearance=clearance, state_logger=state_logger,
                  contact_logger=contact_logger, leg_logger=leg_logger,
                  desired_logger=desired_logger, visualizer=visualizer)


#: Systems the hand-over does not copy: the plants (their states are set), the scene graphs,
#: the loggers, the visualizers and each phase's own systems.
_NOT_HANDED_OVER = ("MultibodyPlant", "SceneGraph", "VectorLogSink", "MeshcatVisualizer",
                    "ContactVisualizer", "LandingSupervisor", "GroundClearance")


def _hand_over(flight: _Phase, flight_root, stance: _Phase, stance_root) -> None:
    """Start the stance where the flight is: the time, the plant's positions and velocities,
    and every other system's state and parameters (the controller, the measurement chain, the
    motor, the plans), paired by type and order of addition."""
    def by_type(diagram):
        groups = {}
        for system in diagram.GetSystems():
            kind = type(system).__name__
            if not kind.startswith(_NOT_HANDED_OVER):
                groups.setdefault(kind, []).append(system)
        return groups

    source, target = by_type(flight.diagram), by_type(stance.diagram)
    if {k: len(v) for k, v in source.items()} != {k: len(v) for k, v in target.items()}:
        raise LandingError("the flight and stance Diagrams differ in their controller systems")
    for kind, systems in source.items():
        for a, b in zip(systems, target[kind]):
            b.GetMyMutableContextFromRoot(stance_root).SetStateAndParametersFrom(
                a.GetMyContextFromRoot(flight_root))
    stance_root.SetTime(flight_root.get_time())
    stance.plant.SetPositionsAndVelocities(
        stance.plant.GetMyMutableContextFromRoot(stance_root),
        flight.plant.GetPositionsAndVelocities(flight.plant.GetMyContextFromRoot(flight_root)))


def _snapshot(root) -> tuple:
    """The time and the state of a Diagram context (continuous and discrete; the landing's
    systems have no abstract state)."""
    if root.num_abstract_states():
        raise LandingError("the flight Diagram has abstract state, which the hand-over does not "
                           "copy")
    return (root.get_time(), root.get_continuous_state_vector().CopyToVector(),
            [root.get_discrete_state(i).CopyToVector()
             for i in range(root.num_discrete_state_groups())])


def _restore(root, snapshot: tuple) -> None:
    t, xc, xd = snapshot
    root.SetTimeAndContinuousState(t, xc)
    for i, value in enumerate(xd):
        root.SetDiscreteState(i, value)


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
        ground: ``False`` flies the same robot with no ground (the flight phase alone, on the
            continuous plant to twice the flight time and 0.25 s more).
        controller_params: the appendage controller's model (default :func:`controller_model`),
            or a callable mapping that default to the model (e.g. a perturbed one).
        meshcat: a Meshcat instance: records the landing (and Drake's contact forces).
        **flight: :class:`~drake_tail.drake.flight_scenario.FlightScenario` fields (lift-off
            state, flight time, control loop, noise, seed, rate errors); ``q0`` by default
            :func:`landing_start`.

    Returns:
        :class:`~drake_tail.drake.legged.result.LandingResult`.

    Raises:
        LandingError, DrakeTailError: a bad input (``field`` names it) or a run Drake could not
            integrate.
    """
    s = (scenario or LandingScenario()).validate()
    legs = robot.legs_model()
    flight.setdefault("vx", 0.0)
    fs = FlightScenario.from_robot(robot, **flight)
    if fs.q0 is None:
        fs = fs.replace(q0=landing_start(fs.resolved(), legs))
    fs = fs.resolved()
    mode = appendage or fs.params.appendage
    dt = float(s.plant.time_step)
    start = time.perf_counter()
    t_td = flight_time(fs.vz, z0=0.0, z_td=0.0)  # the CoM lands at its lift-off height
    transition = s.leg_transition if s.leg_transition is not None else min(t_td / 2, 0.1)
    horizon = 2 * t_td + _CONTACT_WAIT + s.settle_time
    steps = check_discrete_steps(horizon, dt, field="time_step", what="the landing's horizon "
                                 "(2 x flight time + 0.25 s + settle_time)")
    key = None if meshcat is not None else (threading.get_ident(), repr((
        fs.params, fs.torque_limit, fs.motor, fs.hinge if fs.hinge_enforce else None,
        dataclasses.replace(flight_measurement(fs), noise_duration=horizon),
        repr(s), legs, mode, ground, horizon, transition)))
    cached = _DIAGRAMS.get(key) if key is not None else None
    # the lift-off height and the controller's model on a scratch context of the flight plant
    parts = None
    if cached is None:
        parts = _phase_plant(fs=fs, s=s, legs=legs, mode=mode, stance=False)
        probe = parts[3]
    else:
        probe = cached[0].model
    scratch = probe.plant.CreateDefaultContext()
    z0 = _standing_com_height(probe, scratch, fs.q0)
    fs = fs.replace(com_height=z0, touchdown_height=z0).resolved()
    ctrl = plan = gains = None
    if mode != "none":
        lumped = controller_model(probe, scratch, fs.params)
        ctrl = (controller_params(lumped) if callable(controller_params)
                else controller_params or lumped)
        gains = fs.gains or gains_for_duration(fs.maneuver_time)
        plan = plan_maneuver(lumped, controller="body-angle",
                             dtheta=fs.touchdown_pitch - fs.theta0, duration=fs.maneuver_time,
                             q0=fs.q0, theta0=fs.theta0, body_rate=fs.body_rate, gains=gains,
                             model_params=ctrl, hold=horizon)
    if cached is None:
        phase = dict(fs=fs, s=s, legs=legs, mode=mode, ctrl=ctrl, plan=plan, gains=gains,
                     horizon=horizon, transition=transition, meshcat=meshcat)
        stance_parts = (_phase_plant(fs=fs, s=s, legs=legs, mode=mode, stance=True)
                        if ground else None)
        cached = (_build_phase(parts=parts, stance=False, geometry=stance_parts, **phase),
                  _build_phase(parts=stance_parts, stance=True, **phase) if ground else None)
        if key is not None:
            if len(_DIAGRAMS) >= _CACHED_LANDINGS:
                _DIAGRAMS.pop(next(iter(_DIAGRAMS)))
            _DIAGRAMS[key] = cached
    fl, st = cached
    if fl.controlled is not None:  # this landing's plan (the Diagrams may be another's)
        for phase_ in cached:
            if phase_ is not None:
                phase_.controlled.plan_source.UpdateTrajectory(plan.trajectory)

    simulator = Simulator(fl.diagram)
    ApplySimulatorConfig(s.simulator, simulator)
    root = simulator.get_mutable_context()
    root.SetAccuracy(s.simulator.accuracy)  # the witness isolation reads the context's accuracy
    if fl.controlled is not None:
        controller = fl.controlled.controller
        controller.set_model(controller.GetMyMutableContextFromRoot(root), ctrl, gains)
    context = fl.plant.GetMyMutableContextFromRoot(root)
    model = fl.model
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
    if fl.controlled is not None:
        from_state = fl.plant.GetPositionsAndVelocities(context)
        initialize_measurement(fl.controlled.chain, root, seed=fs.seed, state=from_state,
                               torque_port=fl.controlled.controller.torque_output,
                               torque_system=fl.controlled.controller)
    if fl.visualizer is not None:
        fl.visualizer.StartRecording()
    clearance_context = (fl.clearance.GetMyMutableContextFromRoot(root)
                         if fl.clearance is not None else None)
    budget, stance_budget, wall_guard = {}, {}, discrete_wall_time(steps)
    simulator.set_monitor(budget_monitor(simulator, fl.diagram, t_final=horizon,
                                         wall_time=wall_guard, record=budget))
    simulator.Initialize()
    limit = 2 * t_td + _CONTACT_WAIT
    first = touchdown = t_k = None
    stance_root = None
    try:
        # the flight, _CHECK_STEPS plant steps at a time (keeping the state at each stretch's
        # start); a stretch that reached the ground is flown again one plant step at a time
        k, stride = 0, _CHECK_STEPS
        while root.get_time() < limit - 1e-12:
            saved = _snapshot(root)
            simulator.AdvanceTo(min((k + stride) * dt, limit))
            if ground and fl.clearance.clearance(clearance_context) <= 0.0:
                if stride == 1:
                    t_k = saved[0]
                    break
                _restore(root, saved)  # back to the stretch's start, then step by step
                simulator.Initialize()
                stride = 1
                continue
            k += stride
        if t_k is not None:  # the lowest point reached the ground in [t_k, t_k + dt]
            _restore(root, saved)
            # the stance: the discrete plant with SAP contact from the step's start t_k
            stance_sim = Simulator(st.diagram)
            stance_sim.set_monitor(budget_monitor(stance_sim, st.diagram, t_final=horizon,
                                                  wall_time=wall_guard, record=stance_budget))
            stance_root = stance_sim.get_mutable_context()
            _hand_over(fl, root, st, stance_root)
            # the flight again from t_k with the witness armed: it stops at the contact
            if fl.clearance.clearance(clearance_context) > 0.0:
                fl.clearance.arm(clearance_context)
                simulator.Initialize()
                simulator.AdvanceTo(t_k + dt)
                first = fl.clearance.contact_time(clearance_context)
                if first is None:  # touched and left within the step: its end
                    first = root.get_time()
            else:  # in contact from the start (at lift-off)
                first = t_k
            touchdown = (first, fl.plant.GetPositionsAndVelocities(context).copy())
            stance_sim.Initialize()
            stance_sim.AdvanceTo(first + s.settle_time)
    except RuntimeError as err:
        t = (stance_root or root).get_time()
        over = budget if budget.get("over") else stance_budget
        if over.get("over"):
            raise budget_error(over, t=t, t_final=horizon, wall_time=wall_guard,
                               blame=("time_step", f"{steps} SAP steps of {dt:g} s")) from None
        detail = error_line(err)
        raise LandingError(f"the landing could not be integrated at t = {t:.6g} s: "
                           f"{detail}") from None
    wall = time.perf_counter() - start
    if fl.visualizer is not None:
        fl.visualizer.StopRecording()
        fl.visualizer.PublishRecording()
    logs = _phase_logs(fl, root, until=t_k)
    if stance_root is not None:
        logs = _merge(logs, _phase_logs(st, stance_root, after=t_k))
    return _collect(probe, scratch, s, fs, mode, t_td, first, wall, logs, touchdown,
                    controlled=fl.controlled is not None)


def _phase_logs(phase: _Phase, root, *, until=None, after=None) -> dict:
    """One phase's logs (rows in time order, one per plant step): its samples up to ``until``
    (each time once) or after ``after`` [s]."""
    log = phase.state_logger.FindLog(root)
    times = log.sample_times().copy()
    keep = np.ones(len(times), dtype=bool)
    if until is not None:
        keep &= times <= until + 1e-12
    if after is not None:
        keep &= times > after + 1e-12
    first = np.zeros(len(times), dtype=bool)  # each time's first sample (a re-run step repeats)
    first[np.unique(times, return_index=True)[1]] = True
    keep &= first
    n = int(np.sum(keep))

    def rows(logger):
        return logger.FindLog(root).data().T[keep].copy()

    logs = {"time": times[keep], "state": rows(phase.state_logger),
            "leg_torque": rows(phase.leg_logger), "leg_desired": rows(phase.desired_logger),
            "contact": (rows(phase.contact_logger) if phase.contact_logger is not None
                        else np.zeros((n, len(CONTACT_COLUMNS)))),
            "hinge_request": np.zeros(n), "hinge_torque": np.zeros(n)}
    if phase.controlled is not None:
        logs["hinge_request"] = rows(phase.controlled.commanded_torque_logger)[:, 0]
        logs["hinge_torque"] = rows(phase.controlled.applied_torque_logger)[:, 0]
    return logs


def _merge(first: dict, second: dict) -> dict:
    return {key: np.concatenate([first[key], second[key]]) for key in first}


def _collect(model, scratch, s, fs, mode, t_td, first, wall, logs, touchdown, *,
             controlled: bool) -> LandingResult:
    plant = model.plant
    states, times, contact = logs["state"], logs["time"], logs["contact"]
    leg_torque, leg_desired = logs["leg_torque"], logs["leg_desired"]
    idx = model.state_indices()
    qi, vi = model.leg_state_indices()
    n = len(times)
    com = np.empty((n, 2))
    momentum, energy = np.empty(n), np.empty(n)
    slip_speed = np.zeros((n, 2))
    touching = (contact[:, [0, 3]] > 0).tolist()  # each foot's contact, per row
    set_state, com_of = plant.SetPositionsAndVelocities, plant.CalcCenterOfMassPositionInWorld
    for k, x in enumerate(states):
        set_state(scratch, x)
        p_WScm = com_of(scratch)  # once for both
        com[k] = p_WScm[0], p_WScm[2]
        momentum[k] = model.angular_momentum(scratch, p_WScm)
        energy[k] = model.mechanical_energy(scratch)
        for foot, shank in enumerate(model.shanks):
            if not touching[k][foot]:
                continue
            z = plant.EvalBodyPoseInWorld(scratch, shank).translation()[2]
            velocity = plant.EvalBodySpatialVelocityInWorld(scratch, shank)
            # the x of v + w x r at the contact point in the x-z plane (w along y):
            # v_x + w_y r_z, r the contact point from the shank's origin
            slip_speed[k, foot] = abs(velocity.translational()[0]
                                      + velocity.rotational()[1]
                                      * (contact[k, 13 + 2 * foot] - z))
    dts = np.diff(times, prepend=times[0])
    slip = tuple(float(np.sum(slip_speed[:, j] * dts)) for j in range(2))
    # Work of each step: the torque applied over the step times the joint's displacement.
    leg_work = np.sum(leg_torque[:-1] * np.diff(states[:, qi], axis=0), axis=1)
    hinge_request, hinge_torque = logs["hinge_request"], logs["hinge_torque"]
    envelope = False
    in_range = True
    step_work = leg_work
    if controlled:
        q = states[:, idx[3]]
        envelope, in_range = appendage_limits(fs, hinge_request, q, states[:, idx[7]])
        step_work = leg_work + hinge_torque[:-1] * np.diff(q)
    work = np.concatenate([[0.0], np.cumsum(step_work)])
    zeros = np.zeros(n)
    touchdown_state = None
    if touchdown is not None:
        t_c, x = touchdown
        plant.SetPositionsAndVelocities(scratch, x)
        touchdown_state = {
            "time": float(t_c), "pitch": float(x[idx[2]]), "pitch_rate": float(x[idx[6]]),
            "hinge": float(x[idx[3]]) if controlled else 0.0,
            "hinge_rate": float(x[idx[7]]) if controlled else 0.0,
            "com_height": float(model.com_position(scratch)[1]),
            "momentum": float(model.angular_momentum(scratch))}
    return LandingResult(
        scenario=s, appendage=mode, robot_mass=model.total_mass,
        standing_height=model.legs.standing_height(), flight_time=t_td,
        first_contact_time=first, time=times, x=states[:, idx[0]], z=states[:, idx[1]],
        theta=states[:, idx[2]], thetadot=states[:, idx[6]],
        q=states[:, idx[3]] if controlled else zeros,
        qdot=states[:, idx[7]] if controlled else zeros,
        leg_q=states[:, qi], leg_v=states[:, vi], com=com, momentum=momentum, energy=energy,
        actuator_work=work, contact=contact, leg_torque=leg_torque, leg_desired=leg_desired,
        hinge_request=hinge_request, hinge_torque=hinge_torque, foot_slip=slip,
        torque_limits=model.legs.torque_limits, motor_envelope_exceeded=envelope,
        hinge_in_range=in_range, wall_time=wall,
        hinge_inertia=(fs.params.I1 + fs.params.m1 * fs.params.l ** 2 if controlled else 0.0),
        touchdown_state=touchdown_state)
