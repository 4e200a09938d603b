"""The paper's controllers as Drake LeafSystems (paper V, eqs. 12, 16-19; docs/errata.md items 3-5).

Every feedback controller has the input ports ``plant_state`` (the MultibodyPlant's full state
vector; the template's coordinates are picked with ``state_indices``, default ``[x, z, theta, q,
xdot, zdot, thetadot, qdot]`` = 0..7) and ``desired_state`` (the plan ``[y_d, ydot_d, yddot_d]``,
e.g. from Drake's ``TrajectorySource(plan, output_derivative_order=2)``), and the output port
``hinge_torque`` [N m]. The controller's model ``[m0, I0, m1, I1, r, l, Jr]`` (Jr: the motor's
reflected rotor inertia at the hinge) and gains ``[kp, kv]`` are a numeric parameter in the
Context (``set_model``), so one built Diagram runs any design; the model may differ from the
plant's.
The inertias are eq. (3)'s coefficients (:func:`drake_tail.model.dynamics.coefficients`).
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector,
    LeafSystem,
    NumericParameterIndex,
    ValueProducer,
)

from drake_tail.model import bounds, dynamics
from drake_tail.model.closed_forms import body_angle_zero_momentum
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams

__all__ = ["DEFAULT_STATE_INDICES", "ControllerConfigurationError", "Gains", "gains_for_duration",
           "BodyAngleController", "TailAngleController", "BangBangController",
           "check_body_angle_plan"]

DEFAULT_STATE_INDICES = tuple(range(8))
Q = 3  # the hinge angle in the state [x, z, theta, q, xdot, zdot, thetadot, qdot]


class ControllerConfigurationError(DrakeTailError):
    """A controller cannot be built as asked (singular configuration, bad gains, ...)."""


@dataclass(frozen=True)
class Gains:
    """PD gains of the feedback-linearized error dynamics e'' + kv e' + kp e = 0."""

    kp: float  # [1/s^2]
    kv: float  # [1/s]

    def __post_init__(self):
        for name in ("kp", "kv"):  # the bounds of model/bounds.py
            bounds.check(name, getattr(self, name), error=ControllerConfigurationError)


def gains_for_duration(duration: float, *, bandwidth: float = 10.0) -> Gains:
    """Gains that "depend on the maneuver's duration" (paper V.A): a critically damped error
    dynamics with natural frequency wn = bandwidth / duration, kp = wn^2, kv = 2 wn.

    Args:
        duration: maneuver time T [s], > 0.
        bandwidth: wn T (dimensionless), default 10: the error decays ~e^-10 over one maneuver.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ControllerConfigurationError(f"duration = {duration}: accepted range > 0 s",
                                           field="duration")
    bounds.check("bandwidth", bandwidth, error=ControllerConfigurationError)
    wn = bandwidth / duration
    if wn ** 2 > bounds.BOUNDS["kp"].high or 2 * wn > bounds.BOUNDS["kv"].high:
        raise ControllerConfigurationError(
            f"bandwidth = {bandwidth:g} over a maneuver of {duration:g} s: kp = (bandwidth / "
            f"duration)^2 = {wn ** 2:.3g} 1/s^2; accepted kp {bounds.accepted('kp')}, kv "
            f"{bounds.accepted('kv')} (a lower bandwidth or a longer maneuver)",
            field="bandwidth")
    return Gains(kp=wn ** 2, kv=2 * wn)


class _Model(NamedTuple):
    """The controller's model as :func:`dynamics.coefficients` reads it."""

    mu: float
    I0: float
    I1: float
    r: float
    l: float
    Jr: float


class _Constants(NamedTuple):
    """The per-design constants of the control laws: eq. (3)'s coefficients (``m22`` = M22 with
    the reflected rotor inertia) and the gains, as Python floats."""

    a: float
    b: float
    c: float
    m22: float
    kp: float
    kv: float


def _parameter_vector(params: TemplateParams, gains: Gains) -> list:
    return [params.m0, params.I0, params.m1, params.I1, params.r, params.l, params.Jr, gains.kp,
            gains.kv]


