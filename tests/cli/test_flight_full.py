"""``drake-tail flight --plant full``: the full robot beside the template in the JSON, the
contract's exit codes, and a robot file without a model refused naming the flag."""

import base64
import json
import re
from pathlib import Path

import pytest

from drake_tail.io.robot_file import shipped_robot_path
from tests.cli.runner import run

QUADRUPED = str(shipped_robot_path("quadruped"))
FLIGHT = ["--flight-time", "0.15", "--body-rate", "0", "--pitch-error-deg", "5", "--q0-deg",
          "-30"]


def test_full_plant_json_side_by_side(capsys, tmp_path):
    csv = tmp_path / "full.csv"
    code, out, err = run(capsys, "flight", "--robot", QUADRUPED, *FLIGHT, "--plant", "full",
                         "--legs", "weld", "--csv", str(csv), "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["plant"] == "full" and data["legs"] == "weld"
    for key in ("touchdown_pitch", "peak_torque", "momentum_drift"):
        assert key in data["template"] and key in data["template_error"]
        assert data["units"][key]
    assert abs(data["template_error"]["touchdown_pitch"]) < 1e-6
    assert data["full_robot"]["mount_angle"] < 0  # the CoM sits below the hinge line
    assert data["outputs"]["csv"] == str(csv) and csv.is_file()
    assert data["warnings"] == []


def test_full_plant_needs_a_model_section(capsys):
    code, _, err = run(capsys, "flight", "--robot", str(shipped_robot_path("tail_12kg")),
                       "--flight-time", "0.3", "--plant", "full")
    assert code == 2 and "--plant full" in err and "model: section" in err
    code, _, err = run(capsys, "flight", "--leg-kp", "100")
    assert code == 2 and "--leg-kp" in err
    code, _, err = run(capsys, "flight", "--robot", QUADRUPED, "--flight-time", "0.3",
                       "--plant", "full", "--leg-kp",
                       "-1")
    assert code == 2 and "--leg-kp" in err


def test_full_plant_html_records_the_full_robot(capsys, tmp_path):
    html = tmp_path / "full.html"
    code, out, err = run(capsys, "flight", "--robot", QUADRUPED, *FLIGHT, "--plant", "full",
                         "--legs", "weld", "--html", str(html), "--json")
    if code == 2 and "Meshcat could not start" in err:
        pytest.skip("Meshcat cannot start here")
    assert code == 0, err
    text = html.read_text()
    assert "<html" in text.lower() and "meshcat" in text.lower()
    # the scene's messages are base64 in the page: the user's legs and the appendage are there
    scene = b"".join(base64.b64decode(c) for c in re.findall(r"base64,([A-Za-z0-9+/=]+)", text))
    assert b"fl_shank" in scene and b"trunk" in scene and b"tail" in scene
    data = json.loads(out)
    assert data["inputs"]["plant"] == {"value": "full", "unit": "", "source": "flag"}
    assert data["inputs"]["mount"]["source"] == "robot file"


def test_bad_model_entries_exit_2_naming_them(capsys, tmp_path):
    robot = tmp_path / "robot.yaml"
    base = ("body: {m0: 13.2, I0: 0.46}\n"
            "appendage: {type: tail, m1: 1.0, r: 0.24, l: 0.5, I1: 0.0}\n"
            "model:\n  mount: [-0.24, 0.0, 0.0]\n")
    robot.write_text(base + "  path: package://drake_tail/quadruped.urdf\n"
                            "  flight_pose: {fl_knee: 1.0}\n")
    code, _, err = run(capsys, "flight", "--robot", str(robot), "--flight-time", "0.3",
                       "--plant", "full")
    assert code == 2 and "model.flight_pose: fl_knee = 1: outside the joint's limits" in err
    robot.write_text(base + "  path: missing.urdf\n")
    code, _, err = run(capsys, "flight", "--robot", str(robot), "--flight-time", "0.3",
                       "--plant", "full")
    assert code == 2 and str(tmp_path / "missing.urdf") in err
    robot.write_text(base + "  path: package://drake_tail/quadruped.urdf\n  forward: up\n")
    code, _, err = run(capsys, "flight", "--robot", str(robot), "--flight-time", "0.3")
    assert code == 2 and "model.forward" in err


def test_quirky_model_flies_with_its_mesh_in_the_replay(capsys, tmp_path):
    """The quirky model: a massless dummy root above the base, no actuators (PD actuators are
    added and reported), a package:// OBJ mesh that the replay embeds."""
    quirky = Path(__file__).resolve().parents[1] / "data" / "quirky" / "quirky.urdf"
    robot, html = tmp_path / "quirky.yaml", tmp_path / "quirky.html"
    code, _, err = run(capsys, "import-robot", str(quirky), "--mount=-0.16,0,0", "--appendage",
                       "tail", "--m1", "0.3", "--l", "0.3", "--out", str(robot),
                       "--sweep-samples", "0")
    assert code == 0, err
    code, out, err = run(capsys, "flight", "--robot", str(robot), "--plant", "full",
                         "--flight-time", "0.1", "--body-rate", "0", "--pitch-error-deg", "5",
                         "--html", str(html), "--json")
    if code == 2 and "Meshcat could not start" in err:
        pytest.skip("Meshcat cannot start here")
    assert code == 0, err
    data = json.loads(out)
    assert any("no actuator on front_hip, rear_hip" in w for w in data["warnings"])
    assert any("vendor_orange" in w for w in data["warnings"])
    assert abs(data["template_error"]["touchdown_pitch"]) < 1e-2
    text = html.read_text()
    scene = b"".join(base64.b64decode(c) for c in re.findall(r"base64,([A-Za-z0-9+/=]+)", text))
    assert b"v -0.15 -0.1 -0.05" in scene  # the OBJ shell's first vertex, embedded


def test_full_plant_with_the_estimator(capsys):
    code, out, err = run(capsys, "flight", "--robot", QUADRUPED, *FLIGHT, "--plant", "full",
                         "--legs", "weld", "--control-rate", "500", "--estimator", "kalman",
                         "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["inputs"]["estimator"] == {"value": "kalman", "unit": "", "source": "flag"}
    assert abs(data["template_error"]["touchdown_pitch"]) < 1e-6
