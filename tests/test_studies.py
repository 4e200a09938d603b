"""The task executor and tables (drake_tail.analysis.studies) and the Monte Carlo study built on them
(drake_tail.drake.flight): order, failures, bitwise reproducibility on a pool and on Dask, the CSV."""
import io
import math
import os

import numpy as np
import pytest

from drake_tail.analysis.studies import Progress, TaskError, read_table, run_tasks, write_table
from drake_tail.cli import main
from drake_tail.drake.flight import (
    ERROR_NAMES,
    monte_carlo,
    monte_carlo_tasks,
    run_flight_task,
    sample_seeds,
    success_statistics,
)
from drake_tail.model.params import paper_tail

# A tiny study: 2 samples x 2 noise levels x 2 appendages = 8 sampled-control flights.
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


# --------------------------------------------------------------------------- executor
def test_run_tasks_in_order_serial_and_on_a_pool():
    tasks = list(range(12))
    expected = [math.factorial(n) for n in tasks]
    assert run_tasks(math.factorial, tasks, processes=1, progress=False) == expected
    assert run_tasks(math.factorial, tasks, processes=2, progress=False) == expected
    assert run_tasks(math.factorial, [], progress=False) == []


def test_run_tasks_reports_the_failing_task():
    for processes in (1, 2):
        with pytest.raises(TaskError, match="task 2 failed: ValueError") as info:
            run_tasks(math.sqrt, [4.0, 1.0, -1.0, 9.0], processes=processes, progress=False)
        assert info.value.index == 2 and info.value.task == -1.0
    with pytest.raises(ValueError, match="processes"):
        run_tasks(math.sqrt, [1.0], processes=0, progress=False)


def test_progress_bar_without_a_terminal():
    stream = io.StringIO()
    bar = Progress(20, label="demo", stream=stream)
    for _ in range(20):
        bar.update()
    lines = stream.getvalue().splitlines()
    assert lines[-1].startswith("demo: 20/20 (100 %)") and 10 <= len(lines) <= 11
    silent = io.StringIO()
    Progress(3, enabled=False, stream=silent).update()
    assert silent.getvalue() == ""


# --------------------------------------------------------------------------- tables
def test_write_table_is_atomic_and_round_trips(tmp_path):
    rows = [{"a": 0.1 + 0.2, "b": None, "name": "tail", "ok": True, "n": 3},
            {"a": -1e-300, "c": math.inf, "ok": False, "n": np.int64(4),
             "x": np.float64(1 / 3)}]
    path = write_table(rows, tmp_path / "sub" / "table.csv")
    assert os.listdir(path.parent) == ["table.csv"]  # no temporary left
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    back = read_table(path)
    assert list(back[0]) == ["a", "b", "name", "ok", "n", "c", "x"]
    assert back[0]["a"] == 0.1 + 0.2 and back[0]["b"] is None and back[0]["ok"] is True
    assert back[1]["a"] == -1e-300 and back[1]["c"] == math.inf and back[1]["n"] == 4
    assert back[1]["x"] == 1 / 3 and back[1]["name"] is None
    write_table(rows[:1], path)  # replaced in place
    assert len(read_table(path)) == 1


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


# --------------------------------------------------------------------------- Monte Carlo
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


def test_monte_carlo_writes_tables_and_plots(tmp_path, serial_rows):
    result = monte_carlo(out=tmp_path, processes=1, progress=False, **STUDY)
    _bitwise_equal(result.rows, serial_rows)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["flights.csv", "statistics.csv", "success_rate.png",
                     "touchdown_error_histogram.png"]
    table = read_table(tmp_path / "flights.csv")
    assert len(table) == 8
    for written, row in zip(table, result.rows):
        assert written["touchdown_pitch_error"] == row["touchdown_pitch_error"]
        assert written["ctrl_I0"] == row["ctrl_I0"] and written["seed"] == row["seed"]
    assert len(read_table(tmp_path / "statistics.csv")) == 4


# --------------------------------------------------------------------------- command line
def test_cli_montecarlo(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["montecarlo", "--samples", "2", "--appendage", "wheel", "--noise-levels",
                 "0,0.02", "--processes", "1", "--no-progress", "--seed", "3", "--out",
                 str(out), "--control-rate", "500"]) == 0
    text = capsys.readouterr().out
    assert "4 flights" in text and "wheel, noise 0.02 rad" in text
    table = read_table(out / "flights.csv")
    assert len(table) == 4 and {r["appendage"] for r in table} == {"wheel"}
    assert {r["control_rate"] for r in table} == {500.0}
    assert (out / "success_rate.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "touchdown_error_histogram.png").stat().st_size > 1000


@pytest.mark.parametrize("argv", [
    ["montecarlo", "--samples", "0"], ["montecarlo", "--noise-levels", "a,b"],
    ["montecarlo", "--noise-levels", "-1"], ["montecarlo", "--model-error", "-0.1"],
    ["montecarlo", "--control-rate", "1000", "--delay", "0.0005"],
    ["montecarlo", "--appendage", "fish"],
])
def test_cli_montecarlo_bad_flags_exit_2(argv, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(argv + ["--out", str(tmp_path / "x"), "--no-progress"]))
    assert info.value.code == 2
    assert not (tmp_path / "x").exists()
