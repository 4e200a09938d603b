"""The batch engine's controller side, as numpy arrays over the samples: the designs, the plan,
eq. (19)'s body-angle law with the Drake controller's clamp, and the actuator chain.

Each function mirrors one Drake system of the flight Diagram so that both engines compute the
same torque from the same measurement:

* :func:`body_angle_torque` - :class:`drake_tail.drake.controllers.BodyAngleController`:
  ``tau = D*(q) (thetaddot_d + kv (thetadot_d - thetadot) + kp (theta_d - theta)) + C*(q, qdot,
  thetadot)`` (eq. 19, D* and C* of eq. 18 from :mod:`drake_tail.model.dynamics`, on the
  controller's own parameters). Within ``|M12| < singular_tolerance (I1 + mu l^2)`` (the D*
  singularity, docs/errata.md item 4) it is ``+-singular_torque`` with the sign the full law
  would have; a non-finite torque becomes 0 (NaN) or ``+-singular_torque`` (inf).
* :func:`tail_angle_torque` - :class:`drake_tail.drake.controllers.TailAngleController`:
  eqs. (16)-(17), ``D(q) command + C(q, qdot) qdot + G(q, h0^2)``
  (:func:`drake_tail.model.dynamics.hinge_angle_inverse_dynamics`, h0 of eq. 3 on the measured
  state), for maneuvers.
* :func:`applied_torque` - the motor (:func:`drake_tail.model.actuator.clip_torque`, the
  four-quadrant envelope at the true hinge rate) then the plant's effort limit (Drake clamps the
  actuation at the URDF effort limit). The motor is one
  :class:`~drake_tail.model.actuator.Motor` for every sample or a :class:`MotorArrays` (one per
  sample: the actuator functions are elementwise, so each sample sees its own motor exactly).
* :class:`Plan` - the quintic of :func:`drake_tail.model.trajectories.quintic_coefficients` from
  ``theta0`` at the planned lift-off rate to the touchdown pitch at rest in the maneuver time,
  then held (a PiecewisePolynomial evaluated past its end holds its end value). Samples with the
  same plan share one row of coefficients: at one time for all, a plan is evaluated once.

Units: SI, radians.
"""

import numpy as np

from drake_tail.drake.motor import CLIP_REPORT_RTOL
from drake_tail.model import dynamics
from drake_tail.model.actuator import Motor, clip_torque, exceeds_envelope
from drake_tail.model.trajectories import quintic_coefficients

__all__ = ["LAWS", "DesignArrays", "MotorArrays", "Plan", "body_angle_torque",
           "tail_angle_torque", "applied_torque", "envelope_exceeded"]

#: The feedback laws the batch engine evaluates (the Drake controllers' names).
LAWS = ("body-angle", "tail-angle")


class DesignArrays:
    """Template parameters as arrays, one entry per sample (anything
    :func:`drake_tail.model.dynamics.coefficients` takes): ``m0, I0, m1, I1, r, l`` and the
    reflected rotor inertia ``Jr`` at the hinge [SI]."""

    FIELDS = ("m0", "I0", "m1", "I1", "r", "l", "Jr")

    def __init__(self, *, m0, I0, m1, I1, r, l, Jr=0.0):
        values = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                       for v in (m0, I0, m1, I1, r, l, Jr)))
        for name, value in zip(self.FIELDS, values):
            setattr(self, name, np.array(value, dtype=float).reshape(-1))

    @classmethod
    def from_params(cls, params_list, Jr=None) -> "DesignArrays":
        """From :class:`~drake_tail.model.params.TemplateParams` objects (``Jr``: one value or
        one per design; default each design's own ``Jr``, 0 where it has none)."""
        params_list = list(params_list)
        if Jr is None:
            Jr = [float(getattr(p, "Jr", 0.0)) for p in params_list]
        columns = {name: [float(getattr(p, name)) for p in params_list]
                   for name in cls.FIELDS[:-1]}
        return cls(**columns, Jr=Jr)

    @property
    def mu(self):
        """Effective mass m0 m1 / (m0 + m1) [kg] (docs/errata.md item 1)."""
        return dynamics.effective_mass(self.m0, self.m1)

    def __len__(self) -> int:
        return self.m0.size

    def take(self, index) -> "DesignArrays":
        return DesignArrays(**{name: getattr(self, name)[index] for name in self.FIELDS})


