"""``drake-tail spatial cone | maneuver | reorient``: documented JSON fields (SI, with units),
bad flags exit 2 naming the flag."""

import json
import math

import pytest

from drake_tail.cli import main


def run_json(capsys, *argv):
    assert main(["spatial", *argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert isinstance(data["units"], dict)
    for key in data["units"]:
        assert key in data
    return data


def test_cone_json(capsys):
    data = run_json(capsys, "cone", "--cone-deg", "30", "--cycles", "1", "--period", "0.8",
                    "--m0", "40", "--Ix", "0.5", "--Iy", "2.0", "--Iz", "2.2", "--m1", "0.5",
                    "--l", "0.5", "--r", "0.4")
    assert len(data["net_rotation_vector"]) == 3
    norm = math.sqrt(sum(v * v for v in data["net_rotation_vector"]))
    assert data["net_rotation_deg"] == pytest.approx(math.degrees(norm), rel=1e-12)
    assert 10 < data["net_rotation_deg"] < 30  # mostly roll, ~18 deg per loop at 30 deg
    assert data["momentum_drift"] < 1e-8
    assert data["units"]["net_rotation_vector"].startswith("rad")
    assert data["units"]["momentum_drift"] == "kg m^2/s"


def test_maneuver_json(capsys):
    data = run_json(capsys, "maneuver", "--appendage", "tail2", "--pitch-deg", "10",
                    "--duration", "0.2", "--q0-deg", "90")
    for key in ("peak_torque", "peak_hinge_rate", "final_attitude_error"):
        assert key in data and key in data["units"]
    assert data["peak_torque"] == pytest.approx(41.40, abs=0.01)  # the planar value
    assert data["final_attitude_error"] < 1e-6


@pytest.mark.parametrize("appendage", ["wheels3", "tail2"])
def test_reorient_json(capsys, appendage):
    extra = ["--Iw", "0.02", "--mw", "1.5"] if appendage == "wheels3" else []
    data = run_json(capsys, "reorient", "--appendage", appendage, "--rpy-deg", "20,0,0",
                    "--duration", "0.8", *extra)
    assert data["final_attitude_error"] < 1e-6
    assert data["feasible"] is True
    assert len(data["peak_torques"]) == (3 if appendage == "wheels3" else 2)
    assert ("final_tail_direction_error" in data) == (appendage == "tail2")
    assert data["units"]["final_attitude_error"] == "rad"


@pytest.mark.parametrize("argv, flag", [
    (["cone", "--cone-deg", "95"], "--cone-deg"),
    (["cone", "--cycles", "0"], "--cycles"),
    (["cone", "--period", "-1"], "--period"),
    (["cone", "--Ix", "-1"], "--Ix"),
    (["cone", "--Ix", "9"], "--Ix"),
    (["maneuver", "--duration", "0"], "--duration"),
    (["maneuver", "--q0-deg", "400"], "--q0-deg"),
    (["reorient", "--rpy-deg", "1,2"], "--rpy-deg"),
    (["reorient", "--appendage", "wheels3", "--m1", "2"], "--m1"),
    (["reorient", "--torque-limit", "-3"], "--torque-limit"),
    (["reorient", "--appendage", "tail3"], "--appendage"),
    (["cone", "--html", "/nonexistent-folder/x.html"], "--html"),
])
def test_bad_flags_exit_2_naming_the_flag(capsys, argv, flag):
    try:
        code = main(["spatial", *argv])
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    assert code == 2
    assert flag in capsys.readouterr().err
