"""The Monte Carlo study (drake_tail.analysis.monte_carlo): seeded draws up front, rows and
statistics, failures as rows, bitwise reproducibility on a pool and on Dask."""
import math

import pytest

from drake_tail.analysis.monte_carlo import (
    ERROR_NAMES,
    flight_verdict,
    monte_carlo,
    monte_carlo_tasks,
    run_flight_task,
    sample_seeds,
    success_statistics,
)
from drake_tail.analysis.parallel import TaskError, run_tasks
from drake_tail.model.actuator import Motor
from drake_tail.model.params import paper_tail
from tests.conftest import MC_STUDY, assert_rows_bitwise_equal

STUDY = MC_STUDY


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
                    "peak_torque", "peak_rotor_speed", "success", "tolerance"):
            assert key in row
        assert row["error"] == "" and row["engine"] == "drake"
        pitch = abs(row["touchdown_pitch_error"]) < row["tolerance"]
        rate = abs(row["touchdown_body_rate"]) < row["rate_tolerance"]
        motor = not row["motor_envelope_exceeded"]
        assert row["success"] == (pitch and rate and motor and row["hinge_in_range"])
        assert row["pitch_out_of_tolerance"] == (not pitch)
        assert row["rate_out_of_tolerance"] == (not rate)
    # 10 % model/rate error without noise: within 1e-3 rad (measured <= 5e-4 rad).
    assert all(abs(r["touchdown_pitch_error"]) < 1e-3 for r in rows if r["noise"] == 0)
    stats = success_statistics(rows)
    assert [(g["appendage"], g["noise"]) for g in stats] == [
        ("tail", 0.0), ("tail", 0.01), ("wheel", 0.0), ("wheel", 0.01)]
    assert all(g["samples"] == 2 and g["failed_flights"] == 0 for g in stats)
    assert stats[0]["success_rate"] == 1.0
    for group in stats:  # each cause counts the flights it failed
        members = [r for r in rows if (r["appendage"], r["noise"]) == (group["appendage"],
                                                                      group["noise"])]
        for cause in ("hinge_out_of_range", "motor_envelope_exceeded", "pitch_out_of_tolerance",
                      "rate_out_of_tolerance"):
            assert group[cause] == sum(bool(r[cause]) for r in members)
    # Noise 0.01 rad spreads the touchdown error more than the model error alone.
    assert stats[1]["pitch_error_std"] > stats[0]["pitch_error_std"]


def test_failed_flight_is_a_row_not_a_crash():
    task = monte_carlo_tasks(**{**STUDY, "samples": 1, "appendages": ("tail",),
                                "noise_levels": (0.0,), "touchdown_height": 0.9})[0]
    row = run_flight_task(task)
    assert row["success"] is False and "apex" in row["error"]
    assert row["failure_cause"] == "error"


def test_verdict_names_every_failed_condition():
    """Each condition fails on its own, at its bound (strict inequalities), and they combine."""
    base = dict(touchdown_pitch_error=0.0, touchdown_body_rate=0.0, hinge_in_range=True,
                motor_envelope_exceeded=False, tolerance=0.01, rate_tolerance=0.5)
    assert flight_verdict(**base) == {
        "success": True, "pitch_out_of_tolerance": False, "rate_out_of_tolerance": False,
        "motor_envelope_exceeded": False, "hinge_out_of_range": False, "failure_cause": ""}
    for change, cause in ((dict(touchdown_pitch_error=-0.01), "pitch"),
                          (dict(touchdown_body_rate=0.5), "body_rate"),
                          (dict(motor_envelope_exceeded=True), "motor"),
                          (dict(hinge_in_range=False), "hinge"),
                          (dict(touchdown_pitch_error=math.nan), "pitch"),
                          (dict(touchdown_pitch_error=1.0, hinge_in_range=False), "pitch+hinge")):
        verdict = flight_verdict(**{**base, **change})
        assert verdict["success"] is False and verdict["failure_cause"] == cause


def test_rate_error_abs_draw_leaves_the_other_draws():
    """The absolute lift-off rate error is drawn last: the relative errors and the noise seed of
    every sample are those of a study without it."""
    plain = monte_carlo_tasks(**STUDY)
    shifted = monte_carlo_tasks(**STUDY, rate_error_abs=0.2)
    for a, b in zip(plain, shifted):
        assert all(a[name] == b[name] for name in ERROR_NAMES)
        assert a["scenario"].seed == b["scenario"].seed
        assert a["e_rate_abs"] == 0.0 and 0 < abs(b["e_rate_abs"]) <= 0.2


def test_same_seed_same_numbers_on_a_local_pool(serial_rows):
    rows = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY), processes=2, progress=False)
    assert_rows_bitwise_equal(rows, serial_rows)


