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

Conventions: SI units; x forward, z up; theta > 0 nose-up; hinge q relative to the body, 0
straight back, +pi/2 straight down.
"""

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_tail.drake.controllers import Gains, gains_for_duration
from drake_tail.drake.diagrams import (
    build_template_diagram,
    cached_template_diagram,
    default_simulator_config,
    set_design,
)
from drake_tail.drake.maneuver import collect_result, plan_maneuver
from drake_tail.drake.sensing import Measurement, initialize_measurement
from drake_tail.model.cheetah import default_hinge_start
from drake_tail.model.flight_phase import (
    DEFAULT_COM_HEIGHT,
    DEFAULT_FORWARD_SPEED,
    DEFAULT_TAIL_RANGE,
    DEFAULT_TOLERANCE,
    GRAVITY,
    FlightError,
    flight_time,
    get_phase,
)
from drake_tail.model.params import TemplateParams, paper_tail

__all__ = ["CONTROLLER_TORQUE_CLAMP", "FlightScenario", "FlightResult", "flight_measurement",
           "simulate_flight"]

#: The body-angle controller's own torque clamp (its ``singular_torque`` default) [N m].
CONTROLLER_TORQUE_CLAMP = 1e3


# ============================================================================ scenario
@dataclass
class FlightScenario:
    """Every input of one flight (SI units, radians). ``None`` fields take the documented default.

    Attributes:
        params: the plant's design (default: the paper's tail, r = 0.4 m).
        controller_params: the controller's model (default ``params``: a perfect model).
        phase: a :data:`PHASES` name giving flight time and lift-off rate, or ``None`` (then
            ``body_rate`` and ``vz`` are required).
        body_rate: lift-off pitch rate [rad/s] (default: the phase's omega).
        vx: lift-off CoM forward speed [m/s].
        vz: lift-off CoM vertical speed [m/s] (default: g dt / 2 of the phase).
        com_height: lift-off CoM height z0 [m]. touchdown_height: touchdown CoM height [m]
            (default z0).
        theta0: lift-off pitch [rad]. touchdown_pitch: desired pitch at touchdown [rad]
            (default theta0).
        q0: lift-off hinge angle [rad] (default :func:`default_hinge_start`).
        q_min, q_max: hinge range [rad] for ``hinge_in_range`` (default :data:`DEFAULT_TAIL_RANGE`
            for a tail, unbounded for a wheel); ``-inf``/``inf`` for none.
        control_rate: controller rate [Hz]; ``None`` for continuous-time control.
        noise: std of the angle measurement noise [rad] (>= 0).
        rate_noise_scale: rate noise std / angle noise std [1/s] (default wn = sqrt(kp)).
        delay: measurement delay [s] (a whole number of control periods).
        torque_limit: hinge effort limit [N m] (``None``: unlimited).
        liftoff_rate_error: relative error of the true lift-off rate w.r.t. the planned one.
        seed: noise seed (uint32).
        gains: PD gains (default :func:`~drake_tail.drake.controllers.gains_for_duration` of the
            flight time).
        touchdown_detection: ``"exact"`` (simulate to the parabola's touchdown time) or
            ``"witness"`` (stop at the zero of a witness function CoM z - touchdown height).
        log_period: logging period [s] (default flight time / 2000).
    """

    params: TemplateParams = field(default_factory=paper_tail)
    controller_params: "TemplateParams | None" = None
    phase: "str | None" = "extended"
    body_rate: "float | None" = None
    vx: float = DEFAULT_FORWARD_SPEED
    vz: "float | None" = None
    com_height: float = DEFAULT_COM_HEIGHT
    touchdown_height: "float | None" = None
    theta0: float = 0.0
    touchdown_pitch: "float | None" = None
    q0: "float | None" = None
    q_min: "float | None" = None
    q_max: "float | None" = None
    control_rate: "float | None" = None
    noise: float = 0.0
    rate_noise_scale: "float | None" = None
    delay: float = 0.0
    torque_limit: "float | None" = None
    liftoff_rate_error: float = 0.0
    seed: int = 0
    gains: "Gains | None" = None
    touchdown_detection: str = "exact"
    log_period: "float | None" = None

    def replace(self, **changes) -> "FlightScenario":
        return dataclasses.replace(self, **changes)

    def resolved(self) -> "FlightScenario":
        """A copy with every default filled in and every input checked.

        Raises:
            FlightError: naming the first bad input.
        """
        s = dataclasses.replace(self)
        s.params = s.params.replace()
        s.params.validate()
        s.controller_params = (s.params.replace() if s.controller_params is None
                               else s.controller_params.replace())
        s.controller_params.validate()
        if s.controller_params.appendage != s.params.appendage:
            raise FlightError("controller_params: the controller's model must be the same "
                              f"appendage as the plant ({s.params.appendage})",
                              field="controller_params")
        phase = get_phase(s.phase) if s.phase is not None else None
        if s.body_rate is None:
            if phase is None:
                raise FlightError("body_rate: required when no phase is given", field="body_rate")
            s.body_rate = phase.body_rate
        if s.vz is None:
            if phase is None:
                raise FlightError("vz: required when no phase is given", field="vz")
            s.vz = phase.liftoff_vertical_speed()
        if s.touchdown_height is None:
            s.touchdown_height = s.com_height
        if s.touchdown_pitch is None:
            s.touchdown_pitch = s.theta0
        if s.q0 is None:
            s.q0 = default_hinge_start(s.params, s.body_rate)
        default_range = (DEFAULT_TAIL_RANGE if s.params.appendage == "tail"
                         else (-math.inf, math.inf))
        s.q_min = default_range[0] if s.q_min is None else float(s.q_min)
        s.q_max = default_range[1] if s.q_max is None else float(s.q_max)
        for name in ("body_rate", "vx", "vz", "com_height", "touchdown_height", "theta0",
                     "touchdown_pitch", "q0", "liftoff_rate_error"):
            value = getattr(s, name)
            if not math.isfinite(value):
                raise FlightError(f"{name} = {value}: must be finite", field=name)
            setattr(s, name, float(value))
        if not s.q_min < s.q_max or math.isnan(s.q_min) or math.isnan(s.q_max):
            raise FlightError(f"hinge range [{s.q_min:g}, {s.q_max:g}] rad: need q_min < q_max",
                              field="q_min")
        if not s.q_min <= s.q0 <= s.q_max:
            raise FlightError(f"q0 = {s.q0:g} rad: outside the hinge range "
                              f"[{s.q_min:g}, {s.q_max:g}] rad", field="q0")
        if s.control_rate is not None and not (math.isfinite(s.control_rate)
                                               and s.control_rate > 0):
            raise FlightError(f"control_rate = {s.control_rate}: accepted range > 0 Hz "
                              "(or None for continuous-time control)", field="control_rate")
        if not (math.isfinite(s.noise) and s.noise >= 0):
            raise FlightError(f"noise = {s.noise}: accepted range >= 0 rad", field="noise")
        if s.rate_noise_scale is not None and not (math.isfinite(s.rate_noise_scale)
                                                   and s.rate_noise_scale >= 0):
            raise FlightError(f"rate_noise_scale = {s.rate_noise_scale}: accepted range >= 0 1/s",
                              field="rate_noise_scale")
        if not (math.isfinite(s.delay) and s.delay >= 0):
            raise FlightError(f"delay = {s.delay}: accepted range >= 0 s", field="delay")
        if s.delay > 0:
            if s.control_rate is None:
                raise FlightError("delay: a measurement delay needs a control rate "
                                  "(it is a whole number of control periods)", field="delay")
            steps = s.delay * s.control_rate
            if abs(steps - round(steps)) > 1e-6:
                raise FlightError(f"delay = {s.delay:g} s: not a whole number of control periods "
                                  f"({1.0 / s.control_rate:g} s)", field="delay")
        if s.torque_limit is not None and not (math.isfinite(s.torque_limit)
                                               and s.torque_limit > 0):
            raise FlightError(f"torque_limit = {s.torque_limit}: accepted range > 0 N m (or None)",
                              field="torque_limit")
        if not (isinstance(s.seed, (int, np.integer)) and 0 <= int(s.seed) < 2 ** 32):
            raise FlightError(f"seed = {s.seed!r}: accepted range 0 .. 2^32 - 1 (an integer)",
                              field="seed")
        s.seed = int(s.seed)
        if s.touchdown_detection not in ("exact", "witness"):
            raise FlightError(f"touchdown_detection: {s.touchdown_detection!r}; accepted: "
                              "'exact' or 'witness'", field="touchdown_detection")
        if s.log_period is not None and not (math.isfinite(s.log_period) and s.log_period > 0):
            raise FlightError(f"log_period = {s.log_period}: accepted range > 0 s",
                              field="log_period")
        flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)  # raises if no touchdown
        return s

    @property
    def flight_time(self) -> float:
        """The exact touchdown time of the parabola [s] (:func:`flight_time`)."""
        s = self.resolved()
        return flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)

    def as_row(self) -> dict:
        """The inputs as a flat dict (plant parameters ``plant_*``, controller ``ctrl_*``),
        resolved (as given when they do not resolve)."""
        try:
            s = self.resolved()
        except FlightError:
            s = self
        row = {"appendage": s.params.appendage}
        for key, value in s.params.as_dict().items():
            if key != "appendage":
                row[f"plant_{key}"] = value
        for key, value in (s.controller_params or s.params).as_dict().items():
            if key != "appendage":
                row[f"ctrl_{key}"] = value
        for f in dataclasses.fields(s):
            if f.name in ("params", "controller_params", "gains"):
                continue
            row[f.name] = getattr(s, f.name)
        gains = s.gains
        if gains is None and s is not self:
            gains = gains_for_duration(flight_time(s.vz, z0=s.com_height,
                                                   z_td=s.touchdown_height))
        row["kp"], row["kv"] = (gains.kp, gains.kv) if gains is not None else (None, None)
        return row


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
        s = self.scenario
        return bool(s.q_min <= self.hinge_min and self.hinge_max <= s.q_max)

    @property
    def peak_torque(self) -> float:
        return float(np.max(np.abs(self.applied_torque)))

    @property
    def peak_motor_speed(self) -> float:
        return float(max(np.max(np.abs(self.qdot)), abs(self.touchdown_state["qdot"])))

    @property
    def saturated(self) -> bool:
        limit = self.scenario.torque_limit
        return bool(limit is not None
                    and np.any(np.abs(self.commanded_torque) > limit * (1 + 1e-12)))

    def success(self, tolerance: float = DEFAULT_TOLERANCE) -> bool:
        """|touchdown pitch error| < ``tolerance`` [rad] and the hinge stayed in range."""
        return bool(abs(self.touchdown_pitch_error) < tolerance and self.hinge_in_range)

    def summary(self) -> dict:
        """The outputs of ``drake-tail flight --json`` (radians, rad/s, N m, m, s)."""
        s, td = self.scenario, self.touchdown_state
        return {
            "phase": s.phase,
            "appendage": s.params.appendage,
            "flight_time": self.flight_time,
            "touchdown_time": self.touchdown_time,
            "touchdown_pitch_error": self.touchdown_pitch_error,
            "touchdown_pitch": td["theta"],
            "touchdown_body_rate": td["thetadot"],
            "touchdown_hinge_angle": td["q"],
            "touchdown_hinge_rate": td["qdot"],
            "touchdown_com_height": td["com_z"],
            "hinge_in_range": self.hinge_in_range,
            "hinge_min": self.hinge_min,
            "hinge_max": self.hinge_max,
            "q_min": s.q_min,
            "q_max": s.q_max,
            "peak_torque": self.peak_torque,
            "peak_commanded_torque": float(np.max(np.abs(self.commanded_torque))),
            "peak_motor_speed": self.peak_motor_speed,
            "torque_limit": s.torque_limit,
            "saturated": self.saturated,
            "controller_clamped": bool(np.max(np.abs(self.commanded_torque))
                                       >= CONTROLLER_TORQUE_CLAMP * (1 - 1e-12)),
            "initial_momentum": self.h0,
            "momentum_drift": float(np.max(np.abs(self.momentum - self.momentum[0]))),
            "natural_rotation": s.body_rate * (1 + s.liftoff_rate_error) * self.flight_time,
            "control_rate": s.control_rate,
            "noise": s.noise,
            "delay": s.delay,
            "wall_time": self.wall_time,
        }

    def as_row(self) -> dict:
        """Inputs (:meth:`FlightScenario.as_row`) and outputs (:meth:`summary`) in one flat dict."""
        row = self.scenario.as_row()
        for key, value in self.summary().items():
            if key not in row:
                row[key] = value
        return row


def flight_measurement(s: FlightScenario) -> Measurement:
    """The measurement chain of a resolved scenario ``s``."""
    period = None if s.control_rate is None else 1.0 / s.control_rate
    gains = s.gains or gains_for_duration(flight_time(s.vz, z0=s.com_height,
                                                      z_td=s.touchdown_height))
    rate_scale = math.sqrt(gains.kp) if s.rate_noise_scale is None else s.rate_noise_scale
    return Measurement(
        control_period=period,
        noise_std=(s.noise, s.noise, s.noise * rate_scale, s.noise * rate_scale),
        delay_steps=int(round(s.delay * s.control_rate)) if s.delay > 0 else 0)


def simulate_flight(scenario: "FlightScenario | None" = None, *, meshcat=None,
                    simulator_config=None, reuse: bool = False, **overrides) -> FlightResult:
    """Simulate one flight phase on the URDF plant with gravity (see the module docstring).

    Args:
        scenario: the inputs (default ``FlightScenario()``: the extended flight phase of Table I
            with the paper's tail, perfect model, continuous control, no noise).
        meshcat: a Meshcat instance: adds a MeshcatVisualizer and records the flight.
        simulator_config: Drake SimulatorConfig (default
            :func:`drake_tail.drake.diagrams.default_simulator_config`).
        reuse: fly on this process's cached Diagram for the scenario's structure (appendage,
            torque limit, logging period, measurement chain, touchdown detection) with the
            designs and the plan written into a fresh Context (the same numbers, no URDF parse):
            for studies of many flights.
        **overrides: fields of :class:`FlightScenario` to change.

    Returns:
        :class:`FlightResult`.

    Raises:
        FlightError: bad inputs.
    """
    s = (scenario or FlightScenario()).replace(**overrides).resolved()
    if reuse and meshcat is not None:
        raise FlightError("reuse: a recorded (meshcat) flight builds its own Diagram",
                          field="reuse")
    params, ctrl = s.params, s.controller_params
    t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
    gains = s.gains or gains_for_duration(t_td)
    plan = plan_maneuver(params, controller="body-angle", dtheta=s.touchdown_pitch - s.theta0,
                         duration=t_td, q0=s.q0, theta0=s.theta0, body_rate=s.body_rate,
                         gains=gains, model_params=ctrl)
    true_rate = s.body_rate * (1.0 + s.liftoff_rate_error)
    h0 = float(params.M11(s.q0) * true_rate)
    witness = s.touchdown_detection == "witness"
    options = dict(controller="body-angle", torque_limit=s.torque_limit, gravity=True,
                   log_period=s.log_period or t_td / 2000.0, measurement=flight_measurement(s),
                   singular_torque=CONTROLLER_TORQUE_CLAMP, name="drake_tail_flight")
    if reuse:
        built = cached_template_diagram(params.appendage, touchdown=witness, **options)
        root = built.diagram.CreateDefaultContext()
        set_design(built.controlled, root, params=params, model_params=ctrl, gains=gains,
                   trajectory=plan.trajectory)
        simulator = Simulator(built.diagram, root)
    else:
        built = build_template_diagram(
            params, gains=gains, trajectory=plan.trajectory, model_params=ctrl,
            touchdown_height=s.touchdown_height if witness else None, meshcat=meshcat,
            **options)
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
    simulator.Initialize()
    start = time.perf_counter()
    if detector is None:
        simulator.AdvanceTo(t_td)
    else:
        status = simulator.AdvanceTo(1.5 * t_td + 0.05)
        if detector.touchdown_time(detector.GetMyContextFromRoot(root)) is None:
            raise FlightError(f"the witness function did not detect touchdown "
                              f"({status.FormatMessage()})")
    wall = time.perf_counter() - start
    built.diagram.ForcedPublish(root)  # a last log sample at touchdown
    if built.visualizer is not None:
        built.visualizer.StopRecording()
        built.visualizer.PublishRecording()

    maneuver = collect_result(controlled, root, plan=plan, params=params,
                              torque_limit=s.torque_limit, wall_time=wall)
    times = maneuver.time
    keep = np.concatenate([np.diff(times) > 0, [True]])  # drop a duplicate final sample
    momentum_log = controlled.momentum_logger.FindLog(root).data().T[keep]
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
        com=momentum_log[:, 1:3], com_velocity=momentum_log[:, 3:5],
        momentum=maneuver.momentum[keep], theta_desired=maneuver.desired[keep, 0],
        commanded_torque=maneuver.commanded_torque[keep],
        applied_torque=maneuver.applied_torque[keep],
        touchdown_state=touchdown_state, liftoff_com=p0, liftoff_com_velocity=v0,
        wall_time=wall)
