"""Many closed-loop flights at once: the flight Diagram's loop on the reduced model, vectorized
over the samples (numpy arrays), for Monte Carlo studies and sweeps.

**What is integrated.** The relative motion ``(theta, q, thetadot, qdot)`` of the template about
its CoM: eq. (2) solved by :func:`drake_tail.model.dynamics.accelerations` (the package's one
coefficient function, M22 = c + Jr with the motor's reflected inertia). Gravity moves the CoM on
its parabola only, so the relative motion does not depend on it, and the flight ends at the
parabola's touchdown time :func:`drake_tail.model.flight_phase.flight_time`, as in the Drake
flight with exact touchdown. The loop is the Drake flight's (:mod:`drake_tail.drake.sensing`)::

    state --(+ noise n_k)--(delay d periods)--> eq. (19) on the controller's model --(hold)-->
    motor envelope at the true hinge rate --> effort limit --> plant

* sampled control at period ``T``: the torque held on ``[t_k, t_k+1)``, ``t_k = k T``, is the law
  (:func:`~drake_tail.analysis.batch_control.body_angle_torque`) at ``t_k`` of the measurement
  ``x(t_{k-d}) + n_{k-d}`` (the noise-free lift-off state while ``k < d``);
* continuous control (``period=None``): the law is evaluated at every integrator stage on
  ``x(t) + n_k``, the noise held on ``[t_k, t_k+1)`` at the noise period ``T``;
* the noise ``n_k = std * z_k``: ``z`` the sample's pre-drawn standard normals
  (:func:`drake_tail.drake.sensing.noise_sequence` of its seed, the sequence the Drake diagram
  reads), so any sample can be replayed on the Diagram;
* the estimator (sampled control): the law reads the low-pass filter's state or the Kalman
  filter's estimate instead of the measurement, as the Diagram's
  (:mod:`drake_tail.analysis.batch_estimator`);
* the motor (:func:`drake_tail.model.actuator.clip_torque`) clips the held request to its
  four-quadrant envelope at the true hinge rate, re-evaluated at every stage; then the effort
  limit. ``motor_envelope_exceeded`` is set when a request lay outside the envelope at a stage
  (beyond the Drake flight's reporting slack, ``drake_tail.drake.motor.CLIP_REPORT_RTOL``).

**Integration.** Classic RK4 with a fixed step: every control (or noise) period is cut into
``ceil(T / max_step)`` equal steps, so a step never straddles a torque or noise jump and the
right-hand side is smooth within a step (except where the motor's clip starts or stops). The
last period ends exactly at touchdown. With the default :data:`DEFAULT_MAX_STEP` (0.25 ms) the
touchdown pitch of the paper's flights is within ~1e-10 rad of the step-halved result (measured
by ``tests/analysis/test_batch.py`` and ``benchmarks/bench_montecarlo.py``). Hinge extremes and
peak rates are read at every step, peak torques at every stage.

Every sample's arithmetic is elementwise, so its result does not depend on which other samples
share its batch (tables are bitwise identical whatever the chunking).
"""

import math
from dataclasses import dataclass

import numpy as np

from drake_tail.analysis.batch_control import (
    LAWS,
    DesignArrays,
    MotorArrays,
    Plan,
    applied_torque,
    body_angle_torque,
    envelope_exceeded,
    tail_angle_torque,
)
from drake_tail.analysis.batch_estimator import (
    BatchEstimator,
    kalman_update,
    lowpass_derivative,
)
from drake_tail.drake.flight import DIVERGED_RATE
from drake_tail.drake.step_budget import MAX_DISCRETE_STEPS, StepBudgetError
from drake_tail.model import bounds, dynamics
from drake_tail.model.actuator import Motor, electrical
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot_hardware import HingeRange

__all__ = ["DEFAULT_MAX_STEP", "BatchError", "FlightBatch", "FlightBatchResult",
           "sample_count", "simulate_batch"]

#: Largest RK4 step [s]: 4 steps per 1 kHz control period.
DEFAULT_MAX_STEP = 2.5e-4