class _TemplateController(LeafSystem):
    """Shared ports (``plant_state``, ``desired_state`` in; ``hinge_torque`` out), the model
    parameter ``[m0, I0, m1, I1, r, l, Jr, kp, kv]`` and its derived constants.

    The constants (:class:`_Constants`) are a cache entry of the Context whose only prerequisite
    is the numeric parameter: Drake recomputes them when the model or gains change
    (:meth:`set_model`), not on every evaluation of the law, which then costs scalar ``math``
    operations only.
    """

    def __init__(self, model_params: TemplateParams, gains: Gains, state_size: int,
                 state_indices):
        super().__init__()
        self._indices = tuple(int(i) for i in state_indices)
        self._model_index = self.DeclareNumericParameter(
            BasicVector(_parameter_vector(model_params, gains)))
        self._constants_cache = self.DeclareCacheEntry(
            "model constants (a, b, c, m22, kp, kv)",
            ValueProducer(allocate=AbstractValue.Make(_Constants(*[0.0] * 6)).Clone,
                          calc=self.CalcConstants),
            {self.numeric_parameter_ticket(NumericParameterIndex(self._model_index))})
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.desired_input = self.DeclareVectorInputPort("desired_state", 3)
        self.torque_output = self.DeclareVectorOutputPort(
            "hinge_torque", 1, self.CalcHingeTorque)

    def set_model(self, context, model_params: TemplateParams, gains: Gains) -> None:
        """Set the controller's model and gains in ``context`` (this system's context)."""
        context.get_mutable_numeric_parameter(self._model_index).SetFromVector(
            _parameter_vector(model_params, gains))

    def CalcConstants(self, context, value):  # noqa: N802 (Drake style)
        """The cache entry's value from the numeric parameter (eq. 3 via
        :func:`dynamics.coefficients`)."""
        m0, I0, m1, I1, r, l, Jr, kp, kv = context.get_numeric_parameter(
            self._model_index).value()
        k = dynamics.coefficients(_Model(dynamics.effective_mass(m0, m1), I0, I1, r, l, Jr))
        value.set_value(_Constants(float(k.a), float(k.b), float(k.c), float(k.m22), float(kp),
                                   float(kv)))

    def _constants(self, context) -> _Constants:
        return self._constants_cache.Eval(context)

    def _angles(self, context) -> tuple:
        """``(theta, q, thetadot, qdot)`` of the template as Python floats."""
        x = self.plant_state_input.Eval(context).tolist()
        i = self._indices
        return x[i[2]], x[i[Q]], x[i[6]], x[i[7]]

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        raise NotImplementedError


