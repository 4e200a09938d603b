"""``import-robot --appendage tail2|wheels3``: the robot file's ``spatial:`` section, round trip
import -> file -> command.

Independent truths:
* the file's spatial body is the model's: ``spatial reorient|maneuver --robot FILE`` (the
  template alone, reading the file) runs on the same Ix, Iy, Iz, m0 and wheel offset as
  ``--plant full`` derives from the model at the flight pose (the import's pose here) on
  Drake's plant: within 1e-12 relative (the same numbers written and read back);
* the planar projection of wheels3 (the roll and yaw wheels lumped into the body): its total
  mass and its locked pitch inertia about the system CoM equal those of Drake's wheels3 plant of
  the file's spatial template (CalcSpatialInertia of every body, shifted to the CoM): 1e-12;
* the welded full robot's wheels3 reorientation equals the template's (final attitudes within
  1e-6 rad).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from drake_tail.cli import main
from drake_tail.drake.spatial_plant import make_spatial_plant
from drake_tail.io.robot_file import load_robot
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.robot_hardware import RobotError
from tests.cli.runner import run

ROOT = Path(__file__).resolve().parents[2]
QUADRUPED = str(ROOT / "urdf" / "quadruped.urdf")
POSE = ",".join([f"{leg}_hip_pitch=0.5" for leg in ("fl", "fr", "rl", "rr")]
                + [f"{leg}_knee=-1.0" for leg in ("fl", "fr", "rl", "rr")])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("spatial")
    out = {}
    for kind, flags in (("tail2", ["--m1", "1.0", "--l", "0.5"]),
                        ("wheels3", ["--m1", "0.3", "--rho", "0.08"])):
        path = folder / f"{kind}.yaml"
        code = main(["import-robot", QUADRUPED, "--mount=-0.24,0,0", "--pose", POSE,
                     "--flight-pose", POSE, "--appendage", kind, *flags, "--out", str(path),
                     "--sweep-samples", "0"])
        assert code == 0
        out[kind] = path
    return out


def test_the_files_carry_the_spatial_section(files):
    tail2, wheels3 = load_robot(files["tail2"]), load_robot(files["wheels3"])
    assert tail2.appendage.type == "tail" and tail2.spatial.appendage == "tail2"
    assert wheels3.appendage.type == "wheel" and wheels3.spatial.appendage == "wheels3"
    offset = np.array(wheels3.spatial.wheel_offset)
    assert np.hypot(offset[0], offset[2]) == pytest.approx(wheels3.appendage.r, rel=1e-12)
    p = wheels3.spatial_params()
    assert (p.appendage, p.Iw, p.mw) == ("wheels3", pytest.approx(0.3 * 0.08 ** 2), 0.3)
    # the body frame's roll inertia (wheels3) and the hinge axis frame's (tail2) differ by the
    # mount angle's rotation of the product Ixz; Iy is the same
    assert tail2.spatial.Ix != wheels3.spatial.Ix
    assert tail2.spatial_params().Iy == wheels3.spatial_params().Iy


@pytest.mark.parametrize("kind,argv", [
    ("tail2", ["spatial", "maneuver", "--duration", "0.2", "--q0-deg", "60"]),
    ("wheels3", ["spatial", "reorient", "--rpy-deg", "0,-5,0", "--duration", "0.5"]),
])
def test_round_trip_the_file_is_the_model(capsys, files, kind, argv):
    code, out, err = run(capsys, *argv, "--robot", str(files[kind]), "--json")
    assert code == 0, err
    template = json.loads(out)
    for name in ("Ix", "Iz"):
        assert template["inputs"][name]["source"] == "robot file"
    code, out, err = run(capsys, *argv, "--robot", str(files[kind]), "--plant", "full",
                         "--legs", "weld", "--json")
    assert code == 0, err
    full = json.loads(out)
    for name, value in full["template_params"].items():
        np.testing.assert_allclose(template["parameters"][name], value, rtol=1e-12, atol=1e-15)
    assert full["template_error"]["final_attitude_difference"] < 1e-6
    if kind == "wheels3":
        assert template["inputs"]["Iw"]["source"] == "robot file"


def test_wheels3_planar_projection_is_drakes_composite(files):
    robot = load_robot(files["wheels3"])
    planar, spatial = robot.params(), robot.spatial_params()
    assert planar.appendage == "wheel" and planar.m1 == 0.3
    plant, model, _ = make_spatial_plant(spatial)
    context = plant.CreateDefaultContext()
    M = plant.CalcSpatialInertia(context, plant.world_frame(), plant.GetBodyIndices(
        model.model_instance))
    inertia = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    assert planar.m0 + planar.m1 == pytest.approx(M.get_mass(), rel=1e-12)
    mu = planar.m0 * planar.m1 / (planar.m0 + planar.m1)
    locked = planar.I0 + planar.I1 + mu * planar.r ** 2
    assert locked == pytest.approx(inertia[1, 1], rel=1e-12)
    tail = load_robot(files["tail2"])
    assert tail.params().I0 == tail.body.I0 and tail.params().l == 0.5  # tail2 at zero yaw


def test_planar_commands_fly_the_projection_and_full_flight_refuses_wheels3(capsys, files):
    flight = ["flight", "--flight-time", "0.25", "--body-rate", "0", "--pitch-error-deg", "10"]
    for kind in files:
        code, out, err = run(capsys, *flight, "--robot", str(files[kind]), "--json")
        assert code in (0, 1), err
        assert json.loads(out)["inputs"]
    code, _, err = run(capsys, *flight, "--robot", str(files["wheels3"]), "--plant", "full")
    assert code == 2 and "spatial.appendage: wheels3" in err


def test_a_mismatched_spatial_section_is_refused(tmp_path, files):
    """(The model path is not opened by the loader: the copy may sit elsewhere.)"""
    bad = tmp_path / "bad.yaml"
    bad.write_text(files["tail2"].read_text().replace("appendage: tail2", "appendage: wheels3"))
    with pytest.raises(RobotError) as err:
        load_robot(bad)
    assert err.value.field == "spatial.appendage"
    bad.write_text(files["wheels3"].read_text().replace("wheel_offset: [", "wheel_offset: [1.0, "))
    with pytest.raises(RobotError) as err:
        load_robot(bad)
    assert err.value.field == "spatial.wheel_offset"


@pytest.mark.parametrize("kind,argv", [
    ("wheels3", ["design"]), ("wheels3", ["holonomy"]),
    ("wheels3", ["maneuver", "--duration", "0.1"]), ("tail2", ["maneuver", "--duration", "0.1"]),
    ("tail2", ["spatial", "cone", "--period", "0.05"]),
])
def test_every_command_reads_the_spatial_files(capsys, files, kind, argv):
    code, out, err = run(capsys, *argv, "--robot", str(files[kind]), "--json")
    assert code in (0, 1), err
    assert json.loads(out)["inputs"]


@pytest.mark.parametrize("value,field", [("5", "spatial.wheel_offset"),
                                         ("[a, 0, 0]", "spatial.wheel_offset[0]")])
def test_a_bad_wheel_offset_is_named(tmp_path, files, value, field):
    text = files["wheels3"].read_text()
    start = text.index("wheel_offset: [")
    end = text.index("]", start) + 1
    bad = tmp_path / "bad.yaml"
    bad.write_text(text[:start] + f"wheel_offset: {value}" + text[end:])
    with pytest.raises(DrakeTailError) as err:
        load_robot(bad)
    assert err.value.field == field