#: A last period shorter than this fraction of T is not integrated (it is rounding, e.g. 0.08 s
#: = 80.00000000000001 periods of 1 ms).
_TINY = 1e-9


class BatchError(DrakeTailError):
    """A batch of flights is ill-posed (``field`` names the input)."""


def sample_count(end_time: float, period: float) -> int:
    """Number of control (noise) samples ``t_k = k period`` with ``t_k < end_time``, ignoring a
    last period shorter than 1e-9 of ``period``."""
    return max(1, int(math.ceil(end_time / period - _TINY)))


@dataclass
class FlightBatch:
    """The inputs of N flights, arrays of shape (N,) unless stated (SI units, radians).

    Attributes:
        plant: the true designs (with ``Jr``, the reflected rotor inertia).
        ctrl: the controllers' models (may differ from ``plant``).
        theta0, q0: lift-off pitch and hinge angle [rad]; the hinge leaves at rest.
        true_rate: the true lift-off pitch rate [rad/s].
        plan: the body-angle plans (start at the *planned* rate).
        kp, kv: PD gains [1/s^2], [1/s].
        end_time: touchdown time [s] (the parabola's).
        period: control period [s], or ``None`` for continuous-time control.
        noise_period: noise sample period [s] (the control period when sampled).
        delay_steps: measurement delay [control periods] (sampled control only).
        noise_std: (N, 4) stds on theta, q, thetadot, qdot [rad, rad, rad/s, rad/s].
        noise: (M, K, 4) standard normals (``None``: no noise), K >= the sample count; flight
            i reads row ``noise_rows[i]`` (M = N and row i without ``noise_rows``).
        torque_limit: hinge effort limit [N m] (``inf``: none).
        motor: one :class:`~drake_tail.model.actuator.Motor` for every flight, a
            :class:`~drake_tail.analysis.batch_control.MotorArrays` (one motor per flight), or
            ``None``.
        q_min, q_max: hinge range [rad] (``-inf``/``inf``: none).
        singular_tolerance, singular_torque: the controller's clamp (as the Drake controller).
        controller: ``"body-angle"`` (eq. 19; ``plan`` is the pitch's) or ``"tail-angle"``
            (eqs. 16-17; ``plan`` is the hinge angle's).
        estimator: the filter between the measurement and the controller
            (:mod:`drake_tail.analysis.batch_estimator`; sampled control only), or ``None``.
        noise_rows: (N,) the row of ``noise`` each flight reads (``None``: its own), so that
            many flights share one noise sequence (the co-design's candidates fly one study's
            draws).
    """

    plant: DesignArrays
    ctrl: DesignArrays
    theta0: np.ndarray
    q0: np.ndarray
    true_rate: np.ndarray
    plan: Plan
    kp: np.ndarray
    kv: np.ndarray
    end_time: np.ndarray
    period: "float | None"
    noise_period: float
    delay_steps: int
    noise_std: np.ndarray
    noise: "np.ndarray | None"
    torque_limit: np.ndarray
    motor: "Motor | MotorArrays | None"
    q_min: np.ndarray
    q_max: np.ndarray
    singular_tolerance: float = 1e-3
    singular_torque: float = 1e3
    controller: str = "body-angle"
    estimator: "BatchEstimator | None" = None
    noise_rows: "np.ndarray | None" = None

    def __len__(self) -> int:
        return len(self.plant)

    def check(self) -> "FlightBatch":
        """Raise :class:`BatchError` naming the first inconsistent input."""
        n = len(self)
        for name in ("theta0", "q0", "true_rate", "kp", "kv", "end_time", "torque_limit",
                     "q_min", "q_max"):
            value = np.asarray(getattr(self, name), dtype=float).reshape(-1)
            if value.size == 1 and n != 1:
                value = np.full(n, value[0])
            if value.shape != (n,):
                raise BatchError(f"{name}: {value.size} values for {n} flights", field=name)
            setattr(self, name, value)
        if len(self.ctrl) != n or self.plan.duration.shape != (n,):
            raise BatchError(f"ctrl/plan: need {n} entries", field="ctrl")
        if not np.all(np.isfinite(self.end_time) & (self.end_time > 0)):
            raise BatchError("end_time: accepted range > 0 s", field="end_time")
        if self.period is not None and not (math.isfinite(self.period) and self.period > 0):
            raise BatchError(f"period = {self.period}: accepted range > 0 s (or None)",
                             field="period")
        if not (math.isfinite(self.noise_period) and self.noise_period > 0):
            raise BatchError(f"noise_period = {self.noise_period}: accepted range > 0 s",
                             field="noise_period")
        if self.controller not in LAWS:
            raise BatchError(f"controller: {self.controller!r}; accepted: {', '.join(LAWS)}",
                             field="controller")
        if self.delay_steps and self.period is None:
            raise BatchError("delay: a measurement delay needs a control rate", field="delay")
        if self.estimator is not None:
            if self.period is None:
                raise BatchError("estimator: the batch engine filters under sampled control "
                                 "only", field="estimator")
            self.estimator.check(n)
        if isinstance(self.motor, MotorArrays) and len(self.motor) != n:
            raise BatchError(f"motor: {len(self.motor)} motors for {n} flights", field="motor")
        self.noise_std = np.broadcast_to(np.asarray(self.noise_std, dtype=float), (n, 4))
        if self.noise is not None:
            need = sample_count(float(np.max(self.end_time)), self.grid_period)
            need += 1 if self.estimator is not None else 0  # the low-pass reads row k + 1
            rows = n
            if self.noise_rows is not None:
                self.noise_rows = np.asarray(self.noise_rows, dtype=np.intp).reshape(-1)
                rows = len(self.noise)
                if self.noise_rows.shape != (n,) or np.any(
                        (self.noise_rows < 0) | (self.noise_rows >= rows)):
                    raise BatchError(f"noise_rows: need {n} rows of 0 .. {rows - 1}",
                                     field="noise_rows")
            if (self.noise.shape[0] != rows or self.noise.shape[1] < need
                    or self.noise.shape[2] != 4):
                raise BatchError(f"noise: shape {self.noise.shape}, need ({rows}, >= {need}, 4)",
                                 field="noise")
        return self

    def noise_at(self, k: int) -> np.ndarray:
        """The (N, 4) standard normals of sample ``k`` of every flight."""
        if self.noise_rows is None:
            return self.noise[:, k, :]
        return self.noise[self.noise_rows, k, :]

    def take(self, index) -> "FlightBatch":
        """The flights ``index`` (an index array or slice) as a batch of their own."""
        per_flight = {name: getattr(self, name)[index] for name in (
            "theta0", "q0", "true_rate", "kp", "kv", "end_time", "noise_std", "torque_limit",
            "q_min", "q_max")}
        shared = self.noise_rows is not None
        noise = self.noise if self.noise is None or shared else self.noise[index]
        motor = self.motor.take(index) if isinstance(self.motor, MotorArrays) else self.motor
        return FlightBatch(
            plant=self.plant.take(index), ctrl=self.ctrl.take(index), plan=self.plan.take(index),
            period=self.period, noise_period=self.noise_period, delay_steps=self.delay_steps,
            noise=noise, motor=motor, noise_rows=self.noise_rows[index] if shared else None,
            singular_tolerance=self.singular_tolerance, singular_torque=self.singular_torque,
            controller=self.controller,
            estimator=None if self.estimator is None else self.estimator.take(index),
            **per_flight)

    @property
    def grid_period(self) -> float:
        """The period of the loop's samples [s]: control period, or noise period."""
        return self.period if self.period is not None else self.noise_period


