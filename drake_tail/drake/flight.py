"""The whole flight phase: ballistic flight with gravity, touchdown and a sampled control loop
(beyond the paper; Table I gives the phases, :mod:`drake_tail.model.flight_phase` the parabola).

**Scenario.** The URDF plant (:func:`drake_tail.drake.plant.make_plant`, gravity on) leaves the
ground with its system CoM at height ``com_height`` moving at ``(vx, vz)``, body pitch ``theta0``
at rate ``body_rate`` and the hinge at rest at ``q0``, so the angular momentum about the CoM is
``h0 = M11(q0) * body_rate`` (eq. 3). The CoM then follows the parabola and touches down when it
comes back to ``touchdown_height`` at :func:`~drake_tail.model.flight_phase.flight_time`. During
the flight the body-angle controller (eq. 19,
:class:`~drake_tail.drake.controllers.BodyAngleController`) tracks the quintic that starts at
``theta0`` with rate ``body_rate`` and ends *at rest* at the touchdown pitch (default ``theta0``:
cancel the phase's rotation) at ``t_td``. With ``h0 != 0`` the appendage then has to carry all
of the momentum at touchdown, ``qdot_td = h0 / M12(q_td)`` (eq. 20).

**Control loop**: the measurement chain of :mod:`drake_tail.drake.sensing` (wired by
:func:`drake_tail.drake.diagrams.add_controlled_template`)::

    plant state --(+ noise)--(DiscreteTimeDelay)--> controller --(ZeroOrderHold)--> plant actuation

* ``control_rate`` [Hz]: ``None`` is continuous-time control; otherwise the torque is sampled
  and held at period 1/rate, first sample at t = 0.
* ``noise`` [rad]: standard deviation of Gaussian noise added to the measured theta and q; the
  measured rates thetadot, qdot get ``noise * rate_noise_scale`` [rad/s] with the default scale the
  loop's natural frequency ``wn = kp^0.5`` [1/s] (rates estimated from the angles through a filter
  of the loop's bandwidth amplify the angle noise by ~wn). The noise is drawn at the control rate
  (1 kHz under continuous control), seeded with ``seed`` (runs are bitwise reproducible).
* ``delay`` [s]: the measurement reaches the controller ``delay`` later (a whole number of
  control periods; before lift-off the sensor read the lift-off state).
* ``torque_limit`` [N m]: written into the URDF effort limit; Drake clamps the actuation, and the
  applied torque is logged from the plant's ``net_actuation`` port.
* Model error: the controller uses ``controller_params`` (default: the plant's ``params``).
  ``liftoff_rate_error`` (relative) makes the true lift-off rate ``body_rate (1 + error)`` while the
  plan still starts at ``body_rate``.

The body-angle controller clamps its torque at :data:`CONTROLLER_TORQUE_CLAMP` (1000 N m;
``controller_clamped`` in the summary): with large noise the peak torque sits there. Touchdown is
either the exact parabola time or the zero of a witness function
(:class:`~drake_tail.drake.sensing.TouchdownDetector`, which records the time in its state).

Logs: a log sample at a sampling instant ``t_k`` shows the torque held up to ``t_k`` (Drake
publishes before the discrete update at ``t_k``); the ``touchdown_*`` values are read from the
context at touchdown.

**The user's robot** (:meth:`FlightScenario.from_robot`, ``simulate_flight(robot=...)``): its
design, its motor (gearbox and rotor in the plant, the envelope in a
:class:`~drake_tail.drake.motor.MotorSystem` before it; the controller's model carries the
reflected inertia) and its hinge range (``hinge_enforce``: a joint limit of a discrete plant).
The lift-off state is the phase's, or ``time_of_flight`` (which sets vz), ``vz``, ``body_rate``
and ``theta0`` (a lift-off pitch error to correct, with ``touchdown_pitch`` the target). With
``maneuver_time`` shorter than the flight the quintic reaches the target at rest at that time and
the plan then holds the attitude until touchdown (with h0 != 0 the appendage keeps carrying the
momentum, so a tail may run into its stops).

**Success** (:meth:`FlightResult.success`): |touchdown pitch error| < ``tolerance``,
|touchdown body rate| < ``rate_tolerance``, the torque asked for never left the motor's envelope
(or the URDF effort limit: nothing was clipped) and the hinge stayed in its range;
:meth:`FlightResult.failure_causes` names the criteria a flight failed.

Conventions: SI units; x forward, z up; theta > 0 nose-up; hinge q relative to the body, 0
straight back, +pi/2 straight down.
"""

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from drake_tail.drake.controllers import gains_for_duration
from drake_tail.drake.diagrams import (
    build_template_diagram,
    cached_template_diagram,
    default_simulator_config,
    set_design,
)
from drake_tail.drake.estimator import Estimator, unit_torque_response
from drake_tail.drake.flight_scenario import (
    CONTROLLER_TORQUE_CLAMP,
    DEFAULT_RATE_TOLERANCE,
    FlightScenario,
)
from drake_tail.drake.maneuver import collect_result, plan_maneuver
from drake_tail.drake.motor import CLIP_REPORT_RTOL, MOTOR_STATE_NAMES, electrical_energy
from drake_tail.drake.sensing import Measurement, initialize_measurement
from drake_tail.drake.step_budget import budget_error, budget_monitor, error_line
from drake_tail.model.actuator import exceeds_envelope
from drake_tail.model.flight_phase import (
    DEFAULT_TOLERANCE,
    GRAVITY,
    FlightError,
    flight_time,
)
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot import Robot
from drake_tail.model.robot_hardware import HINGE_RANGE_TOL

