"""``drake-tail import-robot``: the JSON keys users rely on, the robot file it writes (read back
by the loader and flown by ``flight --robot``), the quirky model's warnings, bad input exiting 2
with the file or flag named and nothing written."""

import json
from pathlib import Path

import pytest

from drake_tail.io import model_import
from drake_tail.io.robot_file import load_robot, shipped_robot, shipped_robot_path
from tests.cli.runner import run

ROOT = Path(__file__).resolve().parents[2]
QUADRUPED = str(ROOT / "urdf" / "quadruped.urdf")
QUIRKY = str(ROOT / "tests" / "data" / "quirky" / "quirky.urdf")
KEYS = {"mass", "com", "inertia", "body", "spatial", "products", "r", "mount_angle", "I0_range",
        "warnings", "units", "inputs"}


def test_json_keys_and_numbers(capsys):
    code, out, err = run(capsys, "import-robot", QUADRUPED, "--mount=-0.24,0,0", "--json",
                         "--sweep-samples", "8")
    assert code == 0, err
    data = json.loads(out)
    assert KEYS <= set(data)
    assert set(data["body"]) == {"m0", "I0"} and set(data["spatial"]) == {"Ix", "Iy", "Iz"}
    assert set(data["I0_range"]) >= {"min", "max"}
    assert len(data["com"]) == 3 and len(data["inertia"]) == 3
    assert data["body"]["I0"] == data["spatial"]["Iy"] == data["inertia"][1][1]
    assert data["units"]["mass"] == "kg" and data["units"]["r"] == "m"
    assert data["inputs"]["mount"] == {"value": [-0.24, 0.0, 0.0], "unit": "m", "source": "flag"}
    assert data["inputs"]["base"]["source"] == "default"
    assert data["warnings"] == []


def test_quirky_model_warnings_in_json(capsys):
    code, out, err = run(capsys, "import-robot", QUIRKY, "--json", "--sweep-samples", "0")
    assert code == 0, err
    data = json.loads(out)
    assert data["base"] == "trunk"  # the massless base_footprint skipped
    assert len(data["warnings"]) == 5
    assert any("vendor_orange" in w for w in data["warnings"])
    assert data["r"] is None and data["inputs"]["mount"]["source"] == "default"


def test_out_writes_a_robot_file_every_command_reads(capsys, tmp_path):
    out = tmp_path / "robot.yaml"
    code, _, err = run(capsys, "import-robot", QUADRUPED, "--mount=-0.24,0,0", "--appendage",
                       "tail", "--m1", "1.0", "--l", "0.5", "--motor-stall-torque", "1",
                       "--motor-free-speed", "600", "--gear-ratio", "15", "--rotor-inertia",
                       "1e-5", "--flight-pose", "fl_knee=-1.0,fr_knee=-1.0", "--out", str(out),
                       "--sweep-samples", "0")
    assert code == 0, err
    robot = load_robot(out)
    assert robot.model.path == str(Path(QUADRUPED).resolve())
    assert robot.model.flight_pose == {"fl_knee": -1.0, "fr_knee": -1.0}
    assert robot.model.mount == [-0.24, 0.0, 0.0]
    assert robot.body.m0 == pytest.approx(13.2, abs=1e-12)
    assert "../" in out.read_text() or "quadruped.urdf" in out.read_text()
    code, flown, err = run(capsys, "flight", "--robot", str(out), "--flight-time", "0.25",
                           "--body-rate", "0", "--pitch-error-deg", "10", "--json")
    assert code == 0, err
    assert json.loads(flown)["success"]


def test_shipped_quadruped_robot_file():
    robot = shipped_robot("quadruped")
    assert robot.model.path == "package://drake_tail/quadruped.urdf"
    assert shipped_robot_path("quadruped").is_file()


