"""The whole flight phase: ballistic flight with gravity, touchdown, a sampled control loop, and
Monte Carlo robustness studies (beyond the paper; Table I gives the phases).

**Scenario.** The URDF plant (:func:`drake_tail.drake.plant.make_plant`, gravity on) leaves the ground
with its system CoM at height ``com_height`` moving at ``(vx, vz)``, body pitch ``theta0`` at
rate ``body_rate`` and the hinge at rest at ``q0``, so the angular momentum about the CoM is
``h0 = M11(q0) * body_rate`` (eq. 3). The CoM then follows the parabola
``p(t) = p0 + v0 t - g t^2 / 2 e_z`` and touches down when it comes back to ``touchdown_height``:

    t_td = (vz + sqrt(vz^2 + 2 g (z0 - z_td))) / g            (:func:`flight_time`)

For the Table I presets :data:`PHASES` the lift-off vertical speed is ``vz = g dt / 2`` so that
the flight lasts the phase's ``dt`` exactly. During the flight the body-angle controller (eq. 19,
:class:`~drake_tail.drake.controllers.BodyAngleController`) tracks the quintic that starts at ``theta0``
with rate ``body_rate`` and ends *at rest* at the touchdown pitch (default ``theta0``: cancel the
phase's rotation) at ``t_td``. With ``h0 != 0`` the appendage then has to carry all of the
momentum at touchdown, ``qdot_td = h0 / M12(q_td)`` (eq. 20).

**Control loop** (:func:`simulate_flight` builds the Diagram)::

    plant state --(+ noise)--(DiscreteTimeDelay)--> controller --(ZeroOrderHold)--> plant actuation

* ``control_rate`` [Hz]: ``None`` is continuous-time control; otherwise the controller's torque is
  sampled and held (ZeroOrderHold, period 1/rate, first sample at t = 0): the torque applied in
  ``[t_k, t_k+1)`` is computed from the measurement at ``t_k``.
* ``noise`` [rad]: standard deviation of Gaussian noise added to the measured theta and q; the
  measured rates thetadot, qdot get ``noise * rate_noise_scale`` [rad/s] with the default scale the
  loop's natural frequency ``wn = kp^0.5`` [1/s] (rates estimated from the angles through a filter
  of the loop's bandwidth amplify the angle noise by ~wn). The noise is drawn by Drake's
  ``RandomSource`` at the control rate (1 kHz under continuous control), seeded with ``seed``
  (runs are bitwise reproducible).
* ``delay`` [s]: the measurement reaches the controller ``delay`` later (a DiscreteTimeDelay of
  ``delay * control_rate`` periods, which must be a whole number; before lift-off the sensor read
  the lift-off state).
* ``torque_limit`` [N m]: written into the URDF effort limit; Drake clamps the actuation, and the
  applied torque is logged from the plant's ``net_actuation`` port.
* Model error: the controller uses ``controller_params`` (default: the plant's ``params``).
  ``liftoff_rate_error`` (relative) makes the true lift-off rate ``body_rate (1 + error)`` while the
  plan still starts at ``body_rate``.

**Monte Carlo** (:func:`monte_carlo`): per sample, the controller's m1, l (tail) or rho (wheel), I0
and r are each multiplied by ``(1 + e)``, ``e`` uniform in ``[-level, level]`` or normal with std
``level``, and the lift-off rate gets its own relative error. ``numpy.random.default_rng(seed)``
makes the per-sample seeds up front (:func:`sample_seeds`); each sample draws its errors and its
noise seed from its own generator and shares them with every appendage and noise level (common
random numbers), so results depend neither on scheduling nor on the number of samples. Flights
run through :func:`drake_tail.analysis.studies.run_tasks` (local process pool or Dask); a flight that
fails to build or integrate is a failed row, not a crash. Note that the body-angle controller
clamps its torque at :data:`CONTROLLER_TORQUE_CLAMP` (1000 N m; ``controller_clamped`` in the
summary): with large noise the peak torque sits there.

Logs: a log sample at a sampling instant ``t_k`` shows the torque held up to ``t_k`` (Drake
publishes before the discrete update at ``t_k``); the ``touchdown_*`` values are read from the
context at touchdown.

Conventions: SI units; x forward, z up; theta > 0 nose-up; hinge q relative to the body, 0
straight back, +pi/2 straight down.
"""

import dataclasses
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from drake_tail.drake.controllers import BodyAngleController, Gains, gains_for_duration
from drake_tail.model.cheetah import default_hinge_start, flight_phases  # noqa: F401 (re-exported)
from drake_tail.model.params import TemplateParams, paper_preset, paper_tail