__all__ = ["DIVERGED_RATE", "FAILURE_CAUSES", "FLIGHT_UNITS", "FlightResult", "flight_estimator",
           "flight_measurement", "simulate_flight"]

#: A body or hinge rate [rad/s] beyond which a flight's closed loop has diverged (100 x the
#: largest lift-off body rate accepted, far beyond any tail or wheel motor): the Drake flight
#: stops there with a :class:`FlightError`, where Drake's error control would take ever smaller
#: steps through the runaway (minutes for an unstable 250 Hz loop with 8 ms delay).
DIVERGED_RATE = 1e4

#: The failure causes :meth:`FlightResult.failure_causes` reports.
FAILURE_CAUSES = ("pitch", "body_rate", "motor", "hinge")

#: Units of the numeric fields of :meth:`FlightResult.summary` (the ``units`` block of --json).
FLIGHT_UNITS = {
    "flight_time": "s", "touchdown_time": "s", "maneuver_time": "s",
    "touchdown_pitch_error": "rad", "touchdown_pitch": "rad", "touchdown_body_rate": "rad/s",
    "touchdown_hinge_angle": "rad", "touchdown_hinge_rate": "rad/s", "touchdown_com_height": "m",
    "hinge_min": "rad", "hinge_max": "rad", "q_min": "rad", "q_max": "rad", "peak_torque": "N m",
    "peak_commanded_torque": "N m", "peak_shaft_torque": "N m", "peak_hinge_rate": "rad/s",
    "peak_rotor_speed": "rad/s", "torque_limit": "N m",
    "initial_momentum": "kg m^2/s", "momentum_drift": "kg m^2/s", "natural_rotation": "rad",
    "control_rate": "Hz", "noise": "rad", "delay": "s", "wall_time": "s", "gear_ratio": "1",
    "reflected_inertia": "kg m^2", "peak_current": "A", "energy": "J", "tolerance": "rad",
    "rate_tolerance": "rad/s", "body_rate": "rad/s", "vz": "m/s",
}


