"""One maneuver in closed loop: ``simulate(*, ...)`` ->
:class:`~drake_tail.drake.maneuver_result.ManeuverResult` (paper V-VI).

:func:`plan_maneuver` resolves a request into a
:class:`~drake_tail.drake.maneuver_result.ManeuverPlan` (controller, targets, the quintic plan,
gains); :func:`run_plan` builds the Diagram of
:func:`drake_tail.drake.diagrams.build_template_diagram` (or reuses the per-process one of
:func:`~drake_tail.drake.diagrams.cached_template_diagram` with the design written into its
Context), simulates it and reads the logs with :func:`collect_result`. The desired trajectory is
logged like every other signal. Gravity is off by default: a uniform field moves only the system
CoM, not the relative motion, and a replay keeps the robot in view.

**The user's robot.** ``simulate(robot=...)`` (a :class:`~drake_tail.model.robot.Robot`, e.g.
from :func:`drake_tail.io.robot_file.load_robot`) flies its design, its motor and its hinge
range; ``params``, ``motor`` and ``hinge`` override the robot's. With a motor its gearbox and
rotor are in the plant (reflected inertia N^2 J_m, also in the controllers' model through
``Jr``) and its envelope is a :class:`~drake_tail.drake.motor.MotorSystem` before the plant; the
summary reports whether the request ever left the envelope (``motor_envelope_exceeded``: the
applied torque was clipped) and whether the hinge left its range (``hinge_range_exceeded``, with
:data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL`), enforced as a joint limit or not.
"""

import math
import time

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

from drake_tail.drake.controllers import (
    ControllerConfigurationError,
    Gains,
    check_body_angle_plan,
    gains_for_duration,
)
from drake_tail.drake.diagrams import (
    CONTROLLERS,
    ControlledTemplate,
    build_template_diagram,
    cached_template_diagram,
    default_simulator_config,
    frame_side_view,
    set_design,
    set_initial_state,
)
from drake_tail.drake.maneuver_result import ManeuverPlan, ManeuverResult
from drake_tail.drake.plant import params_with_motor
from drake_tail.drake.step_budget import budget_error, budget_monitor, error_line
from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.params import ParameterError, TemplateParams, paper_tail
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import HingeRange
from drake_tail.model.trajectories import quintic

__all__ = ["plan_maneuver", "collect_result", "run_plan", "resolve_robot",
           "maneuver_simulator_config", "simulate"]

def plan_maneuver(params: TemplateParams, *, controller: str = "body-angle", dtheta: float,
                  duration: float, q0: float, theta0: float = 0.0, body_rate: float = 0.0,
                  hinge_sweep: "float | None" = None, gains: "Gains | None" = None,
                  bang_bang_torque: "float | None" = None, hold: float = 0.0,
                  model_params: "TemplateParams | None" = None) -> ManeuverPlan:
    """Resolve a maneuver request into a :class:`ManeuverPlan` (checks it; no simulation).

    Args:
        params: the plant's design (sets h0 = M11(q0) body_rate with the hinge at rest).
        controller: ``"body-angle"`` (target theta0 + dtheta at rest in ``duration``),
            ``"tail-angle"`` (target q0 + hinge_sweep) or ``"bang-bang"`` (eq. 12, torque from
            ``bang_bang_torque`` or -4 I0 dtheta / T^2).
        dtheta: body rotation [rad]; duration: maneuver time [s]; q0: initial hinge angle [rad];
        theta0: initial pitch [rad]; body_rate: initial pitch rate [rad/s].
        hinge_sweep: hinge sweep for tail-angle control [rad] (required there).
        gains: override :func:`~drake_tail.drake.controllers.gains_for_duration`.
        hold: time the plan holds its target after ``duration`` [s].
        model_params: the controller's model (default ``params``).
    """
    if controller not in CONTROLLERS:
        raise ControllerConfigurationError(
            f"controller: unknown controller {controller!r}; accepted: {', '.join(CONTROLLERS)}",
            field="controller")
    # the plausibility bounds (drake_tail.model.bounds): beyond them the integration overflows
    # (Drake then aborts the process) or cannot end
    for name, value in (("dtheta", dtheta), ("q0", q0), ("theta0", theta0),
                        ("body_rate", body_rate), ("duration", duration)):
        bounds.check(name, value, error=ControllerConfigurationError)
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
        if hinge_sweep is None or not math.isfinite(hinge_sweep):
            raise ControllerConfigurationError(
                "hinge_sweep: tail-angle control needs a finite hinge sweep [rad]",
                field="hinge_sweep")
        plan.q_target = q0 + hinge_sweep
        plan.trajectory = quintic(q0, q0 + hinge_sweep, duration, hold=hold)
    else:
        plan.theta_target = theta0 + dtheta
        plan.bang_bang_torque = (bang_bang_torque if bang_bang_torque is not None
                                 else -4.0 * model_params.I0 * dtheta / duration ** 2)
    return plan