#: Drake's default gravity magnitude [m/s^2] (make_plant keeps it).
GRAVITY = 9.81

#: Default hinge range of a tail [rad]: it lives behind the body and may sweep from 10 deg past
#: straight up (-100 deg) through straight back (0) to 10 deg past straight down (+100 deg).
#: A wheel spins freely (no range).
DEFAULT_TAIL_RANGE = (math.radians(-100.0), math.radians(100.0))

#: Default success tolerance on |touchdown pitch error| [rad] for the Monte Carlo (1 deg).
DEFAULT_TOLERANCE = math.radians(1.0)

#: Default CoM height at lift-off [m] and forward speed [m/s] (they only move the parabola).
DEFAULT_COM_HEIGHT = 0.5
DEFAULT_FORWARD_SPEED = 5.0

#: The body-angle controller's own torque clamp (its ``singular_torque`` default) [N m].
CONTROLLER_TORQUE_CLAMP = 1e3

#: Noise sampling rate under continuous-time control [Hz].
CONTINUOUS_NOISE_RATE = 1000.0


class FlightError(ValueError):
    """A flight scenario is ill-posed (the message names the input and its accepted range)."""


@dataclass(frozen=True)
class FlightPhase:
    """One flight phase of the cheetah's rotary gallop (paper Table I).

    Attributes:
        name: ``"extended"`` or ``"gathered"``.
        duration: phase time dt [s].
        dtheta: body pitch change over the phase [rad] (what the body does with no appendage
            motion: ~ body_rate * duration).
        body_rate: omega = dtheta / dt [rad/s], the lift-off pitch rate.
    """

    name: str
    duration: float
    dtheta: float
    body_rate: float

    def liftoff_vertical_speed(self, g: float = GRAVITY) -> float:
        """vz = g dt / 2 [m/s]: the CoM comes back to its lift-off height after ``duration``."""
        return g * self.duration / 2.0


#: The two flight phases of paper Table I (derived from the shipped data, drake_tail.model.cheetah):
#: extended dt = 0.08 s, omega = -3.05 rad/s; gathered dt = 0.06 s, omega = 1.83 rad/s.
PHASES = {name: FlightPhase(name, duration=ph["dt"], dtheta=ph["dtheta"], body_rate=ph["omega"])
          for name, ph in flight_phases().items()}


def get_phase(name: str) -> FlightPhase:
    try:
        return PHASES[name]
    except KeyError:
        raise FlightError(f"phase: unknown phase {name!r}; accepted: "
                          f"{', '.join(sorted(PHASES))}") from None


# ============================================================================ ballistics
def flight_time(vz: float, *, z0: float = 0.0, z_td: "float | None" = None,
                g: float = GRAVITY) -> float:
    """Time [s] for a CoM leaving height ``z0`` [m] at vertical speed ``vz`` [m/s] to come down to
    ``z_td`` (default ``z0``) on the parabola: ``(vz + sqrt(vz^2 + 2 g (z0 - z_td))) / g``.

    Raises:
        FlightError: the CoM never reaches ``z_td`` on the way down (apex below it), or the
            flight time is not positive.
    """
    z_td = z0 if z_td is None else z_td
    for name, value in (("vz", vz), ("z0", z0), ("z_td", z_td)):
        if not math.isfinite(value):
            raise FlightError(f"{name} = {value}: must be finite")
    if not (math.isfinite(g) and g > 0):
        raise FlightError(f"g = {g}: accepted range > 0 m/s^2")
    disc = vz ** 2 + 2.0 * g * (z0 - z_td)
    if disc < 0:
        apex = z0 + vz ** 2 / (2 * g)
        raise FlightError(f"touchdown height {z_td:g} m is above the apex {apex:.6g} m of the "
                          f"parabola (vz = {vz:g} m/s from z0 = {z0:g} m)")
    t = (vz + math.sqrt(disc)) / g
    if not t > 0:
        raise FlightError(f"flight time {t:g} s: accepted range > 0 s (give vz > 0 when "
                          "touching down at the lift-off height)")
    return t


