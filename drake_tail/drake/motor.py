"""The hinge motor as a Drake LeafSystem between the controller and the plant's actuation input.

:class:`MotorSystem` gives the plant the hinge torque the motor can actually produce: the
controller's request clipped to the four-quadrant envelope of
:func:`drake_tail.model.actuator.clip_torque` at the hinge rate read from the plant's state (the
one envelope implementation, shared with the batch engine; the braking assumption is in
:mod:`drake_tail.model.actuator`). The gearbox's reflected inertia is not here: it is in the
plant (``drake:rotor_inertia``, see :mod:`drake_tail.drake.plant`).

Ports: ``torque_request`` [N m at the hinge] and ``plant_state`` (the MultibodyPlant's full
state) in; ``hinge_torque`` [N m, applied] and ``motor_state`` out, the latter
``[request, applied, rotor_speed, shaft_torque, current, voltage, power, copper_loss]``
(N m, N m, rad/s, N m, A, V, W, W; the electrical entries are NaN without the motor's
``torque_constant`` and ``resistance``). The motor's numbers are a numeric parameter of the
Context (:meth:`MotorSystem.set_motor`), so one built Diagram runs any motor.

Several joints (the spatial templates: two tail joints, three wheels): with ``rate_indices`` the
system drives n joints with the same motor and gearbox, each clipped at its own rate (the
envelope is vectorized). The ports are then n wide and ``motor_state`` holds the eight
quantities above for every joint, quantity by quantity: entry ``k n + j`` is quantity ``k`` of
joint ``j`` (:func:`motor_state_column`). With one joint this is the planar layout.
"""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_tail.model import actuator
from drake_tail.model.actuator import Motor

__all__ = ["MOTOR_STATE_NAMES", "CLIP_REPORT_RTOL", "MotorSystem", "electrical_energy",
           "motor_state_column"]

#: A request beyond the envelope by more than this fraction of the hinge stall torque counts as
#: clipped in the results (``motor_envelope_exceeded``); smaller excesses are the tracking noise
#: of a plan that rides the motor line (~1e-6 for the optimizer's plans).
CLIP_REPORT_RTOL = 1e-3

MOTOR_STATE_NAMES = ("torque_request", "torque_applied", "rotor_speed", "shaft_torque",
                     "current", "voltage", "electrical_power", "copper_loss")
_FIELDS = ("stall_torque", "free_speed", "rotor_inertia", "gear_ratio", "torque_constant",
           "resistance", "voltage", "peak_current")
_QDOT = 7  # the hinge rate in the template's [x, z, theta, q, xdot, zdot, thetadot, qdot]


def _vector(motor: Motor) -> list:
    return [math.nan if getattr(motor, name) is None else float(getattr(motor, name))
            for name in _FIELDS]


class MotorSystem(LeafSystem):
    """The hinge motor's torque envelope (see the module docstring).

    Args:
        motor: the motor and gearbox (:class:`~drake_tail.model.actuator.Motor`).
        state_size: size of the plant's state vector.
        state_indices: where the template's ``[x, z, theta, q, xdot, zdot, thetadot, qdot]``
            sit in it (the planar template; the hinge rate is its entry 7).
        rate_indices: instead, the indices in the plant's state of the rates [rad/s] of the n
            joints this motor drives (one motor and gearbox per joint); the ports are n wide.
    """

    def __init__(self, motor: Motor, *, state_size: int = 8, state_indices=tuple(range(8)),
                 rate_indices=None):
        super().__init__()
        self.set_name("hinge_motor")
        if rate_indices is None:
            rate_indices = [np.asarray(state_indices, dtype=int)[_QDOT]]
        self._rate_indices = np.asarray(rate_indices, dtype=int).reshape(-1)
        n = self.num_joints
        self._motor_index = self.DeclareNumericParameter(BasicVector(_vector(motor)))
        self.torque_request_input = self.DeclareVectorInputPort("torque_request", n)
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.torque_output = self.DeclareVectorOutputPort("hinge_torque", n, self.CalcHingeTorque)
        self.motor_state_output = self.DeclareVectorOutputPort(
            "motor_state", len(MOTOR_STATE_NAMES) * n, self.CalcMotorState)

    @property
    def num_joints(self) -> int:
        """The number of joints this motor model drives."""
        return len(self._rate_indices)

    def set_motor(self, context, motor: Motor) -> None:
        """Use ``motor`` in ``context`` (this system's context)."""
        context.get_mutable_numeric_parameter(self._motor_index).SetFromVector(_vector(motor))

    def motor(self, context) -> Motor:
        """The :class:`~drake_tail.model.actuator.Motor` in ``context``."""
        values = context.get_numeric_parameter(self._motor_index).value()
        return Motor(**{name: (None if math.isnan(v) else float(v))
                        for name, v in zip(_FIELDS, values)})

    def _applied(self, context):
        motor = self.motor(context)
        request = np.array(self.torque_request_input.Eval(context), dtype=float)
        qdot = np.array(self.plant_state_input.Eval(context), dtype=float)[self._rate_indices]
        return motor, request, qdot, np.asarray(actuator.clip_torque(motor, request, qdot))

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        output.SetFromVector(self._applied(context)[3])

    def CalcMotorState(self, context, output: BasicVector):  # noqa: N802
        motor, request, qdot, applied = self._applied(context)
        nan = np.full(self.num_joints, math.nan)
        values = [request, applied, actuator.rotor_speed(motor, qdot),
                  applied / motor.gear_ratio, nan, nan, nan, nan]
        if motor.has_electrical:
            e = actuator.electrical(motor, applied, qdot)
            values[4:] = [e[key] for key in ("current", "voltage", "power", "copper_loss")]
        output.SetFromVector(np.concatenate(values))


def motor_state_column(motor_state, name: str, joint: int = 0, num_joints: int = 1):
    """Quantity ``name`` (one of :data:`MOTOR_STATE_NAMES`) of joint ``joint`` from logged
    ``motor_state`` rows (N, 8 num_joints) of a :class:`MotorSystem` driving ``num_joints``."""
    return np.asarray(motor_state)[:, MOTOR_STATE_NAMES.index(name) * num_joints + joint]


def electrical_energy(time, power) -> float:
    """The electrical energy drawn [J]: the trapezoidal integral of max(power, 0) over ``time``
    [s] (regenerated energy is not stored, :mod:`drake_tail.model.actuator`); NaN when the power
    is unknown."""
    time, power = np.asarray(time, dtype=float), np.asarray(power, dtype=float)
    if power.size == 0 or np.any(np.isnan(power)):
        return math.nan
    drawn = np.maximum(power, 0.0)
    return float(np.sum(0.5 * (drawn[1:] + drawn[:-1]) * np.diff(time)))
