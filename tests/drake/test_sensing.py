"""The measurement chain (drake_tail.drake.sensing) against hand-built signals: the delay is
exactly d control periods into the torque hold, and the pre-drawn noise reaches the hold (and a
continuous-time reader) row by row, as the batch engine reads it."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_tail.drake.sensing import (
    Measurement,
    PreDrawnNoise,
    add_measurement_chain,
    add_torque_hold,
    initialize_measurement,
    noise_count,
    noise_sequence,
)
from drake_tail.model.errors import DrakeTailError

PERIOD = 1e-3


def _sampled_chain(measurement, *, seed=0, end=0.01):
    """A ramp u(t) = 1000 t on every state entry through the chain into the torque hold; the
    value the hold applies on each period (read mid-period)."""
    builder = DiagramBuilder()
    ramp = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(
        [0.0, 1.0], np.outer(np.ones(8), [0.0, 1000.0]))))
    measured, chain = add_measurement_chain(builder, ramp.get_output_port(), measurement,
                                            state_indices=range(8), state_size=8)
    # The "controller" reads the measured theta (index 2) and the hold applies it.
    from pydrake.systems.primitives import MatrixGain
    pick = builder.AddSystem(MatrixGain(np.eye(8)[[2]]))
    builder.Connect(measured, pick.get_input_port())
    held = add_torque_hold(builder, pick.get_output_port(), measurement, chain)
    log = LogVectorOutput(held, builder, PERIOD / 2)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    initialize_measurement(chain, root, seed=seed, state=np.zeros(8), torque_port=pick
                           .get_output_port(), torque_system=pick)
    simulator.AdvanceTo(end)
    data = log.FindLog(root)
    times, values = data.sample_times(), data.data()[0]
    middle = np.abs((times / PERIOD) % 1.0 - 0.5) < 1e-6
    return np.round(times[middle] / PERIOD - 0.5).astype(int), values[middle], chain


@pytest.mark.parametrize("delay", [0, 1, 2, 3])
def test_delay_is_whole_control_periods(delay):
    """The torque held on [t_k, t_k+1) comes from the measurement at t_{k-d} (the initial state,
    0, while k < d): the ramp's 1000 t_{k-d} = k - d exactly."""
    k, held, _ = _sampled_chain(Measurement(control_period=PERIOD, delay_steps=delay))
    assert len(k) >= 8
    assert np.allclose(held, np.maximum(k - delay, 0), atol=1e-9)


def test_pre_drawn_noise_reaches_the_hold_row_by_row():
    """With noise the hold applies ramp + row k of std * noise_sequence(seed) on period k, with
    or without delay (then row k - d); the rows are the seed's, independent of the table size."""
    std = (0.1, 0.2, 0.3, 0.4)
    z = noise_sequence(7, 40)
    assert np.array_equal(noise_sequence(7, 12), z[:12])
    assert not np.array_equal(noise_sequence(8, 12), z[:12])
    for delay in (0, 2):
        m = Measurement(control_period=PERIOD, noise_std=std, delay_steps=delay,
                        noise_duration=0.02)
        k, held, chain = _sampled_chain(m, seed=7)
        expected = np.where(k >= delay, (k - delay) + std[0] * z[np.maximum(k - delay, 0), 0],
                            0.0)
        assert np.allclose(held, expected, atol=1e-9)
        assert chain.noise_source.rows == noise_count(0.02, PERIOD)


def test_continuous_reader_sees_row_k_during_period_k():
    """Without a hold (continuous-time control) the noise output is row k on (t_k, t_k+1]
    (advanced at t_k before integrating that period), and a run past the table raises."""
    builder = DiagramBuilder()
    source = builder.AddSystem(PreDrawnNoise(period=PERIOD, rows=6, sampled=False))
    log = LogVectorOutput(source.noise_output, builder, PERIOD / 4)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    table = np.arange(24.0).reshape(6, 4)
    source.set_table(source.GetMyMutableContextFromRoot(root), table)
    simulator.AdvanceTo(0.0045)
    data = log.FindLog(root)
    times, values = data.sample_times(), data.data()
    inside = np.abs((times / PERIOD) % 1.0) > 1e-6
    rows = np.floor(times[inside] / PERIOD).astype(int)
    assert np.array_equal(values[:, inside].T, table[rows])
    with pytest.raises(Exception, match="pre-drawn table"):
        simulator.AdvanceTo(0.01)
    with pytest.raises(DrakeTailError, match="noise table"):
        source.set_table(source.GetMyMutableContextFromRoot(root), table[:3])