def ballistic_com(t, p0, v0, g: float = GRAVITY) -> np.ndarray:
    """The CoM ``[x, z]`` [m] on the parabola at times ``t``: ``p0 + v0 t - g t^2 / 2 e_z``;
    shape (len(t), 2)."""
    t = np.asarray(t, dtype=float)[..., None]
    return (np.asarray(p0, dtype=float) + np.asarray(v0, dtype=float) * t
            - 0.5 * g * t ** 2 * np.array([0.0, 1.0]))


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
                              f"appendage as the plant ({s.params.appendage})")
        phase = get_phase(s.phase) if s.phase is not None else None
        if s.body_rate is None:
            if phase is None:
                raise FlightError("body_rate: required when no phase is given")
            s.body_rate = phase.body_rate
        if s.vz is None:
            if phase is None:
                raise FlightError("vz: required when no phase is given")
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
                raise FlightError(f"{name} = {value}: must be finite")
            setattr(s, name, float(value))
        if not s.q_min < s.q_max or math.isnan(s.q_min) or math.isnan(s.q_max):
            raise FlightError(f"hinge range [{s.q_min:g}, {s.q_max:g}] rad: need q_min < q_max")
        if not s.q_min <= s.q0 <= s.q_max:
            raise FlightError(f"q0 = {s.q0:g} rad: outside the hinge range "
                              f"[{s.q_min:g}, {s.q_max:g}] rad")
        if s.control_rate is not None and not (math.isfinite(s.control_rate)
                                               and s.control_rate > 0):
            raise FlightError(f"control_rate = {s.control_rate}: accepted range > 0 Hz "
                              "(or None for continuous-time control)")
        if not (math.isfinite(s.noise) and s.noise >= 0):
            raise FlightError(f"noise = {s.noise}: accepted range >= 0 rad")
        if s.rate_noise_scale is not None and not (math.isfinite(s.rate_noise_scale)
                                                   and s.rate_noise_scale >= 0):
            raise FlightError(f"rate_noise_scale = {s.rate_noise_scale}: accepted range >= 0 1/s")
        if not (math.isfinite(s.delay) and s.delay >= 0):
            raise FlightError(f"delay = {s.delay}: accepted range >= 0 s")
        if s.delay > 0:
            if s.control_rate is None:
                raise FlightError("delay: a measurement delay needs a control rate "
                                  "(it is a whole number of control periods)")
            steps = s.delay * s.control_rate
            if abs(steps - round(steps)) > 1e-6:
                raise FlightError(f"delay = {s.delay:g} s: not a whole number of control periods "
                                  f"({1.0 / s.control_rate:g} s)")
        if s.torque_limit is not None and not (math.isfinite(s.torque_limit)
                                               and s.torque_limit > 0):
            raise FlightError(f"torque_limit = {s.torque_limit}: accepted range > 0 N m (or None)")
        if not (isinstance(s.seed, (int, np.integer)) and 0 <= int(s.seed) < 2 ** 32):
            raise FlightError(f"seed = {s.seed!r}: accepted range 0 .. 2^32 - 1 (an integer)")
        s.seed = int(s.seed)
        if s.touchdown_detection not in ("exact", "witness"):
            raise FlightError(f"touchdown_detection: {s.touchdown_detection!r}; accepted: "
                              "'exact' or 'witness'")
        if s.log_period is not None and not (math.isfinite(s.log_period) and s.log_period > 0):
            raise FlightError(f"log_period = {s.log_period}: accepted range > 0 s")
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


# ============================================================================ Diagram
def _touchdown_detector_class():
    from pydrake.systems.framework import (
        EventStatus,
        LeafSystem,
        PublishEvent,
        WitnessFunctionDirection,
    )

    class TouchdownDetector(LeafSystem):
        """Input ``plant_state``; a witness function (CoM z - touchdown height, positive then
        non-positive) whose event ends the simulation at touchdown."""

        def __init__(self, model, touchdown_height):
            super().__init__()
            self.set_name("touchdown_detector")
            self._model = model
            self._plant_context = model.plant.CreateDefaultContext()
            self._height = float(touchdown_height)
            self.touchdown_time = None
            self.plant_state_input = self.DeclareVectorInputPort(
                "plant_state", model.plant.num_multibody_states())
            self._witness = self.MakeWitnessFunction(
                "com_touchdown", WitnessFunctionDirection.kPositiveThenNonPositive,
                self._height_above, PublishEvent(self._on_touchdown))

        def _height_above(self, context):
            self._model.plant.SetPositionsAndVelocities(self._plant_context,
                                                        self.plant_state_input.Eval(context))
            return float(self._model.com_position(self._plant_context)[1] - self._height)

        def _on_touchdown(self, context, event):
            self.touchdown_time = context.get_time()
            return EventStatus.ReachedTermination(self, "touchdown")

        def DoGetWitnessFunctions(self, context):  # noqa: N802
            return [self._witness]

    return TouchdownDetector


