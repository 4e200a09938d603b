"""The closed-loop Diagram and ``simulate(*, ...)`` (paper V-VI).

The Diagram: the URDF MultibodyPlant (with the given parameters and optional effort limit) +
a controller LeafSystem (body-angle eq. 19, tail-angle eq. 17, or bang-bang eq. 12) + loggers
(``LogVectorOutput``) for the plant state, the commanded torque, the torque the plant actually
applied (its ``net_actuation`` port: Drake clamps silently at the URDF effort limit), and the
angular momentum about the system CoM with the CoM itself (a :class:`MomentumMonitor`).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from drake_tail.drake.controllers import (
    BangBangController,
    BodyAngleController,
    ControllerConfigurationError,
    Gains,
    TailAngleController,
    check_body_angle_plan,
    gains_for_duration,
)
from drake_tail.drake.plant import TemplateModel, make_plant
from drake_tail.model.params import ParameterError, TemplateParams, paper_tail
from drake_tail.model.trajectories import quintic

CONTROLLERS = ("body-angle", "tail-angle", "bang-bang")


def default_simulator_config() -> SimulatorConfig:
    """Drake's error-controlled RK5 at accuracy 1e-10: final body-angle errors ~1e-9 rad and
    momentum drift ~1e-10 kg m^2/s on the paper's maneuvers (see tests/test_simulation.py)."""
    return SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-10,
                           max_step_size=0.01, use_error_control=True)


class MomentumMonitor(LeafSystem):
    """Drake's read-out of one template: input ``plant_state``; output ``momentum`` =
    [h about the system CoM (nose-up positive) [kg m^2/s], CoM x, CoM z [m], CoM xdot, zdot [m/s]]
    (CalcSpatialMomentumInWorldAboutPoint, CalcCenterOfMassPositionInWorld)."""

    def __init__(self, model: TemplateModel):
        super().__init__()
        self.set_name("momentum_monitor")
        self._model = model
        self._plant_context = model.plant.CreateDefaultContext()
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", model.plant.num_multibody_states())
        self.momentum_output = self.DeclareVectorOutputPort("momentum", 5, self.CalcMomentum)

    def CalcMomentum(self, context, output):  # noqa: N802
        self._model.plant.SetPositionsAndVelocities(self._plant_context,
                                                    self.plant_state_input.Eval(context))
        m = self._model
        output.SetFromVector(np.concatenate([[m.angular_momentum(self._plant_context)],
                                             m.com_position(self._plant_context),
                                             m.com_velocity(self._plant_context)]))


@dataclass
class ManeuverPlan:
    """What a maneuver asks, resolved: controller kind, targets, trajectories and gains."""

    controller: str
    duration: float
    theta0: float
    q0: float
    body_rate: float
    h0: float
    theta_target: "float | None"
    q_target: "float | None"
    trajectory: object = None
    gains: "Gains | None" = None
    bang_bang_torque: "float | None" = None


