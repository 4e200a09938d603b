"""Design studies (drake_tail.analysis.design, issue 6 items 3-4): the r = 0 formulas against closed-loop
Drake simulations over r, the screening against simulate(), and the sweep on a local pool and on
a Dask cluster. Seeded; tolerances stated where used. ``pytest -s`` prints the measured numbers.
"""

import math
import pickle

import matplotlib.image
import numpy as np
import pytest

from drake_tail.analysis import design
from drake_tail.analysis.studies import read_table
from drake_tail.drake.simulation import simulate
from drake_tail.model.params import TemplateParams, paper_wheel
from drake_tail.symbolic import holonomy

DEG = math.pi / 180.0
R_VALUES = (0.0, 0.2, 0.4)
# simulate() integrates with RK5 at accuracy 1e-10 (final errors ~1e-11 here) and the bang-bang
# torque is piecewise constant, switching exactly on a log sample: the r = 0 peaks and rotation
# must match the formulas to far better than 1e-6 (measured ~2e-11).
EXACT = 1e-6
# The body-angle (quintic) peaks are sampled every T/2000: the smooth torque peak is missed by
# at most ~0.5 |s''''/s''| (T/4000)^2 / T^2 = 1.1e-6 relative.
SAMPLED = 1e-5


@pytest.fixture(scope="module")
def deviations():
    """formula_vs_simulation for the paper's tail (eq. 14 mass, 0.476 kg) and wheel, r = 0, 0.2,
    0.4 m, with the calibrated bang-bang."""
    return {appendage: design.formula_vs_simulation(appendage, R_VALUES)
            for appendage in ("tail", "wheel")}


# ------------------------------------------------------------------------ formulas vs simulation
@pytest.mark.parametrize("appendage", ["tail", "wheel"])
def test_formulas_exact_at_r0(deviations, appendage):
    row = deviations[appendage][0]
    assert row["r"] == 0.0
    assert row["m1"] == pytest.approx(10 / 21 if appendage == "tail" else 2.0, rel=1e-12)
    dtheta = 10 * DEG
    # bang-bang with the eq. (12) torque: peak torque = eq. 12, peak speed = eq. 13 / 15,
    # rotation = dtheta, body at rest at T
    assert row["formula_torque"] == pytest.approx(4 * 2.0 * dtheta / 0.2 ** 2, rel=1e-14)
    assert row["bb_peak_torque"] == pytest.approx(row["formula_torque"], rel=EXACT)
    assert row["bb_peak_speed"] == pytest.approx(row["formula_speed"], rel=EXACT)
    assert row["bb_rotation"] == pytest.approx(dtheta, rel=EXACT)
    assert abs(row["bb_final_body_rate"]) < 1e-6
    assert abs(row["bb_sweep"]) == pytest.approx(row["formula_sweep"], rel=EXACT)
    if appendage == "tail":      # eq. (14) sized the tail for a half-turn
        assert row["bb_sweep"] == pytest.approx(-math.pi, rel=EXACT)
        assert row["formula_speed"] == pytest.approx(2 * math.pi / 0.2, rel=1e-12)
    else:
        assert row["formula_speed"] == pytest.approx(
            design.wheel_speed(row["formula_torque"], 0.2, 2.0, 0.125), rel=1e-14)
    # nothing to calibrate at r = 0
    assert row["bbc_simulations"] == 0 and row["bbc_torque_dev"] == 0.0
    # body-angle quintic at r = 0: its own closed forms (factors 10/(4 sqrt 3) and 15/16)
    assert row["ba_peak_torque"] == pytest.approx(row["quintic_torque"], rel=SAMPLED)
    assert row["ba_peak_speed"] == pytest.approx(row["quintic_speed"], rel=SAMPLED)
    assert row["ba_rotation"] == pytest.approx(dtheta, rel=1e-8)
    assert row["ba_torque_dev"] == pytest.approx(design.QUINTIC_TORQUE_FACTOR - 1, abs=SAMPLED)
    assert row["ba_error"] == ""


