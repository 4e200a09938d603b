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
"""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_tail.model import actuator
from drake_tail.model.actuator import Motor

__all__ = ["MOTOR_STATE_NAMES", "CLIP_REPORT_RTOL", "MotorSystem", "electrical_energy"]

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
            sit in it.
    """

    def __init__(self, motor: Motor, *, state_size: int = 8, state_indices=tuple(range(8))):
        super().__init__()
        self.set_name("hinge_motor")
        self._qdot_index = int(np.asarray(state_indices, dtype=int)[_QDOT])
        self._motor_index = self.DeclareNumericParameter(BasicVector(_vector(motor)))
        self.torque_request_input = self.DeclareVectorInputPort("torque_request", 1)
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.torque_output = self.DeclareVectorOutputPort("hinge_torque", 1, self.CalcHingeTorque)
        self.motor_state_output = self.DeclareVectorOutputPort(
            "motor_state", len(MOTOR_STATE_NAMES), self.CalcMotorState)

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
        request = float(self.torque_request_input.Eval(context)[0])
        qdot = float(self.plant_state_input.Eval(context)[self._qdot_index])
        return motor, request, qdot, float(actuator.clip_torque(motor, request, qdot))

    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        output.SetAtIndex(0, self._applied(context)[3])

    def CalcMotorState(self, context, output: BasicVector):  # noqa: N802
        motor, request, qdot, applied = self._applied(context)
        values = [request, applied, float(actuator.rotor_speed(motor, qdot)),
                  applied / motor.gear_ratio] + [math.nan] * 4
        if motor.has_electrical:
            e = actuator.electrical(motor, applied, qdot)
            values[4:] = [float(e[key]) for key in ("current", "voltage", "power",
                                                     "copper_loss")]
        output.SetFromVector(values)


def electrical_energy(time, power) -> float:
    """The electrical energy drawn [J]: the trapezoidal integral of max(power, 0) over ``time``
    [s] (regenerated energy is not stored, :mod:`drake_tail.model.actuator`); NaN when the power
    is unknown."""
    time, power = np.asarray(time, dtype=float), np.asarray(power, dtype=float)
    if power.size == 0 or np.any(np.isnan(power)):
        return math.nan
    drawn = np.maximum(power, 0.0)
    return float(np.sum(0.5 * (drawn[1:] + drawn[:-1]) * np.diff(time)))