def plan_maneuver(params: TemplateParams, *, controller: str = "body-angle", dtheta: float,
                  duration: float, q0: float, theta0: float = 0.0, body_rate: float = 0.0,
                  tail_sweep: "float | None" = None, gains: "Gains | None" = None,
                  bang_bang_torque: "float | None" = None, hold: float = 0.0,
                  model_params: "TemplateParams | None" = None) -> ManeuverPlan:
    """Resolve a maneuver request into a :class:`ManeuverPlan` (checks it; no simulation).

    Args:
        params: the plant's design (sets h0 = M11(q0) body_rate with the hinge at rest).
        controller: ``"body-angle"`` (target theta0 + dtheta at rest in ``duration``),
            ``"tail-angle"`` (target q0 + tail_sweep) or ``"bang-bang"`` (eq. 12, torque from
            ``bang_bang_torque`` or -4 I0 dtheta / T^2).
        dtheta: body rotation [rad]; duration: maneuver time [s]; q0: initial hinge angle [rad];
        theta0: initial pitch [rad]; body_rate: initial pitch rate [rad/s].
        tail_sweep: hinge sweep for tail-angle control [rad] (required there).
        gains: override :func:`gains_for_duration`.
        model_params: the controller's model (default ``params``).
    """
    if controller not in CONTROLLERS:
        raise ControllerConfigurationError(
            f"controller: unknown controller {controller!r}; accepted: {', '.join(CONTROLLERS)}")
    for name, value in (("dtheta", dtheta), ("q0", q0), ("theta0", theta0),
                        ("body_rate", body_rate)):
        if not math.isfinite(value):
            raise ControllerConfigurationError(f"{name} = {value}: must be finite")
    if not (math.isfinite(duration) and duration > 0):
        raise ControllerConfigurationError(f"duration = {duration}: accepted range > 0 s")
    model_params = model_params or params
    h0 = float(params.M11(q0) * body_rate)
    gains = gains or gains_for_duration(duration)
    plan = ManeuverPlan(controller=controller, duration=duration, theta0=theta0, q0=q0,
                        body_rate=body_rate, h0=h0, theta_target=None, q_target=None, gains=gains)
    if controller == "body-angle":
        check_body_angle_plan(model_params, q0=q0, dtheta=dtheta, h0=h0)
        plan.theta_target = theta0 + dtheta
        plan.trajectory = quintic(theta0, theta0 + dtheta, duration, start_rate=body_rate,
                                  hold=hold)
    elif controller == "tail-angle":
        if tail_sweep is None or not math.isfinite(tail_sweep):
            raise ControllerConfigurationError(
                "tail_sweep: tail-angle control needs a finite hinge sweep [rad]")
        plan.q_target = q0 + tail_sweep
        plan.trajectory = quintic(q0, q0 + tail_sweep, duration, hold=hold)
    else:
        plan.theta_target = theta0 + dtheta
        plan.bang_bang_torque = (bang_bang_torque if bang_bang_torque is not None
                                 else -4.0 * model_params.I0 * dtheta / duration ** 2)
    return plan


@dataclass
class ControlledTemplate:
    """Handles to one template wired into a Diagram with its controller and loggers."""

    model: TemplateModel
    plan: ManeuverPlan
    controller: object
    state_logger: object
    commanded_torque_logger: object
    applied_torque_logger: object
    momentum_logger: object
    singular_logger: object = None


def add_controlled_template(builder, plant, model: TemplateModel, plan: ManeuverPlan, *,
                            model_params: "TemplateParams | None" = None,
                            log_period: float = 1e-4) -> ControlledTemplate:
    """Wire ``plan``'s controller to ``model`` (already in the finalized ``plant`` inside
    ``builder``) and add loggers. Several templates can share one plant (e.g. the side-by-side
    replay); each gets its own controller, loggers and momentum monitor.

    The applied torque is read from the plant's ``net_actuation`` output (after Drake's clamping to
    the effort limit) restricted to this template's actuator.
    """
    model_params = model_params or model.params
    state_size = plant.num_multibody_states()
    indices = model.state_indices()
    if plan.controller == "body-angle":
        controller = BodyAngleController(model_params, plan.trajectory, gains=plan.gains,
                                         state_size=state_size, state_indices=indices)
    elif plan.controller == "tail-angle":
        controller = TailAngleController(model_params, plan.trajectory, gains=plan.gains,
                                         state_size=state_size, state_indices=indices)
    else:
        controller = BangBangController(plan.bang_bang_torque, plan.duration)
    suffix = "" if plant.num_model_instances() <= 3 else f"_{plant.GetModelInstanceName(model.model_instance)}"
    controller.set_name(controller.get_name() + suffix)
    builder.AddSystem(controller)
    if hasattr(controller, "plant_state_input"):
        builder.Connect(plant.get_state_output_port(), controller.plant_state_input)
    if plant.num_model_instances() > 3:  # world, default + >1 templates: per-instance actuation
        builder.Connect(controller.torque_output, plant.get_actuation_input_port(model.model_instance))
    else:
        builder.Connect(controller.torque_output, plant.get_actuation_input_port())
    monitor = builder.AddSystem(MomentumMonitor(model))
    monitor.set_name(monitor.get_name() + suffix)
    builder.Connect(plant.get_state_output_port(), monitor.plant_state_input)
    controlled = ControlledTemplate(
        model=model, plan=plan, controller=controller,
        state_logger=LogVectorOutput(plant.get_state_output_port(), builder, log_period),
        commanded_torque_logger=LogVectorOutput(controller.torque_output, builder, log_period),
        applied_torque_logger=LogVectorOutput(
            plant.get_net_actuation_output_port(model.model_instance), builder, log_period),
        momentum_logger=LogVectorOutput(monitor.momentum_output, builder, log_period))
    if isinstance(controller, BodyAngleController):
        controlled.singular_logger = LogVectorOutput(controller.singular_output, builder,
                                                     log_period)
    return controlled


