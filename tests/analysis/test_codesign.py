"""The robust co-design (drake_tail.analysis.codesign): Wilson bounds against their closed form,
common random numbers, the Pareto front, the catalog, and the checks that can fail: a design
found at target re-flown with fresh seeds, more noise never raising success at a fixed design,
a larger budget never giving a heavier best design, montecarlo re-flying the best identically.

Sized small (100 flights of 0.2 s per candidate, 1 ms RK4 steps, tens of candidates, in
process): the target is scaled to 0.95 (the 95 % Wilson lower bound of 100 flights reaches it
from 98/100 successes) so that the checks stay fast and can still fail."""

import dataclasses
import json
import math

import pytest
from scipy.stats import norm

from drake_tail.analysis.batch_population import (
    ROW_KEYS,
    fly_population,
    study_tasks,
    study_template,
)
from drake_tail.analysis.codesign import (
    BANDWIDTH_RANGE,
    Budget,
    Candidate,
    CodesignError,
    codesign,
    evaluate,
    evaluate_candidate,
    evaluate_population,
    nominal_candidate,
    pareto_front,
    wilson_floor_samples,
    wilson_interval,
)
from drake_tail.analysis.monte_carlo import monte_carlo, run_batch_task
from drake_tail.drake.controllers import gains_for_duration
from drake_tail.io.motor_catalog import load_motor_catalog
from drake_tail.io.robot_file import load_robot, robot_yaml, shipped_robot
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot_design import EstimatorSpec

TARGET = 0.95
ROBOT = dataclasses.replace(shipped_robot("tail_12kg"),
                            estimator=EstimatorSpec("lowpass", cutoff_hz=30.0))
SCENARIO = dict(q_min=-math.radians(100), q_max=math.radians(100), control_rate=1000.0,
                phase=None, body_rate=0.0, time_of_flight=0.2, theta0=math.radians(8),
                touchdown_pitch=0.0, q0=math.radians(-30))


def study(**changes) -> dict:
    base = dict(samples=100, seed=1, noise_levels=(0.005,), model_error=0.1, rate_error=0.1,
                rate_error_abs=0.0, distribution="uniform", tolerance=math.radians(1),
                rate_tolerance=1.0, scenario=SCENARIO)
    base.update(changes)
    return base


SEARCH = dict(target=TARGET, gear_range=(8.0, 60.0), max_candidates=40, popsize=4, seed=3,
              max_step=1e-3, processes=1)


@pytest.fixture(scope="module")
def found():
    return codesign(ROBOT, study=study(), budget=Budget(1.0, 0.5), **SEARCH)


def sensor(found) -> dict:
    """The search's scenario: its rate noise fixed at the nominal loop's sqrt(kp) (bandwidth 10
    over the 0.2 s maneuver: 50 1/s)."""
    assert found.optimizer["rate_noise_scale"] == pytest.approx(50.0, rel=1e-12)
    return dict(SCENARIO, rate_noise_scale=found.optimizer["rate_noise_scale"])


def test_wilson_bounds_against_the_closed_form():
    """All successes: the Wilson lower bound is n / (n + z^2) (z the 97.5 % normal quantile);
    the floor is the smallest n reaching the target."""
    z = norm.ppf(0.975)
    for n in (10, 100, 1000):
        assert wilson_interval(n, n)[0] == pytest.approx(n / (n + z * z), rel=1e-9)
    n = wilson_floor_samples(0.99)
    assert n / (n + z * z) >= 0.99 > (n - 1) / (n - 1 + z * z)
    assert n == math.ceil(0.99 * z * z / 0.01)
    low, high = wilson_interval(50, 100)
    assert low == pytest.approx(1 - high) and 0.39 < low < 0.41


def test_common_random_numbers_and_reproducible():
    """Two designs fly the same draws (model errors, lift-off errors, noise seeds); the same
    candidate evaluated twice gives the same summary, bit for bit."""
    other = dataclasses.replace(ROBOT, appendage=dataclasses.replace(ROBOT.appendage, m1=0.4))
    _, a = evaluate(ROBOT, study(samples=20), max_step=1e-3)
    _, b = evaluate(other, study(samples=20), max_step=1e-3)
    for ta, tb in zip(a, b):
        assert ta["scenario"].seed == tb["scenario"].seed
        for key in ("e_m1", "e_size", "e_I0", "e_r", "e_rate", "e_rate_abs"):
            assert ta[key] == tb[key]
        assert ta["scenario"].params.m1 != tb["scenario"].params.m1
    job = dict(robot=ROBOT, study=study(samples=30), max_step=1e-3,
               candidate=Candidate(m1=0.5, size=0.5, motor=ROBOT.motor,
                                   estimator=ROBOT.estimator))
    assert evaluate_candidate(job) == evaluate_candidate(job)