def test_same_seed_same_numbers_on_a_dask_cluster(serial_rows):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        with distributed.Client(cluster) as client:
            rows = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY), scheduler=client,
                             progress=False)
            assert_rows_bitwise_equal(rows, serial_rows)
            # By address too (run_tasks opens and closes its own client).
            again = run_tasks(run_flight_task, monte_carlo_tasks(**STUDY)[:3],
                              scheduler=cluster.scheduler_address, progress=False)
            assert_rows_bitwise_equal(again, serial_rows[:3])
            with pytest.raises(TaskError, match="task 1 failed"):
                run_tasks(math.sqrt, [1.0, -1.0], scheduler=client, progress=False)


BATCH_STUDY = dict(samples=6, seed=5, appendages=("tail", "wheel"), noise_levels=(0.0, 0.01),
                   model_error=0.1, rate_error=0.1, rate_error_abs=0.05, control_rate=1000.0,
                   delay=0.001)


@pytest.fixture(scope="module")
def batch_serial():
    return monte_carlo(engine="batch", chunk_size=5, processes=1, progress=False, **BATCH_STUDY)


def test_batch_engine_rows_match_the_drake_engine(batch_serial):
    """The same draws on both engines, sample by sample (noise, delay, model and rate errors):
    the same columns, touchdown pitch within 1e-6 rad (measured ~1e-11), the same verdict and
    cause; --verify's report agrees with a direct comparison."""
    drake = monte_carlo(engine="drake", processes=1, progress=False,
                        **{**BATCH_STUDY, "samples": 2})
    batch_rows = [r for r in batch_serial.rows if r["sample"] < 2]
    assert len(batch_rows) == len(drake.rows) == 8
    for b, d in zip(batch_rows, drake.rows):
        assert set(b) | {"wall_time"} == set(d) | {"wall_time"}
        assert (b["sample"], b["appendage"], b["noise"]) == (d["sample"], d["appendage"],
                                                              d["noise"])
        assert abs(b["touchdown_pitch_error"] - d["touchdown_pitch_error"]) <= 1e-6
        assert abs(b["touchdown_hinge_angle"] - d["touchdown_hinge_angle"]) <= 1e-5
        assert (b["success"], b["failure_cause"]) == (d["success"], d["failure_cause"])
    verified = monte_carlo(engine="batch", verify=3, processes=1, progress=False,
                           **{**BATCH_STUDY, "samples": 2})
    v = verified.verification
    assert v["samples"] == 3 and v["verdict_mismatches"] == 0 and v["failed"] == 0
    assert v["max_pitch_difference"] <= 1e-6 and v["max_hinge_difference"] <= 1e-5
    worst = max(range(8), key=lambda i: abs(verified.rows[i]["touchdown_pitch_error"]))
    assert v["flights"][0]["index"] == worst


def test_batch_engine_is_bitwise_reproducible_on_a_pool_and_on_dask(batch_serial):
    """Same seed, any chunk size, a local pool or a Dask LocalCluster: bitwise the same table."""
    pooled = monte_carlo(engine="batch", chunk_size=7, processes=2, progress=False,
                         **BATCH_STUDY)
    assert_rows_bitwise_equal(pooled.rows, batch_serial.rows)
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            dask_rows = monte_carlo(engine="batch", chunk_size=24, scheduler=client,
                                    progress=False, **BATCH_STUDY).rows
    assert_rows_bitwise_equal(dask_rows, batch_serial.rows)


@pytest.mark.parametrize("free_speed, succeeds", [(800.0, False), (3000.0, True)])
def test_a_wheel_on_too_slow_a_motor_fails_with_the_motor_as_the_cause(free_speed, succeeds):
    """The paper's wheel needs ~90 rad/s at the hinge in the extended phase (h0 / M12 at the
    end). Behind a 20:1 gearbox a motor of 800 rad/s free speed gives at most 40 rad/s: every
    flight is clipped (cause "motor") and its hinge never passes the free speed; 3000 rad/s
    (150 rad/s at the hinge) with the same 1000 N m at the hinge flies every sample. The batch
    verdicts agree with the Drake Diagram's MotorSystem sample by sample (--verify)."""
    motor = Motor(stall_torque=50.0, free_speed=free_speed, gear_ratio=20.0)
    result = monte_carlo(engine="batch", verify=2, samples=4, seed=3, appendages=("wheel",),
                         noise_levels=(0.0,), control_rate=1000.0, motor=motor, processes=1,
                         progress=False)
    group = result.statistics[0]
    assert group["success_rate"] == (1.0 if succeeds else 0.0)
    assert group["motor_envelope_exceeded"] == (0 if succeeds else 4)
    for row in result.rows:
        assert ("motor" in row["failure_cause"].split("+")) == (not succeeds)
        assert row["peak_hinge_rate"] <= motor.hinge_free_speed * (1 + 1e-6) or succeeds
    assert result.verification["verdict_mismatches"] == 0
    assert result.verification["max_pitch_difference"] <= 1e-6