def set_initial_state(controlled: ControlledTemplate, plant_context, *, x: float = 0.0,
                      z: float = 0.0, com_velocity=(0.0, 0.0)) -> None:
    """The plan's initial state: pitch theta0 at rate body_rate, hinge q0 at rest."""
    plan = controlled.plan
    controlled.model.set_state_with_momentum(
        plant_context, theta=plan.theta0, q=plan.q0, qdot=0.0, h0=plan.h0,
        com_velocity=com_velocity, x=x, z=z)


@dataclass
class ManeuverResult:
    """Time series (numpy arrays, SI units) and summary of one simulated maneuver."""

    params: TemplateParams
    plan: ManeuverPlan
    torque_limit: "float | None"
    time: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    thetadot: np.ndarray
    qdot: np.ndarray
    x: np.ndarray
    z: np.ndarray
    commanded_torque: np.ndarray
    applied_torque: np.ndarray
    momentum: np.ndarray
    com: np.ndarray
    desired: "np.ndarray | None" = None
    singular: "np.ndarray | None" = None
    wall_time: float = 0.0
    model_params: "TemplateParams | None" = None  # the controller's model (default: params)

    @property
    def power(self) -> np.ndarray:
        """Mechanical power at the hinge tau * qdot [W]."""
        return self.applied_torque * self.qdot

    def summary(self) -> dict:
        """The fields of ``drake-tail maneuver --json`` (radians, N m, rad/s, W, kg m^2/s)."""
        plan = self.plan
        if plan.controller == "tail-angle":
            tracking = float(np.max(np.abs(self.q - self.desired[:, 0])))
        elif plan.controller == "body-angle":
            tracking = float(np.max(np.abs(self.theta - self.desired[:, 0])))
        else:
            tracking = None
        saturated = False
        if self.torque_limit is not None:
            saturated = bool(np.any(np.abs(self.commanded_torque) > self.torque_limit * (1 + 1e-12)))
        return {
            "controller": plan.controller,
            "duration": plan.duration,
            "simulated_time": float(self.time[-1]),
            "initial_momentum": plan.h0,
            "peak_torque": float(np.max(np.abs(self.applied_torque))),
            "peak_commanded_torque": float(np.max(np.abs(self.commanded_torque))),
            "peak_motor_speed": float(np.max(np.abs(self.qdot))),
            "peak_power": float(np.max(np.abs(self.power))),
            "tail_sweep": float(self.q[-1] - self.q[0]),
            "body_rotation": float(self.theta[-1] - self.theta[0]),
            "final_body_angle_error": (None if plan.theta_target is None
                                       else float(self.theta[-1] - plan.theta_target)),
            "final_hinge_angle_error": (None if plan.q_target is None
                                        else float(self.q[-1] - plan.q_target)),
            "final_body_rate": float(self.thetadot[-1]),
            "final_hinge_rate": float(self.qdot[-1]),
            "tracking_error": tracking,
            "momentum_drift": float(np.max(np.abs(self.momentum - self.momentum[0]))),
            "hinge_angle_min": float(np.min(self.q)),
            "hinge_angle_max": float(np.max(self.q)),
            "torque_limit": self.torque_limit,
            "saturated": saturated,
            "singular": self._touched_singularity(),
        }

    def _touched_singularity(self) -> bool:
        """The body-angle controller met its D* singularity: flagged at a logged sample, or
        M12(q) of the controller's model changed sign between two samples."""
        if self.plan.controller != "body-angle":
            return False
        if self.singular is not None and np.any(self.singular > 0.5):
            return True
        m12 = (self.model_params or self.params).M12(self.q)
        return bool(np.any(np.sign(m12[1:]) != np.sign(m12[:-1])))