def test_deviations_grow_with_r(deviations):
    """Every measured deviation from the r = 0 formulas grows in magnitude with r, and at the
    paper's r = 0.4 m none is negligible (> 10 %): the tail needs less torque and speed (VI.B.a),
    the wheel more (VI.B.b)."""
    print("\nformula vs closed-loop Drake simulation (relative deviation, %):")
    print(f"{'':6} {'r':>4} {'bb rot':>8} {'bb spd':>8} {'bbc tau':>8} {'bbc spd':>8} "
          f"{'ba tau':>8} {'ba spd':>8}")
    for appendage, rows in deviations.items():
        for row in rows:
            print(f"{appendage:6} {row['r']:4.1f} " + " ".join(
                f"{100 * row[k]:8.2f}" for k in ("bb_rotation_dev", "bb_speed_dev",
                                                  "bbc_torque_dev", "bbc_speed_dev",
                                                  "ba_torque_dev_r0", "ba_speed_dev_r0")))
        for key in ("bb_rotation_dev", "bbc_torque_dev", "bbc_speed_dev", "ba_torque_dev_r0",
                    "ba_speed_dev_r0"):
            magnitude = [abs(row[key]) for row in rows]
            assert magnitude[0] < 1e-5 and magnitude[0] < magnitude[1] < magnitude[2], \
                (appendage, key, magnitude)
        assert all(row["bbc_converged"] for row in rows)
        assert all(abs(row["bbc_rotation"] / row["dtheta"] - 1) < 1e-8 for row in rows)
    tail, wheel = deviations["tail"][-1], deviations["wheel"][-1]
    assert tail["r"] == wheel["r"] == 0.4
    assert tail["bbc_torque_dev"] < -0.1 and tail["ba_torque_dev_r0"] < -0.1
    assert tail["bbc_speed_dev"] < -0.1 and tail["ba_speed_dev_r0"] < -0.1
    assert wheel["bbc_torque_dev"] > 0.1 and wheel["ba_torque_dev_r0"] > 0.1
    # the tail's bang-bang is no longer rest to rest at r > 0; the wheel's is
    assert abs(tail["bbc_final_body_rate"]) > 1e-2 and abs(wheel["bbc_final_body_rate"]) < 1e-8


def test_wheel_deviation_closed_form(deviations):
    """A wheel (l = 0) at any r is the r = 0 system with I0 -> I0' = I0 + mu r^2 (M11 and M12 are
    constants): the eq. (12) torque turns the body by I0/I0' dtheta, the torque that reaches
    dtheta is 4 I0' dtheta / T^2 and the quintic's peaks scale the same way."""
    p = paper_wheel()
    for row in deviations["wheel"]:
        ratio = (p.I0 + p.mu * row["r"] ** 2) / p.I0
        assert row["bb_rotation"] == pytest.approx(row["dtheta"] / ratio, rel=EXACT)
        assert 1 + row["bbc_torque_dev"] == pytest.approx(ratio, rel=EXACT)
        assert 1 + row["ba_torque_dev_r0"] == pytest.approx(ratio, rel=SAMPLED)
        speed = ratio * (1 / p.I1 + 1 / (ratio * p.I0)) / (1 / p.I1 + 1 / p.I0)
        assert 1 + row["bbc_speed_dev"] == pytest.approx(speed, rel=EXACT)


def test_plot_formula_vs_simulation(deviations, tmp_path):
    path = tmp_path / "deviation.png"
    figure = design.plot_formula_vs_simulation(deviations, path)
    assert len(figure.axes) == 3
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200
    design.plot_formula_vs_simulation(deviations["tail"])          # a plain list works too


def test_formula_vs_simulation_reports_refused_body_angle():
    """A tail hinged beyond its CoM (l < r) whose quintic plan crosses M12 = 0: the body-angle
    controller refuses it, the row says why and its peaks are NaN; the bang-bang still runs."""
    p = TemplateParams.tail(m1=2.0, l=0.2, r=0.0)
    rows = design.formula_vs_simulation(p, [0.5], dtheta=-60 * DEG, calibrate=False)
    row = rows[0]
    assert row["ba_error"] and math.isnan(row["ba_peak_torque"])
    assert row["bb_peak_torque"] == pytest.approx(row["formula_torque"], rel=1e-12)
    with pytest.raises(design.DesignError, match="appendage"):
        design.formula_vs_simulation("fin", [0.0])


# ------------------------------------------------------------------------ screening vs simulate
def _screened_random_designs():
    """3 tails and 3 wheels from random_designs (bodies, hinge offsets, inertias all random),
    random maneuvers; the singular / unresolved ones (screen_designs flags them) skipped."""
    rng = np.random.default_rng(606)
    chosen = []
    for appendage, seed in (("tail", 61), ("wheel", 62)):
        d = design.random_designs(12, seed=seed, appendage=appendage)
        dth = rng.uniform(5, 20, 12) * DEG * rng.choice([-1.0, 1.0], 12)
        T = rng.uniform(0.15, 0.35, 12)
        res = design.screen_designs(**d, dtheta=dth, duration=T)
        ok = [i for i in range(12) if not res.singular[i] and res.resolved[i]][:3]
        assert len(ok) == 3
        for i in ok:
            params = TemplateParams(appendage=appendage, **{k: float(v[i]) for k, v in d.items()})
            chosen.append((params, float(dth[i]), float(T[i]),
                           {k: float(getattr(res, k)[i]) for k in ("peak_torque", "peak_speed",
                                                                   "peak_power", "sweep")}))
    return chosen


