"""Time-history CSV files: exact round trip, units in the header, atomic writes."""

import numpy as np
import pytest

from drake_tail.io.timeseries import read_timeseries, write_timeseries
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