class BodyAngleController(_TemplateController):
    """Feedback linearization of the body angle, eq. (19):

        tau = D*(q) (thetaddot_d + kv (thetadot_d - thetadot) + kp (theta_d - theta))
              + C*(q, qdot, thetadot)

    with D*, C* of eq. (18) and ``desired_state`` = ``[theta_d, thetadot_d, thetaddot_d]``. D* is
    singular where M12(q) = 0 (docs/errata.md item 4): within ``singular_tolerance``
    (|M12| < singular_tolerance * (I1 + mu l^2)) the torque is replaced by +-``singular_torque``
    [N m] (the sign of the full law) and the ``singular`` output port reads 1. Elsewhere the law
    is not clipped (the actuator's limits are the motor system's and the plant's).

    Ports: ``plant_state``, ``desired_state`` (in); ``hinge_torque`` (out, [N m]), ``singular``
    (out, 0 or 1).
    """

    def __init__(self, model_params: TemplateParams, *, gains: Gains, state_size: int = 8,
                 state_indices=DEFAULT_STATE_INDICES, singular_tolerance: float = 1e-3,
                 singular_torque: float = 1e3):
        super().__init__(model_params, gains, state_size, state_indices)
        self.set_name("body_angle_controller")
        self.singular_tolerance = singular_tolerance
        self.singular_torque = singular_torque
        self.singular_output = self.DeclareVectorOutputPort("singular", 1, self.CalcSingular)

    def CalcHingeTorque(self, context, output):  # noqa: N802
        # _angles and _constants inlined: this runs at every derivative evaluation
        x = self.plant_state_input.Eval(context).tolist()
        i = self._indices
        theta, q, thetadot, qdot = x[i[2]], x[i[Q]], x[i[6]], x[i[7]]
        theta_d, thetadot_d, thetaddot_d = self.desired_input.Eval(context).tolist()
        a, b, c, m22, kp, kv = self._constants_cache.Eval(context)
        command = thetaddot_d + kv * (thetadot_d - thetadot) + kp * (theta_d - theta)
        cos_q = math.cos(q)
        m11, m12 = a + 2.0 * b * cos_q, c + b * cos_q
        limit = self.singular_torque
        if abs(m12) < self.singular_tolerance * c:
            # D* = m12 - m11 M22 / m12 -> infinity: keep the sign the full law would have, at the
            # clamp magnitude.
            d_star_sign = -math.copysign(1.0, m12) if m12 != 0 else 1.0
            torque = math.copysign(limit, d_star_sign * command) if command else 0.0
        else:
            # eq. (18): D* = M12 - M11 M22 / M12, C* = b2 - M22 b1 / M12 with b of eq. (2).
            ks = b * math.sin(q)
            b1 = -ks * (qdot * qdot + 2.0 * qdot * thetadot)
            b2 = ks * thetadot * thetadot
            d_star = m12 - m11 * m22 / m12
            c_star = b2 - m22 * b1 / m12
            torque = d_star * command + c_star
            if not math.isfinite(torque):  # never hand inf/NaN to the plant
                torque = 0.0 if math.isnan(torque) else math.copysign(limit, torque)
        output.SetAtIndex(0, torque)

    def CalcSingular(self, context, output):  # noqa: N802
        q = float(self.plant_state_input.Eval(context)[self._indices[Q]])
        k = self._constants(context)
        b, c = k.b, k.c
        singular = abs(c + b * math.cos(q)) < self.singular_tolerance * c
        output.SetAtIndex(0, 1.0 if singular else 0.0)


class TailAngleController(_TemplateController):
    """Feedback linearization of the hinge angle on the Routhian reduction, eqs. (16)-(17):

        tau = D(q) (qddot_d + kv (qdot_d - qdot) + kp (q_d - q)) + C(q, qdot) qdot + G(q, h0^2)

    D, C, G as corrected in docs/errata.md item 3, ``desired_state`` = ``[q_d, qdot_d, qddot_d]``.
    The momentum h0 is the model's eq. (3) evaluated on the measured state (constant for the true
    plant), unless ``h0`` is given.

    Ports: ``plant_state``, ``desired_state`` (in); ``hinge_torque`` (out, [N m]).
    """

    def __init__(self, model_params: TemplateParams, *, gains: Gains,
                 h0: "float | None" = None, state_size: int = 8,
                 state_indices=DEFAULT_STATE_INDICES):
        super().__init__(model_params, gains, state_size, state_indices)
        self.set_name("tail_angle_controller")
        self.h0 = h0

    def CalcHingeTorque(self, context, output):  # noqa: N802
        _, q, thetadot, qdot = self._angles(context)
        q_d, qdot_d, qddot_d = self.desired_input.Eval(context).tolist()
        a, b, c, m22, kp, kv = self._constants(context)
        cos_q = math.cos(q)
        m11, m12 = a + 2.0 * b * cos_q, c + b * cos_q
        h0 = self.h0 if self.h0 is not None else m11 * thetadot + m12 * qdot  # eq. (3)
        command = qddot_d + kv * (qdot_d - qdot) + kp * (q_d - q)
        # eq. (16), docs/errata.md item 3: D = M22 - M12^2/M11, C = D'(q) qdot / 2,
        # G = h0^2 b sin q / M11^2
        s = math.sin(q)
        dm11, dm12 = -2.0 * b * s, -b * s
        d = m22 - m12 * m12 / m11
        d_prime = -(2.0 * m12 * dm12 * m11 - m12 * m12 * dm11) / (m11 * m11)
        torque = d * command + 0.5 * d_prime * qdot * qdot + h0 * h0 * b * s / (m11 * m11)
        output.SetAtIndex(0, torque)