# ============================================================================ result
@dataclass
class FlightResult:
    """Time series (numpy arrays, SI units) and summary of one flight.

    The ``touchdown_*`` values are read from the plant's context at the touchdown time (not from
    the logs); the peaks and the hinge range check use the logs (period ``log_period``) and the
    touchdown state.
    """

    scenario: FlightScenario  # resolved
    flight_time: float  # exact parabola [s]
    touchdown_time: float  # when the simulation stopped [s] (= flight_time unless witness)
    h0: float  # true angular momentum about the CoM [kg m^2/s]
    time: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    thetadot: np.ndarray
    qdot: np.ndarray
    com: np.ndarray  # (N, 2) system CoM [x, z]
    com_velocity: np.ndarray  # (N, 2)
    momentum: np.ndarray
    theta_desired: np.ndarray
    commanded_torque: np.ndarray  # torque reaching the plant's input (after the ZOH)
    applied_torque: np.ndarray  # after Drake's clamp to the effort limit
    touchdown_state: dict  # theta, thetadot, q, qdot, com_x, com_z, com_xdot, com_zdot
    liftoff_com: np.ndarray  # system CoM [x, z] at lift-off (Drake's read-out) [m]
    liftoff_com_velocity: np.ndarray  # [m/s]
    wall_time: float = 0.0
    motor_state: "np.ndarray | None" = None  # (N, 8), columns MOTOR_STATE_NAMES (with a motor)

    # ---------------------------------------------------------------- summary values
    @property
    def touchdown_pitch_error(self) -> float:
        return self.touchdown_state["theta"] - self.scenario.touchdown_pitch

    @property
    def hinge_min(self) -> float:
        return float(min(np.min(self.q), self.touchdown_state["q"]))

    @property
    def hinge_max(self) -> float:
        return float(max(np.max(self.q), self.touchdown_state["q"]))

    @property
    def hinge_in_range(self) -> bool:
        """The hinge stayed in ``[q_min, q_max]`` (within
        :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL` [rad] of an enforced range,
        whose stops are stiff, not rigid)."""
        s = self.scenario
        tol = HINGE_RANGE_TOL if s.hinge_enforce else 0.0
        return bool(s.q_min - tol <= self.hinge_min and self.hinge_max <= s.q_max + tol)

    @property
    def hinge_stop_hit(self) -> bool:
        """An enforced stop was reached (within
        :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL`)."""
        s = self.scenario
        return bool(s.hinge_enforce and (self.hinge_min <= s.q_min + HINGE_RANGE_TOL
                                         or self.hinge_max >= s.q_max - HINGE_RANGE_TOL))

    @property
    def gear_ratio(self) -> float:
        return 1.0 if self.scenario.motor is None else self.scenario.motor.gear_ratio

    @property
    def peak_torque(self) -> float:
        return float(np.max(np.abs(self.applied_torque)))

    @property
    def peak_hinge_rate(self) -> float:
        """Largest |qdot| [rad/s] over the logs and the touchdown state."""
        return float(max(np.max(np.abs(self.qdot)), abs(self.touchdown_state["qdot"])))

    @property
    def peak_rotor_speed(self) -> float:
        """Largest motor shaft speed gear_ratio x |qdot| [rad/s]."""
        return self.gear_ratio * self.peak_hinge_rate

    @property
    def saturated(self) -> bool:
        limit = self.scenario.torque_limit
        return bool(limit is not None
                    and np.any(np.abs(self.commanded_torque) > limit * (1 + 1e-12)))

    @property
    def motor_envelope_exceeded(self) -> bool:
        """The torque asked for left the motor's envelope at the measured speed (it was clipped,
        by more than :data:`~drake_tail.drake.motor.CLIP_REPORT_RTOL` of the hinge stall torque)
        at a logged sample, or exceeded the URDF effort limit."""
        motor = self.scenario.motor
        clipped = motor is not None and bool(
            np.any(exceeds_envelope(motor, self.commanded_torque, self.qdot,
                                    rtol=CLIP_REPORT_RTOL)))
        return clipped or self.saturated

    @property
    def energy(self) -> "float | None":
        """Electrical energy drawn during the flight [J] (``None`` without electrical keys)."""
        motor = self.scenario.motor
        if motor is None or not motor.has_electrical or self.motor_state is None:
            return None
        return electrical_energy(self.time,
                                 self.motor_state[:, MOTOR_STATE_NAMES.index("electrical_power")])

    def failure_causes(self, tolerance: float = DEFAULT_TOLERANCE,
                       rate_tolerance: float = DEFAULT_RATE_TOLERANCE) -> tuple:
        """The :data:`FAILURE_CAUSES` this flight fails: ``"pitch"`` (|touchdown pitch error| >=
        ``tolerance`` [rad]), ``"body_rate"`` (|touchdown body rate| >= ``rate_tolerance``
        [rad/s]), ``"motor"`` (:attr:`motor_envelope_exceeded`), ``"hinge"`` (out of range)."""
        causes = []
        if not abs(self.touchdown_pitch_error) < tolerance:
            causes.append("pitch")
        if not abs(self.touchdown_state["thetadot"]) < rate_tolerance:
            causes.append("body_rate")
        if self.motor_envelope_exceeded:
            causes.append("motor")
        if not self.hinge_in_range:
            causes.append("hinge")
        return tuple(causes)

    def success(self, tolerance: float = DEFAULT_TOLERANCE,
                rate_tolerance: float = DEFAULT_RATE_TOLERANCE) -> bool:
        """No :meth:`failure_causes`: pitch error and body rate at touchdown within tolerance,
        nothing clipped, the hinge in range."""
        return not self.failure_causes(tolerance, rate_tolerance)

    def timeseries(self) -> dict:
        """The time history as columns for :func:`drake_tail.io.timeseries.write_timeseries`
        (SI units)."""
        columns = {"time": self.time, "theta": self.theta, "q": self.q,
                   "thetadot": self.thetadot, "qdot": self.qdot,
                   "theta_desired": self.theta_desired, "torque_request": self.commanded_torque,
                   "torque_applied": self.applied_torque,
                   "rotor_speed": self.gear_ratio * self.qdot,
                   "com_x": self.com[:, 0], "com_z": self.com[:, 1]}
        motor = self.scenario.motor
        if motor is not None and motor.has_electrical and self.motor_state is not None:
            for name in ("current", "voltage", "electrical_power", "copper_loss"):
                columns[name] = self.motor_state[:, MOTOR_STATE_NAMES.index(name)]
        return columns

    def summary(self, tolerance: float = DEFAULT_TOLERANCE,
                rate_tolerance: float = DEFAULT_RATE_TOLERANCE) -> dict:
        """The outputs of ``drake-tail flight --json`` (SI: radians, rad/s, N m, m, s; the
        ``units`` block names each)."""
        s, td = self.scenario, self.touchdown_state
        causes = self.failure_causes(tolerance, rate_tolerance)
        current = None
        if self.energy is not None:
            current = float(np.max(np.abs(
                self.motor_state[:, MOTOR_STATE_NAMES.index("current")])))
        return {
            "phase": s.phase,
            "appendage": s.params.appendage,
            "flight_time": self.flight_time,
            "maneuver_time": s.maneuver_time,
            "touchdown_time": self.touchdown_time,
            "touchdown_pitch_error": self.touchdown_pitch_error,
            "touchdown_pitch": td["theta"],
            "touchdown_body_rate": td["thetadot"],
            "touchdown_hinge_angle": td["q"],
            "touchdown_hinge_rate": td["qdot"],
            "touchdown_com_height": td["com_z"],
            "hinge_in_range": self.hinge_in_range,
            "hinge_range_exceeded": not self.hinge_in_range,
            "hinge_range_enforced": s.hinge_enforce,
            "hinge_stop_hit": self.hinge_stop_hit,
            "hinge_min": self.hinge_min,
            "hinge_max": self.hinge_max,
            "q_min": s.q_min,
            "q_max": s.q_max,
            "peak_torque": self.peak_torque,
            "peak_commanded_torque": float(np.max(np.abs(self.commanded_torque))),
            "peak_shaft_torque": self.peak_torque / self.gear_ratio,
            "peak_hinge_rate": self.peak_hinge_rate,
            "peak_rotor_speed": self.peak_rotor_speed,
            "torque_limit": s.torque_limit,
            "saturated": self.saturated,
            "motor": None if s.motor is None else dataclasses.asdict(s.motor),
            "gear_ratio": self.gear_ratio,
            "reflected_inertia": float(s.params.Jr),
            "motor_envelope_exceeded": self.motor_envelope_exceeded,
            "peak_current": current,
            "energy": self.energy,
            "controller_clamped": bool(np.max(np.abs(self.commanded_torque))
                                       >= CONTROLLER_TORQUE_CLAMP * (1 - 1e-12)),
            "initial_momentum": self.h0,
            "momentum_drift": float(np.max(np.abs(self.momentum - self.momentum[0]))),
            "natural_rotation": ((s.body_rate * (1 + s.liftoff_rate_error)
                                  + s.liftoff_rate_offset) * self.flight_time),
            "control_rate": s.control_rate,
            "noise": s.noise,
            "delay": s.delay,
            "wall_time": self.wall_time,
            "tolerance": tolerance,
            "rate_tolerance": rate_tolerance,
            "success": not causes,
            "failure_causes": list(causes),
            "units": dict(FLIGHT_UNITS),
        }

    def as_row(self) -> dict:
        """Inputs (:meth:`FlightScenario.as_row`) and outputs (:meth:`summary`, without its
        ``units`` block and ``wall_time``, so that a seeded table is reproducible bit for bit;
        ``failure_causes`` joined by ``+``) in one flat dict."""
        row = self.scenario.as_row()
        for key, value in self.summary().items():
            if key in ("units", "wall_time") or key in row:
                continue
            row[key] = "+".join(value) if key == "failure_causes" else value
        return row


