"""Every input of one flight phase as one typed record: :class:`FlightScenario` (the design,
the controller's model, the lift-off state, the flight and maneuver times, the sampled
control loop, the motor and the hinge range), with its validation and resolved defaults;
:func:`drake_tail.drake.flight.simulate_flight` flies it."""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from drake_tail.drake.controllers import Gains, gains_for_duration
from drake_tail.drake.plant import params_with_motor
from drake_tail.model import bounds
from drake_tail.model.actuator import Motor
from drake_tail.model.bounds import BOUNDS
from drake_tail.model.constants import DEFAULT_RATE_TOLERANCE
from drake_tail.model.flight_phase import (
    DEFAULT_COM_HEIGHT,
    DEFAULT_FORWARD_SPEED,
    DEFAULT_TAIL_RANGE,
    GRAVITY,
    FlightError,
    flight_time,
    get_phase,
)
from drake_tail.model.hinge_start import default_q0, preferred_q0, rotation_to_produce
from drake_tail.model.params import TemplateParams, paper_tail
from drake_tail.model.robot import Robot
from drake_tail.model.robot_design import EstimatorSpec
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["CONTROLLER_TORQUE_CLAMP", "DEFAULT_RATE_TOLERANCE", "FlightScenario",
           "estimator_row"]

#: The body-angle controller's own torque clamp (its ``singular_torque`` default) [N m].
CONTROLLER_TORQUE_CLAMP = 1e3


def estimator_row(spec: "EstimatorSpec | None") -> dict:
    """The estimator's settings as table cells (``estimator_type``, ``estimator_cutoff_hz``,
    ``estimator_process_std``; ``none`` and empty cells without one)."""
    if spec is None or spec.type == "none":
        return {"estimator_type": "none", "estimator_cutoff_hz": None,
                "estimator_process_std": None}
    return {"estimator_type": spec.type,
            "estimator_cutoff_hz": spec.cutoff_hz if spec.type == "lowpass" else None,
            "estimator_process_std": spec.process_std if spec.type == "kalman" else None}