class Plan:
    """The body-angle plans of the samples: quintic coefficients ``c`` (N, 6) on ``[0, T]``,
    ``T = duration`` (N,), then the end value held. The distinct plans are kept once
    (``rows`` (N,) indexes them)."""

    FIELDS = ("c", "c1", "c2", "duration", "target")

    def __init__(self, *, theta0, target, duration, start_rate):
        theta0, target, duration, start_rate = np.broadcast_arrays(
            *(np.asarray(v, dtype=float).reshape(-1) for v in (theta0, target, duration,
                                                               start_rate)))
        cache = {}
        rows = []
        for key in zip(theta0.tolist(), target.tolist(), duration.tolist(), start_rate.tolist()):
            if key not in cache:
                cache[key] = len(cache)
            rows.append(cache[key])
        keys = list(cache)
        self.rows = np.array(rows, dtype=np.intp)
        self.unique = {"c": np.array([quintic_coefficients(k[0], k[1], k[2], start_rate=k[3])
                                      for k in keys], dtype=float).reshape(-1, 6),
                       "duration": np.array([k[2] for k in keys], dtype=float),
                       "target": np.array([k[1] for k in keys], dtype=float)}
        self.unique["c1"] = self.unique["c"][:, 1:] * np.arange(1, 6)     # d/dt
        self.unique["c2"] = self.unique["c1"][:, 1:] * np.arange(1, 5)    # d2/dt2

    def __getattr__(self, name):
        if name in Plan.FIELDS:  # the per-sample view: c (N, 6), duration (N,), ...
            return self.unique[name][self.rows]
        raise AttributeError(name)

    def take(self, index) -> "Plan":
        plan = object.__new__(Plan)
        plan.unique, plan.rows = self.unique, self.rows[index]
        return plan

    def desired(self, t):
        """``(theta_d, thetadot_d, thetaddot_d)`` at time(s) ``t`` [s] (scalar or (N,))."""
        u = self.unique
        if np.ndim(t) == 0:  # one time for all: each distinct plan once
            values = _desired(u["c"], u["c1"], u["c2"], u["duration"], u["target"], t)
            return tuple(v[self.rows] for v in values)
        return _desired(*(u[name][self.rows] for name in Plan.FIELDS), t)


def _desired(c, c1, c2, duration, target, t):
    s = np.minimum(np.broadcast_to(np.asarray(t, dtype=float), duration.shape), duration)
    value = _horner(c, s)
    rate = _horner(c1, s)
    acceleration = _horner(c2, s)
    after = np.asarray(t, dtype=float) >= duration
    return (np.where(after, target, value), np.where(after, 0.0, rate),
            np.where(after, 0.0, acceleration))


class MotorArrays:
    """One motor per sample: the fields of :class:`~drake_tail.model.actuator.Motor` as (N,)
    arrays, read by the actuator functions of :mod:`drake_tail.model.actuator` exactly as a
    Motor's (they are elementwise). Built from validated Motors (:meth:`from_motors`); the
    electrical keys are all given or all absent."""

    FIELDS = ("stall_torque", "free_speed", "rotor_inertia", "gear_ratio", "torque_constant",
              "resistance", "torque_cap")

    def __init__(self, **fields):
        for name in self.FIELDS:
            value = fields[name]
            setattr(self, name, None if value is None else np.asarray(value, dtype=float))

    @classmethod
    def from_motors(cls, motors) -> "MotorArrays":
        """From :class:`~drake_tail.model.actuator.Motor` objects, one per sample.

        Raises:
            ValueError: some have a torque constant and resistance and others not.
        """
        motors = list(motors)
        electrical = {m.has_electrical for m in motors}
        if len(electrical) != 1:
            raise ValueError("motors: either all have torque_constant and resistance, or none")
        columns = {name: [getattr(m, name) for m in motors] for name in cls.FIELDS}
        if not electrical.pop():
            columns.update(torque_constant=None, resistance=None)
        return cls(**columns)

    def __len__(self) -> int:
        return self.gear_ratio.size

    def take(self, index) -> "MotorArrays":
        return MotorArrays(**{name: None if getattr(self, name) is None
                              else getattr(self, name)[index] for name in self.FIELDS})

    @property
    def has_electrical(self) -> bool:
        return self.torque_constant is not None and self.resistance is not None

    @property
    def hinge_stall_torque(self):
        """gear_ratio x torque_cap [N m] (as
        :attr:`~drake_tail.model.actuator.Motor.hinge_stall_torque`)."""
        return self.gear_ratio * self.torque_cap


