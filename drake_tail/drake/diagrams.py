"""The one wiring helper: a template's plant, controller, plan, measurement chain and loggers in a
Drake Diagram (paper V-VI).

:func:`add_controlled_template` wires one template already in a finalized MultibodyPlant::

    TrajectorySource --desired_state--> controller <--(estimator)--(measurement chain)-- plant state
    controller --hinge_torque--(torque hold)--(motor)--> plant actuation

The plan is Drake's ``TrajectorySource`` with ``output_derivative_order=2`` (the controllers'
``desired_state`` = ``[y_d, y_d', y_d'']``). It logs (``LogVectorOutput``) the plant state, the
plan, the torque asked for (after the hold), the torque the plant actually applied (its
``net_actuation`` port: after the motor's envelope, :class:`~drake_tail.drake.motor.MotorSystem`,
and Drake's clamp at the URDF effort limit) and the motor's state (rotor speed, current, power:
with a motor). The angular momentum about the system CoM and the CoM itself are Drake's
read-outs of the logged states after the run
(:meth:`~drake_tail.drake.plant.TemplateModel.readouts`), not a system in the loop.
:func:`build_template_diagram` builds the Diagram of one template;
:func:`cached_template_diagram` keeps one per process, thread and set of structural options, and
:func:`set_design` writes a design, a motor, a controller model and a plan into a fresh Context
of it, so a study that runs many designs builds and parses once.
"""

import functools
import threading
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import MeshcatVisualizer
from pydrake.math import RigidTransform
from pydrake.systems.analysis import SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.drake import plant as plant_module
from drake_tail.drake.controllers import (
    BangBangController,
    BodyAngleController,
    ControllerConfigurationError,
    Gains,
    TailAngleController,
)
from drake_tail.drake.estimator import add_estimator
from drake_tail.drake.motor import MotorSystem
from drake_tail.drake.plant import TemplateModel, make_plant, params_with_motor
from drake_tail.drake.sensing import (
    Measurement,
    MeasurementChain,
    TouchdownDetector,
    add_measurement_chain,
    add_torque_hold,
)
from drake_tail.model.actuator import Motor
from drake_tail.model.constants import CONTROLLERS
from drake_tail.model.params import TemplateParams, paper_preset
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["CONTROLLERS", "default_simulator_config", "ControlledTemplate",
           "add_controlled_template", "set_initial_state", "set_design", "TemplateDiagram",
           "build_template_diagram", "cached_template_diagram", "frame_side_view"]


def default_simulator_config() -> SimulatorConfig:
    """Drake's error-controlled RK5 at accuracy 1e-10: final body-angle errors ~1e-9 rad and
    momentum drift ~1e-10 kg m^2/s on the paper's maneuvers (see tests/drake/test_maneuver.py)."""
    return SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-10,
                           max_step_size=0.01, use_error_control=True)


@dataclass
class ControlledTemplate:
    """Handles to one template wired into a Diagram with its controller, plan and loggers."""

    model: TemplateModel
    controller_kind: str
    controller: object
    state_logger: object
    commanded_torque_logger: object
    applied_torque_logger: object
    plan_source: "TrajectorySource | None" = None
    desired_logger: object = None
    singular_logger: object = None
    chain: MeasurementChain = field(default_factory=MeasurementChain)
    motor_system: "MotorSystem | None" = None
    motor_logger: object = None