@dataclass
class FlightScenario:
    """Every input of one flight (SI units, radians). ``None`` fields take the documented default.

    Attributes:
        params: the plant's design (default: the paper's tail, r = 0.4 m).
        controller_params: the controller's model (default ``params``: a perfect model).
        phase: a :data:`~drake_tail.model.flight_phase.PHASES` name giving flight time and
            lift-off rate, or ``None`` (then
            ``body_rate`` and ``vz`` are required).
        body_rate: lift-off pitch rate [rad/s] (default: the phase's omega).
        vx: lift-off CoM forward speed [m/s].
        vz: lift-off CoM vertical speed [m/s] (default: g dt / 2 of the phase).
        com_height: lift-off CoM height z0 [m]. touchdown_height: touchdown CoM height [m]
            (default z0).
        theta0: lift-off pitch [rad]. touchdown_pitch: desired pitch at touchdown [rad]
            (default theta0).
        q0: lift-off hinge angle [rad] (default
            :func:`~drake_tail.model.hinge_start.default_q0` in the hinge range, for the
            rotation touchdown_pitch - theta0 - body_rate x flight time).
        q_min, q_max: hinge range [rad] for ``hinge_in_range`` (default :data:`DEFAULT_TAIL_RANGE`
            for a tail, unbounded for a wheel); ``-inf``/``inf`` for none.
        control_rate: controller rate [Hz]; ``None`` for continuous-time control.
        noise: std of the angle measurement noise [rad] (>= 0).
        rate_noise_scale: rate noise std / angle noise std [1/s] (default wn = sqrt(kp)).
        delay: measurement delay [s] (a whole number of control periods).
        torque_limit: hinge effort limit [N m] (``None``: unlimited).
        liftoff_rate_error: relative error of the true lift-off rate w.r.t. the planned one.
        liftoff_rate_offset: absolute error of the true lift-off rate [rad/s]: the body leaves
            at ``body_rate (1 + liftoff_rate_error) + liftoff_rate_offset``.
        seed: noise seed (uint32).
        gains: PD gains (default :func:`~drake_tail.drake.controllers.gains_for_duration` of the
            maneuver time).
        touchdown_detection: ``"exact"`` (simulate to the parabola's touchdown time) or
            ``"witness"`` (stop at the zero of a witness function CoM z - touchdown height).
        log_period: logging period [s] (default flight time / 2000).
        motor: the hinge motor and gearbox (``None``: an ideal actuator). With a motor the
            plant's and the controller's ``Jr`` are its reflected inertia.
        hinge_enforce: make ``[q_min, q_max]`` a joint limit of a discrete plant.
        time_of_flight: the flight time [s] (> 0); sets ``vz`` (give one of the two, or neither
            for the phase's).
        maneuver_time: the maneuver's duration [s] (default: the whole flight), at most the
            flight time; the attitude is then held until touchdown.
        estimator: the filter between the sensors and the controller
            (:class:`~drake_tail.model.robot_design.EstimatorSpec`; ``None``: none).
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
    liftoff_rate_offset: float = 0.0
    seed: int = 0
    gains: "Gains | None" = None
    touchdown_detection: str = "exact"
    log_period: "float | None" = None
    motor: "Motor | None" = None
    hinge_enforce: bool = False
    time_of_flight: "float | None" = None
    maneuver_time: "float | None" = None
    estimator: "EstimatorSpec | None" = None

    @classmethod
    def from_robot(cls, robot: Robot, **fields) -> "FlightScenario":
        """The scenario of ``robot``: its design, motor, hinge range (unlimited when the file
        has none), estimator and sensor's ``rate_noise_scale``, with ``fields`` overriding them
        and setting the rest (a ``rate_noise_scale`` of ``None`` in ``fields`` keeps the
        sensor's)."""
        hinge = robot.hinge_range()
        sensor = getattr(robot, "sensor", None)
        base = dict(params=robot.params(), motor=robot.motor_model(), q_min=hinge.q_min,
                    q_max=hinge.q_max, hinge_enforce=hinge.enforce, estimator=robot.estimator,
                    rate_noise_scale=None if sensor is None else sensor.rate_noise_scale)
        base.update({key: value for key, value in fields.items()
                     if not (key == "rate_noise_scale" and value is None)})
        return cls(**base)

    @property
    def hinge(self) -> HingeRange:
        """The hinge range (resolved scenario)."""
        return HingeRange(self.q_min, self.q_max, bool(self.hinge_enforce))

    def replace(self, **changes) -> "FlightScenario":
        return dataclasses.replace(self, **changes)

    def resolved(self) -> "FlightScenario":
        """A copy with every default filled in and every input checked.

        Raises:
            FlightError: naming the first bad input.
        """
        s = dataclasses.replace(self)
        if s.motor is not None:
            if not isinstance(s.motor, Motor):
                raise FlightError(f"motor: {s.motor!r} is not a Motor", field="motor")
            s.motor = s.motor.replace()
        for name in ("params", "controller_params"):
            value = getattr(s, name)
            if value is not None and not isinstance(value, TemplateParams):
                raise FlightError(f"{name}: {value!r} is not a TemplateParams", field=name)
        bounds.check_motor(s.motor, error=FlightError)
        s.params = params_with_motor(s.params.replace(), s.motor)
        bounds.check_design(s.params.validate(), error=FlightError)
        s.controller_params = (s.params.replace() if s.controller_params is None
                               else params_with_motor(s.controller_params.replace(), s.motor))
        bounds.check_design(s.controller_params.validate(), error=FlightError,
                            name=lambda f: f"controller_params.{f}")
        if s.controller_params.appendage != s.params.appendage:
            raise FlightError("controller_params: the controller's model must be the same "
                              f"appendage as the plant ({s.params.appendage})",
                              field="controller_params")
        phase = get_phase(s.phase) if s.phase is not None else None
        if s.body_rate is None:
            if phase is None:
                raise FlightError("body_rate: required when no phase is given", field="body_rate")
            s.body_rate = phase.body_rate
        if s.touchdown_height is None:
            s.touchdown_height = s.com_height
        for name in ("com_height", "touchdown_height"):
            bounds.check("com_height", getattr(s, name), name=name, error=FlightError)
        if s.time_of_flight is not None:
            t = bounds.check("time_of_flight", s.time_of_flight, error=FlightError)
            # z_td = z0 + vz t - g t^2 / 2
            vz = (float(s.touchdown_height) - float(s.com_height)) / t + GRAVITY * t / 2
            if s.vz is not None and not math.isclose(s.vz, vz, rel_tol=1e-12, abs_tol=1e-12):
                raise FlightError("time_of_flight and vz: give one of the two (each sets the "
                                  "other)", field="time_of_flight")
            s.vz = vz
        if s.vz is None:
            if phase is None:
                raise FlightError("vz: required when no phase is given", field="vz")
            s.vz = phase.liftoff_vertical_speed()
        s.vz = bounds.check("vz", s.vz, error=FlightError)  # before vz^2 can overflow
        if s.touchdown_pitch is None:
            s.touchdown_pitch = s.theta0
        default_range = (DEFAULT_TAIL_RANGE if s.params.appendage == "tail"
                         else (-math.inf, math.inf))
        s.q_min = default_range[0] if s.q_min is None else float(s.q_min)
        s.q_max = default_range[1] if s.q_max is None else float(s.q_max)
        if s.q0 is None:  # a NaN range is refused below, naming q_min
            # the correction asked for less the lift-off rate's drift over the flight
            t_flight = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
            rotation = rotation_to_produce(s.touchdown_pitch - s.theta0, s.body_rate, t_flight)
            s.q0 = (preferred_q0(s.params.appendage, rotation)
                    if math.isnan(s.q_min) or math.isnan(s.q_max)
                    else default_q0(s.params.appendage, rotation, s.q_min, s.q_max))
        for name in ("body_rate", "vx", "vz", "com_height", "touchdown_height", "theta0",
                     "touchdown_pitch", "q0", "liftoff_rate_error", "liftoff_rate_offset"):
            value = getattr(s, name)
            if not math.isfinite(value):
                raise FlightError(f"{name} = {value}: must be finite", field=name)
            setattr(s, name, float(value))
        for name in ("body_rate", "vx", "theta0", "touchdown_pitch", "q0"):
            bounds.check(name, getattr(s, name), error=FlightError)
        true_rate = s.body_rate * (1.0 + s.liftoff_rate_error) + s.liftoff_rate_offset
        if not BOUNDS["body_rate"].contains(true_rate):
            raise FlightError(f"liftoff_rate_error = {s.liftoff_rate_error:g}, "
                              f"liftoff_rate_offset = {s.liftoff_rate_offset:g}: the true lift-off "
                              f"rate {true_rate:g} rad/s is outside "
                              f"{BOUNDS['body_rate'].accepted()}", field="liftoff_rate_error")
        if not s.q_min < s.q_max or math.isnan(s.q_min) or math.isnan(s.q_max):
            raise FlightError(f"hinge range [{s.q_min:g}, {s.q_max:g}] rad: need q_min < q_max",
                              field="q_min")
        if not s.q_min <= s.q0 <= s.q_max:
            raise FlightError(f"q0 = {s.q0:g} rad: outside the hinge range "
                              f"[{s.q_min:g}, {s.q_max:g}] rad", field="q0")
        # the plausibility bounds (drake_tail.model.bounds): beyond them the integration
        # overflows (Drake then aborts the process) or takes hours
        if s.control_rate is not None:
            s.control_rate = bounds.check("control_rate", s.control_rate, error=FlightError)
        s.noise = bounds.check("noise", s.noise, error=FlightError)
        if s.rate_noise_scale is not None:
            bounds.check("rate_noise_scale", s.rate_noise_scale, error=FlightError)
        bounds.check("delay", s.delay, error=FlightError)
        if s.torque_limit is not None:
            bounds.check("torque_limit", s.torque_limit, error=FlightError)
        if s.log_period is not None:
            bounds.check("log_period", s.log_period, error=FlightError)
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
        t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)  # raises: no touchdown
        flight = BOUNDS["time_of_flight"]
        if not flight.contains(t_td):
            raise FlightError(f"vz = {s.vz:g}: the flight would last {t_td:.6g} s; accepted "
                              f"flight times {flight.accepted()}", field="vz")
        if s.maneuver_time is None:
            s.maneuver_time = t_td
        if not (math.isfinite(s.maneuver_time) and 0 < s.maneuver_time <= t_td * (1 + 1e-12)):
            raise FlightError(f"maneuver_time = {s.maneuver_time}: accepted range 0 < "
                              f"maneuver_time <= the flight time {t_td:.6g} s",
                              field="maneuver_time")
        s.maneuver_time = float(min(s.maneuver_time, t_td))
        s.hinge_enforce = bool(s.hinge_enforce)
        if s.estimator is not None:
            if not isinstance(s.estimator, EstimatorSpec):
                raise FlightError(f"estimator: {s.estimator!r} is not an EstimatorSpec",
                                  field="estimator")
            s.estimator = dataclasses.replace(s.estimator).validate()
            if s.estimator.type == "none":
                s.estimator = None
            elif s.estimator.type == "kalman" and s.control_rate is None:
                raise FlightError("estimator.type: the Kalman filter is discrete; it needs a "
                                  "control rate (sampled control)", field="estimator.type")
        if s.hinge_enforce and not (math.isfinite(s.q_min) and math.isfinite(s.q_max)):
            raise FlightError("hinge_enforce: enforced stops need a finite q_min and q_max",
                              field="hinge_enforce")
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
            if f.name in ("params", "controller_params", "gains", "motor", "estimator"):
                continue
            row[f.name] = getattr(s, f.name)
        row.update(estimator_row(s.estimator))
        if s.motor is not None:
            for key, value in dataclasses.asdict(s.motor).items():
                row[f"motor_{key}"] = value
        gains = s.gains
        if gains is None and s is not self:
            gains = gains_for_duration(s.maneuver_time)
        row["kp"], row["kv"] = (gains.kp, gains.kv) if gains is not None else (None, None)
        return row