def collect_result(controlled: ControlledTemplate, root_context, *, params, torque_limit,
                   wall_time=0.0, model_params=None) -> ManeuverResult:
    """Read the loggers of one :class:`ControlledTemplate` into a :class:`ManeuverResult`."""
    def log(logger):
        return logger.FindLog(root_context)
    state_log = log(controlled.state_logger)
    states = state_log.data()[controlled.model.state_indices()].T
    momentum = log(controlled.momentum_logger).data().T
    desired = None
    if hasattr(controlled.controller, "desired_output"):
        desired = np.array([[float(controlled.plan.trajectory.value(t)[0, 0]),
                             float(controlled.plan.trajectory.EvalDerivative(t, 1)[0, 0]),
                             float(controlled.plan.trajectory.EvalDerivative(t, 2)[0, 0])]
                            for t in state_log.sample_times()])
    singular = None
    if controlled.singular_logger is not None:
        singular = log(controlled.singular_logger).data()[0]
    return ManeuverResult(
        params=params, plan=controlled.plan, torque_limit=torque_limit,
        time=state_log.sample_times().copy(), x=states[:, 0], z=states[:, 1],
        theta=states[:, 2], q=states[:, 3], thetadot=states[:, 6], qdot=states[:, 7],
        commanded_torque=log(controlled.commanded_torque_logger).data()[0],
        applied_torque=log(controlled.applied_torque_logger).data()[0],
        momentum=momentum[:, 0], com=momentum[:, 1:3], desired=desired, singular=singular,
        wall_time=wall_time, model_params=model_params)


def simulate(*, params: "TemplateParams | None" = None, controller: str = "body-angle",
             dtheta: float = math.radians(10.0), duration: float = 0.2,
             q0: float = math.radians(90.0), theta0: float = 0.0, body_rate: float = 0.0,
             tail_sweep: "float | None" = None, torque_limit: "float | None" = None,
             model_params: "TemplateParams | None" = None, gains: "Gains | None" = None,
             bang_bang_torque: "float | None" = None, settle_time: "float | None" = None,
             simulator_config: "SimulatorConfig | None" = None, gravity: bool = True,
             log_period: "float | None" = None, meshcat=None) -> ManeuverResult:
    """Simulate one maneuver of the URDF plant in closed loop (keyword-only, Drake style).

    Args:
        params: the plant's design (default: the paper's tail at r = 0.4 m).
        controller: ``"body-angle"`` (eq. 19), ``"tail-angle"`` (eq. 17), ``"bang-bang"`` (eq. 12).
        dtheta: body rotation [rad] (body-angle and bang-bang), default 10 deg.
        duration: maneuver time T [s], default 0.2.
        q0: initial hinge angle [rad], default +90 deg (tail straight down, ERRATA item 8).
        theta0: initial pitch [rad]. body_rate: initial pitch rate [rad/s] (sets h0).
        tail_sweep: hinge sweep [rad] for tail-angle control (default -pi).
        torque_limit: hinge effort limit [N m] written into the URDF (Drake clamps to it).
        model_params: the controllers' model (default ``params``; give a wrong one to test
            robustness).
        gains: PD gains (default :func:`gains_for_duration`).
        bang_bang_torque: first-half torque [N m] (default -4 I0 dtheta / T^2, eq. 12).
        settle_time: simulated time after the maneuver [s] (default T / 4).
        simulator_config: Drake SimulatorConfig (default :func:`default_simulator_config`).
        gravity: keep gravity on (it moves the CoM on a parabola only).
        log_period: logging period [s] (default min(1 ms, (T + settle) / 200); 0 logs every
            integrator step). Periodic logging ends an integrator step at every sample.
        meshcat: a Meshcat instance: adds a MeshcatVisualizer and records the run
            (see :mod:`drake_tail.viz.replay`).

    Returns:
        :class:`ManeuverResult`.
    """
    params = params or paper_tail()
    params.validate()
    if controller == "tail-angle" and tail_sweep is None:
        tail_sweep = -math.pi
    settle_time = duration / 4 if settle_time is None else settle_time
    if not (math.isfinite(settle_time) and settle_time >= 0):
        raise ControllerConfigurationError(f"settle_time = {settle_time}: accepted range >= 0 s")
    t_final = duration + settle_time
    if log_period is None:
        log_period = min(1e-3, t_final / 200)
    if not (math.isfinite(log_period) and log_period >= 0):
        raise ControllerConfigurationError(f"log_period = {log_period}: accepted range >= 0 s "
                                           "(0 logs every integrator step)")
    plan = plan_maneuver(params, controller=controller, dtheta=dtheta, duration=duration, q0=q0,
                         theta0=theta0, body_rate=body_rate, tail_sweep=tail_sweep, gains=gains,
                         bang_bang_torque=bang_bang_torque, model_params=model_params)
    return run_plan(params, plan, torque_limit=torque_limit, model_params=model_params,
                    gravity=gravity, log_period=log_period, t_final=t_final,
                    simulator_config=simulator_config, meshcat=meshcat)


