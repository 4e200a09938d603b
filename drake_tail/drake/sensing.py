"""The measurement chain (sampled control, noise, delay) and the touchdown witness.

**Measurement chain** (:class:`Measurement`, wired by :func:`add_measurement_chain` and
:func:`add_torque_hold` inside :func:`drake_tail.drake.diagrams.add_controlled_template`)::

    plant state --(+ noise)--(DiscreteTimeDelay)--> controller --(ZeroOrderHold)--> plant actuation

* ``control_period`` [s]: ``None`` is continuous-time control; otherwise the controller's torque
  is sampled and held (ZeroOrderHold, first sample at t = 0): the torque applied in
  ``[t_k, t_k+1)`` is computed from the measurement at ``t_k``.
* ``noise_std``: standard deviations [rad, rad, rad/s, rad/s] of Gaussian noise added to the
  measured theta, q, thetadot, qdot. The noise is pre-drawn: :func:`noise_sequence` turns a seed
  into the whole sequence of standard normals ``z_k`` up front, and a :class:`PreDrawnNoise`
  system reads row k of ``noise_std * z`` (a parameter of its Context) on the k-th noise period
  ``[t_k, t_k+1)``, ``t_k = k noise_period``. The batch engine
  (:mod:`drake_tail.analysis.batch`) reads the same rows, so a flight of either engine can be
  replayed on the other, noise included.
* ``delay_steps``: the controller's torque held from ``t_k`` is computed from the measurement
  taken at ``t_{k-d}`` (before t = 0 the sensor read the initial state). A DiscreteTimeDelay of
  ``d - 1`` steps does it: its output is discrete state, which the hold samples at ``t_k``
  *before* the delay's own update at ``t_k``, one more period.

The touchdown witness holds a Context of the plant as an abstract parameter (a scratch copy
carrying the design, see :meth:`TouchdownDetector.set_design`), so it follows a design set on a
built Diagram.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector,
    EventStatus,
    LeafSystem,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)
from pydrake.systems.primitives import Adder, DiscreteTimeDelay, MatrixGain, ZeroOrderHold

from drake_tail.drake.estimator import Estimator, initialize_estimator
from drake_tail.drake.plant import TemplateModel, set_design
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import TemplateParams

__all__ = ["CONTINUOUS_NOISE_RATE", "noise_sequence", "noise_count", "PreDrawnNoise",
           "Measurement", "MeasurementChain", "add_measurement_chain", "add_torque_hold",
           "initialize_measurement", "TouchdownDetector"]

#: Noise sampling rate under continuous-time control [Hz].
CONTINUOUS_NOISE_RATE = 1000.0


def noise_sequence(seed: int, count: int) -> np.ndarray:
    """The ``(count, 4)`` standard normals of noise seed ``seed``: row k is the noise sample of
    period k on (theta, q, thetadot, qdot), from ``numpy.random.default_rng(seed)`` (a longer
    sequence extends a shorter one: row k does not depend on ``count``)."""
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise DrakeTailError(f"seed = {seed!r}: accepted an integer >= 0", field="seed")
    return np.random.default_rng(int(seed)).standard_normal((int(count), 4))


def noise_count(end_time: float, period: float) -> int:
    """Rows of :func:`noise_sequence` a run to ``end_time`` [s] reads at ``period`` [s]: every
    ``t_k = k period <= end_time`` and one more."""
    return int(math.floor(end_time / period + 1e-9)) + 2


class PreDrawnNoise(LeafSystem):
    """Output ``noise`` (4) = row k of a pre-drawn table (numeric parameter ``table``, rows of
    [theta, q, thetadot, qdot] noise in rad, rad, rad/s, rad/s) during noise period k.

    The row index is discrete state, advanced by a periodic update every ``period`` [s]
    (offset 0), which also ends an integrator step at every ``t_k``. With ``sampled=True`` (a
    zero-order hold reads the measurement at the same instants) the update at ``t_k`` already
    selects row k + 1: the hold samples before the updates at ``t_k``, so it reads row k; with
    ``sampled=False`` (a continuous-time controller) the update at ``t_k`` selects row k for the
    integration over ``[t_k, t_k+1]``. A run that outlives the table raises.
    """

    def __init__(self, *, period: float, rows: int, sampled: bool):
        super().__init__()
        self.set_name("measurement_noise")
        self._period, self._rows, self._lead = float(period), int(rows), 1 if sampled else 0
        self._table_index = self.DeclareNumericParameter(BasicVector(np.zeros(4 * self._rows)))
        self._row_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self.UpdateRow)
        self.noise_output = self.DeclareVectorOutputPort(
            "noise", 4, self.CalcNoise,
            prerequisites_of_calc={self.xd_ticket(), self.all_parameters_ticket()})

    @property
    def rows(self) -> int:
        return self._rows

    def set_table(self, context, table) -> None:
        """Write the ``(rows, 4)`` noise table into ``context`` (this system's context)."""
        table = np.asarray(table, dtype=float)
        if table.shape != (self._rows, 4):
            raise DrakeTailError(f"noise table: shape {table.shape}, need ({self._rows}, 4)",
                                 field="noise")
        context.get_mutable_numeric_parameter(self._table_index).SetFromVector(table.ravel())
        context.SetDiscreteState(self._row_index, [0.0])

    def UpdateRow(self, context, discrete_state):  # noqa: N802 (Drake style)
        row = int(round(context.get_time() / self._period)) + self._lead
        if row >= self._rows:
            raise DrakeTailError(f"measurement noise: the pre-drawn table has {self._rows} rows, "
                                 f"the run needs row {row} at t = {context.get_time():g} s",
                                 field="noise")
        discrete_state.set_value(self._row_index, [float(row)])

    def CalcNoise(self, context, output: BasicVector):  # noqa: N802
        row = int(context.get_discrete_state(self._row_index).GetAtIndex(0))
        table = context.get_numeric_parameter(self._table_index).get_value()
        output.SetFromVector(table[4 * row:4 * row + 4])


class TouchdownDetector(LeafSystem):
    """Input ``plant_state``; a witness function (CoM z - touchdown height, positive then
    non-positive) whose event records the touchdown time in the discrete state and ends the
    simulation (the Simulator returns ``kReachedTerminationCondition``). The touchdown height
    [m] is a numeric parameter; the CoM is Drake's (CalcCenterOfMassPositionInWorld) on a
    scratch Context of the plant held as an abstract parameter, carrying the design
    (:meth:`set_design`)."""

    def __init__(self, model: TemplateModel, touchdown_height: float):
        super().__init__()
        self.set_name("touchdown_detector")
        self._model = model
        self._plant_context_index = self.DeclareAbstractParameter(
            AbstractValue.Make(model.plant.CreateDefaultContext()))
        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", model.plant.num_multibody_states())
        self._height_index = self.DeclareNumericParameter(BasicVector([float(touchdown_height)]))
        self._time_index = self.DeclareDiscreteState([math.nan])
        self._witness = self.MakeWitnessFunction(
            "com_touchdown", WitnessFunctionDirection.kPositiveThenNonPositive,
            self._height_above, UnrestrictedUpdateEvent(self._on_touchdown))

    def set_design(self, context, params: TemplateParams) -> None:
        """Read out the design ``params`` in ``context`` (this system's context)."""
        plant_context = context.get_mutable_abstract_parameter(
            self._plant_context_index).get_mutable_value()
        set_design(self._model, plant_context, params)

    def set_touchdown_height(self, context, height: float) -> None:
        context.get_mutable_numeric_parameter(self._height_index).SetAtIndex(0, float(height))

    def touchdown_time(self, context) -> "float | None":
        """The recorded touchdown time [s] (``None`` before touchdown)."""
        t = context.get_discrete_state(self._time_index).GetAtIndex(0)
        return None if math.isnan(t) else float(t)

    def _plant_context(self, context):
        plant_context = context.get_abstract_parameter(self._plant_context_index).get_value()
        self._model.plant.SetPositionsAndVelocities(plant_context,
                                                    self.plant_state_input.Eval(context))
        return plant_context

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
        noise_duration: the longest run the pre-drawn noise covers [s].
        estimator: the filter between the chain and the controller
            (:mod:`drake_tail.drake.estimator`; ``None``: none).
    """

    control_period: "float | None" = None
    noise_std: tuple = (0.0, 0.0, 0.0, 0.0)
    noise_period: "float | None" = None
    delay_steps: int = 0
    noise_duration: float = 1.0
    estimator: "Estimator | None" = None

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

        if not (math.isfinite(self.noise_duration) and self.noise_duration > 0):
            raise DrakeTailError(f"noise_duration = {self.noise_duration}: accepted range > 0 s",
                                 field="noise_duration")

    @property
    def noisy(self) -> bool:
        return any(v > 0 for v in self.noise_std)

    @property
    def noise_sample_period(self) -> float:
        """The noise's sample period [s]: ``noise_period``, else the control period, else
        1 / :data:`CONTINUOUS_NOISE_RATE`."""
        return self.noise_period or self.control_period or 1.0 / CONTINUOUS_NOISE_RATE


@dataclass
class MeasurementChain:
    """Handles of the systems :func:`add_measurement_chain` and :func:`add_torque_hold` added
    (``None`` where the chain has no such stage)."""

    noise_source: object = None
    noise_std: object = None
    delay: object = None
    hold: object = None
    state_size: int = 0
    estimator: object = None  # EstimatorHandles


def add_measurement_chain(builder, state_port, measurement: Measurement, *, state_indices,
                          state_size: int) -> tuple:
    """Add noise and delay between ``state_port`` (the plant's state) and the controller.

    Returns:
        ``(measured_port, MeasurementChain)``.
    """
    chain = MeasurementChain(state_size=state_size)
    measured = state_port
    if measurement.noisy:
        period = measurement.noise_sample_period
        chain.noise_source = builder.AddSystem(PreDrawnNoise(
            period=period, rows=noise_count(measurement.noise_duration, period),
            sampled=measurement.control_period is not None))
        chain.noise_std = np.asarray(measurement.noise_std, dtype=float)
        indices = np.asarray(state_indices, dtype=int)
        shaping = np.zeros((state_size, 4))
        for column, index in enumerate(indices[[2, 3, 6, 7]]):
            shaping[index, column] = 1.0
        shaper = builder.AddSystem(MatrixGain(shaping))
        adder = builder.AddSystem(Adder(2, state_size))
        adder.set_name("noisy_measurement")
        builder.Connect(chain.noise_source.get_output_port(0), shaper.get_input_port(0))
        builder.Connect(measured, adder.get_input_port(0))
        builder.Connect(shaper.get_output_port(0), adder.get_input_port(1))
        measured = adder.get_output_port(0)
    if measurement.delay_steps:
        chain.delay = builder.AddSystem(DiscreteTimeDelay(
            measurement.control_period, int(measurement.delay_steps) - 1, state_size))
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
    """Start the chain in ``root_context``: the noise table ``noise_std * noise_sequence(seed)``,
    the delay buffer full of the initial plant ``state``, and the hold at the controller's torque
    at t = 0 (``torque_port`` of ``torque_system``) so that the t = 0 log agrees; the estimator
    starts at ``state``."""
    if chain.noise_source is not None:
        source = chain.noise_source
        source.set_table(source.GetMyMutableContextFromRoot(root_context),
                         noise_sequence(seed, source.rows) * chain.noise_std)
    if chain.delay is not None:
        buffer = chain.delay.GetMyMutableContextFromRoot(root_context).get_mutable_discrete_state(0)
        buffer.SetFromVector(np.tile(np.asarray(state), buffer.size() // chain.state_size))
    if chain.estimator is not None:
        initialize_estimator(chain.estimator, root_context, state)
    if chain.hold is not None:
        chain.hold.GetMyMutableContextFromRoot(root_context).SetDiscreteState(
            torque_port.Eval(torque_system.GetMyContextFromRoot(root_context)))