@dataclass
class FlightBatchResult:
    """Per-flight outputs, arrays of shape (N,) (SI units, radians).

    ``touchdown_*``: the state at the end time; ``hinge_min``/``hinge_max`` over every step;
    ``peak_torque`` the largest applied |torque|, ``peak_commanded_torque`` the largest held
    request; ``peak_hinge_rate`` the largest |qdot|; flags ``saturated`` (a request beyond the
    effort limit), ``motor_envelope_exceeded``, ``controller_clamped`` (the law hit its clamp),
    ``hinge_in_range``, ``singular`` (the law met its D* singularity, or M12 of the
    controller's model changed sign between steps); ``peak_power`` the largest |tau qdot| [W],
    ``tracking_error`` the largest |theta - theta_d| (tail-angle: |q - q_d|) [rad] over the
    steps; ``energy`` the
    electrical energy drawn [J] (motor with electrical keys; regenerated energy not stored);
    ``h0`` and ``momentum_drift`` (|h(end) - h0|, an integration check); ``diverged_time`` the
    time [s] a body or hinge rate passed :data:`~drake_tail.drake.flight.DIVERGED_RATE` (NaN
    when it never did): that flight stops there, as the Drake flight does, and its outputs are
    not a landing.
    """

    touchdown_pitch: np.ndarray
    touchdown_body_rate: np.ndarray
    touchdown_hinge_angle: np.ndarray
    touchdown_hinge_rate: np.ndarray
    hinge_min: np.ndarray
    hinge_max: np.ndarray
    hinge_in_range: np.ndarray
    peak_torque: np.ndarray
    peak_commanded_torque: np.ndarray
    peak_hinge_rate: np.ndarray
    saturated: np.ndarray
    motor_envelope_exceeded: np.ndarray
    controller_clamped: np.ndarray
    singular: np.ndarray
    peak_power: np.ndarray
    tracking_error: np.ndarray
    energy: "np.ndarray | None"
    h0: np.ndarray
    momentum_drift: np.ndarray
    diverged_time: "np.ndarray | None" = None
    steps: int = 0


