"""Time-history CSV files: exact round trip, units in the header, atomic writes."""

import numpy as np
import pytest

from drake_tail.io.timeseries import read_timeseries, uniform_grid, write_timeseries
from drake_tail.model.errors import DrakeTailError


def test_round_trip_is_exact_and_headers_carry_units(tmp_path):
    rng = np.random.default_rng(7)
    columns = {"time": np.linspace(0, 1, 11), "theta": rng.normal(size=11),
               "torque_applied": rng.normal(size=11), "current": None}
    path = write_timeseries(columns, tmp_path / "run.csv")
    header = path.read_text().splitlines()[0]
    assert header == "time [s],theta [rad],torque_applied [N m]"
    back = read_timeseries(path)
    assert list(back) == ["time", "theta", "torque_applied"]
    for name in back:
        assert np.array_equal(back[name], columns[name])


def test_unequal_columns_leave_no_file(tmp_path):
    with pytest.raises(DrakeTailError) as err:
        write_timeseries({"time": [0.0, 1.0], "theta": [0.0]}, tmp_path / "bad.csv")
    assert err.value.field == "csv"
    assert list(tmp_path.iterdir()) == []


def _irregular_log():
    """A logger's times: every 10 ms from 0 to 0.2 s plus the stop at 0.2034 s (a touchdown)."""
    time = np.append(np.arange(21) * 0.01, 0.2034)
    return {"time": time, "theta": 3.0 * time + 1.0, "q": np.sin(time)}


def test_uniform_grid_is_exact_for_a_linear_signal_and_keeps_the_periodic_samples():
    log = _irregular_log()
    grid = uniform_grid(log)  # default dt: the median spacing, 10 ms
    assert np.allclose(np.diff(grid["time"]), 0.01, rtol=0, atol=1e-15)
    assert grid["time"][0] == 0.0 and grid["time"][-1] == pytest.approx(0.2, abs=1e-15)
    assert len(grid["time"]) == 21  # the 0.2034 s stop falls between grid times
    # linear interpolation of a line is the line (independent of the code: 3 t + 1)
    assert np.allclose(grid["theta"], 3.0 * grid["time"] + 1.0, rtol=0, atol=1e-13)
    # grid times on the periodic samples keep the logged values
    assert np.allclose(grid["q"], np.sin(grid["time"]), rtol=0, atol=1e-15)
    finer = uniform_grid(log, 0.004)
    assert len(finer["time"]) == 51 and np.allclose(np.diff(finer["time"]), 0.004, atol=1e-15)
    # between samples: the chord of sin, within its curvature bound h^2/8 max|sin''|
    assert np.max(np.abs(finer["q"] - np.sin(finer["time"]))) <= 0.01 ** 2 / 8 * 0.21


def test_dt_zero_writes_the_logged_samples_and_bad_dt_is_refused(tmp_path):
    log = _irregular_log()
    assert uniform_grid(log, 0.0) is log
    raw = read_timeseries(write_timeseries(log, tmp_path / "raw.csv"))
    assert np.array_equal(raw["time"], log["time"])
    even = read_timeseries(write_timeseries(log, tmp_path / "even.csv", dt=None))
    assert len(even["time"]) == 21
    for dt in (-0.01, float("nan"), 1e-9):
        with pytest.raises(DrakeTailError) as info:
            write_timeseries(log, tmp_path / "bad.csv", dt=dt)
        assert info.value.field == "csv_dt"
    assert not (tmp_path / "bad.csv").exists()
