"""The batch engine (drake_tail.analysis.batch) against independent truths: the Drake flight
Diagram sample by sample, the closed forms of a perfect continuous loop (eqs. 3, 20), RK4's
order under step halving, and the sampled loop's first-order convergence in the control period."""
import math
from pathlib import Path

import numpy as np
import pytest

from drake_tail.analysis.batch import DEFAULT_MAX_STEP, BatchError, simulate_batch
from drake_tail.analysis.batch_control import DesignArrays, MotorArrays
from drake_tail.analysis.batch_inputs import batch_from_scenarios, maneuver_batch
from drake_tail.analysis.monte_carlo import monte_carlo, perturbed_params
from drake_tail.analysis.sweeps import run_sweep
from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.flight_scenario import FlightScenario
from drake_tail.drake.maneuver import simulate
from drake_tail.model.actuator import Motor
from drake_tail.model.flight_phase import PHASES, FlightError
from drake_tail.model.formulas import DesignError
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel
from drake_tail.model.sampling import random_params
from drake_tail.viz.flight import plot_monte_carlo

PITCH_TOLERANCE = 1e-6  # [rad] batch vs Drake at touchdown
# (control rate [Hz], angle noise [rad], delay [periods]) of the random flights: loops that stay
# stable on the random designs (longer delays at 250 Hz destabilize some).
LOOPS = ((250.0, 0.0, 0), (500.0, 0.005, 1), (1000.0, 0.01, 2), (1000.0, 0.005, 0))


def _random_scenarios(seed, count, **fields):
    """Seeded random designs, model and lift-off-rate errors (+-10 %), control rates, noise
    levels (with their noise seeds), measurement delays (0-2 periods), torque limits and phases
    (the hinge range left open: random tails sweep anywhere)."""
    rng = np.random.default_rng(seed)
    scenarios = []
    for i in range(count):
        p = random_params(rng)
        e = rng.uniform(-0.1, 0.1, 5)
        rate, noise, delay = LOOPS[i % len(LOOPS)]
        options = dict(control_rate=rate, torque_limit=(None, 80.0)[i % 2],
                       phase=("extended", "gathered")[i % 2], q_min=-math.inf, q_max=math.inf,
                       noise=noise, seed=int(rng.integers(2 ** 32)), delay=delay / rate)
        options.update(fields)
        scenarios.append(FlightScenario(
            params=p, controller_params=perturbed_params(p, e_m1=e[0], e_size=e[1], e_I0=e[2],
                                                         e_r=e[3]),
            liftoff_rate_error=e[4], **options))
    return scenarios


def _compare(scenario):
    drake = simulate_flight(scenario, reuse=True)
    batch = simulate_batch(batch_from_scenarios([scenario]))
    td = drake.touchdown_state
    return drake, batch, {
        "pitch": abs(batch.touchdown_pitch[0] - td["theta"]),
        "hinge": abs(batch.touchdown_hinge_angle[0] - td["q"]),
        "rate": abs(batch.touchdown_body_rate[0] - td["thetadot"])}


@pytest.mark.parametrize("seed", [11, 12])
def test_batch_matches_the_drake_diagram_sample_by_sample(seed):
    """Random designs, +-10 % model and rate errors, 250 Hz - 1 kHz, noise 0 - 0.01 rad (the same
    pre-drawn sequence on both), delays of 0 - 2 periods, with and without an effort limit:
    touchdown pitch within 1e-6 rad of the Drake Diagram's (measured <= ~1e-10 rad), hinge angle
    and body rate within 1e-5, the same saturation verdict and the same side of the 1 deg
    tolerance."""
    for scenario in _random_scenarios(seed, 4):
        drake, batch, diff = _compare(scenario)
        assert diff["pitch"] <= PITCH_TOLERANCE
        assert diff["hinge"] <= 1e-5 and diff["rate"] <= 1e-5
        assert bool(batch.saturated[0]) == drake.saturated
        tolerance = math.radians(1.0)
        assert (abs(batch.touchdown_pitch[0] - scenario.resolved().touchdown_pitch) < tolerance
                ) == (abs(drake.touchdown_pitch_error) < tolerance)
        assert batch.peak_torque[0] == pytest.approx(drake.peak_torque, rel=1e-6, abs=1e-9)