def _derivative(plant, torque, t, x, stages):  # plant: its ReducedCoefficients
    """d/dt (theta, q, thetadot, qdot) under ``torque(t, *x) -> (request, applied, singular)``;
    the stage's request, applied torque, hinge rate and singular flag are appended to
    ``stages``."""
    theta, q, thetadot, qdot = x
    request, tau, singular = torque(t, theta, q, thetadot, qdot)
    stages.append((request, tau, qdot, singular))
    thetaddot, qddot = dynamics.accelerations(plant, q, thetadot, qdot, tau)
    return thetadot, qdot, thetaddot, qddot


def simulate_batch(batch: FlightBatch, *, max_step: float = DEFAULT_MAX_STEP
                   ) -> FlightBatchResult:
    """Fly every flight of ``batch`` (module docstring) and return the per-flight outputs.

    Args:
        batch: the inputs (:class:`FlightBatch`).
        max_step: largest RK4 step [s] (:data:`~drake_tail.model.bounds.BOUNDS` ``max_step``).

    Raises:
        BatchError: inconsistent inputs.
        StepBudgetError: more RK4 steps than
            :data:`~drake_tail.drake.step_budget.MAX_DISCRETE_STEPS` (a fixed-step integration
            is bounded like a discrete plant's run).
    """
    batch.check()
    bounds.check("max_step", max_step, error=BatchError)
    b = batch
    n = len(b)
    T = b.grid_period
    substeps = max(1, int(math.ceil(T / max_step - _TINY)))
    periods = sample_count(float(np.max(b.end_time)), T)
    if periods * substeps > MAX_DISCRETE_STEPS:  # bounded by construction, as a Drake run
        raise StepBudgetError(
            f"max_step: the batch's longest flight ({float(np.max(b.end_time)):.4g} s) in RK4 "
            f"steps of at most {max_step:g} s takes {periods * substeps} steps; accepted at "
            f"most {MAX_DISCRETE_STEPS} (a larger max_step or shorter flights)",
            field="max_step")
    sampled = b.period is not None
    law = dict(singular_tolerance=b.singular_tolerance, singular_torque=b.singular_torque)
    feedback = body_angle_torque if b.controller == "body-angle" else tail_angle_torque
    tracked = 0 if b.controller == "body-angle" else 1  # theta or q against the plan
    motor, limit = b.motor, b.torque_limit
    plant, ctrl = dynamics.coefficients(b.plant), dynamics.coefficients(b.ctrl)  # formed once

    theta, q, thetadot, qdot = (b.theta0.copy(), b.q0.copy(), b.true_rate.copy(), np.zeros(n))
    liftoff = (theta.copy(), q.copy(), thetadot.copy(), qdot.copy())
    h0 = dynamics.angular_momentum(plant, q, thetadot, qdot)
    hinge_min, hinge_max = q.copy(), q.copy()
    peak_torque = np.zeros(n)
    peak_request = np.zeros(n)
    peak_rate = np.zeros(n)
    saturated = np.zeros(n, dtype=bool)
    exceeded = np.zeros(n, dtype=bool)
    clamped = np.zeros(n, dtype=bool)
    touched = np.zeros(n, dtype=bool)
    peak_power = np.zeros(n)
    energy = np.zeros(n) if motor is not None and motor.has_electrical else None
    tracking = np.abs((theta, q)[tracked] - b.plan.desired(0.0)[0])
    m12_before = dynamics.m12(ctrl, q)
    history = []  # measurements for the delay line
    diverged_time = np.full(n, np.nan)
    est = b.estimator
    lowpass = est is not None and est.kind == "lowpass"
    xhat = liftoff if est is not None and est.kind == "kalman" else None
    z = liftoff if lowpass else ()  # the low-pass filter's state, integrated with the plant

    # A diverging flight overflows (inf, NaN) before its rate test stops it: no warnings.
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(periods):
            t0 = k * T
            span = np.clip(b.end_time - t0, 0.0, T)
            span = np.where((span > _TINY * T) & np.isnan(diverged_time), span, 0.0)
            active = span > 0.0
            if b.noise is not None:
                offset = b.noise_std * b.noise_at(k)
            else:
                offset = None
            filter_input = None
            if sampled:
                measured = (theta, q, thetadot, qdot)
                if offset is not None:
                    measured = tuple(v + offset[:, j] for j, v in enumerate(measured))
                if b.delay_steps:
                    history.append(measured)
                    seen = history[k - b.delay_steps] if k >= b.delay_steps else liftoff
                else:
                    seen = measured
                if lowpass:  # what the Diagram's filter integrates over [t_k, t_k+1)
                    ahead = k + 1 - b.delay_steps
                    if not b.delay_steps:
                        filter_input = (np.zeros((n, 4)) if b.noise is None
                                        else b.noise_std * b.noise_at(k + 1))
                    else:
                        filter_input = history[ahead] if ahead >= 0 else liftoff
                read = z if lowpass else xhat if xhat is not None else seen
                request, singular = feedback(ctrl, b.plan, t0, b.kp, b.kv, *read, **law)
                if xhat is not None:
                    xhat = kalman_update(est, xhat, seen, request, T)
                peak_request = np.where(active, np.maximum(peak_request, np.abs(request)),
                                        peak_request)
                clamped |= active & (np.abs(request) >= b.singular_torque * (1 - 1e-12))
                saturated |= active & (np.abs(request) > limit * (1 + 1e-12))

                def torque(t, th, qq, thd, qd, request=request, singular=singular):
                    return (request, applied_torque(request, qd, motor=motor, torque_limit=limit),
                            singular)
            else:
                def torque(t, th, qq, thd, qd, offset=offset):
                    m = (th, qq, thd, qd)
                    if offset is not None:
                        m = tuple(v + offset[:, j] for j, v in enumerate(m))
                    request, singular = feedback(ctrl, b.plan, t, b.kp, b.kv, *m, **law)
                    return (request, applied_torque(request, qd, motor=motor, torque_limit=limit),
                            singular)

            def rhs(t, x, stages, filter_input=filter_input):
                d = _derivative(plant, torque, t, x[:4], stages)
                if not lowpass:
                    return d
                u = filter_input if b.delay_steps else tuple(
                    v + filter_input[:, j] for j, v in enumerate(x[:4]))
                return d + lowpass_derivative(x[4:], u, est.time_constant)

            h = span / substeps
            if np.all(span == span[0]):  # one step for all: the plan is read once a stage
                h = h[0]
            for j in range(substeps):
                t = t0 + j * h
                x = (theta, q, thetadot, qdot) + tuple(z)
                stages = []
                k1 = rhs(t, x, stages)
                half = 0.5 * h
                k2 = rhs(t + half, tuple(v + half * d for v, d in zip(x, k1)), stages)
                k3 = rhs(t + half, tuple(v + half * d for v, d in zip(x, k2)), stages)
                k4 = rhs(t + h, tuple(v + h * d for v, d in zip(x, k3)), stages)
                sixth = h / 6.0
                x = tuple(np.where(active, v + sixth * (d1 + 2.0 * d2 + 2.0 * d3 + d4), v)
                          for v, d1, d2, d3, d4 in zip(x, k1, k2, k3, k4))
                theta, q, thetadot, qdot = x[:4]
                z = x[4:]
                if energy is not None:  # Simpson's weights of the RK4 stages: drawn power only
                    drawn = [np.maximum(electrical(motor, tau, qd)["power"], 0.0)
                             for _, tau, qd, _ in stages]
                    energy += np.where(active, sixth * (drawn[0] + 2.0 * drawn[1] + 2.0 * drawn[2]
                                                        + drawn[3]), 0.0)
                for request, tau, qd, singular in stages:
                    peak_torque = np.where(active, np.maximum(peak_torque, np.abs(tau)),
                                           peak_torque)
                    peak_power = np.where(active, np.maximum(peak_power, np.abs(tau * qd)),
                                          peak_power)
                    touched |= active & singular
                    if motor is not None:
                        exceeded |= active & envelope_exceeded(request, qd, motor=motor)
                    if not sampled:
                        peak_request = np.where(active, np.maximum(peak_request, np.abs(request)),
                                                peak_request)
                        clamped |= active & (np.abs(request) >= b.singular_torque * (1 - 1e-12))
                        saturated |= active & (np.abs(request) > limit * (1 + 1e-12))
                if b.controller == "body-angle":
                    m12 = dynamics.m12(ctrl, q)
                    touched |= active & (np.sign(m12) != np.sign(m12_before))
                    m12_before = m12
                tracking = np.where(active, np.maximum(tracking, np.abs(
                    (theta, q)[tracked] - b.plan.desired(t + h)[0])), tracking)
                hinge_min = np.where(active, np.minimum(hinge_min, q), hinge_min)
                hinge_max = np.where(active, np.maximum(hinge_max, q), hinge_max)
                peak_rate = np.where(active, np.maximum(peak_rate, np.abs(qdot)), peak_rate)
                runaway = active & ~((np.abs(thetadot) <= DIVERGED_RATE)
                                     & (np.abs(qdot) <= DIVERGED_RATE))
                diverged_time = np.where(runaway, t + h, diverged_time)
                if np.any(runaway):
                    active = active & ~runaway
                    h = np.where(active, h, 0.0)

    hinge = HingeRange(q_min=b.q_min, q_max=b.q_max)
    drift = np.abs(dynamics.angular_momentum(plant, q, thetadot, qdot) - h0)
    return FlightBatchResult(
        touchdown_pitch=theta, touchdown_body_rate=thetadot, touchdown_hinge_angle=q,
        touchdown_hinge_rate=qdot, hinge_min=hinge_min, hinge_max=hinge_max,
        hinge_in_range=hinge.contains(hinge_min, tol=0.0) & hinge.contains(hinge_max, tol=0.0),
        peak_torque=peak_torque, peak_commanded_torque=peak_request, peak_hinge_rate=peak_rate,
        saturated=saturated, motor_envelope_exceeded=exceeded, controller_clamped=clamped,
        singular=touched, peak_power=peak_power, tracking_error=tracking, energy=energy, h0=h0,
        momentum_drift=drift, diverged_time=diverged_time, steps=periods * substeps)