def add_controlled_template(builder, plant, model: TemplateModel, *, controller: str,
                            gains: "Gains | None" = None, trajectory=None,
                            bang_bang_torque: "float | None" = None,
                            duration: "float | None" = None,
                            model_params: "TemplateParams | None" = None,
                            log_period: float = 1e-4,
                            measurement: "Measurement | None" = None,
                            per_instance: bool = False,
                            singular_torque: float = 1e3,
                            motor: "Motor | None" = None,
                            torque_filter=None,
                            diagnostic_logs: bool = True) -> ControlledTemplate:
    """Wire a controller to ``model`` (already in the finalized ``plant`` inside ``builder``)
    and add loggers.

    Args:
        controller: ``"body-angle"`` (eq. 19), ``"tail-angle"`` (eq. 17) or ``"bang-bang"``
            (eq. 12).
        gains: PD gains (feedback controllers).
        trajectory: the plan (a scalar PiecewisePolynomial: theta_d or q_d), fed to the controller
            through Drake's ``TrajectorySource`` (feedback controllers).
        bang_bang_torque, duration: the open-loop maneuver [N m], [s] (bang-bang).
        model_params: the controller's model (default ``model.params``).
        log_period: logging period [s] (0 logs every integrator step).
        measurement: the measurement chain (default: continuous, exact, undelayed).
        per_instance: ``True`` when several templates share ``plant`` (each drives its own model
            instance's actuation port and gets the instance name as a suffix).
        singular_torque: the body-angle controller's clamp [N m] at its singularity.
        motor: the hinge motor: a :class:`~drake_tail.drake.motor.MotorSystem` between the
            torque hold and the plant limits the torque to its envelope (``None``: an ideal
            actuator).
        torque_filter: ``None``, or ``torque_filter(builder, port) -> port``: a stage between
            the torque hold and the motor (the landing's stance policy takes over the hinge
            there); the logged request is its output.
        diagnostic_logs: log the plan and the body-angle controller's singularity flag too
            (``False``: only the state, the torque asked for, the applied torque and the motor;
            each logged Python output costs a call per step).

    The applied torque is read from the plant's ``net_actuation`` output (after Drake's clamping
    to the effort limit) restricted to this template's actuator.
    """
    if controller not in CONTROLLERS:
        raise ControllerConfigurationError(
            f"controller: unknown controller {controller!r}; accepted: {', '.join(CONTROLLERS)}",
            field="controller")
    model_params = model_params or model.params
    measurement = measurement or Measurement()
    state_size = plant.num_multibody_states()
    indices = model.state_indices()
    suffix = f"_{plant.GetModelInstanceName(model.model_instance)}" if per_instance else ""
    feedback = controller != "bang-bang"
    if controller == "body-angle":
        system = BodyAngleController(model_params, gains=gains, state_size=state_size,
                                     state_indices=indices, singular_torque=singular_torque)
    elif controller == "tail-angle":
        system = TailAngleController(model_params, gains=gains, state_size=state_size,
                                     state_indices=indices)
    else:
        system = BangBangController(bang_bang_torque, duration)
    system.set_name(system.get_name() + suffix)
    builder.AddSystem(system)
    chain = MeasurementChain(state_size=state_size)
    plan_source = desired_logger = None
    if feedback:
        measured, chain = add_measurement_chain(builder, plant.get_state_output_port(),
                                                measurement, state_indices=indices,
                                                state_size=state_size)
        measured, chain.estimator = add_estimator(
            builder, measured, system.torque_output, measurement.estimator,
            control_period=measurement.control_period, noise_std=measurement.noise_std,
            state_indices=indices, state_size=state_size)
        builder.Connect(measured, system.plant_state_input)
        plan_source = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=2))
        plan_source.set_name("plan" + suffix)
        builder.Connect(plan_source.get_output_port(), system.desired_input)
        if diagnostic_logs:
            desired_logger = LogVectorOutput(plan_source.get_output_port(), builder, log_period)
    torque = add_torque_hold(builder, system.torque_output, measurement, chain)
    if torque_filter is not None:
        torque = torque_filter(builder, torque)
    requested = torque
    motor_system = None
    if motor is not None:
        motor_system = builder.AddSystem(MotorSystem(motor, state_size=state_size,
                                                     state_indices=indices))
        motor_system.set_name(motor_system.get_name() + suffix)
        builder.Connect(torque, motor_system.torque_request_input)
        builder.Connect(plant.get_state_output_port(), motor_system.plant_state_input)
        torque = motor_system.torque_output
    if per_instance:
        builder.Connect(torque, plant.get_actuation_input_port(model.model_instance))
    else:
        builder.Connect(torque, plant.get_actuation_input_port())
    controlled = ControlledTemplate(
        model=model, controller_kind=controller, controller=system,
        state_logger=LogVectorOutput(plant.get_state_output_port(), builder, log_period),
        commanded_torque_logger=LogVectorOutput(requested, builder, log_period),
        applied_torque_logger=LogVectorOutput(
            plant.get_net_actuation_output_port(model.model_instance), builder, log_period),
        plan_source=plan_source, desired_logger=desired_logger, chain=chain,
        motor_system=motor_system)
    if motor_system is not None:
        controlled.motor_logger = LogVectorOutput(motor_system.motor_state_output, builder,
                                                  log_period)
    if controller == "body-angle" and diagnostic_logs:
        controlled.singular_logger = LogVectorOutput(system.singular_output, builder, log_period)
    return controlled


