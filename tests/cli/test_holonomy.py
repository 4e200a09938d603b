"""Tests of ``drake-tail holonomy`` (drake_tail.cli.holonomy)."""

import json
import math
import subprocess
import sys

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot, shipped_robot_path
from drake_tail.model.closed_forms import body_angle_zero_momentum
from drake_tail.model.params import TemplateParams, paper_tail, paper_wheel


def run_json(capsys, *argv, code=0):
    assert main(["holonomy", *argv, "--json"]) == code
    return json.loads(capsys.readouterr().out)


def test_json_zero_momentum_sweep(capsys):
    data = run_json(capsys, "--q-from-deg", "90", "--q-to-deg", "-90")
    for key in ("condition", "condition_value", "holonomic", "time_invariant", "reason",
                "parameters", "body_rotation", "closed_form"):
        assert key in data
    assert "sin(q)" in data["condition"] and "mu" in data["condition"]
    assert data["holonomic"] is True and data["time_invariant"] is True
    assert data["closed_form"] == "eq. (8)"
    expected = body_angle_zero_momentum(paper_tail(), -math.pi / 2, q0=math.pi / 2)
    assert data["body_rotation"] == pytest.approx(expected, rel=1e-14)  # JSON float round trip
    assert data["body_rotation_deg"] == pytest.approx(math.degrees(expected), rel=1e-14)
    assert data["q_from"] == pytest.approx(math.pi / 2) and data["q_to_deg"] == -90.0
    params = data["parameters"]
    assert params["m0"] == 40.0 and params["r"] == 0.4 and params["h0"] == 0.0
    assert params["mu"] == pytest.approx(paper_tail().mu)


def test_json_multi_turn_sweep_custom_design(capsys):
    data = run_json(capsys, "--m1", "2", "--l", "0.7", "--I1", "0.01", "--r", "0.3",
                    "--q-from-deg", "-30", "--q-to-deg", "690")
    p = TemplateParams.tail(m1=2, l=0.7, I1=0.01, r=0.3)
    assert data["body_rotation"] == pytest.approx(
        body_angle_zero_momentum(p, math.radians(690), q0=math.radians(-30)), rel=1e-14)


def test_json_nonholonomic(capsys):
    data = run_json(capsys, "--h0", "1.2", "--q-from-deg", "0", "--q-to-deg", "45")
    assert data["holonomic"] is False
    assert data["time_invariant"] is None  # JSON null
    assert data["body_rotation"] is None
    assert "path" in data["body_rotation_note"]
    assert "sin(q)" in data["condition_value"]
    assert "nonholonomic" in data["reason"]


def test_json_rheonomic_wheel(capsys):
    data = run_json(capsys, "--appendage", "wheel", "--h0", "-0.5", "--q-from-deg", "0",
                    "--q-to-deg", "360")
    assert data["holonomic"] is True and data["time_invariant"] is False
    assert data["closed_form"] == "eq. (10)"
    assert data["body_rotation"] is None and "elapsed time" in data["body_rotation_note"]
    w = paper_wheel()
    m11 = w.I0 + w.I1 + w.mu * w.r ** 2
    assert data["body_rotation_shape_part"] == pytest.approx(-w.I1 * 2 * math.pi / m11)
    assert data["body_drift_rate"] == pytest.approx(-0.5 / m11)
    assert data["parameters"]["appendage"] == "wheel" and data["parameters"]["l"] == 0.0


def test_json_without_sweep_and_tail_at_com(capsys):
    data = run_json(capsys, "--r", "0", "--h0", "2")
    assert data["closed_form"] == "eq. (9)" and data["time_invariant"] is False
    assert "body_rotation" not in data
    data = run_json(capsys, "--appendage", "wheel", "--r", "0", "--h0", "2")
    assert data["closed_form"] == "eq. (11)"


def test_human_output(capsys):
    assert main(["holonomy", "--q-from-deg", "90", "--q-to-deg", "-90"]) == 0
    out = capsys.readouterr().out
    assert "holonomic, scleronomic" in out and "eq. (8)" in out
    assert "body rotation" in out and "14.35" in out  # 0.2505 rad for the paper tail
    assert main(["holonomy", "--h0", "1"]) == 0
    out = capsys.readouterr().out
    assert "nonholonomic" in out and "sin(q)" in out
    assert main(["holonomy", "--h0", "1", "--q-from-deg", "0", "--q-to-deg", "10"]) == 0
    assert "not determined by the end points" in capsys.readouterr().out


def test_robot_file_gives_the_design_and_its_hinge_stops(capsys, tmp_path):
    """--robot: the file's design (eq. 8 on it) and stops (+-100 deg for the shipped geared
    tail): a sweep inside them is reported in range, two turns past them as exceeded; a design
    flag overrides the file."""
    geared = str(shipped_robot_path("geared_tail"))
    params = shipped_robot("geared_tail").params()
    data = run_json(capsys, "--robot", geared, "--q-from-deg", "90", "--q-to-deg", "0")
    assert data["parameters"]["r"] == params.r and data["parameters"]["m1"] == params.m1
    assert data["body_rotation"] == pytest.approx(
        body_angle_zero_momentum(params, 0.0, q0=math.pi / 2), rel=1e-14)
    assert data["q_min"] == pytest.approx(-math.radians(100)) and not data["hinge_range_exceeded"]
    data = run_json(capsys, "--robot", geared, "--q-from-deg", "90", "--q-to-deg", "720", code=1)
    assert data["hinge_range_exceeded"] is True
    assert main(["holonomy", "--robot", geared, "--q-from-deg", "90", "--q-to-deg", "720"]) == 1
    assert "HINGE RANGE EXCEEDED" in capsys.readouterr().out
    data = run_json(capsys, "--robot", geared, "--r", "0.2", "--q-from-deg", "0",
                    "--q-to-deg", "10")
    assert data["parameters"]["r"] == 0.2
    assert "hinge_range_exceeded" not in run_json(capsys, "--q-from-deg", "0", "--q-to-deg",
                                                  "720")  # no robot: no stops
    bad = tmp_path / "bad.yaml"
    bad.write_text("appendage: {type: tail, m1: -1, l: 0.5, r: 0.4}\n")
    assert main(["holonomy", "--robot", str(bad)]) == 2
    assert "appendage.m1" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--h0", "nan"], "--h0"),
    (["--h0", "inf"], "--h0"),
    (["--q-from-deg", "10"], "--q-to-deg"),
    (["--q-to-deg", "10"], "--q-from-deg"),
    (["--q-from-deg", "inf", "--q-to-deg", "1"], "--q-from-deg"),
    (["--m0", "-1"], "--m0"),
    (["--appendage", "wheel", "--l", "0.3"], "--l"),
    (["--rho", "0.2"], "--rho"),
])
def test_bad_flags_exit_2(capsys, argv, message):
    assert main(["holonomy", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("drake-tail holonomy: error:") and message in err


def test_unparsable_flag_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["holonomy", "--h0", "abc"])
    assert exc.value.code == 2
    assert "--h0" in capsys.readouterr().err


def test_subprocess_entry_point():
    proc = subprocess.run([sys.executable, "-m", "drake_tail.cli", "holonomy", "--h0", "0.5",
                           "--r", "0", "--json"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["holonomic"] is True and data["time_invariant"] is False
    proc = subprocess.run([sys.executable, "-m", "drake_tail.cli", "holonomy", "--h0", "nan"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2 and "--h0" in proc.stderr
