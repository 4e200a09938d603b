"""The Monte Carlo job (drake_tail.apps.montecarlo): the study and its tables and plots."""

import numpy as np
import pytest

from drake_tail.analysis.monte_carlo import (
    monte_carlo_tasks,
    run_flight_task,
)
from drake_tail.analysis.parallel import run_tasks
from drake_tail.apps.montecarlo import run_monte_carlo
from drake_tail.io.tables import read_table

STUDY = dict(samples=2, seed=11, noise_levels=(0.0, 0.01), model_error=0.1, rate_error=0.1,
             control_rate=1000.0)


NONDETERMINISTIC = {"wall_time"}


def _comparable(rows):
    return [{k: v for k, v in row.items() if k not in NONDETERMINISTIC} for row in rows]


def _bitwise_equal(rows_a, rows_b):
    assert len(rows_a) == len(rows_b)
    for a, b in zip(_comparable(rows_a), _comparable(rows_b)):
        assert a.keys() == b.keys()
        for key in a:
            if isinstance(a[key], float):
                assert np.float64(a[key]).tobytes() == np.float64(b[key]).tobytes(), key
            else:
                assert a[key] == b[key], key


@pytest.fixture(scope="module")
def serial_rows():
    return run_tasks(run_flight_task, monte_carlo_tasks(**STUDY), processes=1, progress=False)


def test_monte_carlo_writes_tables_and_plots(tmp_path, serial_rows):
    result = run_monte_carlo(tmp_path, engine="drake", processes=1, progress=False, **STUDY)
    _bitwise_equal(result.rows, serial_rows)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["MANIFEST.json", "flights.csv", "statistics.csv", "success_rate.png",
                     "touchdown_error_histogram.png"]
    table = read_table(tmp_path / "flights.csv")
    assert len(table) == 8
    for written, row in zip(table, result.rows):
        assert written["touchdown_pitch_error"] == row["touchdown_pitch_error"]
        assert written["ctrl_I0"] == row["ctrl_I0"] and written["seed"] == row["seed"]
    assert len(read_table(tmp_path / "statistics.csv")) == 4


def test_batch_monte_carlo_writes_its_verification(tmp_path):
    """The batch engine with --verify: the verification table has one row per re-flown sample,
    within 1e-6 rad of the batch's touchdown pitch."""
    result = run_monte_carlo(tmp_path, engine="batch", verify=2, processes=1, progress=False,
                             **STUDY)
    assert result.engine == "batch" and len(result.rows) == 8
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["MANIFEST.json", "flights.csv", "statistics.csv", "success_rate.png",
                     "touchdown_error_histogram.png", "verification.csv"]
    table = read_table(tmp_path / "verification.csv")
    assert len(table) == 2 and all(row["pitch_difference"] <= 1e-6 for row in table)
    assert {r["engine"] for r in read_table(tmp_path / "flights.csv")} == {"batch"}