def test_pareto_front_by_hand():
    records = [{"design_mass": m, "success_rate": p} for m, p in
               ((0.5, 0.9), (0.3, 0.5), (0.4, 0.5), (0.6, 0.9), (0.7, 1.0), (0.2, 0.1))]
    front = pareto_front(records)
    assert [(r["design_mass"], r["success_rate"]) for r in front] == [
        (0.2, 0.1), (0.3, 0.5), (0.5, 0.9), (0.7, 1.0)]


def test_found_design_meets_the_target_and_is_lighter_than_the_budget(found):
    best = found.best
    assert best is not None, "no design met the scaled target"
    assert best["ci_low"] >= TARGET
    assert best["successes"] >= 98
    assert best["appendage_mass"] <= 1.0 and best["size"] <= 0.5
    assert found.optimizer["evaluated"] == len(found.candidates) <= 40
    assert found.best_robot.appendage.m1 == pytest.approx(best["appendage_mass"])
    assert found.best_robot.motor.gear_ratio == pytest.approx(best["gear_ratio"])
    assert all(r["design_mass"] >= best["design_mass"] for r in found.candidates
               if r["ci_low"] >= TARGET)


def test_found_design_re_flown_with_fresh_seeds_succeeds(found):
    """The best design under draws it was not chosen on (another study seed, 400 flights):
    success >= 0.97 (selection on 100 flights can flatter a design; this can fail)."""
    rows, _ = evaluate(found.best_robot, study(samples=400, seed=987, scenario=sensor(found)),
                       max_step=1e-3)
    rate = sum(bool(r["success"]) for r in rows) / len(rows)
    assert rate >= 0.97, rate


def test_design_found_at_target_0_99_re_flown_with_fresh_seeds_succeeds():
    """The issue's check at its own target: a search at 0.99 (400 flights per candidate, the
    fewest whose Wilson bound can reach 0.99 is 380) finds a design; re-flown under 1,000 fresh
    draws (another study seed) it succeeds at >= 0.97 (this can fail: a design chosen on one
    set of draws may have been lucky on them)."""
    result = codesign(ROBOT, study=study(samples=400), budget=Budget(1.0, 0.5),
                      **dict(SEARCH, target=0.99, max_candidates=15, popsize=3))
    assert result.best is not None and result.best["ci_low"] >= 0.99
    rows, _ = evaluate(result.best_robot, study(samples=1000, seed=4242, scenario=dict(
        SCENARIO, rate_noise_scale=result.optimizer["rate_noise_scale"])), max_step=1e-3)
    rate = sum(bool(r["success"]) for r in rows) / len(rows)
    assert rate >= 0.97, rate


def test_montecarlo_re_flies_the_best_robot_file_identically(found):
    """best_robot.yaml read back and flown by montecarlo's engine with the same study flags
    and the file's loop (its bandwidth over the 0.2 s maneuver): the same successes and peaks
    as the search reported (identical draws, bit for bit)."""
    robot = load_robot(data=robot_yaml(found.best_robot))
    bandwidth = robot.controller.bandwidth
    assert BANDWIDTH_RANGE[0] <= bandwidth <= BANDWIDTH_RANGE[1]
    assert bandwidth == found.best["bandwidth"]
    gains = gains_for_duration(0.2, bandwidth=bandwidth)
    assert (found.best["kp"], found.best["kv"]) == ((bandwidth / 0.2) ** 2, 2 * bandwidth / 0.2)
    s = study()
    result = monte_carlo(
        samples=s["samples"], seed=s["seed"], appendages=("tail",),
        designs={"tail": robot.params()}, noise_levels=s["noise_levels"],
        model_error=s["model_error"], rate_error=s["rate_error"], tolerance=s["tolerance"],
        motor=robot.motor_model(), estimator=robot.estimator, gains=gains, max_step=1e-3,
        processes=1, progress=False, **sensor(found))
    assert result.statistics[0]["successes"] == found.best["successes"]
    peak = max(r["peak_shaft_torque"] for r in result.rows if not r["error"])
    assert peak == found.best["peak_shaft_torque"]


def _design(m1, l, gear, estimator, robot=ROBOT):
    size = "rho" if robot.appendage.type == "wheel" else "l"
    return dataclasses.replace(
        robot, appendage=dataclasses.replace(robot.appendage, m1=m1, **{size: l}),
        motor=dataclasses.replace(robot.motor, gear_ratio=gear), estimator=estimator).validate()