class BangBangController(LeafSystem):
    """The open-loop maneuver of eq. (12): +tau for T/2, -tau for T/2, then zero.

    ``[torque [N m], duration [s], start_time [s]]`` is a numeric parameter of the Context
    (:meth:`set_maneuver`). Ports: ``hinge_torque`` (out, [N m]). It reads no state (open loop).
    """

    def __init__(self, torque: float, duration: float, *, start_time: float = 0.0):
        super().__init__()
        self.set_name("bang_bang_controller")
        _check_bang_bang(torque, duration)
        self._maneuver_index = self.DeclareNumericParameter(
            BasicVector([float(torque), float(duration), float(start_time)]))
        self.torque_output = self.DeclareVectorOutputPort("hinge_torque", 1, self.CalcHingeTorque)

    def set_maneuver(self, context, torque: float, duration: float, *,
                     start_time: float = 0.0) -> None:
        """Set the maneuver in ``context`` (this system's context)."""
        _check_bang_bang(torque, duration)
        context.get_mutable_numeric_parameter(self._maneuver_index).SetFromVector(
            [float(torque), float(duration), float(start_time)])

    def CalcHingeTorque(self, context, output):  # noqa: N802
        torque, duration, start_time = context.get_numeric_parameter(self._maneuver_index).value()
        s = context.get_time() - start_time
        if 0.0 <= s < duration / 2:
            value = torque
        elif duration / 2 <= s < duration:
            value = -torque
        else:
            value = 0.0
        output.SetAtIndex(0, value)


def _check_bang_bang(torque, duration):
    if not (math.isfinite(torque) and math.isfinite(duration) and duration > 0):
        raise ControllerConfigurationError(
            f"bang-bang torque = {torque}, duration = {duration}: need a finite torque and "
            "duration > 0 s", field="bang_bang_torque" if math.isfinite(duration) else "duration")


def check_body_angle_plan(params: TemplateParams, *, q0: float, dtheta: float, h0: float) -> None:
    """Refuse a body-angle maneuver whose planned path must cross the D* singularity.

    Detectable reliably only for h0 = 0, where the hinge angle is tied to the body angle by the
    holonomic constraint (eq. 8): dtheta/dq = -M12/M11 vanishes at the singular angles, so the body
    rotation reachable from q0 without crossing one is bounded. (With h0 != 0 the path depends on
    time and the controller's saturation flag is the run-time guard.)

    Raises:
        ControllerConfigurationError: naming the reachable range.
    """
    if not params.has_body_angle_singularity:
        return
    p = params
    if abs(p.M12(q0)) < 1e-9 * p.appendage_inertia:
        raise ControllerConfigurationError(
            f"q0 = {q0:.6g} rad: the body-angle controller is singular there (M12(q0) = 0, "
            "docs/errata.md item 4); start the hinge elsewhere or use tail-angle control",
            field="q0")
    if h0 != 0.0:
        return
    singular = np.array(p.singular_hinge_angles())
    # Nearest singular angles above and below q0 (with 2 pi periodicity).
    k_above = np.ceil((q0 - singular) / (2 * np.pi))
    above = (singular + 2 * np.pi * k_above).min()
    k_below = np.floor((q0 - singular) / (2 * np.pi))
    below = (singular + 2 * np.pi * k_below).max()
    # eq. (8), exact over any sweep
    reach = [float(body_angle_zero_momentum(p, q_end, q0)) for q_end in (above, below)]
    lo, hi = min(reach), max(reach)
    if not (lo < dtheta < hi):
        raise ControllerConfigurationError(
            f"dtheta = {dtheta:.6g} rad: with h0 = 0 this design can only rotate its body by "
            f"{lo:.6g} .. {hi:.6g} rad from q0 = {q0:.6g} rad before the hinge reaches the D* "
            f"singularity (M12(q) = 0 at q = {', '.join(f'{s:.4g}' for s in singular)} rad, "
            "docs/errata.md item 4): the planned path crosses it", field="dtheta")