def collect_result(controlled: ControlledTemplate, root_context, *, plan: ManeuverPlan,
                   params: TemplateParams, torque_limit, wall_time=0.0,
                   model_params=None, motor: "Motor | None" = None,
                   hinge: "HingeRange | None" = None) -> ManeuverResult:
    """Read the loggers of one :class:`~drake_tail.drake.diagrams.ControlledTemplate` into a
    :class:`ManeuverResult`."""
    def log(logger):
        return logger.FindLog(root_context)
    state_log = log(controlled.state_logger)
    model = controlled.model
    states = state_log.data()[model.state_indices()].T
    readouts = model.readouts(model.plant.GetMyContextFromRoot(root_context), state_log.data().T)
    desired = None
    if controlled.desired_logger is not None:
        desired = log(controlled.desired_logger).data().T.copy()
    singular = None
    if controlled.singular_logger is not None:
        singular = log(controlled.singular_logger).data()[0]
    motor_state = None
    if controlled.motor_logger is not None:
        motor_state = log(controlled.motor_logger).data().T.copy()
    return ManeuverResult(
        params=params, plan=plan, torque_limit=torque_limit,
        time=state_log.sample_times().copy(), x=states[:, 0], z=states[:, 1],
        theta=states[:, 2], q=states[:, 3], thetadot=states[:, 6], qdot=states[:, 7],
        commanded_torque=log(controlled.commanded_torque_logger).data()[0],
        applied_torque=log(controlled.applied_torque_logger).data()[0],
        momentum=readouts[:, 0], com=readouts[:, 1:3], com_velocity=readouts[:, 3:5],
        desired=desired, singular=singular,
        wall_time=wall_time, model_params=model_params, motor=motor,
        hinge=hinge or HingeRange(), motor_state=motor_state)