def run_plan(params: TemplateParams, plan: ManeuverPlan, *, t_final: float,
             torque_limit: "float | None" = None, model_params: "TemplateParams | None" = None,
             gravity: bool = True, log_period: float = 1e-3,
             simulator_config: "SimulatorConfig | None" = None, meshcat=None,
             name: str = "drake_tail_maneuver") -> ManeuverResult:
    """Build the closed-loop Diagram for a resolved ``plan`` (e.g. from :func:`plan_maneuver`,
    or one whose trajectory comes from an optimizer), simulate it to ``t_final`` [s] from the
    plan's initial state and return the logs. Other arguments as in :func:`simulate`."""
    import time as _time
    builder = DiagramBuilder()
    plant, model, scene_graph = make_plant(params, torque_limit=torque_limit, gravity=gravity,
                                           builder=builder)
    controlled = add_controlled_template(builder, plant, model, plan,
                                         model_params=model_params, log_period=log_period)
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(name)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    root = simulator.get_mutable_context()
    set_initial_state(controlled, plant.GetMyMutableContextFromRoot(root))
    if visualizer is not None:
        visualizer.StartRecording()
    simulator.Initialize()
    start = _time.perf_counter()
    simulator.AdvanceTo(t_final)
    wall = _time.perf_counter() - start
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()
    return collect_result(controlled, root, params=params, torque_limit=torque_limit,
                          wall_time=wall, model_params=model_params)


# ----------------------------------------------------------------------------- scenarios
@dataclass
class ManeuverScenario:
    """A maneuver as a typed YAML document (``yaml_load_typed``); angles in degrees.

    Example::

        design: {appendage: wheel, m1: 2.0, I1: 0.125, l: 0.0, rho: 0.25, r: 0.4}
        controller: body-angle
        dtheta_deg: 10.0
        duration: 0.2
        torque_limit: 5.0
    """

    design: TemplateParams = field(default_factory=paper_tail)
    controller: str = "body-angle"
    dtheta_deg: float = 10.0
    duration: float = 0.2
    q0_deg: float = 90.0
    body_rate: float = 0.0
    tail_sweep_deg: float = -180.0
    torque_limit: float | None = None
    settle_time: float | None = None
    simulator_config: SimulatorConfig = field(default_factory=default_simulator_config)

    def simulate(self, **overrides) -> ManeuverResult:
        """Run this scenario through :func:`simulate`."""
        kwargs = dict(params=self.design, controller=self.controller,
                      dtheta=math.radians(self.dtheta_deg), duration=self.duration,
                      q0=math.radians(self.q0_deg), body_rate=self.body_rate,
                      tail_sweep=math.radians(self.tail_sweep_deg),
                      torque_limit=self.torque_limit, settle_time=self.settle_time,
                      simulator_config=self.simulator_config)
        kwargs.update(overrides)
        return simulate(**kwargs)


def load_scenario(*, filename: "str | None" = None, data: "str | None" = None
                  ) -> ManeuverScenario:
    """Load a :class:`ManeuverScenario` with Drake's ``yaml_load_typed`` (unknown keys are an
    error; the design is validated)."""
    from pydrake.common.yaml import yaml_load_typed
    try:
        scenario = yaml_load_typed(schema=ManeuverScenario, filename=filename, data=data)
    except FileNotFoundError:
        raise ParameterError(f"scenario file {filename!r} does not exist") from None
    except Exception as err:  # yaml syntax errors, schema errors (Drake raises several types)
        raise ParameterError(f"bad scenario YAML: {err}") from None
    scenario.design.validate()
    if scenario.controller not in CONTROLLERS:
        raise ParameterError(f"controller: unknown controller {scenario.controller!r}; "
                             f"accepted: {', '.join(CONTROLLERS)}")
    return scenario
