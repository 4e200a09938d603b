"""Tests of drake_tail.analysis.comparison: the r = 0 formulas against closed-loop Drake simulations
over r. Seeded; tolerances stated where used. ``pytest -s`` prints the measured numbers.
"""

import math

import pytest

from drake_tail.analysis.comparison import formula_vs_simulation
from drake_tail.model.formulas import QUINTIC_TORQUE_FACTOR, DesignError, wheel_speed
from drake_tail.model.params import TemplateParams, paper_wheel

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
    return {appendage: formula_vs_simulation(appendage, R_VALUES)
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
            wheel_speed(row["formula_torque"], 0.2, 2.0, 0.125), rel=1e-14)
    # nothing to calibrate at r = 0
    assert row["bbc_simulations"] == 0 and row["bbc_torque_dev"] == 0.0
    # body-angle quintic at r = 0: its own closed forms (factors 10/(4 sqrt 3) and 15/16)
    assert row["ba_peak_torque"] == pytest.approx(row["quintic_torque"], rel=SAMPLED)
    assert row["ba_peak_speed"] == pytest.approx(row["quintic_speed"], rel=SAMPLED)
    assert row["ba_rotation"] == pytest.approx(dtheta, rel=1e-8)
    assert row["ba_torque_dev"] == pytest.approx(QUINTIC_TORQUE_FACTOR - 1, abs=SAMPLED)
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


def test_formula_vs_simulation_reports_refused_body_angle():
    """A tail hinged beyond its CoM (l < r) whose quintic plan crosses M12 = 0: the body-angle
    controller refuses it, the row says why and its peaks are NaN; the bang-bang still runs."""
    p = TemplateParams.tail(m1=2.0, l=0.2, r=0.0)
    rows = formula_vs_simulation(p, [0.5], dtheta=-60 * DEG, calibrate=False)
    row = rows[0]
    assert row["ba_error"] and math.isnan(row["ba_peak_torque"])
    assert row["bb_peak_torque"] == pytest.approx(row["formula_torque"], rel=1e-12)
    with pytest.raises(DesignError, match="appendage"):
        formula_vs_simulation("fin", [0.0])