def test_screening_matches_simulate():
    """screen_designs (ideal tracking, exact peaks) vs simulate() (Drake, body-angle control,
    logged every T/2000): peak torque, peak speed, peak power and sweep within 0.5 % (the
    requirement; measured worst ~1e-5, printed with -s). The screening's end point also
    satisfies eq. (8) of holonomy.body_angle_zero_momentum (1e-10 rad)."""
    worst = 0.0
    for params, dth, T, screened in _screened_random_designs():
        s = simulate(params=params, controller="body-angle", dtheta=dth, duration=T,
                     settle_time=0.0, log_period=T / 2000).summary()
        assert not s["singular"]
        assert s["body_rotation"] == pytest.approx(dth, rel=1e-8)
        for key, sim_key in (("peak_torque", "peak_torque"), ("peak_speed", "peak_motor_speed"),
                             ("peak_power", "peak_power"), ("sweep", "tail_sweep")):
            err = abs(s[sim_key] / screened[key] - 1.0)
            worst = max(worst, err)
            assert err < 5e-3, (params, key, s[sim_key], screened[key])
        q0 = math.pi / 2
        assert holonomy.body_angle_zero_momentum(params, q0 + screened["sweep"], q0) \
            == pytest.approx(dth, abs=1e-10)
    print(f"\nscreen_designs vs simulate(): worst relative difference {worst:.2e}")


def test_body_angle_change_is_holonomy_eq8():
    """design.body_angle_change is holonomy.body_angle_zero_momentum on arrays of designs."""
    d = design.random_designs(5, seed=9, appendage="tail")
    q = np.linspace(-7.0, 9.0, 17)[:, None]
    got = design.body_angle_change(0.3, q, **{k: v for k, v in d.items() if k != "rho"})
    assert got.shape == (17, 5)
    for i in range(5):
        p = TemplateParams(appendage="tail", **{k: float(v[i]) for k, v in d.items()})
        np.testing.assert_array_equal(got[:, i], holonomy.body_angle_zero_momentum(
            p, q[:, 0], q0=0.3))


# ------------------------------------------------------------------------ sweeps
def test_sweep_designs_seeded_grid_and_errors():
    a = design.sweep_designs(5, seed=3)
    b = design.sweep_designs(5, seed=3)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert list(a["appendage"]) == ["tail"] * 5 + ["wheel"] * 5
    assert (a["l"][5:] == 0).all() and (a["I1"][:5] == 0).all()
    np.testing.assert_allclose(a["I1"][5:], a["m1"][5:] * a["rho"][5:] ** 2, rtol=1e-15)
    # an appendage's designs do not depend on whether the other one is swept
    wheels = design.sweep_designs(5, seed=3, appendages=("wheel",))
    np.testing.assert_array_equal(wheels["m1"], a["m1"][5:])
    lo, hi = design.SWEEP_RANGES["duration"]
    assert ((a["duration"] >= lo) & (a["duration"] <= hi)).all()
    g = design.sweep_designs(grid={"m1": [0.5, 1.0], "r": [0.0, 0.2, 0.4]})
    assert g["m1"].size == 2 * 2 * 3
    assert set(g["size"][:6]) == {0.5} and set(g["size"][6:]) == {0.25}  # defaults per appendage
    with pytest.raises(design.DesignError, match="exactly one"):
        design.sweep_designs(5, grid={"m1": [1.0]})
    with pytest.raises(design.DesignError, match="unknown keys"):
        design.sweep_designs(grid={"mass": [1.0]})
    with pytest.raises(design.DesignError, match="appendages"):
        design.sweep_designs(2, appendages=("fin",))