def test_motor_envelope_matches_the_drake_motor_system():
    """Random designs on random geared motors (stall 1-40 N m, free speed 100-600 rad/s, gear
    1-20, rotor 0-2e-5 kg m^2: some clip, some do not), 1 kHz: the batch engine's envelope (clipped
    at every RK4 stage at the true hinge rate, reflected inertia in M22) against the Diagram's
    MotorSystem and rotor inertia: touchdown pitch within 1e-6 rad (measured <= 3e-8 rad: the
    clip's kinks cost RK4 its order there), the same motor verdict, and the peak torque within
    5e-3 relative (measured <= 1.2e-3: a clipped torque falls within a period as the hinge
    speeds up, and Drake's log, every T/2000 from the instant before the new sample, misses the
    start of the period that the batch's first RK4 stage reads)."""
    rng = np.random.default_rng(21)
    verdicts = set()
    for i in range(4):
        p = random_params(rng)
        motor = Motor(stall_torque=rng.uniform(1.0, 40.0), free_speed=rng.uniform(100.0, 600.0),
                      gear_ratio=rng.uniform(1.0, 20.0), rotor_inertia=rng.uniform(0.0, 2e-5))
        e = rng.uniform(-0.1, 0.1, 5)
        scenario = FlightScenario(
            params=p, controller_params=perturbed_params(p, e_m1=e[0], e_size=e[1], e_I0=e[2],
                                                         e_r=e[3]),
            liftoff_rate_error=e[4], motor=motor, control_rate=1000.0, q_min=-math.inf,
            q_max=math.inf, phase=("extended", "gathered")[i % 2])
        drake, batch, diff = _compare(scenario)
        assert diff["pitch"] <= PITCH_TOLERANCE and diff["hinge"] <= 1e-5
        assert batch.peak_torque[0] == pytest.approx(drake.peak_torque, rel=5e-3)
        exceeded = bool(batch.motor_envelope_exceeded[0] or batch.saturated[0])
        assert exceeded == drake.motor_envelope_exceeded
        verdicts.add(exceeded)
    assert verdicts == {True, False}  # both kinds of motor were drawn


@pytest.mark.parametrize("maneuver", [dict(hinge_sweep=-math.pi, duration=0.2),
                                      dict(hinge_sweep=1.0, duration=0.3, body_rate=2.0)],
                         ids=["h0=0", "h0!=0"])
def test_tail_angle_maneuvers_match_drake(maneuver):
    """The tail-angle law (eqs. 16-17) under continuous control, as simulate() flies it at its
    tight accuracy: hinge sweep and body rotation within 1e-9 rad (measured <= 6e-11), peak
    torque within 1e-4 relative (sampled peaks; measured <= 2e-5), tracking error below 1e-9."""
    rng = np.random.default_rng(1)
    designs = [paper_tail(), paper_wheel(), random_params(rng)]
    batch = simulate_batch(maneuver_batch(designs, controller="tail-angle", q0=math.pi / 2,
                                          **maneuver))
    for i, p in enumerate(designs):
        drake = simulate(params=p, controller="tail-angle", q0=math.pi / 2, settle_time=0.0,
                         simulator_config=default_simulator_config(), log_period=1e-4,
                         **maneuver).summary()
        assert abs(batch.touchdown_hinge_angle[i] - math.pi / 2 - drake["hinge_sweep"]) <= 1e-9
        assert abs(batch.touchdown_pitch[i] - drake["body_rotation"]) <= 1e-9
        assert batch.peak_torque[i] == pytest.approx(drake["peak_torque"], rel=1e-4)
        assert batch.tracking_error[i] <= 1e-9 and not batch.singular[i]


def test_perfect_continuous_loop_meets_the_closed_forms():
    """Continuous control on an exact model tracks the plan exactly: the body lands at the
    lift-off pitch at rest (1e-8 rad, 1e-6 rad/s; measured ~1e-12), the momentum
    h0 = M11(q0) omega is conserved (1e-7 kg m^2/s; measured 1.3e-8) and the appendage carries
    it all, qdot_td = h0 / M12(q_td) (eq. 20); a wheel's hinge turns by h0 dt / I1 (M11, M12
    constant)."""
    scenarios = [FlightScenario(params=p, phase=phase) for p in (paper_tail(), paper_wheel())
                 for phase in PHASES]
    result = simulate_batch(batch_from_scenarios(scenarios))
    for i, s in enumerate(scenarios):
        s = s.resolved()
        p = s.params
        assert abs(result.touchdown_pitch[i] - s.touchdown_pitch) <= 1e-8
        assert abs(result.touchdown_body_rate[i]) <= 1e-6
        assert result.h0[i] == pytest.approx(float(p.M11(s.q0)) * s.body_rate, rel=1e-14)
        assert result.momentum_drift[i] <= 1e-7
        q_td = result.touchdown_hinge_angle[i]
        assert result.touchdown_hinge_rate[i] == pytest.approx(
            result.h0[i] / float(p.M12(q_td)), rel=1e-6)
        if p.appendage == "wheel":
            assert q_td == pytest.approx(s.q0 + result.h0[i] * PHASES[s.phase].duration / p.I1,
                                         abs=1e-8)