@pytest.mark.parametrize("argv,needle", [
    (["nothing.urdf"], "nothing.urdf: the model file does not exist"),
    ([QUADRUPED, "--mount", "1,2"], "--mount"),
    ([QUADRUPED, "--mount=-0.2,0,0", "--pose", "fl_knee=2"],
     "--pose: fl_knee = 2: outside the joint's limits"),
    ([QUADRUPED, "--mount=-0.2,0,0", "--base", "nose"], "--base: no link 'nose'"),
    ([QUADRUPED, "--package-path", "nope"], "--package-path"),
    ([QUADRUPED, "--appendage", "tail", "--m1", "1"], "--l"),
])
def test_bad_input_exits_2_naming_it(capsys, tmp_path, argv, needle):
    out = tmp_path / "robot.yaml"
    code, _, err = run(capsys, "import-robot", *argv, "--out", str(out))
    assert code == 2
    assert needle in err
    assert not out.exists()


def test_unreadable_model_names_the_file(capsys, tmp_path):
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    code, _, err = run(capsys, "import-robot", str(bad))
    assert code == 2 and "broken.urdf" in err
    sdf = tmp_path / "broken.sdf"
    sdf.write_text("<sdf version='1.7'><model name='m'><link name='a'></model></sdf>")
    code, _, err = run(capsys, "import-robot", str(sdf))
    assert code == 2 and "broken.sdf" in err


@pytest.mark.parametrize("argv", [
    ["design"], ["holonomy"], ["maneuver", "--duration", "0.1"],
    ["spatial", "cone", "--period", "0.05"],
])
def test_every_command_reads_a_robot_file_with_a_model_section(capsys, argv):
    code, out, err = run(capsys, *argv, "--robot", str(shipped_robot_path("quadruped")),
                         "--json")
    assert code in (0, 1), err
    assert json.loads(out)


def test_package_path_flag_resolves_package_urls(capsys, tmp_path):
    """The quirky model copied away from its package.xml: its package:// meshes resolve with
    --package-path NAME=DIR, and without it the unknown package is named (exit 2)."""
    copy = tmp_path / "alone" / "quirky.urdf"
    copy.parent.mkdir()
    copy.write_text(Path(QUIRKY).read_text())
    code, _, err = run(capsys, "import-robot", str(copy), "--json", "--sweep-samples", "0")
    assert code == 2 and "quirky_bot" in err
    code, out, err = run(capsys, "import-robot", str(copy), "--package-path",
                         f"quirky_bot={Path(QUIRKY).parent}", "--json", "--sweep-samples", "0")
    assert code == 0, err
    reference = json.loads(run(capsys, "import-robot", QUIRKY, "--json",
                               "--sweep-samples", "0")[1])
    assert json.loads(out)["mass"] == reference["mass"]
    assert json.loads(out)["inputs"]["package_paths"]["source"] == "flag"


def test_pose_from_a_yaml_map_equals_the_flag(capsys, tmp_path):
    pose = tmp_path / "pose.yaml"
    pose.write_text("fl_knee: -1.0\nfr_knee: -1.0\n")
    results = []
    for value in (str(pose), "fl_knee=-1.0,fr_knee=-1.0"):
        code, out, err = run(capsys, "import-robot", QUADRUPED, "--mount=-0.24,0,0", "--pose",
                             value, "--json", "--sweep-samples", "0")
        assert code == 0, err
        results.append(json.loads(out))
    assert results[0]["inertia"] == results[1]["inertia"]
    assert results[0]["pose"]["fl_knee"] == -1.0


def test_a_model_file_over_the_size_cap_is_refused(capsys, monkeypatch, tmp_path):
    """A model file larger than ``MAX_MODEL_BYTES`` is refused from its size, before it is read,
    naming the file and the cap (exit 2, nothing written); the shipped quadruped is far under it."""
    assert Path(QUADRUPED).stat().st_size < model_import.MAX_MODEL_BYTES / 100
    monkeypatch.setattr(model_import, "MAX_MODEL_BYTES", 1000)
    out_file = tmp_path / "robot.yaml"
    code, out, err = run(capsys, "import-robot", QUADRUPED, "--out", str(out_file))
    assert code == 2
    assert "quadruped.urdf: the model file has" in err and "accepted at most 1000 bytes" in err
    assert not out_file.exists()