def set_initial_state(controlled: ControlledTemplate, plant_context, *, theta0: float, q0: float,
                      h0: float, x: float = 0.0, z: float = 0.0, com_velocity=(0.0, 0.0),
                      params: "TemplateParams | None" = None) -> None:
    """Pitch ``theta0``, hinge ``q0`` at rest, momentum ``h0`` about the CoM (eq. 3), the system
    CoM moving at ``com_velocity``; ``params`` is the plant's design in ``plant_context``."""
    controlled.model.set_state_with_momentum(
        plant_context, theta=theta0, q=q0, qdot=0.0, h0=h0, com_velocity=com_velocity, x=x, z=z,
        params=params)


def set_design(controlled: ControlledTemplate, root_context, *, params: TemplateParams,
               model_params: "TemplateParams | None" = None, gains: "Gains | None" = None,
               trajectory=None, bang_bang_torque: "float | None" = None,
               duration: "float | None" = None, motor: "Motor | None" = None) -> None:
    """Write the plant's design ``params`` (``params.Jr`` = the motor's
    reflected inertia), the motor (its system and the plant's gear ratio and rotor inertia), the
    controller's model (default ``params``) with ``gains``, and the plan (``trajectory``, or the
    bang-bang ``bang_bang_torque`` and ``duration``) into ``root_context`` of a built Diagram.

    Everything but the plan lives in the Context. Drake's ``TrajectorySource`` keeps its
    trajectory in the System (``UpdateTrajectory``), so a Diagram flies one plan at a time: set
    the design just before simulating that Context (as :func:`cached_template_diagram`'s users
    do, one thread per Diagram).

    Raises:
        ControllerConfigurationError: a motor for a Diagram built without one, or the reverse.
    """
    model = controlled.model
    if (motor is None) != (controlled.motor_system is None):
        raise ControllerConfigurationError(
            "motor: the Diagram was built " + ("without" if motor is not None else "with")
            + " a motor system; build it with the same structure", field="motor")
    plant_module.set_design(model, model.plant.GetMyMutableContextFromRoot(root_context), params,
                            motor)
    if motor is not None:
        controlled.motor_system.set_motor(
            controlled.motor_system.GetMyMutableContextFromRoot(root_context), motor)
    system = controlled.controller
    context = system.GetMyMutableContextFromRoot(root_context)
    if controlled.controller_kind == "bang-bang":
        system.set_maneuver(context, bang_bang_torque, duration)
        return
    system.set_model(context, model_params or params, gains)
    controlled.plan_source.UpdateTrajectory(trajectory)


@dataclass
class TemplateDiagram:
    """A built Diagram holding one controlled template."""

    diagram: object
    plant: object
    model: TemplateModel
    controlled: ControlledTemplate
    detector: "TouchdownDetector | None" = None
    visualizer: object = None
    motor: "Motor | None" = None
    hinge: "HingeRange | None" = None