@pytest.mark.parametrize("estimator, extra", [
    (EstimatorSpec("lowpass", cutoff_hz=30.0), {}),
    (EstimatorSpec("kalman", process_std=300.0), {"delay": 0.002}),
    (None, {}),
])
def test_population_flies_the_per_flight_numbers(estimator, extra):
    """Four designs flown together on one study template give every row's verdict and peaks of
    montecarlo's per-flight path on each design's own tasks, bit for bit (JSON text compares
    NaN), with a design whose short tail (l = 0.28 m < r = 0.3 m) meets the D* singularity on some
    controller models (refused plans: failed rows) and one under other gains."""
    s = study(samples=60, rate_error_abs=0.05, scenario=dict(SCENARIO, **extra))
    robots = [_design(0.5, 0.45, 20.0, estimator), _design(0.2, 0.28, 12.0, estimator),
              _design(0.3, 0.31, 30.0, estimator), _design(0.9, 0.5, 8.0, estimator)]
    studies = [s, s, dict(s, scenario=dict(s["scenario"],
                                           gains=gains_for_duration(0.2, bandwidth=6.0))), s]
    flown = fly_population(study_template(robots[0], s), list(zip(robots, studies)),
                           max_step=1e-3)
    refused = 0
    for rows, robot, design_study in zip(flown, robots, studies):
        expected = run_batch_task({"flights": study_tasks(robot, design_study),
                                   "max_step": 1e-3})
        assert len(rows) == len(expected)
        for row, want in zip(rows, expected):
            assert json.dumps([row.get(k) for k in ROW_KEYS]) == json.dumps(
                [want.get(k) for k in ROW_KEYS])
            refused += "D* singularity" in want["error"]
    assert refused >= 1  # the singular short tail's check ran


def test_population_of_wheels_flies_the_per_flight_numbers():
    """A wheel's controller models (I1 = m1 rho^2 scaled by both errors) in the population."""
    wheel = dataclasses.replace(shipped_robot("paper_wheel"), motor=ROBOT.motor,
                                estimator=EstimatorSpec("lowpass", cutoff_hz=40.0)).validate()
    s = study(samples=40, scenario=dict(SCENARIO, q_min=-math.inf, q_max=math.inf, q0=0.0))
    robots = [_design(1.5, 0.2, 20.0, wheel.estimator, wheel),
              _design(3.0, 0.3, 40.0, wheel.estimator, wheel)]
    flown = fly_population(study_template(robots[0], s), [(r, s) for r in robots],
                           max_step=1e-3)
    for rows, robot in zip(flown, robots):
        expected = run_batch_task({"flights": study_tasks(robot, s), "max_step": 1e-3})
        assert json.dumps([[r.get(k) for k in ROW_KEYS] for r in rows]) == json.dumps(
            [[r.get(k) for k in ROW_KEYS] for r in expected])


def test_evaluate_population_matches_evaluate_candidate():
    """The co-design's two evaluations of a candidate (with a searched bandwidth) agree."""
    candidate = Candidate(m1=0.4, size=0.45, motor=dataclasses.replace(ROBOT.motor,
                                                                        gear_ratio=25.0),
                          estimator=ROBOT.estimator, bandwidth=7.5)
    s = study(samples=50)
    job = dict(robot=ROBOT, study=s, max_step=1e-3, candidate=candidate)
    alone = evaluate_candidate(job)
    together = evaluate_population(dict(job, candidates=[candidate], duration=0.2,
                                         template=study_template(ROBOT, s)))[0]
    assert json.dumps(alone) == json.dumps(together)
    assert alone["kp"] == (7.5 / 0.2) ** 2 and alone["bandwidth"] == 7.5


def test_more_noise_never_raises_success_at_a_fixed_design(found):
    """The best design at noise 0.002 .. 0.02 rad (the same standard normals scaled): the
    success count never rises with the noise."""
    counts = []
    for noise in (0.002, 0.005, 0.01, 0.02):
        rows, _ = evaluate(found.best_robot, study(noise_levels=(noise,), scenario=sensor(found)),
                           max_step=1e-3)
        counts.append(sum(bool(r["success"]) for r in rows))
    assert counts == sorted(counts, reverse=True), counts
    assert counts[-1] < counts[0]  # the noise matters for this design


