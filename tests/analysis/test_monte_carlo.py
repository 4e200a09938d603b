"""The Monte Carlo study (drake_tail.analysis.monte_carlo): seeded draws up front, rows and
statistics, failures as rows, bitwise reproducibility on a pool and on Dask."""
import math

import numpy as np
import pytest

from drake_tail.analysis.monte_carlo import (
    ERROR_NAMES,
    monte_carlo_tasks,
    run_flight_task,
    sample_seeds,
    success_statistics,
)
from drake_tail.analysis.parallel import TaskError, run_tasks
from drake_tail.model.params import paper_tail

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


def test_tasks_are_seeded_up_front_and_share_draws():
    a = monte_carlo_tasks(**STUDY)
    b = monte_carlo_tasks(**{**STUDY, "samples": 4})
    assert len(a) == 8 and len(b) == 16
    assert sample_seeds(11, 2) == sample_seeds(11, 4)[:2]
    first = {(t["scenario"].params.appendage, t["scenario"].noise, t["sample"]): t for t in b}
    for task in a:  # sample i is the same whatever the number of samples
        key = (task["scenario"].params.appendage, task["scenario"].noise, task["sample"])
        for name in ERROR_NAMES:
            assert task[name] == first[key][name]
        assert task["scenario"].seed == first[key]["scenario"].seed
    # Common random numbers: sample 0 has the same errors for both appendages and noise levels.
    zeros = [t for t in a if t["sample"] == 0]
    assert len({tuple(t[n] for n in ERROR_NAMES) for t in zeros}) == 1
    assert all(abs(t[n]) <= 0.1 for t in a for n in ERROR_NAMES)
    tail = next(t for t in a if t["scenario"].params.appendage == "tail")
    ctrl = tail["scenario"].controller_params
    assert ctrl.m1 == pytest.approx(0.5 * (1 + tail["e_m1"]), rel=1e-15)
    assert ctrl.l == pytest.approx(0.5 * (1 + tail["e_size"]), rel=1e-15)
    assert tail["scenario"].params == paper_tail()


def test_monte_carlo_rows_statistics_and_success(serial_rows):
    rows = serial_rows
    assert [r["appendage"] for r in rows] == ["tail"] * 4 + ["wheel"] * 4
    for row in rows:  # every input and output is in the row
        for key in ("plant_m1", "ctrl_m1", "ctrl_l", "ctrl_rho", "ctrl_I0", "ctrl_r", "e_rate",
                    "liftoff_rate_error", "noise", "seed", "sample_seed", "control_rate",
                    "phase", "q_min", "kp", "touchdown_pitch_error", "hinge_in_range",
                    "peak_torque", "peak_motor_speed", "success", "tolerance"):
            assert key in row
        assert row["error"] == ""
        assert row["success"] == (abs(row["touchdown_pitch_error"]) < row["tolerance"]
                                  and row["hinge_in_range"])
    # 10 % model/rate error without noise: within 1e-3 rad (measured <= 5e-4 rad).
    assert all(abs(r["touchdown_pitch_error"]) < 1e-3 for r in rows if r["noise"] == 0)
    stats = success_statistics(rows)
    assert [(g["appendage"], g["noise"]) for g in stats] == [
        ("tail", 0.0), ("tail", 0.01), ("wheel", 0.0), ("wheel", 0.01)]
    assert all(g["samples"] == 2 and g["failed_flights"] == 0 for g in stats)
    assert stats[0]["success_rate"] == 1.0
    # Noise 0.01 rad spreads the touchdown error more than the model error alone.
    assert stats[1]["pitch_error_std"] > stats[0]["pitch_error_std"]


def test_failed_flight_is_a_row_not_a_crash():
    task = monte_carlo_tasks(**{**STUDY, "samples": 1, "appendages": ("tail",),
                                "noise_levels": (0.0,), "touchdown_height": 0.9})[0]
    row = run_flight_task(task)
    assert row["success"] is False and "apex" in row["error"]


def test_same_seed_same_numbers_on_a_local_pool(serial_rows):
    rows = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY), processes=2, progress=False)
    _bitwise_equal(rows, serial_rows)


def test_same_seed_same_numbers_on_a_dask_cluster(serial_rows):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        with distributed.Client(cluster) as client:
            rows = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY), scheduler=client,
                             progress=False)
            _bitwise_equal(rows, serial_rows)
            # By address too (run_tasks opens and closes its own client).
            again = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY)[:3],
                              scheduler=cluster.scheduler_address, progress=False)
            _bitwise_equal(again, serial_rows[:3])
            with pytest.raises(TaskError, match="task 1 failed"):
                run_tasks(math.sqrt, [1.0, -1.0], scheduler=client, progress=False)