def simulate_flight(scenario: "FlightScenario | None" = None, *, meshcat=None,
                    simulator_config=None, **overrides) -> FlightResult:
    """Simulate one flight phase on the URDF plant with gravity (see the module docstring).

    Args:
        scenario: the inputs (default ``FlightScenario()``: the extended flight phase of Table I
            with the paper's tail, perfect model, continuous control, no noise).
        meshcat: a Meshcat instance: adds a MeshcatVisualizer and records the flight.
        simulator_config: Drake SimulatorConfig (default
            :func:`drake_tail.drake.simulation.default_simulator_config`).
        **overrides: fields of :class:`FlightScenario` to change.

    Returns:
        :class:`FlightResult`.

    Raises:
        FlightError: bad inputs.
    """
    from pydrake.common import RandomDistribution, RandomGenerator
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (
        Adder,
        DiscreteTimeDelay,
        LogVectorOutput,
        MatrixGain,
        RandomSource,
        ZeroOrderHold,
    )

    from drake_tail.drake.plant import make_plant
    from drake_tail.drake.simulation import (
        ControlledTemplate,
        MomentumMonitor,
        collect_result,
        default_simulator_config,
        plan_maneuver,
    )

    s = (scenario or FlightScenario()).replace(**overrides).resolved()
    params, ctrl = s.params, s.controller_params
    t_td = flight_time(s.vz, z0=s.com_height, z_td=s.touchdown_height)
    gains = s.gains or gains_for_duration(t_td)
    plan = plan_maneuver(params, controller="body-angle", dtheta=s.touchdown_pitch - s.theta0,
                         duration=t_td, q0=s.q0, theta0=s.theta0, body_rate=s.body_rate,
                         gains=gains, model_params=ctrl)
    true_rate = s.body_rate * (1.0 + s.liftoff_rate_error)
    h0 = float(params.M11(s.q0) * true_rate)

    builder = DiagramBuilder()
    plant, model, scene_graph = make_plant(params, torque_limit=s.torque_limit, builder=builder)
    gravity = plant.gravity_field().gravity_vector()
    if not np.allclose(gravity, [0.0, 0.0, -GRAVITY], rtol=0, atol=1e-12):
        raise FlightError(f"the plant's gravity {gravity} is not (0, 0, -{GRAVITY}) m/s^2, "
                          "which the touchdown time assumes")
    n = plant.num_multibody_states()
    indices = model.state_indices()
    controller = builder.AddSystem(BodyAngleController(
        ctrl, plan.trajectory, gains=gains, state_size=n, state_indices=indices,
        singular_torque=CONTROLLER_TORQUE_CLAMP))

    period = None if s.control_rate is None else 1.0 / s.control_rate
    measured = plant.get_state_output_port()
    noise_source = None
    if s.noise > 0:
        rate_scale = math.sqrt(gains.kp) if s.rate_noise_scale is None else s.rate_noise_scale
        noise_period = period if period is not None else 1.0 / CONTINUOUS_NOISE_RATE
        noise_source = builder.AddSystem(
            RandomSource(RandomDistribution.kGaussian, 4, noise_period))
        noise_source.set_name("measurement_noise")
        shaping = np.zeros((n, 4))
        for column, (index, std) in enumerate(zip(indices[[2, 3, 6, 7]],
                                                  (s.noise, s.noise, s.noise * rate_scale,
                                                   s.noise * rate_scale))):
            shaping[index, column] = std
        shaper = builder.AddSystem(MatrixGain(shaping))
        adder = builder.AddSystem(Adder(2, n))
        adder.set_name("noisy_measurement")
        builder.Connect(noise_source.get_output_port(0), shaper.get_input_port(0))
        builder.Connect(measured, adder.get_input_port(0))
        builder.Connect(shaper.get_output_port(0), adder.get_input_port(1))
        measured = adder.get_output_port(0)
    delay_system, delay_steps = None, 0
    if s.delay > 0:
        delay_steps = int(round(s.delay * s.control_rate))
        delay_system = builder.AddSystem(DiscreteTimeDelay(period, delay_steps, n))
        delay_system.set_name("measurement_delay")
        builder.Connect(measured, delay_system.get_input_port())
        measured = delay_system.get_output_port()
    builder.Connect(measured, controller.plant_state_input)
    torque = controller.torque_output
    hold = None
    if period is not None:
        hold = builder.AddSystem(ZeroOrderHold(period, 1))  # first sample at t = 0
        hold.set_name("torque_hold")
        builder.Connect(torque, hold.get_input_port())
        torque = hold.get_output_port()
    builder.Connect(torque, plant.get_actuation_input_port())

    monitor = builder.AddSystem(MomentumMonitor(model))
    builder.Connect(plant.get_state_output_port(), monitor.plant_state_input)
    log_period = s.log_period or t_td / 2000.0
    controlled = ControlledTemplate(
        model=model, plan=plan, controller=controller,
        state_logger=LogVectorOutput(plant.get_state_output_port(), builder, log_period),
        commanded_torque_logger=LogVectorOutput(torque, builder, log_period),
        applied_torque_logger=LogVectorOutput(plant.get_net_actuation_output_port(), builder,
                                              log_period),
        momentum_logger=LogVectorOutput(monitor.momentum_output, builder, log_period))
    detector = None
    if s.touchdown_detection == "witness":
        detector = builder.AddSystem(_touchdown_detector_class()(model, s.touchdown_height))
        builder.Connect(plant.get_state_output_port(), detector.plant_state_input)
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer
        visualizer = MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name("drake_tail_flight")

    simulator = Simulator(diagram)
    config = simulator_config or default_simulator_config()
    ApplySimulatorConfig(config, simulator)
    root = simulator.get_mutable_context()
    if detector is not None:
        root.SetAccuracy(config.accuracy)  # witness isolation reads the context's accuracy
    plant_context = plant.GetMyMutableContextFromRoot(root)
    model.set_state_with_momentum(plant_context, theta=s.theta0, q=s.q0, qdot=0.0, h0=h0,
                                  com_velocity=(s.vx, s.vz))
    # Place the system CoM (not the body's) at (0, com_height).
    offset = np.array([0.0, s.com_height]) - model.com_position(plant_context)
    model.base_joint.set_translation(plant_context, offset)
    if noise_source is not None:
        noise_source.SetRandomContext(noise_source.GetMyMutableContextFromRoot(root),
                                      RandomGenerator(s.seed))
    if delay_system is not None:
        x0 = plant.GetPositionsAndVelocities(plant_context)
        delay_context = delay_system.GetMyMutableContextFromRoot(root)
        buffer = delay_context.get_mutable_discrete_state(0)
        buffer.SetFromVector(np.tile(x0, buffer.size() // n))
    if hold is not None:
        # The hold samples at t = 0 before integrating; start it there so the t = 0 log agrees.
        hold.GetMyMutableContextFromRoot(root).SetDiscreteState(
            controller.torque_output.Eval(controller.GetMyContextFromRoot(root)))
    p0 = model.com_position(plant_context)
    v0 = model.com_velocity(plant_context)

    if visualizer is not None:
        visualizer.StartRecording()
    simulator.Initialize()
    start = _time.perf_counter()
    if detector is None:
        simulator.AdvanceTo(t_td)
    else:
        status = simulator.AdvanceTo(1.5 * t_td + 0.05)
        if detector.touchdown_time is None:
            raise FlightError(f"the witness function did not detect touchdown "
                              f"({status.FormatMessage()})")
    wall = _time.perf_counter() - start
    diagram.ForcedPublish(root)  # a last log sample at touchdown
    if visualizer is not None:
        visualizer.StopRecording()
        visualizer.PublishRecording()

    maneuver = collect_result(controlled, root, params=params, torque_limit=s.torque_limit,
                              wall_time=wall)
    time = maneuver.time
    keep = np.concatenate([np.diff(time) > 0, [True]])  # drop a duplicate final sample
    momentum_log = controlled.momentum_logger.FindLog(root).data().T[keep]
    td_state = model.state(plant_context)
    com_td, vcom_td = model.com_position(plant_context), model.com_velocity(plant_context)
    touchdown_state = {"theta": float(td_state[2]), "q": float(td_state[3]),
                       "thetadot": float(td_state[6]), "qdot": float(td_state[7]),
                       "com_x": float(com_td[0]), "com_z": float(com_td[1]),
                       "com_xdot": float(vcom_td[0]), "com_zdot": float(vcom_td[1])}
    return FlightResult(
        scenario=s, flight_time=t_td, touchdown_time=float(root.get_time()), h0=h0,
        time=time[keep], theta=maneuver.theta[keep], q=maneuver.q[keep],
        thetadot=maneuver.thetadot[keep], qdot=maneuver.qdot[keep],
        com=momentum_log[:, 1:3], com_velocity=momentum_log[:, 3:5],
        momentum=maneuver.momentum[keep], theta_desired=maneuver.desired[keep, 0],
        commanded_torque=maneuver.commanded_torque[keep],
        applied_torque=maneuver.applied_torque[keep],
        touchdown_state=touchdown_state, liftoff_com=p0, liftoff_com_velocity=v0,
        wall_time=wall)


# ============================================================================ Monte Carlo
DISTRIBUTIONS = ("uniform", "normal")
ERROR_NAMES = ("e_m1", "e_size", "e_I0", "e_r", "e_rate")


def perturbed_params(params: TemplateParams, *, e_m1: float = 0.0, e_size: float = 0.0,
                     e_I0: float = 0.0, e_r: float = 0.0) -> TemplateParams:
    """``params`` with m1, the size (l for a tail, rho for a wheel), I0 and r each multiplied by
    ``(1 + e)``. A wheel's I1 scales as m1 rho^2; a tail's I1 is kept."""
    p = params
    changes = dict(m1=p.m1 * (1 + e_m1), I0=p.I0 * (1 + e_I0), r=p.r * (1 + e_r))
    if p.appendage == "tail":
        changes["l"] = p.l * (1 + e_size)
    else:
        changes["rho"] = p.rho * (1 + e_size)
        changes["I1"] = p.I1 * (1 + e_m1) * (1 + e_size) ** 2
    return p.replace(**changes)


def _draw(rng, distribution, level):
    e = rng.uniform(-1.0, 1.0) if distribution == "uniform" else rng.normal()
    return float(max(level * e, -0.99))  # keep every parameter positive


def monte_carlo_tasks(*, samples: int = 20, seed: int = 0, appendages=("tail", "wheel"),
                      noise_levels=(0.0, 0.005, 0.01, 0.02, 0.04), model_error: float = 0.1,
                      rate_error: float = 0.1, distribution: str = "uniform",
                      designs: "dict | None" = None, tolerance: float = DEFAULT_TOLERANCE,
                      **scenario_fields) -> list:
    """The task list of a Monte Carlo study (plain dicts, picklable, one flight each).

    Per sample ``i`` the relative errors ``e_m1, e_size, e_I0, e_r`` of the controller's model
    (level ``model_error``) and ``e_rate`` of the lift-off rate (level ``rate_error``) are drawn
    from ``distribution`` (``"uniform"`` in [-level, level] or ``"normal"`` with std level,
    clipped at -0.99), and a noise seed, all up front from the sample's own generator seeded by
    :func:`sample_seeds`; sample ``i`` uses them for every appendage and noise level (common
    random numbers), and its draws do not depend on ``samples``.

    Args:
        samples: samples per (appendage, noise level), >= 1.
        seed: the study's seed.
        appendages: ``"tail"`` and/or ``"wheel"``.
        noise_levels: angle-noise stds [rad] (see :class:`FlightScenario`).
        model_error, rate_error: relative error levels (>= 0).
        designs: ``{appendage: TemplateParams}`` plant designs (default the paper's presets).
        tolerance: success tolerance on |touchdown pitch error| [rad].
        **scenario_fields: other :class:`FlightScenario` fields (phase, control_rate, delay,
            torque_limit, q_min, q_max, ...), shared by every flight.

    Returns:
        Tasks for :func:`run_flight_task`, in the order appendage, noise level, sample.
    """
    if not (isinstance(samples, (int, np.integer)) and samples >= 1):
        raise FlightError(f"samples = {samples!r}: accepted range >= 1 (an integer)")
    if distribution not in DISTRIBUTIONS:
        raise FlightError(f"distribution: {distribution!r}; accepted: {', '.join(DISTRIBUTIONS)}")
    for name, value in (("model_error", model_error), ("rate_error", rate_error),
                        ("tolerance", tolerance)):
        if not (math.isfinite(value) and value >= 0):
            raise FlightError(f"{name} = {value}: accepted range >= 0")
    appendages = tuple(appendages)
    if not appendages or any(a not in ("tail", "wheel") for a in appendages):
        raise FlightError(f"appendages = {appendages!r}: accepted 'tail' and/or 'wheel'")
    noise_levels = tuple(float(v) for v in noise_levels)
    if not noise_levels or any(not (math.isfinite(v) and v >= 0) for v in noise_levels):
        raise FlightError(f"noise_levels = {noise_levels!r}: need one or more values >= 0 rad")
    unknown = set(scenario_fields) - {f.name for f in dataclasses.fields(FlightScenario)}
    unknown |= {"params", "controller_params", "noise", "seed", "liftoff_rate_error"} & set(
        scenario_fields)
    if unknown:
        raise FlightError(f"unknown or reserved scenario fields: {', '.join(sorted(unknown))}")
    designs = dict(designs or {})
    for appendage in appendages:
        designs.setdefault(appendage, paper_preset(appendage))
    draws = [_sample_draws(sample_seed, distribution, model_error, rate_error)
             for sample_seed in sample_seeds(seed, samples)]
    tasks = []
    for appendage in appendages:
        plant = designs[appendage]
        for noise in noise_levels:
            for i, (sample_seed, e, noise_seed) in enumerate(draws):
                scenario = FlightScenario(
                    params=plant,
                    controller_params=perturbed_params(plant, e_m1=e["e_m1"],
                                                       e_size=e["e_size"], e_I0=e["e_I0"],
                                                       e_r=e["e_r"]),
                    noise=noise, seed=noise_seed, liftoff_rate_error=e["e_rate"],
                    **scenario_fields)
                tasks.append({"sample": i, "study_seed": int(seed), "sample_seed": sample_seed,
                              "distribution": distribution, "model_error": float(model_error),
                              "rate_error": float(rate_error), **e,
                              "tolerance": float(tolerance), "scenario": scenario})
    return tasks


def sample_seeds(seed: int, samples: int) -> list:
    """The per-sample seeds of a study: ``numpy.random.default_rng(seed)`` draws them up front
    (sample i's seed does not depend on how many samples follow)."""
    rng = np.random.default_rng(seed)
    return [int(rng.integers(0, 2 ** 63)) for _ in range(samples)]


def _sample_draws(sample_seed, distribution, model_error, rate_error):
    """One sample's relative errors (dict) and noise seed, from its own generator."""
    rng = np.random.default_rng(sample_seed)
    e = {name: _draw(rng, distribution, rate_error if name == "e_rate" else model_error)
         for name in ERROR_NAMES}
    return sample_seed, e, int(rng.integers(0, 2 ** 32))


def run_flight_task(task: dict) -> dict:
    """Fly one Monte Carlo task (:func:`monte_carlo_tasks`) and return its flat table row: the
    task's inputs, every scenario input, the summary and ``success``. A flight that cannot be
    built or integrated is a failure with its message in ``error``."""
    from drake_tail.drake.controllers import ControllerConfigurationError
    row = {key: value for key, value in task.items() if key != "scenario"}
    scenario = task["scenario"]
    try:
        result = simulate_flight(scenario)
    except (FlightError, ControllerConfigurationError, RuntimeError) as err:
        row.update(scenario.as_row())
        row.update(success=False, error=f"{type(err).__name__}: {err}")
        return row
    row.update(result.as_row())
    row.update(success=result.success(task["tolerance"]), error="")
    return row


@dataclass
class MonteCarloResult:
    """The rows of a Monte Carlo study (one per flight) and its per-group statistics."""

    rows: list
    statistics: list
    wall_time: float = 0.0
    files: dict = field(default_factory=dict)


def success_statistics(rows) -> list:
    """Per (appendage, noise level): samples, successes, success rate, failed flights, hinge out
    of range, and the touchdown pitch error's mean, std, |max| and 95th percentile of |error|
    [rad] (over the flights that ran)."""
    groups = {}
    for row in rows:
        groups.setdefault((row["appendage"], float(row["noise"])), []).append(row)
    table = []
    for (appendage, noise), members in sorted(groups.items()):
        ran = [r for r in members if not r.get("error")]
        errors = np.array([r["touchdown_pitch_error"] for r in ran], dtype=float)
        successes = sum(bool(r["success"]) for r in members)
        table.append({
            "appendage": appendage, "noise": noise, "samples": len(members),
            "successes": successes, "success_rate": successes / len(members),
            "failed_flights": len(members) - len(ran),
            "hinge_out_of_range": sum(not r["hinge_in_range"] for r in ran),
            "tolerance": float(members[0]["tolerance"]),
            "pitch_error_mean": float(np.mean(errors)) if errors.size else math.nan,
            "pitch_error_std": float(np.std(errors)) if errors.size else math.nan,
            "pitch_error_abs_max": float(np.max(np.abs(errors))) if errors.size else math.nan,
            "pitch_error_abs_p95": (float(np.percentile(np.abs(errors), 95)) if errors.size
                                    else math.nan),
            "peak_torque_median": (float(np.median([r["peak_torque"] for r in ran]))
                                   if ran else math.nan),
        })
    return table


def monte_carlo(*, scheduler=None, processes: "int | None" = None, progress: bool = True,
                out: "str | None" = None, **task_options) -> MonteCarloResult:
    """Run a Monte Carlo study (tasks from :func:`monte_carlo_tasks`, options as there) through
    :func:`drake_tail.analysis.studies.run_tasks`; with ``out`` (a folder) write ``flights.csv`` (one row
    per flight, every input and output), ``statistics.csv`` and the plots
    ``touchdown_error_histogram.png`` and ``success_rate.png``."""
    from drake_tail.analysis.studies import run_tasks, write_table
    tasks = monte_carlo_tasks(**task_options)
    start = _time.perf_counter()
    rows = run_tasks(run_flight_task, tasks, scheduler=scheduler, processes=processes,
                     progress=progress, label="flights")
    result = MonteCarloResult(rows=rows, statistics=success_statistics(rows),
                              wall_time=_time.perf_counter() - start)
    if out is not None:
        from pathlib import Path
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        result.files["flights"] = write_table(rows, out / "flights.csv")
        result.files["statistics"] = write_table(result.statistics, out / "statistics.csv")
        result.files.update(plot_monte_carlo(rows, out))
    return result


# ============================================================================ plots
def _save_figure(figure, path):
    from drake_tail.io.files import save_figure
    return save_figure(figure, path, dpi=120)


def plot_flight(result: FlightResult, path) -> "object":
    """Pitch (with the plan), hinge angle (with its range), torque and CoM height against time;
    written to ``path`` (PNG)."""
    from matplotlib.figure import Figure  # no pyplot: no backend or global state
    s = result.scenario
    figure = Figure(figsize=(7, 9))
    axes = figure.subplots(4, 1, sharex=True)
    t = result.time
    axes[0].plot(t, np.degrees(result.theta), label="theta")
    axes[0].plot(t, np.degrees(result.theta_desired), "--", label="plan")
    axes[0].set_ylabel("pitch [deg]")
    axes[0].legend(loc="best")
    axes[1].plot(t, np.degrees(result.q), label="q")
    for bound in (s.q_min, s.q_max):
        if math.isfinite(bound):
            axes[1].axhline(math.degrees(bound), color="r", lw=0.8, ls=":")
    axes[1].set_ylabel("hinge [deg]")
    axes[2].plot(t, result.applied_torque, label="applied")
    axes[2].set_ylabel("torque [N m]")
    axes[3].plot(t, result.com[:, 1])
    axes[3].axhline(s.touchdown_height, color="k", lw=0.8, ls=":")
    axes[3].set_ylabel("CoM z [m]")
    axes[3].set_xlabel("time [s]")
    summary = result.summary()
    figure.suptitle(f"{s.phase or 'custom'} flight, {s.params.appendage}: touchdown pitch error "
                    f"{math.degrees(summary['touchdown_pitch_error']):.3g} deg, hinge "
                    f"{'in' if summary['hinge_in_range'] else 'OUT OF'} range", fontsize=10)
    figure.tight_layout()
    _save_figure(figure, path)
    return path


def plot_monte_carlo(rows, out_dir) -> dict:
    """``touchdown_error_histogram.png`` (touchdown pitch error [deg] per appendage and noise
    level) and ``success_rate.png`` (success rate against noise level) in ``out_dir``."""
    from pathlib import Path

    from matplotlib.figure import Figure
    out_dir = Path(out_dir)
    ran = [r for r in rows if not r.get("error")]
    appendages = sorted({r["appendage"] for r in rows})
    levels = sorted({float(r["noise"]) for r in rows})
    figure = Figure(figsize=(5 * len(appendages), 4))
    axes = figure.subplots(1, len(appendages), squeeze=False)
    for ax, appendage in zip(axes[0], appendages):
        everything = [math.degrees(r["touchdown_pitch_error"]) for r in ran
                      if r["appendage"] == appendage]
        if everything:  # common bins for every noise level
            low, high = min(everything), max(everything)
            span = high - low or max(abs(high), 1e-6)
            edges = np.linspace(low - 0.02 * span, high + 0.02 * span, 31)
        for level in levels:
            errors = [math.degrees(r["touchdown_pitch_error"]) for r in ran
                      if r["appendage"] == appendage and float(r["noise"]) == level]
            if errors:
                ax.hist(errors, bins=edges, alpha=0.5, label=f"noise {level:g} rad")
        tolerance = math.degrees(float(rows[0]["tolerance"]))
        for x in (-tolerance, tolerance):
            ax.axvline(x, color="r", lw=0.8, ls=":")
        ax.set_title(appendage)
        ax.set_xlabel("touchdown pitch error [deg]")
        ax.set_ylabel("flights")
        ax.legend(fontsize=8)
    figure.tight_layout()
    files = {"histogram": _save_figure(figure, out_dir / "touchdown_error_histogram.png")}
    statistics = success_statistics(rows)
    figure = Figure(figsize=(6, 4))
    ax = figure.subplots()
    for appendage in appendages:
        group = [g for g in statistics if g["appendage"] == appendage]
        ax.plot([g["noise"] for g in group], [g["success_rate"] for g in group], "o-",
                label=appendage)
    ax.set_xlabel("angle measurement noise std [rad]")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"|touchdown pitch error| < {math.degrees(float(rows[0]['tolerance'])):g} deg "
                 "and hinge in range")
    ax.legend()
    figure.tight_layout()
    files["success_rate"] = _save_figure(figure, out_dir / "success_rate.png")
    return files