def _horner(c, s):
    value = c[:, -1].copy()
    for k in range(c.shape[1] - 2, -1, -1):
        value = value * s + c[:, k]
    return value


def body_angle_torque(ctrl: DesignArrays, plan: Plan, t, kp, kv, theta, q, thetadot, qdot, *,
                      singular_tolerance: float = 1e-3, singular_torque: float = 1e3):
    """Eq. (19)'s torque [N m] on the controller's model ``ctrl`` for measured ``theta, q,
    thetadot, qdot`` at time ``t`` (arrays over the samples; see the module docstring for the
    clamp). Returns ``(torque, singular)``."""
    theta_d, thetadot_d, thetaddot_d = plan.desired(t)
    command = thetaddot_d + kv * (thetadot_d - thetadot) + kp * (theta_d - theta)
    m12 = dynamics.m12(ctrl, q)
    singular = np.abs(m12) < singular_tolerance * dynamics.coefficients(ctrl).c
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        torque = (dynamics.body_D_star(ctrl, q) * command
                  + dynamics.body_C_star(ctrl, q, thetadot, qdot))
    torque = np.where(np.isnan(torque), 0.0, torque)
    torque = np.where(np.isinf(torque), np.copysign(singular_torque, torque), torque)
    if np.any(singular):
        d_star_sign = np.where(m12 != 0.0, -np.sign(m12), 1.0)
        clamped = np.where(command != 0.0, np.copysign(singular_torque, d_star_sign * command),
                           0.0)
        torque = np.where(singular, clamped, torque)
    return torque, singular


def tail_angle_torque(ctrl: DesignArrays, plan: Plan, t, kp, kv, theta, q, thetadot, qdot, **_):
    """Eqs. (16)-(17)'s torque [N m] on the controller's model ``ctrl``, as
    :class:`drake_tail.drake.controllers.TailAngleController` computes it: the plan is the hinge
    angle's, and h0 is eq. (3) on the measured state (``theta`` is not read). Returns
    ``(torque, singular)`` with ``singular`` all False (the Routhian law has no singularity)."""
    q_d, qdot_d, qddot_d = plan.desired(t)
    command = qddot_d + kv * (qdot_d - qdot) + kp * (q_d - q)
    h0 = dynamics.angular_momentum(ctrl, q, thetadot, qdot)
    torque = dynamics.hinge_angle_inverse_dynamics(ctrl, q, qdot, command, h0)
    return torque, np.zeros(np.shape(torque), dtype=bool)


def applied_torque(request, hinge_rate, *, motor: "Motor | MotorArrays | None", torque_limit):
    """The hinge torque [N m] the plant receives for ``request``: clipped to the motor's envelope
    at the true ``hinge_rate`` (when there is a motor), then to +-``torque_limit`` (inf: none)."""
    tau = request if motor is None else clip_torque(motor, request, hinge_rate)
    return np.minimum(np.maximum(tau, -torque_limit), torque_limit)


def envelope_exceeded(request, hinge_rate, *, motor: "Motor | MotorArrays | None"):
    """True where the motor could not give ``request`` at ``hinge_rate`` by more than
    :data:`~drake_tail.drake.motor.CLIP_REPORT_RTOL` of its hinge stall torque, the Drake
    flight's criterion (False without a motor)."""
    if motor is None:
        return np.zeros(np.shape(request), dtype=bool)
    return exceeds_envelope(motor, request, hinge_rate, rtol=CLIP_REPORT_RTOL)