def test_rk4_step_halving_and_order():
    """The default step (0.25 ms) is within 1e-9 rad of the step-halved touchdown pitch
    (measured ~1e-12 - 1e-10) on random flights, and the step-halving differences fall ~16x per
    halving (RK4 is fourth order; ratio in [10, 24], measured 16.0)."""
    scenarios = _random_scenarios(4, 12, control_rate=1000.0, torque_limit=None, noise=0.0,
                                  delay=0.0)
    batch = batch_from_scenarios(scenarios)
    pitch = {h: simulate_batch(batch, max_step=h).touchdown_pitch
             for h in (4 * DEFAULT_MAX_STEP, 2 * DEFAULT_MAX_STEP, DEFAULT_MAX_STEP,
                       DEFAULT_MAX_STEP / 2)}
    steps = sorted(pitch, reverse=True)
    differences = [np.max(np.abs(pitch[a] - pitch[b])) for a, b in zip(steps[:-1], steps[1:])]
    assert differences[-1] <= 1e-9
    assert 10.0 <= differences[0] / differences[1] <= 24.0


@pytest.mark.parametrize("phase", list(PHASES))
def test_sampled_control_error_halves_with_the_period(phase):
    """Zero-order-held torque: the touchdown error (the continuous loop's is ~0, above) is first
    order in the period: halving it from 2 ms to 1 ms and to 0.5 ms halves the error (ratio in
    [1.6, 2.4]), and it is not zero."""
    rates = (500.0, 1000.0, 2000.0)
    scenarios = [FlightScenario(params=p, phase=phase, control_rate=rate)
                 for p in (paper_tail(), paper_wheel()) for rate in rates]
    errors = np.array(_touchdown_errors(scenarios)).reshape(2, 3)
    for row in errors:
        assert np.all(np.abs(row) > 1e-7)
        assert 1.6 <= row[0] / row[1] <= 2.4 and 1.6 <= row[1] / row[2] <= 2.4


def _touchdown_errors(scenarios):
    """Touchdown pitch errors [rad], one batch per scenario (a batch shares one control rate)."""
    errors = []
    for s in scenarios:
        r = simulate_batch(batch_from_scenarios([s]))
        errors.append(r.touchdown_pitch[0] - s.resolved().touchdown_pitch)
    return errors


def test_results_do_not_depend_on_the_batch():
    """A flight's outputs are bitwise the same alone, in a sub-batch and in the whole batch."""
    scenarios = _random_scenarios(5, 9, control_rate=1000.0, torque_limit=None, delay=0.0)
    batch = batch_from_scenarios(scenarios)
    whole = simulate_batch(batch)
    for index in (slice(0, 4), slice(4, 9), np.array([7]), np.array([8, 0, 3])):
        part = simulate_batch(batch.take(index))
        for name in ("touchdown_pitch", "touchdown_hinge_angle", "peak_torque", "hinge_min"):
            assert np.array_equal(getattr(part, name), getattr(whole, name)[index])


def test_one_motor_per_flight_and_a_shared_noise_sequence():
    """Flights with a motor each (MotorArrays) and one noise sequence read through noise_rows
    give bitwise each flight's outputs of its own one-motor batch with its own noise; a count
    that does not fit is refused."""
    motors = [Motor(stall_torque=2.0, free_speed=300.0, gear_ratio=g, rotor_inertia=1e-5,
                    torque_constant=0.1, resistance=0.5) for g in (8.0, 20.0)]
    alone = []
    for motor in motors:  # the same seed: the same standard normals
        scenario = FlightScenario(motor=motor, control_rate=1000.0, noise=0.01, seed=3,
                                  q_min=-math.inf, q_max=math.inf)
        alone.append((batch_from_scenarios([scenario]), simulate_batch(batch_from_scenarios(
            [scenario]))))
    first, second = alone[0][0], alone[1][0]
    both = first.take(np.array([0, 0]))
    both.plant = DesignArrays(**{k: np.concatenate([getattr(first.plant, k),
                                                    getattr(second.plant, k)])
                                 for k in DesignArrays.FIELDS})
    both.ctrl = DesignArrays(**{k: np.concatenate([getattr(first.ctrl, k),
                                                   getattr(second.ctrl, k)])
                                for k in DesignArrays.FIELDS})
    both.motor = MotorArrays.from_motors(motors)
    both.noise, both.noise_rows = first.noise, np.array([0, 0])
    together = simulate_batch(both.check())
    for j, (_, result) in enumerate(alone):
        for name in ("touchdown_pitch", "touchdown_hinge_angle", "peak_torque",
                     "motor_envelope_exceeded", "energy"):
            assert getattr(together, name)[j] == getattr(result, name)[0], name
    assert together.peak_torque[0] != together.peak_torque[1]  # the motors differ
    both.motor = MotorArrays.from_motors(motors[:1])
    with pytest.raises(BatchError, match="motor"):
        both.check()
    both.motor, both.noise_rows = MotorArrays.from_motors(motors), np.array([0, 1])
    with pytest.raises(BatchError, match="noise_rows"):
        both.check()