def _divergence_monitor(diagram, plant, model, record: dict):
    """A Simulator monitor ending the flight (``EventStatus.Failed``) once the body or hinge
    rate exceeds :data:`DIVERGED_RATE`; ``record`` receives the rate and its name."""
    indices = model.state_indices()

    def monitor(root):
        state = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root))
        for name, index in (("thetadot", indices[6]), ("qdot", indices[7])):
            rate = abs(float(state[index]))
            if not rate <= DIVERGED_RATE:  # NaN too
                record.update(name=name, rate=rate)
                return EventStatus.Failed(diagram, "diverged")
        return EventStatus.Succeeded()
    return monitor


def _integration_failure(err, s: FlightScenario, params: TemplateParams, t: float) -> FlightError:
    """The error for a flight Drake could not integrate: with a D* singularity in the design
    (I1 + mu l^2 < mu r l, docs/errata.md item 4) the body-angle controller's path crossed it
    (``field="l"``); otherwise the inputs and Drake's message."""
    inputs = (f"phase body rate {s.body_rate:.6g} rad/s, q0 = {s.q0:.6g} rad; {params.appendage} "
              f"m1 = {params.m1:g} kg, r = {params.r:g} m, l = {params.l:g} m")
    if params.has_body_angle_singularity:
        angles = ", ".join(f"{q:.4g}" for q in params.singular_hinge_angles())
        return FlightError(
            f"l = {params.l:g}: the flight failed at t = {t:.6g} s: the hinge path crosses the "
            f"body-angle controller's D* singularity (M12(q) = 0 at q = {angles} rad, "
            f"docs/errata.md item 4; {inputs}); a tail with I1 + mu l^2 >= mu r l has none",
            field="l")
    first = error_line(err)
    return FlightError(f"the flight could not be integrated at t = {t:.6g} s ({inputs}): {first}")