def run_plan(params: TemplateParams, plan: ManeuverPlan, *, t_final: float,
             torque_limit: "float | None" = None, model_params: "TemplateParams | None" = None,
             gravity: bool = False, log_period: float = 1e-3,
             simulator_config: "SimulatorConfig | None" = None, meshcat=None,
             name: str = "drake_tail_maneuver", reuse: bool = False,
             motor: "Motor | None" = None, hinge: "HingeRange | None" = None) -> ManeuverResult:
    """Simulate a resolved ``plan`` (e.g. from :func:`plan_maneuver`, or one whose trajectory
    comes from an optimizer) to ``t_final`` [s] from the plan's initial state and return the
    logs. With ``reuse`` the Diagram is the process's
    :func:`~drake_tail.drake.diagrams.cached_template_diagram` for these options, with the design,
    the controller's model and the plan written into a fresh Context (no URDF parse; the same
    numbers). With ``meshcat`` the run is recorded with a side view of the robot filling the
    frame. ``params.Jr`` is set to ``motor``'s reflected inertia. Other arguments as in
    :func:`simulate`. The run is bounded: ``t_final`` and ``log_period`` within
    :data:`~drake_tail.model.bounds.BOUNDS` and the step budget
    (:mod:`drake_tail.drake.step_budget`), which grows with ``t_final``."""
    bounds.check("t_final", t_final, error=ControllerConfigurationError)
    bounds.check("log_period", log_period, error=ControllerConfigurationError)
    params = params_with_motor(params, motor)
    if reuse and meshcat is not None:
        raise ControllerConfigurationError("reuse: a recorded (meshcat) run builds its own "
                                           "Diagram", field="reuse")
    options = dict(controller=plan.controller, torque_limit=torque_limit, gravity=gravity,
                   log_period=log_period, name=name)
    if reuse:
        built = cached_template_diagram(params.appendage, motor=motor is not None,
                                        hinge=hinge, **options)
        root = built.diagram.CreateDefaultContext()
        set_design(built.controlled, root, params=params, model_params=model_params,
                   gains=plan.gains, trajectory=plan.trajectory,
                   bang_bang_torque=plan.bang_bang_torque, duration=plan.duration, motor=motor)
        simulator = Simulator(built.diagram, root)
    else:
        built = build_template_diagram(
            params, gains=plan.gains, trajectory=plan.trajectory,
            bang_bang_torque=plan.bang_bang_torque, duration=plan.duration,
            model_params=model_params, meshcat=meshcat, motor=motor, hinge=hinge, **options)
        simulator = Simulator(built.diagram)
        root = simulator.get_mutable_context()
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    set_initial_state(built.controlled, built.plant.GetMyMutableContextFromRoot(root),
                      theta0=plan.theta0, q0=plan.q0, h0=plan.h0, params=params)
    if built.visualizer is not None:
        frame_side_view(meshcat, params)
        built.visualizer.StartRecording()
    budget = {}
    simulator.set_monitor(budget_monitor(simulator, built.diagram, t_final=t_final,
                                         log_period=log_period, record=budget))
    simulator.Initialize()
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(t_final)
    except RuntimeError as err:  # Drake's integrator gave up (minimum step, non-finite state)
        t = simulator.get_context().get_time()
        if budget.get("over"):
            raise budget_error(budget, t=t, t_final=t_final, params=params,
                               motor=motor, gains=plan.gains) from None
        raise simulation_failure(err, plan=plan, params=params, t=t) from None
    wall = time.perf_counter() - start
    if built.visualizer is not None:
        built.visualizer.StopRecording()
        built.visualizer.PublishRecording()
    return collect_result(built.controlled, root, plan=plan, params=params,
                          torque_limit=torque_limit, wall_time=wall, model_params=model_params,
                          motor=motor, hinge=hinge)


def simulation_failure(err, *, plan, params, t=None) -> ControllerConfigurationError:
    """The error for a closed loop that Drake could not integrate, naming the inputs: when the
    design has a D* singularity (docs/errata.md item 4) and the body-angle controller is flying,
    the same refusal as :func:`~drake_tail.drake.controllers.check_body_angle_plan` gives with
    h0 = 0 (``field="dtheta"``); otherwise the inputs and Drake's message."""
    dtheta = (math.nan if plan.theta_target is None else plan.theta_target - plan.theta0)
    inputs = (f"dtheta = {dtheta:.6g} rad, duration = {plan.duration:.6g} s, "
              f"q0 = {plan.q0:.6g} rad, body rate = {plan.body_rate:.6g} rad/s, "
              f"h0 = {plan.h0:.6g} kg m^2/s; {params.appendage} m1 = {params.m1:g} kg, "
              f"r = {params.r:g} m, l = {params.l:g} m, rho = {params.rho:g} m")
    at = "" if t is None else f" at t = {t:.6g} s"
    if plan.controller == "body-angle" and params.has_body_angle_singularity:
        angles = ", ".join(f"{q:.4g}" for q in params.singular_hinge_angles())
        return ControllerConfigurationError(
            f"dtheta = {dtheta:.6g} rad: the closed loop failed{at}: the planned path "
            f"crosses the body-angle controller's D* singularity (M12(q) = 0 at q = {angles} "
            f"rad, docs/errata.md item 4) ({inputs}); use a smaller rotation, another q0 or "
            "tail-angle control", field="dtheta")
    first = error_line(err)
    return ControllerConfigurationError(
        f"the closed-loop simulation failed{at} for these inputs ({inputs}): {first}")