def test_bad_batches_are_refused():
    batch = batch_from_scenarios([FlightScenario(control_rate=1000.0)])
    with pytest.raises(BatchError, match="max_step"):
        simulate_batch(batch, max_step=0.0)
    with pytest.raises(BatchError, match="control_rate"):
        batch_from_scenarios([FlightScenario(control_rate=1000.0),
                              FlightScenario(control_rate=500.0)])
    batch.end_time = np.array([-1.0])
    with pytest.raises(BatchError, match="end_time"):
        simulate_batch(batch)
    with pytest.raises(BatchError, match="controller"):
        maneuver_batch([paper_tail()], duration=0.2, q0=1.0, controller="pid")
    with pytest.raises(BatchError, match="hinge_enforce"):
        batch_from_scenarios([FlightScenario(control_rate=1000.0, hinge_enforce=True)])


def test_sweep_verification_on_the_batch_engine_matches_drake():
    """The sweep's closed-loop checks on the batch engine and on the Drake Diagram, design by
    design (random tails and wheels, the paper's 10 deg in their own T): body rotation and final
    error within 1e-9 rad (measured ~1e-12), hinge sweep within 1e-8 rad, peak torque, hinge
    speed and power within 1e-4 relative (both read peaks from samples: the batch at every RK4
    stage, Drake every T/2000; measured <= 1e-5)."""
    drake = run_sweep(samples=2, verify=4, processes=1, progress=False, engine="drake")
    batch = run_sweep(samples=2, verify=4, processes=1, progress=False, engine="batch")
    assert len(batch.verification) == len(drake.verification) >= 3
    for b, d in zip(batch.verification, drake.verification):
        assert b.keys() == d.keys() and b["sim_error"] == d["sim_error"] == ""
        for key in ("sim_rotation", "sim_final_error"):
            assert abs(b[key] - d[key]) <= 1e-9
        assert abs(b["sim_sweep"] - d["sim_sweep"]) <= 1e-8
        for key in ("sim_peak_torque", "sim_peak_speed", "sim_peak_power"):
            assert b[key] == pytest.approx(d[key], rel=1e-4)
        assert b["sim_singular"] == d["sim_singular"]
    with pytest.raises(DesignError, match="engine"):
        run_sweep(samples=2, verify=1, engine="fish", progress=False)


def test_a_diverging_flight_stops_in_both_engines_and_fails_its_row(tmp_path):
    """A light tail at 250 Hz with 8 ms delay and 0.02 rad noise runs away. The batch engine
    stops that sample when a rate passes DIVERGED_RATE (finite outputs, no overflow; it used to
    return NaN, which crashed the study's histogram) while its stable neighbour flies on,
    bitwise as alone; the Drake flight stops too (FlightError). In a study both engines make it
    a failed row naming the divergence, and the plots are written."""
    unstable = TemplateParams(appendage="tail", m0=7.975, I0=1.603, m1=0.6075, I1=0.0,
                              r=0.1564, l=0.2497)
    runaway = FlightScenario(params=unstable, control_rate=250.0, delay=0.008, noise=0.02,
                             seed=11)
    calm = FlightScenario(params=paper_tail(), control_rate=250.0, delay=0.008, noise=0.0,
                          seed=3)
    both = simulate_batch(batch_from_scenarios([runaway, calm]))
    alone = simulate_batch(batch_from_scenarios([calm]))
    assert 0.0 < both.diverged_time[0] < 0.08 and np.isnan(both.diverged_time[1])
    assert np.isfinite(both.touchdown_pitch[0]) and np.isfinite(both.peak_torque[0])
    assert both.touchdown_pitch[1] == alone.touchdown_pitch[0]  # bitwise
    with pytest.raises(FlightError, match="diverged"):
        simulate_flight(runaway)
    study = monte_carlo(samples=12, seed=5, appendages=("tail",), designs={"tail": unstable},
                        noise_levels=(0.02,), model_error=0.0, rate_error=0.0,
                        control_rate=250.0, delay=0.008, processes=1, progress=False)
    failed = [r for r in study.rows if r["error"]]
    assert failed and all("diverged" in r["error"] and r["success"] is False for r in failed)
    assert all(np.isfinite(r["touchdown_pitch_error"]) for r in study.rows if not r["error"])
    written = plot_monte_carlo(study.rows, tmp_path)
    assert all(Path(path).stat().st_size > 0 for path in written.values())
