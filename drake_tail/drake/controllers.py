"""The paper's controllers as Drake LeafSystems (paper V, eqs. 12, 16-19; ERRATA items 3-5).

Every controller has an input port ``plant_state`` (the MultibodyPlant's full state vector; the
template's coordinates are picked with ``state_indices``, default ``[x, z, theta, q, xdot, zdot,
thetadot, qdot]`` = 0..7) and an output port ``hinge_torque`` [N m]. Model-based controllers use
their *own* copy of the parameters (``model_params``), which may differ from the plant's.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_tail.model.params import TemplateParams

DEFAULT_STATE_INDICES = tuple(range(8))
THETA, Q, THETADOT, QDOT = 2, 3, 6, 7


class ControllerConfigurationError(ValueError):
    """A controller cannot be built as asked (singular configuration, bad gains, ...)."""


@dataclass(frozen=True)
class Gains:
    """PD gains of the feedback-linearized error dynamics e'' + kv e' + kp e = 0."""

    kp: float  # [1/s^2]
    kv: float  # [1/s]

    def __post_init__(self):
        for name in ("kp", "kv"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ControllerConfigurationError(f"{name} = {value}: accepted range >= 0")


def gains_for_duration(duration: float, *, bandwidth: float = 10.0) -> Gains:
    """Gains that "depend on the maneuver's duration" (paper V.A): a critically damped error
    dynamics with natural frequency wn = bandwidth / duration, kp = wn^2, kv = 2 wn.

    Args:
        duration: maneuver time T [s], > 0.
        bandwidth: wn T (dimensionless), default 10: the error decays ~e^-10 over one maneuver.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ControllerConfigurationError(f"duration = {duration}: accepted range > 0 s")
    wn = bandwidth / duration
    return Gains(kp=wn ** 2, kv=2 * wn)


def _desired(trajectory, t):
    return (float(trajectory.value(t)[0, 0]), float(trajectory.EvalDerivative(t, 1)[0, 0]),
            float(trajectory.EvalDerivative(t, 2)[0, 0]))


class _TemplateController(LeafSystem):
    """Shared ports: ``plant_state`` in, ``hinge_torque`` out."""

    def __init__(self, model_params: TemplateParams, state_size: int, state_indices):
        super().__init__()
        self.model_params = model_params.replace()  # own copy
        self._indices = np.asarray(state_indices, dtype=int)
        p = self.model_params
        # Scalar constants of eq. (2), computed once: the Calc callbacks run at every derivative
        # evaluation, where numpy on single numbers costs more than the physics.
        self._mu = p.mu
        self._m11_const = p.I0 + p.I1 + self._mu * (p.l ** 2 + p.r ** 2)
        self._m11_cos = 2 * self._mu * p.r * p.l
        self._m12_const = p.I1 + self._mu * p.l ** 2
        self._m12_cos = self._mu * p.r * p.l
        self._M22 = p.M22
        self._k = self._mu * p.r * p.l  # mu r l
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.torque_output = self.DeclareVectorOutputPort(
            "hinge_torque", 1, self.CalcHingeTorque)

    def _state(self, context):
        return self.plant_state_input.Eval(context)[self._indices]

    def _m11_m12(self, q):
        c = math.cos(q)
        return self._m11_const + self._m11_cos * c, self._m12_const + self._m12_cos * c

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        raise NotImplementedError


class BodyAngleController(_TemplateController):
    """Feedback linearization of the body angle, eq. (19):

        tau = D*(q) (thetaddot_d + kv (thetadot_d - thetadot) + kp (theta_d - theta)) + C*(q, qdot, thetadot)

    with D*, C* of eq. (18). D* is singular where M12(q) = 0 (ERRATA item 4): within
    ``singular_tolerance`` (|M12| < singular_tolerance * M22) the torque is replaced by
    +-``singular_torque`` [N m] (the sign of the full law) and the ``singular`` output port reads 1.
    Elsewhere the law is not clipped (the actuator limit is the plant's URDF effort limit).

    Ports: ``plant_state`` (in), ``hinge_torque`` (out, [N m]), ``singular`` (out, 0 or 1),
    ``desired_body_angle`` (out, [theta_d, thetadot_d, thetaddot_d]).
    """

    def __init__(self, model_params: TemplateParams, trajectory, *, gains: Gains,
                 state_size: int = 8, state_indices=DEFAULT_STATE_INDICES,
                 singular_tolerance: float = 1e-3, singular_torque: float = 1e3):
        super().__init__(model_params, state_size, state_indices)
        self.set_name("body_angle_controller")
        self.trajectory = trajectory
        self.gains = gains
        self.singular_tolerance = singular_tolerance
        self.singular_torque = singular_torque
        self.singular_output = self.DeclareVectorOutputPort("singular", 1, self.CalcSingular)
        self.desired_output = self.DeclareVectorOutputPort(
            "desired_body_angle", 3, self.CalcDesired)

    def _is_singular(self, q) -> bool:
        return abs(self._m11_m12(q)[1]) < self.singular_tolerance * self._M22

    def CalcHingeTorque(self, context, output):  # noqa: N802
        _, _, theta, q, _, _, thetadot, qdot = self._state(context)
        theta_d, thetadot_d, thetaddot_d = _desired(self.trajectory, context.get_time())
        g = self.gains
        command = thetaddot_d + g.kv * (thetadot_d - thetadot) + g.kp * (theta_d - theta)
        m11, m12 = self._m11_m12(q)
        limit = self.singular_torque
        if abs(m12) < self.singular_tolerance * self._M22:
            # D* = m12 - m11 M22 / m12 -> infinity: keep the sign the full law would have, at the
            # clamp magnitude.
            d_star_sign = -math.copysign(1.0, m12) if m12 != 0 else 1.0
            torque = math.copysign(limit, d_star_sign * command) if command else 0.0
        else:
            # eq. (18): D* = M12 - M11 M22 / M12, C* = b2 - M22 b1 / M12 with b of eq. (2).
            ks = self._k * math.sin(q)
            b1 = -ks * (qdot * qdot + 2.0 * qdot * thetadot)
            b2 = ks * thetadot * thetadot
            d_star = m12 - m11 * self._M22 / m12
            c_star = b2 - self._M22 * b1 / m12
            torque = d_star * command + c_star
            if not math.isfinite(torque):  # never hand inf/NaN to the plant
                torque = 0.0 if math.isnan(torque) else math.copysign(limit, torque)
        output.SetAtIndex(0, torque)

    def CalcSingular(self, context, output):  # noqa: N802
        q = self._state(context)[Q]
        output.SetAtIndex(0, 1.0 if self._is_singular(q) else 0.0)

    def CalcDesired(self, context, output):  # noqa: N802
        output.SetFromVector(_desired(self.trajectory, context.get_time()))


class TailAngleController(_TemplateController):
    """Feedback linearization of the hinge angle on the Routhian reduction, eqs. (16)-(17):

        tau = D(q) (qddot_d + kv (qdot_d - qdot) + kp (q_d - q)) + C(q, qdot) qdot + G(q, h0^2)

    D, C, G as corrected in ERRATA item 3. The momentum h0 is the model's eq. (3) evaluated on the
    measured state (constant for the true plant), unless ``h0`` is given.

    Ports: ``plant_state`` (in), ``hinge_torque`` (out, [N m]), ``desired_hinge_angle`` (out).
    """

    def __init__(self, model_params: TemplateParams, trajectory, *, gains: Gains,
                 h0: "float | None" = None, state_size: int = 8,
                 state_indices=DEFAULT_STATE_INDICES):
        super().__init__(model_params, state_size, state_indices)
        self.set_name("tail_angle_controller")
        self.trajectory = trajectory
        self.gains = gains
        self.h0 = h0
        self.desired_output = self.DeclareVectorOutputPort(
            "desired_hinge_angle", 3, self.CalcDesired)

    def CalcHingeTorque(self, context, output):  # noqa: N802
        _, _, _, q, _, _, thetadot, qdot = self._state(context)
        q_d, qdot_d, qddot_d = _desired(self.trajectory, context.get_time())
        m11, m12 = self._m11_m12(q)
        h0 = self.h0 if self.h0 is not None else m11 * thetadot + m12 * qdot  # eq. (3)
        g = self.gains
        command = qddot_d + g.kv * (qdot_d - qdot) + g.kp * (q_d - q)
        # eq. (16), ERRATA item 3: D = M22 - M12^2/M11, C = D'(q) qdot / 2, G = h0^2 k sin q/M11^2
        s = math.sin(q)
        dm11, dm12 = -2.0 * self._k * s, -self._k * s
        d = self._M22 - m12 * m12 / m11
        d_prime = -(2.0 * m12 * dm12 * m11 - m12 * m12 * dm11) / (m11 * m11)
        torque = d * command + 0.5 * d_prime * qdot * qdot + h0 * h0 * self._k * s / (m11 * m11)
        output.SetAtIndex(0, torque)

    def CalcDesired(self, context, output):  # noqa: N802
        output.SetFromVector(_desired(self.trajectory, context.get_time()))


class BangBangController(LeafSystem):
    """The open-loop maneuver of eq. (12): +tau for T/2, -tau for T/2, then zero.

    Ports: ``hinge_torque`` (out, [N m]). It reads no state (open loop).
    """

    def __init__(self, torque: float, duration: float, *, start_time: float = 0.0):
        super().__init__()
        self.set_name("bang_bang_controller")
        if not (math.isfinite(torque) and math.isfinite(duration) and duration > 0):
            raise ControllerConfigurationError(
                f"bang-bang torque = {torque}, duration = {duration}: need a finite torque and "
                "duration > 0 s")
        self.torque, self.duration, self.start_time = float(torque), float(duration), start_time
        self.torque_output = self.DeclareVectorOutputPort("hinge_torque", 1, self.CalcHingeTorque)

    def CalcHingeTorque(self, context, output):  # noqa: N802
        s = context.get_time() - self.start_time
        if 0.0 <= s < self.duration / 2:
            value = self.torque
        elif self.duration / 2 <= s < self.duration:
            value = -self.torque
        else:
            value = 0.0
        output.SetAtIndex(0, value)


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
    if abs(p.M12(q0)) < 1e-9 * p.M22:
        raise ControllerConfigurationError(
            f"q0 = {q0:.6g} rad: the body-angle controller is singular there (M12(q0) = 0, "
            "ERRATA item 4); start the hinge elsewhere or use tail-angle control")
    if h0 != 0.0:
        return
    singular = np.array(p.singular_hinge_angles())
    # Nearest singular angles above and below q0 (with 2 pi periodicity).
    k_above = np.ceil((q0 - singular) / (2 * np.pi))
    above = (singular + 2 * np.pi * k_above).min()
    k_below = np.floor((q0 - singular) / (2 * np.pi))
    below = (singular + 2 * np.pi * k_below).max()
    from drake_tail.symbolic.holonomy import (
        body_angle_zero_momentum,  # eq. (8), exact over any sweep
    )
    reach = [float(body_angle_zero_momentum(p, q_end, q0)) for q_end in (above, below)]
    lo, hi = min(reach), max(reach)
    if not (lo < dtheta < hi):
        raise ControllerConfigurationError(
            f"dtheta = {dtheta:.6g} rad: with h0 = 0 this design can only rotate its body by "
            f"{lo:.6g} .. {hi:.6g} rad from q0 = {q0:.6g} rad before the hinge reaches the D* "
            f"singularity (M12(q) = 0 at q = {', '.join(f'{s:.4g}' for s in singular)} rad, "
            "ERRATA item 4): the planned path crosses it")