def flight_estimator(s: FlightScenario) -> "Estimator | None":
    """The estimator of a resolved scenario ``s`` (``None`` without one): its settings and the
    Kalman filter's input matrix from the controller's model at rest at ``q0``."""
    spec = s.estimator
    if spec is None or spec.type == "none":
        return None
    response = (0.0, 0.0)  # the low-pass filter has no model (and a cached Diagram per setting)
    if spec.type == "kalman":
        response = tuple(float(v) for v in unit_torque_response(s.controller_params, s.q0))
    return Estimator(kind=spec.type, cutoff_hz=float(spec.cutoff_hz),
                     process_std=float(spec.process_std), unit_response=response)


def flight_measurement(s: FlightScenario) -> Measurement:
    """The measurement chain of a resolved scenario ``s`` (with its estimator)."""
    period = None if s.control_rate is None else 1.0 / s.control_rate
    gains = s.gains or gains_for_duration(s.maneuver_time)
    rate_scale = math.sqrt(gains.kp) if s.rate_noise_scale is None else s.rate_noise_scale
    return Measurement(
        estimator=flight_estimator(s),
        control_period=period,
        noise_std=(s.noise, s.noise, s.noise * rate_scale, s.noise * rate_scale),
        delay_steps=int(round(s.delay * s.control_rate)) if s.delay > 0 else 0,
        noise_duration=flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height))