def resolve_robot(*, robot: "Robot | None" = None, params: "TemplateParams | None" = None,
                  motor: "Motor | None" = None, hinge: "HingeRange | None" = None,
                  default=paper_tail) -> tuple:
    """``(params, motor, hinge)`` of a request: the robot's design, motor and hinge range, each
    overridden by ``params``, ``motor``, ``hinge`` where given (``default()`` without either
    design; an ideal actuator and an unlimited hinge without either). ``params.Jr`` is the
    motor's reflected inertia."""
    for name, value, kind in (("robot", robot, Robot), ("params", params, TemplateParams),
                              ("motor", motor, Motor), ("hinge", hinge, HingeRange)):
        if value is not None and not isinstance(value, kind):
            raise ControllerConfigurationError(
                f"{name}: {value!r} is not a {kind.__module__}.{kind.__name__}", field=name)
    if robot is not None:
        robot.validate()
        params = params if params is not None else robot.params()
        motor = motor if motor is not None else robot.motor_model()
        hinge = hinge if hinge is not None else robot.hinge_range()
    params = params if params is not None else default()
    params.validate()
    bounds.check_design(params, error=ParameterError)
    bounds.check_motor(motor, error=ParameterError)
    return params_with_motor(params, motor), motor, hinge if hinge is not None else HingeRange()


def maneuver_simulator_config() -> SimulatorConfig:
    """:func:`simulate`'s default: Drake's error-controlled RK5 at accuracy 3e-8, about the
    least effort that keeps the body angle within 1e-7 rad of the plan (the stated accuracy;
    ``tests/drake/test_maneuver.py`` checks it). Measured on the paper's and random designs,
    10-30 deg in 0.1-0.2 s: tracking error <= 4.1e-8 rad, final error <= 1.1e-8 rad (2.7e-9 rad
    on the paper's 10 deg maneuver), momentum drift <= 1.9e-5 kg m^2/s. Accuracy 1e-7 is 10 %
    cheaper but leaves the paper's maneuver at 9.7e-9 rad, at the edge of 1e-8.
    ``benchmarks/bench_maneuver.py`` times it against scipy's DOP853 at the same final error
    (1.5x)."""
    return SimulatorConfig(integration_scheme="runge_kutta5", accuracy=3e-8,
                           max_step_size=0.01, use_error_control=True)


