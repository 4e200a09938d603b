"""Tests of drake_tail.analysis.sweeps: seeded and grid designs, the screening table, the selection
for verification and the picklable verification task."""

import math
import pickle

import numpy as np
import pytest

from drake_tail.analysis.sweeps import (
    SWEEP_RANGES,
    screen_table,
    select_for_verification,
    sweep_designs,
    verify_design_task,
)
from drake_tail.model.formulas import QUINTIC_SPEED_FACTOR, QUINTIC_TORQUE_FACTOR, DesignError


# ------------------------------------------------------------------------ sweeps
def test_sweep_designs_seeded_grid_and_errors():
    a = sweep_designs(5, seed=3)
    b = sweep_designs(5, seed=3)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert list(a["appendage"]) == ["tail"] * 5 + ["wheel"] * 5
    assert (a["l"][5:] == 0).all() and (a["I1"][:5] == 0).all()
    np.testing.assert_allclose(a["I1"][5:], a["m1"][5:] * a["rho"][5:] ** 2, rtol=1e-15)
    # an appendage's designs do not depend on whether the other one is swept
    wheels = sweep_designs(5, seed=3, appendages=("wheel",))
    np.testing.assert_array_equal(wheels["m1"], a["m1"][5:])
    lo, hi = SWEEP_RANGES["duration"]
    assert ((a["duration"] >= lo) & (a["duration"] <= hi)).all()
    g = sweep_designs(grid={"m1": [0.5, 1.0], "r": [0.0, 0.2, 0.4]})
    assert g["m1"].size == 2 * 2 * 3
    assert set(g["size"][:6]) == {0.5} and set(g["size"][6:]) == {0.25}  # defaults per appendage
    with pytest.raises(DesignError, match="exactly one"):
        sweep_designs(5, grid={"m1": [1.0]})
    with pytest.raises(DesignError, match="unknown keys"):
        sweep_designs(grid={"mass": [1.0]})
    with pytest.raises(DesignError, match="appendages"):
        sweep_designs(2, appendages=("fin",))


def test_screen_table_feasibility_and_selection():
    designs = sweep_designs(grid={"m1": [0.3, 1.0, 3.0], "size": [0.2, 0.6],
                                         "r": [0.0, 0.4]})
    rows = screen_table(designs, torque_limit=55.0, speed_limit=40.0, q_range=math.pi)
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
                row["formula_torque"] * QUINTIC_TORQUE_FACTOR, rel=1e-9)
            assert row["screen_peak_speed"] == pytest.approx(
                row["formula_speed"] * QUINTIC_SPEED_FACTOR, rel=1e-9)
    assert any(r["feasible"] for r in rows) and not all(r["feasible"] for r in rows)
    picked = select_for_verification(rows, 3)
    assert len(picked) == 3 and all(not r["singular"] for r in picked)
    assert select_for_verification(rows, 0) == []


def test_verify_design_task_row():
    task = screen_table(sweep_designs(1, seed=2, appendages=("wheel",)))[0]
    assert pickle.loads(pickle.dumps(verify_design_task)) is verify_design_task
    row = verify_design_task(task)
    for key, value in task.items():          # every input is in the row
        assert row[key] == value
    assert row["sim_error"] == "" and row["controller"] == "body-angle"
    assert row["log_period"] == pytest.approx(task["duration"] / 2000)
    assert abs(row["err_peak_torque"]) < 5e-3 and abs(row["err_peak_speed"]) < 5e-3
    assert not any("wall" in key for key in row)
    # a refused maneuver is a row with its reason, not a crash
    bad = dict(task, appendage="tail", m1=2.0, I1=0.0, l=0.2, rho=0.0, r=0.5, dtheta=-1.2)
    row = verify_design_task(bad)
    assert "ControllerConfigurationError" in row["sim_error"]
    assert math.isnan(row["sim_peak_torque"])
