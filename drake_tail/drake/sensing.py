"""What the loop measures and what the logs read: the measurement chain (sampled control, noise,
delay), Drake's read-out of the momentum and the CoM, and the touchdown witness.

**Measurement chain** (:class:`Measurement`, wired by :func:`add_measurement_chain` and
:func:`add_torque_hold` inside :func:`drake_tail.drake.diagrams.add_controlled_template`)::

    plant state --(+ noise)--(DiscreteTimeDelay)--> controller --(ZeroOrderHold)--> plant actuation

* ``control_period`` [s]: ``None`` is continuous-time control; otherwise the controller's torque
  is sampled and held (ZeroOrderHold, first sample at t = 0): the torque applied in
  ``[t_k, t_k+1)`` is computed from the measurement at ``t_k``.
* ``noise_std``: standard deviations [rad, rad, rad/s, rad/s] of Gaussian noise added to the
  measured theta, q, thetadot, qdot, drawn by Drake's ``RandomSource`` every ``noise_period``
  [s] from the seed set with :func:`initialize_measurement` (runs are bitwise reproducible).
* ``delay_steps``: the measurement reaches the controller that many control periods later
  (a DiscreteTimeDelay; before t = 0 the sensor read the initial state).

The read-outs hold a Context of the plant as an abstract parameter (a scratch copy carrying the
design, see :meth:`MomentumMonitor.set_design`), so they follow a design set on a built Diagram.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector,
    EventStatus,
    LeafSystem,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)
from pydrake.systems.primitives import (
    Adder,
    DiscreteTimeDelay,
    MatrixGain,
    RandomSource,
    ZeroOrderHold,
)

from drake_tail.drake.plant import TemplateModel, set_design
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams

__all__ = ["CONTINUOUS_NOISE_RATE", "Measurement", "MeasurementChain", "add_measurement_chain",
           "add_torque_hold", "initialize_measurement", "MomentumMonitor", "TouchdownDetector"]

#: Noise sampling rate under continuous-time control [Hz].
CONTINUOUS_NOISE_RATE = 1000.0


class _PlantReadout(LeafSystem):
    """Input ``plant_state``; a scratch Context of the plant (with the design) as a parameter."""

    def __init__(self, model: TemplateModel):
        super().__init__()
        self._model = model
        self._plant_context_index = self.DeclareAbstractParameter(
            AbstractValue.Make(model.plant.CreateDefaultContext()))
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", model.plant.num_multibody_states())

    def set_design(self, context, params: TemplateParams) -> None:
        """Read out the design ``params`` in ``context`` (this system's context)."""
        plant_context = context.get_mutable_abstract_parameter(
            self._plant_context_index).get_mutable_value()
        set_design(self._model, plant_context, params)

    def _plant_context(self, context):
        plant_context = context.get_abstract_parameter(self._plant_context_index).get_value()
        self._model.plant.SetPositionsAndVelocities(plant_context,
                                                    self.plant_state_input.Eval(context))
        return plant_context


class MomentumMonitor(_PlantReadout):
    """Drake's read-out of one template: input ``plant_state``; output ``momentum`` =
    [h about the system CoM (nose-up positive) [kg m^2/s], CoM x, CoM z [m], CoM xdot, zdot [m/s]]
    (CalcSpatialMomentumInWorldAboutPoint, CalcCenterOfMassPositionInWorld)."""

    def __init__(self, model: TemplateModel):
        super().__init__(model)
        self.set_name("momentum_monitor")
        self.momentum_output = self.DeclareVectorOutputPort("momentum", 5, self.CalcMomentum)

    def CalcMomentum(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        plant_context = self._plant_context(context)
        m = self._model
        output.SetFromVector(np.concatenate([[m.angular_momentum(plant_context)],
                                             m.com_position(plant_context),
                                             m.com_velocity(plant_context)]))


class TouchdownDetector(_PlantReadout):
    """Input ``plant_state``; a witness function (CoM z - touchdown height, positive then
    non-positive) whose event records the touchdown time in the discrete state and ends the
    simulation (the Simulator returns ``kReachedTerminationCondition``). The touchdown height
    [m] is a numeric parameter."""

    def __init__(self, model: TemplateModel, touchdown_height: float):
        super().__init__(model)
        self.set_name("touchdown_detector")
        self._height_index = self.DeclareNumericParameter(BasicVector([float(touchdown_height)]))
        self._time_index = self.DeclareDiscreteState([math.nan])
        self._witness = self.MakeWitnessFunction(
            "com_touchdown", WitnessFunctionDirection.kPositiveThenNonPositive,
            self._height_above, UnrestrictedUpdateEvent(self._on_touchdown))

    def set_touchdown_height(self, context, height: float) -> None:
        context.get_mutable_numeric_parameter(self._height_index).SetAtIndex(0, float(height))

    def touchdown_time(self, context) -> "float | None":
        """The recorded touchdown time [s] (``None`` before touchdown)."""
        t = context.get_discrete_state(self._time_index).GetAtIndex(0)
        return None if math.isnan(t) else float(t)

    def _height_above(self, context):
        height = context.get_numeric_parameter(self._height_index).GetAtIndex(0)
        return float(self._model.com_position(self._plant_context(context))[1] - height)

    def _on_touchdown(self, context, event, state):
        state.get_mutable_discrete_state(self._time_index).SetAtIndex(0, context.get_time())
        return EventStatus.ReachedTermination(self, "touchdown")

    def DoGetWitnessFunctions(self, context):  # noqa: N802
        return [self._witness]


@dataclass(frozen=True)
class Measurement:
    """The measurement chain of one controlled template (see the module docstring).

    Attributes:
        control_period: torque sample-and-hold period [s]; ``None``: continuous-time control.
        noise_std: std of the noise on (theta, q, thetadot, qdot) [rad, rad, rad/s, rad/s].
        noise_period: noise sampling period [s] (default: ``control_period``, or
            1 / :data:`CONTINUOUS_NOISE_RATE` under continuous control).
        delay_steps: measurement delay in control periods (needs ``control_period``).
    """

    control_period: "float | None" = None
    noise_std: tuple = (0.0, 0.0, 0.0, 0.0)
    noise_period: "float | None" = None
    delay_steps: int = 0

    def __post_init__(self):
        if self.control_period is not None and not (math.isfinite(self.control_period)
                                                    and self.control_period > 0):
            raise DrakeTailError(f"control_period = {self.control_period}: accepted range > 0 s "
                                 "(or None)", field="control_period")
        if len(self.noise_std) != 4 or any(not (math.isfinite(v) and v >= 0)
                                           for v in self.noise_std):
            raise DrakeTailError(f"noise_std = {self.noise_std!r}: four values >= 0",
                                 field="noise_std")
        if not (isinstance(self.delay_steps, (int, np.integer)) and self.delay_steps >= 0):
            raise DrakeTailError(f"delay_steps = {self.delay_steps!r}: an integer >= 0",
                                 field="delay_steps")
        if self.delay_steps and self.control_period is None:
            raise DrakeTailError("delay: a measurement delay needs a control rate (it is a whole "
                                 "number of control periods)", field="delay")

    @property
    def noisy(self) -> bool:
        return any(v > 0 for v in self.noise_std)


@dataclass
class MeasurementChain:
    """Handles of the systems :func:`add_measurement_chain` and :func:`add_torque_hold` added
    (``None`` where the chain has no such stage)."""

    noise_source: object = None
    delay: object = None
    hold: object = None
    state_size: int = 0


def add_measurement_chain(builder, state_port, measurement: Measurement, *, state_indices,
                          state_size: int) -> tuple:
    """Add noise and delay between ``state_port`` (the plant's state) and the controller.

    Returns:
        ``(measured_port, MeasurementChain)``.
    """
    chain = MeasurementChain(state_size=state_size)
    measured = state_port
    if measurement.noisy:
        period = measurement.noise_period or measurement.control_period or (
            1.0 / CONTINUOUS_NOISE_RATE)
        chain.noise_source = builder.AddSystem(
            RandomSource(RandomDistribution.kGaussian, 4, period))
        chain.noise_source.set_name("measurement_noise")
        indices = np.asarray(state_indices, dtype=int)
        shaping = np.zeros((state_size, 4))
        for column, (index, std) in enumerate(zip(indices[[2, 3, 6, 7]], measurement.noise_std)):
            shaping[index, column] = std
        shaper = builder.AddSystem(MatrixGain(shaping))
        adder = builder.AddSystem(Adder(2, state_size))
        adder.set_name("noisy_measurement")
        builder.Connect(chain.noise_source.get_output_port(0), shaper.get_input_port(0))
        builder.Connect(measured, adder.get_input_port(0))
        builder.Connect(shaper.get_output_port(0), adder.get_input_port(1))
        measured = adder.get_output_port(0)
    if measurement.delay_steps:
        chain.delay = builder.AddSystem(DiscreteTimeDelay(
            measurement.control_period, int(measurement.delay_steps), state_size))
        chain.delay.set_name("measurement_delay")
        builder.Connect(measured, chain.delay.get_input_port())
        measured = chain.delay.get_output_port()
    return measured, chain


def add_torque_hold(builder, torque_port, measurement: Measurement, chain: MeasurementChain):
    """Sample and hold ``torque_port`` every ``control_period`` (first sample at t = 0); returns
    the port that drives the plant (``torque_port`` itself under continuous control)."""
    if measurement.control_period is None:
        return torque_port
    chain.hold = builder.AddSystem(ZeroOrderHold(measurement.control_period, 1))
    chain.hold.set_name("torque_hold")
    builder.Connect(torque_port, chain.hold.get_input_port())
    return chain.hold.get_output_port()


def initialize_measurement(chain: MeasurementChain, root_context, *, seed: int, state,
                           torque_port=None, torque_system=None) -> None:
    """Start the chain in ``root_context``: the noise generator at ``seed``, the delay buffer
    full of the initial plant ``state``, and the hold at the controller's torque at t = 0
    (``torque_port`` of ``torque_system``) so that the t = 0 log agrees."""
    if chain.noise_source is not None:
        chain.noise_source.SetRandomContext(
            chain.noise_source.GetMyMutableContextFromRoot(root_context), RandomGenerator(seed))
    if chain.delay is not None:
        buffer = chain.delay.GetMyMutableContextFromRoot(root_context).get_mutable_discrete_state(0)
        buffer.SetFromVector(np.tile(np.asarray(state), buffer.size() // chain.state_size))
    if chain.hold is not None:
        chain.hold.GetMyMutableContextFromRoot(root_context).SetDiscreteState(
            torque_port.Eval(torque_system.GetMyContextFromRoot(root_context)))