def simulate(*, params: "TemplateParams | None" = None, controller: str = "body-angle",
             dtheta: float = math.radians(10.0), duration: float = 0.2,
             q0: float = math.radians(90.0), theta0: float = 0.0, body_rate: float = 0.0,
             hinge_sweep: "float | None" = None, torque_limit: "float | None" = None,
             model_params: "TemplateParams | None" = None, gains: "Gains | None" = None,
             bang_bang_torque: "float | None" = None, settle_time: "float | None" = None,
             simulator_config: "SimulatorConfig | None" = None, gravity: bool = False,
             log_period: "float | None" = None, meshcat=None,
             reuse: bool = False, robot: "Robot | None" = None, motor: "Motor | None" = None,
             hinge: "HingeRange | None" = None) -> ManeuverResult:
    """Simulate one maneuver of the URDF plant in closed loop (keyword-only, Drake style).

    Args:
        robot: the user's robot (design, motor, hinge range); ``params``, ``motor`` and
            ``hinge`` override its entries.
        params: the plant's design (default: the robot's, else the paper's tail at r = 0.4 m).
        motor: the hinge motor and gearbox (default: the robot's, else an ideal actuator).
        hinge: the hinge range, checked and reported; with ``enforce`` a joint limit of a
            discrete plant (default: the robot's, else unlimited).
        controller: ``"body-angle"`` (eq. 19), ``"tail-angle"`` (eq. 17), ``"bang-bang"`` (eq. 12).
        dtheta: body rotation [rad] (body-angle and bang-bang), default 10 deg.
        duration: maneuver time T [s], default 0.2.
        q0: initial hinge angle [rad], default +90 deg (tail straight down, docs/errata.md
            item 8).
        theta0: initial pitch [rad]. body_rate: initial pitch rate [rad/s] (sets h0).
        hinge_sweep: hinge sweep [rad] for tail-angle control (default -pi).
        torque_limit: hinge effort limit [N m] written into the URDF (Drake clamps to it).
        model_params: the controllers' model (default ``params``; give a wrong one to test
            robustness).
        gains: PD gains (default :func:`~drake_tail.drake.controllers.gains_for_duration`).
        bang_bang_torque: first-half torque [N m] (default -4 I0 dtheta / T^2, eq. 12).
        settle_time: simulated time after the maneuver [s] (default T / 4).
        simulator_config: Drake SimulatorConfig (default :func:`maneuver_simulator_config`:
            RK5 at accuracy 3e-8, tracking within 1e-7 rad; give
            :func:`~drake_tail.drake.diagrams.default_simulator_config` for ~1e-10).
        gravity: Drake's gravity on (default off: it moves only the system CoM on a parabola).
        log_period: logging period [s] (default 0: a sample after every integrator step, where
            the accuracy control put them). A period > 0 ends an integrator step at every
            sample.
        meshcat: a Meshcat instance: adds a MeshcatVisualizer and records the run, seen from the
            side (see :mod:`drake_tail.viz.replay`).
        reuse: run on this process's cached Diagram for the appendage and options (see
            :func:`run_plan`): for studies that simulate many designs.

    Returns:
        :class:`ManeuverResult`.
    """
    params, motor, hinge = resolve_robot(robot=robot, params=params, motor=motor, hinge=hinge)
    if model_params is not None:
        if not isinstance(model_params, TemplateParams):
            raise ControllerConfigurationError(f"model_params: {model_params!r} is not a "
                                               "TemplateParams", field="model_params")
        bounds.check_design(model_params.validate(), error=ParameterError,
                            name=lambda f: f"model_params.{f}")
    if controller == "tail-angle" and hinge_sweep is None:
        hinge_sweep = -math.pi
    # the plausibility bounds of drake_tail.model.bounds, before anything reaches Drake
    check = bounds.check
    check("duration", duration, error=ControllerConfigurationError)
    for name, value in (("dtheta", dtheta), ("q0", q0), ("theta0", theta0),
                        ("body_rate", body_rate), ("hinge_sweep", hinge_sweep),
                        ("settle_time", settle_time), ("torque_limit", torque_limit),
                        ("log_period", log_period), ("bang_bang_torque", bang_bang_torque)):
        if value is not None:
            field = "torque_limit" if name == "bang_bang_torque" else name
            check(field, abs(value) if name == "bang_bang_torque" else value, name=name,
                  error=ControllerConfigurationError)
    settle_time = duration / 4 if settle_time is None else settle_time
    t_final = duration + settle_time
    if log_period is None:
        log_period = 0.0
    if not (math.isfinite(log_period) and log_period >= 0):
        raise ControllerConfigurationError(f"log_period = {log_period}: accepted range >= 0 s "
                                           "(0 logs every integrator step)", field="log_period")
    simulator_config = simulator_config or maneuver_simulator_config()
    plan = plan_maneuver(params, controller=controller, dtheta=dtheta, duration=duration, q0=q0,
                         theta0=theta0, body_rate=body_rate, hinge_sweep=hinge_sweep, gains=gains,
                         bang_bang_torque=bang_bang_torque, model_params=model_params)
    return run_plan(params, plan, torque_limit=torque_limit, model_params=model_params,
                    gravity=gravity, log_period=log_period, t_final=t_final,
                    simulator_config=simulator_config, meshcat=meshcat, reuse=reuse, motor=motor,
                    hinge=hinge)