def simulate_flight(scenario: "FlightScenario | None" = None, *, robot: "Robot | None" = None,
                    meshcat=None, simulator_config=None, reuse: bool = False,
                    wall_time: "float | None" = None, **overrides) -> FlightResult:
    """Simulate one flight phase on the URDF plant with gravity (see the module docstring).

    Args:
        scenario: the inputs (default ``FlightScenario()``: the extended flight phase of Table I
            with the paper's tail, perfect model, continuous control, no noise).
        robot: the user's robot (:meth:`FlightScenario.from_robot`; not with ``scenario``).
        meshcat: a Meshcat instance: adds a MeshcatVisualizer and records the flight.
        simulator_config: Drake SimulatorConfig (default
            :func:`drake_tail.drake.diagrams.default_simulator_config`).
        reuse: fly on this process's cached Diagram for the scenario's structure (appendage,
            torque limit, logging period, measurement chain, touchdown detection) with the
            designs and the plan written into a fresh Context (the same numbers, no URDF parse):
            for studies of many flights.
        wall_time: a wall-time guard [s] (``None``: only the step budget of
            :mod:`drake_tail.drake.step_budget`); past it the flight ends with
            :class:`~drake_tail.drake.step_budget.StepBudgetError`.
        **overrides: fields of :class:`FlightScenario` to change.

    Returns:
        :class:`FlightResult`.

    Raises:
        FlightError: bad inputs.
    """
    if robot is not None:
        if scenario is not None:
            raise FlightError("robot: give a scenario or a robot, not both", field="robot")
        scenario = FlightScenario.from_robot(robot)
    s = (scenario or FlightScenario()).replace(**overrides).resolved()
    if reuse and meshcat is not None:
        raise FlightError("reuse: a recorded (meshcat) flight builds its own Diagram",
                          field="reuse")
    params, ctrl = s.params, s.controller_params
    t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
    gains = s.gains or gains_for_duration(s.maneuver_time)
    plan = plan_maneuver(params, controller="body-angle", dtheta=s.touchdown_pitch - s.theta0,
                         duration=s.maneuver_time, q0=s.q0, theta0=s.theta0,
                         body_rate=s.body_rate, gains=gains, model_params=ctrl,
                         hold=max(t_td - s.maneuver_time, 0.0))
    hinge = s.hinge if s.hinge_enforce else None
    true_rate = s.body_rate * (1.0 + s.liftoff_rate_error) + s.liftoff_rate_offset
    h0 = float(params.M11(s.q0) * true_rate)
    witness = s.touchdown_detection == "witness"
    options = dict(controller="body-angle", torque_limit=s.torque_limit, gravity=True,
                   log_period=s.log_period or t_td / 2000.0, measurement=flight_measurement(s),
                   singular_torque=CONTROLLER_TORQUE_CLAMP, name="drake_tail_flight", hinge=hinge)
    if reuse:
        built = cached_template_diagram(params.appendage, touchdown=witness,
                                        motor=s.motor is not None, **options)
        root = built.diagram.CreateDefaultContext()
        set_design(built.controlled, root, params=params, model_params=ctrl, gains=gains,
                   trajectory=plan.trajectory, motor=s.motor)
        simulator = Simulator(built.diagram, root)
    else:
        built = build_template_diagram(
            params, gains=gains, trajectory=plan.trajectory, model_params=ctrl,
            touchdown_height=s.touchdown_height if witness else None, meshcat=meshcat,
            motor=s.motor, **options)
        simulator = Simulator(built.diagram)
        root = simulator.get_mutable_context()
    plant, model, controlled, detector = built.plant, built.model, built.controlled, built.detector
    gravity = plant.gravity_field().gravity_vector()
    if not np.allclose(gravity, [0.0, 0.0, -GRAVITY], rtol=0, atol=1e-12):
        raise FlightError(f"the plant's gravity {gravity} is not (0, 0, -{GRAVITY}) m/s^2, "
                          "which the touchdown time assumes")
    if detector is not None:
        detector_context = detector.GetMyMutableContextFromRoot(root)
        detector.set_design(detector_context, params)
        detector.set_touchdown_height(detector_context, s.touchdown_height)
    config = simulator_config or default_simulator_config()
    ApplySimulatorConfig(config, simulator)
    if detector is not None:
        root.SetAccuracy(config.accuracy)  # witness isolation reads the context's accuracy
    plant_context = plant.GetMyMutableContextFromRoot(root)
    model.set_state_with_momentum(plant_context, theta=s.theta0, q=s.q0, qdot=0.0, h0=h0,
                                  com_velocity=(s.vx, s.vz), params=params)
    # Place the system CoM (not the body's) at (0, com_height).
    offset = np.array([0.0, s.com_height]) - model.com_position(plant_context)
    model.base_joint.set_translation(plant_context, offset)
    initialize_measurement(controlled.chain, root, seed=s.seed,
                           state=plant.GetPositionsAndVelocities(plant_context),
                           torque_port=controlled.controller.torque_output,
                           torque_system=controlled.controller)
    p0 = model.com_position(plant_context)
    v0 = model.com_velocity(plant_context)

    if built.visualizer is not None:
        built.visualizer.StartRecording()
    diverged, budget = {}, {}
    t_end = t_td if detector is None else 1.5 * t_td + 0.05
    simulator.set_monitor(budget_monitor(
        simulator, built.diagram, t_final=t_end, control_rate=s.control_rate,
        log_period=options["log_period"], wall_time=wall_time,
        record=budget, inner=_divergence_monitor(built.diagram, plant, model, diverged)))
    simulator.Initialize()
    start = time.perf_counter()
    try:
        status = simulator.AdvanceTo(t_end)
    except RuntimeError as err:  # Drake's integrator gave up (minimum step, non-finite state)
        t = simulator.get_context().get_time()
        if budget.get("over"):
            raise budget_error(budget, t=t, t_final=t_end, wall_time=wall_time, params=params,
                               motor=s.motor, control_rate=s.control_rate,
                               gains=gains) from None
        if diverged and not params.has_body_angle_singularity:  # else: the D* crossing, below
            raise FlightError(
                f"the closed loop diverged: |{diverged['name']}| = {diverged['rate']:.6g} rad/s "
                f"> {DIVERGED_RATE:g} rad/s at t = {t:.6g} s (phase body rate "
                f"{s.body_rate:.6g} rad/s, control rate {s.control_rate} Hz, delay {s.delay:g} "
                f"s, noise {s.noise:g} rad; {params.appendage} m1 = {params.m1:g} kg, "
                f"r = {params.r:g} m, l = {params.l:g} m)") from None
        raise _integration_failure(err, s, params, t) from None
    if detector is not None:
        if detector.touchdown_time(detector.GetMyContextFromRoot(root)) is None:
            raise FlightError(f"the witness function did not detect touchdown "
                              f"({status.FormatMessage()})")
    wall = time.perf_counter() - start
    built.diagram.ForcedPublish(root)  # a last log sample at touchdown
    if built.visualizer is not None:
        built.visualizer.StopRecording()
        built.visualizer.PublishRecording()

    maneuver = collect_result(controlled, root, plan=plan, params=params,
                              torque_limit=s.torque_limit, wall_time=wall, motor=s.motor,
                              hinge=s.hinge)
    times = maneuver.time
    keep = np.concatenate([np.diff(times) > 0, [True]])  # drop a duplicate final sample
    td_state = model.state(plant_context)
    com_td, vcom_td = model.com_position(plant_context), model.com_velocity(plant_context)
    touchdown_state = {"theta": float(td_state[2]), "q": float(td_state[3]),
                       "thetadot": float(td_state[6]), "qdot": float(td_state[7]),
                       "com_x": float(com_td[0]), "com_z": float(com_td[1]),
                       "com_xdot": float(vcom_td[0]), "com_zdot": float(vcom_td[1])}
    return FlightResult(
        scenario=s, flight_time=t_td, touchdown_time=float(root.get_time()), h0=h0,
        time=times[keep], theta=maneuver.theta[keep], q=maneuver.q[keep],
        thetadot=maneuver.thetadot[keep], qdot=maneuver.qdot[keep],
        com=maneuver.com[keep], com_velocity=maneuver.com_velocity[keep],
        momentum=maneuver.momentum[keep], theta_desired=maneuver.desired[keep, 0],
        commanded_torque=maneuver.commanded_torque[keep],
        applied_torque=maneuver.applied_torque[keep],
        touchdown_state=touchdown_state, liftoff_com=p0, liftoff_com_velocity=v0,
        wall_time=wall,
        motor_state=None if maneuver.motor_state is None else maneuver.motor_state[keep])