def test_screen_table_feasibility_and_selection():
    designs = design.sweep_designs(grid={"m1": [0.3, 1.0, 3.0], "size": [0.2, 0.6],
                                         "r": [0.0, 0.4]})
    rows = design.screen_table(designs, torque_limit=55.0, speed_limit=40.0, q_range=math.pi)
    assert len(rows) == 24
    for row in rows:
        if row["singular"]:
            assert not row["feasible"] and row["violates"] == "singular"
            continue
        expected = (row["screen_peak_torque"] <= 55.0 and row["screen_peak_speed"] <= 40.0
                    and (row["appendage"] == "wheel" or abs(row["screen_sweep"]) <= math.pi))
        assert row["feasible"] == expected
        if row["r"] == 0.0:      # the quintic at r = 0: eqs. (12)-(15) times its own factors
            assert row["screen_peak_torque"] == pytest.approx(
                row["formula_torque"] * design.QUINTIC_TORQUE_FACTOR, rel=1e-9)
            assert row["screen_peak_speed"] == pytest.approx(
                row["formula_speed"] * design.QUINTIC_SPEED_FACTOR, rel=1e-9)
    assert any(r["feasible"] for r in rows) and not all(r["feasible"] for r in rows)
    picked = design.select_for_verification(rows, 3)
    assert len(picked) == 3 and all(not r["singular"] for r in picked)
    assert design.select_for_verification(rows, 0) == []


def test_verify_design_task_row():
    task = design.screen_table(design.sweep_designs(1, seed=2, appendages=("wheel",)))[0]
    assert pickle.loads(pickle.dumps(design.verify_design_task)) is design.verify_design_task
    row = design.verify_design_task(task)
    for key, value in task.items():          # every input is in the row
        assert row[key] == value
    assert row["sim_error"] == "" and row["controller"] == "body-angle"
    assert row["log_period"] == pytest.approx(task["duration"] / 2000)
    assert abs(row["err_peak_torque"]) < 5e-3 and abs(row["err_peak_speed"]) < 5e-3
    assert not any("wall" in key for key in row)
    # a refused maneuver is a row with its reason, not a crash
    bad = dict(task, appendage="tail", m1=2.0, I1=0.0, l=0.2, rho=0.0, r=0.5, dtheta=-1.2)
    row = design.verify_design_task(bad)
    assert "ControllerConfigurationError" in row["sim_error"]
    assert math.isnan(row["sim_peak_torque"])


SWEEP = dict(samples=2, seed=5, verify=2, torque_limit=40.0, speed_limit=60.0, progress=False)


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for key in x:
            vx, vy = x[key], y[key]
            if isinstance(vx, float) and math.isnan(vx):
                assert isinstance(vy, float) and math.isnan(vy), key
            else:
                assert vx == vy and type(vx) is type(vy), (key, vx, vy)


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep_local")
    return design.design_sweep(**SWEEP, processes=2, out=out), out


def test_sweep_on_local_pool_writes_tables_and_plots(local_sweep):
    result, out = local_sweep
    assert len(result.screening) == 4 and len(result.verification) == 2
    names = sorted(p.name for p in out.iterdir())
    assert names == ["screening.csv", "summary.json", "sweep_feasible.png",
                     "sweep_torque_speed.png", "sweep_verification.png", "verification.csv"]
    table = read_table(out / "verification.csv")
    for written, row in zip(table, result.verification):
        for key in ("m1", "r", "duration", "sim_peak_torque", "screen_peak_torque",
                    "err_peak_speed"):
            assert written[key] == row[key]        # exact round trip
    for name in ("sweep_feasible.png", "sweep_torque_speed.png", "sweep_verification.png"):
        assert matplotlib.image.imread(out / name).ndim == 3
    summary = result.summary()
    worst = summary["worst_relative_difference"]
    print(f"\nsweep: screening {summary['timing']['screening']:.3f} s, verification "
          f"{summary['timing']['verification']:.2f} s (2 simulations, 2 processes); worst "
          f"|sim/screen - 1| torque {worst['peak_torque']:.1e}, speed {worst['peak_speed']:.1e}")
    assert worst["peak_torque"] < 5e-3 and worst["peak_speed"] < 5e-3
    assert summary["failed_simulations"] == 0
    # the same study in this process gives the same table
    serial = design.design_sweep(**SWEEP, processes=1)
    _same(serial.verification, result.verification)


def test_sweep_on_dask_cluster_gives_the_same_table(local_sweep, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    result, out = local_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1") as cluster:
        on_dask = design.design_sweep(**SWEEP, scheduler=cluster.scheduler_address,
                                      out=tmp_path)
    _same(on_dask.screening, result.screening)
    _same(on_dask.verification, result.verification)
    for name in ("screening.csv", "verification.csv"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes()