def test_a_larger_budget_never_yields_a_heavier_best_design():
    """The search within a smaller budget (0.7 kg, 0.4 m), then within the full one (1 kg,
    0.5 m) with the smaller search's best among its first candidates: the larger budget's best
    is no heavier. (A differential evolution of 40 candidates is no exhaustive search; what
    must hold is that the larger room, holding the smaller's winner, never settles on a heavier
    design: a budget-dependent verdict, scoring or choice of the best fails this.) And the
    smaller budget's best is within it."""
    small = codesign(ROBOT, study=study(), budget=Budget(0.7, 0.4), **SEARCH)
    assert small.best is not None
    assert small.best["appendage_mass"] <= 0.7 and small.best["size"] <= 0.4
    large = codesign(ROBOT, study=study(), budget=Budget(1.0, 0.5),
                     include=[small.best_candidate], **SEARCH)
    assert large.best["design_mass"] <= small.best["design_mass"] * (1 + 1e-12)
    again = [r for r in large.candidates if r["generation"] == -1][0]
    assert again["successes"] == small.best["successes"]  # the budget does not change a verdict


def test_nominal_is_eq_14_at_the_budget_length():
    candidate, note = nominal_candidate(ROBOT, study(), Budget(1.0, 0.5))
    dtheta, dq = -math.radians(8), math.radians(100) - math.radians(-30)
    I0, m0, l = 0.35, 12.0, 0.5
    mu_l2 = -I0 * dtheta / (dtheta + dq)  # eq. (4) with r = 0, h0 = 0
    mu = mu_l2 / l ** 2
    assert candidate.m1 == pytest.approx(mu * m0 / (m0 - mu), rel=1e-12)
    assert candidate.size == 0.5 and "eq. (14)" in note


def test_inputs_are_checked():
    with pytest.raises(CodesignError) as err:
        codesign(ROBOT, study=study(samples=50), budget=Budget(1.0, 0.5), **SEARCH)
    assert err.value.field == "samples"
    with pytest.raises(CodesignError) as err:
        codesign(ROBOT, study=study(noise_levels=(0.0, 0.01)), budget=Budget(1.0, 0.5),
                 **SEARCH)
    assert err.value.field == "noise_levels"
    with pytest.raises(CodesignError) as err:
        codesign(ROBOT, study=study(), budget=Budget(-1.0, 0.5), **SEARCH)
    assert err.value.field == "m1_max"


def test_motor_catalog(tmp_path):
    path = tmp_path / "motors.csv"
    path.write_text("name,stall_torque,free_speed,rotor_inertia,mass,gear_ratios\n"
                    "small,0.5,800,5e-6,0.15,10;20\nbig,2.0,400,3e-5,0.4,5 10\n")
    options = load_motor_catalog(path)
    assert [(o.name, o.gear_ratio) for o in options] == [("small", 10.0), ("small", 20.0),
                                                          ("big", 5.0), ("big", 10.0)]
    assert options[3].motor().hinge_stall_torque == pytest.approx(20.0)
    path.write_text("name,stall_torque,free_speed,mass,gear_ratios\nx,1,2,3,4\n")
    with pytest.raises(DrakeTailError, match="rotor_inertia"):
        load_motor_catalog(path)
    path.write_text("name,stall_torque,free_speed,rotor_inertia,mass,gear_ratios\n"
                    "x,-1,600,0,0.1,10\n")
    with pytest.raises(DrakeTailError, match="line 2: stall_torque"):
        load_motor_catalog(path)


def test_catalog_search_counts_the_motor_mass(tmp_path):
    path = tmp_path / "motors.csv"
    path.write_text("name,stall_torque,free_speed,rotor_inertia,mass,gear_ratios\n"
                    "weak,0.2,600,1e-5,0.05,10\nstrong,2.0,600,1e-5,0.3,15;30\n")
    result = codesign(ROBOT, study=study(), budget=Budget(1.0, 0.5),
                      catalog=load_motor_catalog(path), **dict(SEARCH, max_candidates=12))
    for record in result.candidates:
        assert record["design_mass"] == pytest.approx(record["appendage_mass"]
                                                      + record["motor_mass"])
        assert record["motor_name"] in ("weak", "strong")
    if result.best is not None:
        assert result.best_robot.motor.stall_torque in (0.2, 2.0)


def test_same_numbers_in_process_and_on_a_pool():
    """The search's every candidate and verdict are the same on one process and on a pool of
    two (deferred updating: a generation's candidates are fixed before any is flown)."""
    options = dict(SEARCH, max_candidates=10, popsize=2)
    serial = codesign(ROBOT, study=study(samples=80), budget=Budget(1.0, 0.5), **options)
    pooled = codesign(ROBOT, study=study(samples=80), budget=Budget(1.0, 0.5),
                      **dict(options, processes=2))
    # JSON text: NaN peaks (a candidate whose every plan is refused) compare equal
    assert json.dumps(serial.candidates) == json.dumps(pooled.candidates)
    assert json.dumps(serial.best) == json.dumps(pooled.best)
