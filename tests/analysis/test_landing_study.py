"""The landing study: its pairing of tail and wheel, the Wilson interval, the surviving range and
bitwise reproducibility by seed."""

import math

import pytest

from drake_tail.analysis.landing_study import (
    counterpart,
    landing_study,
    landing_tasks,
    surviving_range,
    wilson_interval,
)
from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.io.robot_file import shipped_robot
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot_hardware import AppendageSpec


def test_counterpart_is_the_papers_equal_inertia_pairing():
    """The paper's 0.5 kg tail at 0.5 m pairs with its 2 kg wheel of radius 0.25 m (equal
    inertia about the hinge, 0.125 kg m^2), and back."""
    wheel = counterpart(AppendageSpec(type="tail", m1=0.5, r=0.4, l=0.5, I1=0.0))
    assert (wheel.type, wheel.m1, wheel.rho) == ("wheel", pytest.approx(2.0), 0.25)
    tail = counterpart(wheel)
    assert (tail.type, tail.m1, tail.l) == ("tail", pytest.approx(0.5), 0.5)


def test_wilson_interval_closed_form():
    """Wilson's score interval, written out: (p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) /
    (1 + z^2/n)."""
    z = 1.959963984540054
    for k, n in ((0, 4), (3, 4), (7, 10)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        low, high = wilson_interval(k, n)
        assert low == pytest.approx(centre - half, abs=1e-12)
        assert high == pytest.approx(centre + half, abs=1e-12)


def test_surviving_range_around_zero():
    points = [(-2, 0.5), (-1, 0.9), (0, 1.0), (1, 0.95), (2, 0.2)]
    assert surviving_range(points) == [-1, 1]
    assert surviving_range([(-1, 1.0), (0, 0.8), (1, 1.0)]) is None


def test_study_is_reproducible_by_seed():
    """Two runs of a small seeded study give the same rows, bit for bit."""
    kwargs = dict(robot=shipped_robot("paper_tail"), appendages=("wheel", "none"),
                  rate_errors=(0.0,), samples=1, seed=3, processes=1, phase=None,
                  body_rate=0.0, time_of_flight=0.2,
                  scenario=LandingScenario(settle_time=0.1))
    first, second = landing_study(**kwargs), landing_study(**kwargs)
    assert first["landings"] == second["landings"]
    assert [row["landings"] for row in first["rows"]] == [1, 1]
    assert set(first["surviving_range"]) == {"wheel", "none"}


def test_full_plant_tasks_refuse_what_the_full_robot_cannot_do():
    """``plant="full"``: a robot file without a model, another appendage than the robot's own
    or none, a controller model error, or an unknown plant are refused naming the field."""
    quadruped, paper = shipped_robot("quadruped"), shipped_robot("paper_tail")
    for robot, options, field in (
            (paper, dict(plant="full", model_error=0.0), "plant"),
            (quadruped, dict(plant="full", appendages=("wheel",), model_error=0.0),
             "appendages"),
            (quadruped, dict(plant="full", appendages=("tail",), model_error=0.1),
             "model_error"),
            (quadruped, dict(plant="3d"), "plant")):
        with pytest.raises(DrakeTailError) as err:
            landing_tasks(robot=robot, rate_errors=(0.0,), samples=1, **options)
        assert err.value.field == field, (options, err.value)
    tasks = landing_tasks(robot=quadruped, plant="full", appendages=("tail", "none"),
                          rate_errors=(0.0,), samples=2, model_error=0.0, kp=100.0)
    assert [t["plant"] for t in tasks] == ["full"] * 4
    assert all(t["gains"] == {"kp": 100.0} for t in tasks)


def test_study_rows_are_bitwise_equal_serially_on_a_pool_and_on_dask():
    """The same seeded study (seeded model errors, rate jitter and angle noise) gives the same
    rows bit for bit in one process, on a local pool of 2 and on a Dask cluster of 2 workers;
    the full robot's study (the quadruped in 3D) too, serially and on the pool."""
    kwargs = dict(robot=shipped_robot("paper_tail"), appendages=("tail", "none"),
                  rate_errors=(0.0,), samples=2, seed=7, noise=0.002, phase=None,
                  body_rate=0.0, time_of_flight=0.2, scenario=LandingScenario(settle_time=0.1))
    serial = landing_study(processes=1, **kwargs)["landings"]
    assert len(serial) == 4 and len({row["e_m1"] for row in serial}) == 2
    assert landing_study(processes=2, **kwargs)["landings"] == serial
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        with distributed.Client(cluster) as client:
            assert landing_study(scheduler=client, **kwargs)["landings"] == serial
    full = dict(robot=shipped_robot("quadruped"), plant="full", appendages=("tail",),
                rate_errors=(0.0,), samples=2, seed=7, model_error=0.0, phase=None,
                body_rate=0.0, time_of_flight=0.15, q0=math.radians(-60),
                scenario=LandingScenario(settle_time=0.1))
    full_serial = landing_study(processes=1, **full)["landings"]
    assert len(full_serial) == 2 and full_serial[0]["e_rate_abs"] != full_serial[1]["e_rate_abs"]
    assert landing_study(processes=2, **full)["landings"] == full_serial