def build_template_diagram(params: TemplateParams, *, controller: str, gains=None,
                           trajectory=None, bang_bang_torque=None, duration=None,
                           model_params=None, torque_limit: "float | None" = None,
                           gravity: bool = True, log_period: float = 1e-3,
                           measurement: "Measurement | None" = None,
                           touchdown_height: "float | None" = None, meshcat=None,
                           singular_torque: float = 1e3, motor: "Motor | None" = None,
                           hinge: "HingeRange | None" = None,
                           name: str = "drake_tail_maneuver") -> TemplateDiagram:
    """The URDF plant of ``params`` with :func:`add_controlled_template` (arguments as there),
    a :class:`~drake_tail.drake.sensing.TouchdownDetector` when ``touchdown_height`` [m] is
    given, and a MeshcatVisualizer when ``meshcat`` is given; built. ``motor`` puts its gearbox
    and rotor into the plant (``params.Jr`` is set to its reflected inertia) and its envelope
    between controller and plant; ``hinge`` with ``enforce`` makes the hinge range a joint limit
    of a discrete plant (:func:`~drake_tail.drake.plant.make_plant`)."""
    builder = DiagramBuilder()
    params = params_with_motor(params, motor)
    plant, model, scene_graph = make_plant(params, torque_limit=torque_limit, motor=motor,
                                           hinge=hinge, gravity=gravity, builder=builder)
    controlled = add_controlled_template(
        builder, plant, model, controller=controller, gains=gains, trajectory=trajectory,
        bang_bang_torque=bang_bang_torque, duration=duration, model_params=model_params,
        log_period=log_period, measurement=measurement, singular_torque=singular_torque,
        motor=motor)
    detector = None
    if touchdown_height is not None:
        detector = builder.AddSystem(TouchdownDetector(model, touchdown_height))
        builder.Connect(plant.get_state_output_port(), detector.plant_state_input)
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(name)
    return TemplateDiagram(diagram=diagram, plant=plant, model=model, controlled=controlled,
                           detector=detector, visualizer=visualizer, motor=motor, hinge=hinge)


def cached_template_diagram(appendage: str, *, controller: str,
                            torque_limit: "float | None" = None, gravity: bool = True,
                            log_period: float = 1e-3, measurement: "Measurement | None" = None,
                            touchdown: bool = False, singular_torque: float = 1e3,
                            motor: bool = False, hinge: "HingeRange | None" = None,
                            name: str = "drake_tail_maneuver") -> TemplateDiagram:
    """One :func:`build_template_diagram` per process, thread and structural option (the
    appendage, the controller kind, the URDF effort limit, gravity, the logging period, the
    measurement chain, a touchdown witness, whether a motor system sits before the plant,
    enforced hinge stops): every design, motor, controller model and plan is then written with
    :func:`set_design` (and the detector's height with
    ``TouchdownDetector.set_touchdown_height``). The placeholder design is the paper's preset
    (with a placeholder motor when ``motor``). Per thread because the plan is the System's (see
    :func:`set_design`): threads of one process (e.g. a Dask worker's) never share a Diagram."""
    hinge = hinge if hinge is not None and hinge.enforce else None
    return _cached_template_diagram(threading.get_ident(), appendage, controller, torque_limit,
                                    gravity, log_period, measurement, touchdown,
                                    singular_torque, motor, hinge, name)


@functools.lru_cache(maxsize=32)
def _cached_template_diagram(thread, appendage, controller, torque_limit, gravity, log_period,
                             measurement, touchdown, singular_torque, motor, hinge, name):
    return build_template_diagram(
        paper_preset(appendage), controller=controller, gains=Gains(kp=0.0, kv=0.0),
        trajectory=None if controller == "bang-bang" else PiecewisePolynomial(np.zeros((1, 1))),
        bang_bang_torque=0.0, duration=1.0, torque_limit=torque_limit, gravity=gravity,
        log_period=log_period, measurement=measurement,
        touchdown_height=0.0 if touchdown else None, singular_torque=singular_torque,
        motor=Motor() if motor else None, hinge=hinge, name=name)


def frame_side_view(meshcat, params: TemplateParams, *, center=(0.0, 0.0),
                    margin: float = 0.15) -> None:
    """Point Meshcat's camera at the template from the side: an orthographic view of the x-z
    plane (``Meshcat.Set2dRenderMode``, looking along +y) centred on ``center`` [m] and just
    large enough for the body and the appendage swept all round its hinge."""
    body_half = max(0.8, 2.0 * params.r) / 2
    reach = params.r + max(params.l, params.rho, 0.05)
    x_min, x_max = min(-body_half, -reach) - margin, body_half + margin
    half = max((x_max - x_min) / 2, reach - params.r + margin, 0.3)
    cx = center[0] + (x_min + x_max) / 2
    meshcat.Set2dRenderMode(X_WC=RigidTransform([cx, -2.0, center[1]]), xmin=-half, xmax=half,
                            ymin=-half, ymax=half)
