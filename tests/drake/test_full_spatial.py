"""The 2-DOF tail and the three reaction wheels on the full robot (the example quadruped)
beside the spatial template.

* legs welded, the mount on the sagittal plane: a pitch-only maneuver keeps the robot in its
  plane of symmetry, where the full robot is exactly the template (the dropped product Ixz does
  not act on a rotation about y): the final attitudes agree within 1e-6 rad (~1e-14 measured);
* a cone loop is 3D: the full robot conserves its (zero) angular momentum about the system CoM
  to the integrator's accuracy (< 1e-8 kg m^2/s), and its net rotation differs from the
  template's by what the dropped products make, reported (not zero, under 1 deg here);
* the wheels (wheels3 at the mount, axes along the body frame), legs welded: a pitch-only
  reorientation is the template's exactly (the final attitudes agree within 1e-6 rad, ~1e-16
  measured: Ixz does not act about y); a roll + yaw one conserves the zero momentum about the
  system CoM to the integrator's accuracy (< 1e-9 kg m^2/s; ~1e-14 measured) with every leg
  free to swing too, and differs from the template by the dropped Ixz (reported, > 0, < 1 mrad);
  with the legs under PD the difference is reported side by side;
* a one-link model whose principal axes are the template's (a brick, mount on its x axis for
  the tail; anywhere for the wheels, which sit in B): the full robot IS the template in 3D, so a
  cone loop, tail2's planned roll reorientation and a wheels3 roll-pitch-yaw reorientation agree
  to 1e-9 rad (~1e-15 measured), which checks the tilted cone's and the wheels' wiring.
"""

import base64
import json
import math
import re

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from drake_tail.analysis.cone_planner import plan_cone_reorientation
from drake_tail.cli import main
from drake_tail.drake.robot_model.full_spatial import simulate_full_spatial, spatial_template
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot, shipped_robot_path
from drake_tail.model.robot_3d import ModelSpec
from drake_tail.model.spatial_params import paper_spatial_tail, paper_spatial_wheels

TAIL = paper_spatial_tail().replace(m1=1.0, l=0.5, I1=0.0)
WHEELS = paper_spatial_wheels(Iw=0.002, mw=0.3)


@pytest.fixture(scope="module")
def quadruped():
    robot = shipped_robot("quadruped")
    return robot, prepare_model(model_file(robot.model.path))


def test_welded_pitch_maneuver_is_the_template(quadruped):
    robot, source = quadruped
    run = simulate_full_spatial("maneuver", TAIL, source, robot.model, legs="weld",
                                pitch=math.radians(10), duration=0.1, q0=math.radians(60))
    full, template = run.full.summary(), run.template.summary()
    assert full["final_attitude_error"] < 1e-6
    np.testing.assert_allclose(full["net_rotation_vector"], template["net_rotation_vector"],
                               atol=1e-6)
    assert run.template_params.m0 == pytest.approx(robot.body.m0, rel=1e-12)
    assert run.template_params.Iy == pytest.approx(robot.body.I0, rel=1e-12)


def test_cone_on_the_full_robot_reports_the_template_error(quadruped):
    robot, source = quadruped
    run = simulate_full_spatial("cone", TAIL, source, robot.model, legs="weld",
                                cone_angle=math.radians(30), cycles=1, period=0.3)
    summary = run.summary()
    assert summary["momentum_drift"] < 1e-8
    error = summary["template_error"]["net_rotation_deg"]
    assert error != 0.0 and abs(error) < 1.0
    assert summary["plant"] == "full" and "template_params" in summary


def test_spatial_template_rotates_the_inertia_into_the_template_frame():
    inertia = np.array([[0.3, 0.0, 0.02], [0.0, 0.5, 0.0], [0.02, 0.0, 0.55]])
    p = spatial_template(TAIL, (10.0, np.zeros(3), inertia), 0.0, 0.3)
    assert (p.Ix, p.Iy, p.Iz, p.r, p.m0) == (0.3, 0.5, 0.55, 0.3, 10.0)
    a = 0.2
    p = spatial_template(TAIL, (10.0, np.zeros(3), inertia), a, 0.3)
    c, s = math.cos(a), math.sin(a)  # T's x axis is (c, 0, s) in B
    assert p.Ix == pytest.approx(c * c * 0.3 + 2 * c * s * 0.02 + s * s * 0.55, abs=1e-15)
    assert p.Iy == pytest.approx(0.5, abs=1e-15)


def test_cli_spatial_full_needs_a_model(capsys):
    code = main(["spatial", "cone", "--robot", str(shipped_robot_path("tail_12kg")), "--plant",
                 "full"])
    assert code == 2 and "--plant full" in capsys.readouterr().err


def test_cli_spatial_maneuver_full_json(capsys):
    code = main(["spatial", "maneuver", "--robot", str(shipped_robot_path("quadruped")),
                 "--plant", "full", "--legs", "weld", "--duration", "0.2", "--q0-deg", "60",
                 "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["plant"] == "full" and data["legs"] == "weld"
    assert abs(data["template_error"]["final_attitude_error"]) < 1e-6
    assert data["units"]["template_error"].startswith("as the same keys")
    assert data["warnings"] == []
    for name, value in (("plant", "full"), ("legs", "weld")):
        assert data["inputs"][name] == {"value": value, "unit": "", "source": "flag"}
    assert data["inputs"]["leg_kp"]["value"] is None


def test_welded_pitch_reorientation_is_the_template(quadruped):
    robot, source = quadruped
    run = simulate_full_spatial("reorient", WHEELS, source, robot.model, legs="weld",
                                target=(0.0, -0.2, 0.0), duration=0.3)
    summary = run.summary()
    assert summary["template_error"]["final_attitude_difference"] < 1e-6
    assert abs(summary["template_error"]["peak_torque"]) < 1e-6
    assert summary["final_attitude_error"] < 1e-6 and summary["feasible"]
    p = run.template_params
    assert (p.m0, p.Iy) == (pytest.approx(robot.body.m0, rel=1e-12),
                            pytest.approx(robot.body.I0, rel=1e-12))
    # the wheels sit at the mount: their offset from the CoM is r long in the x-z plane
    assert math.hypot(p.wheel_offset[0], p.wheel_offset[2]) == pytest.approx(run.robot.r)


@pytest.mark.parametrize("legs", ["weld", "free"])
def test_wheels_on_the_full_robot_conserve_momentum(quadruped, legs):
    robot, source = quadruped
    run = simulate_full_spatial("reorient", WHEELS, source, robot.model, legs=legs,
                                target=(0.3, 0.0, 0.2), duration=0.3)
    summary = run.summary()
    assert summary["momentum_drift"] < 1e-9
    difference = summary["template_error"]["final_attitude_difference"]
    assert difference > 0.0 and (legs == "free" or difference < 1e-3)  # free legs swing (2 mrad)


def test_pd_legs_report_the_wheels_difference(quadruped):
    robot, source = quadruped
    run = simulate_full_spatial("reorient", WHEELS, source, robot.model, legs="pd",
                                target=(0.0, -0.2, 0.0), duration=0.3)
    summary = run.summary()
    assert summary["legs"] == "pd"
    for key in ("final_attitude_error", "peak_torque", "momentum_drift", "net_rotation_deg"):
        assert summary["template_error"][key] == pytest.approx(
            summary[key] - summary["template"][key], abs=1e-15)
    assert summary["template_error"]["final_attitude_difference"] > 1e-6  # the legs' effect


def test_cli_spatial_reorient_full_json(capsys, tmp_path):
    html = tmp_path / "wheels.html"
    code = main(["spatial", "reorient", "--robot", str(shipped_robot_path("quadruped")),
                 "--plant", "full", "--legs", "weld", "--rpy-deg", "0,-5,0", "--duration",
                 "0.5", "--json", "--html", str(html)])
    out, err = capsys.readouterr()
    if code == 2 and "Meshcat could not start" in err:
        pytest.skip("Meshcat cannot start here")
    assert code == 0, err
    data = json.loads(out)
    assert data["plant"] == "full" and data["template_params"]["wheel_offset"]
    assert data["template_error"]["final_attitude_difference"] < 1e-6
    assert data["inputs"]["plant"] == {"value": "full", "unit": "", "source": "flag"}
    assert data["inputs"]["legs"] == {"value": "weld", "unit": "", "source": "flag"}
    assert data["inputs"]["mount"]["source"] == "robot file"
    text = html.read_text()
    scene = b"".join(base64.b64decode(c) for c in re.findall(r"base64,([A-Za-z0-9+/=]+)", text))
    assert b"wheel_y" in scene and b"trunk" in scene and b"fl_shank" in scene
    code = main(["spatial", "reorient", "--robot", str(shipped_robot_path("quadruped")),
                 "--plant", "full", "--legs", "weld", "--rpy-deg", "0,-5,0", "--duration",
                 "0.5"])
    out = capsys.readouterr().out
    assert code == 0 and "(full robot)" in out and "wheel_offset (" in out



def test_cli_spatial_reorient_tail2_full_reports_the_plan(capsys, tmp_path):
    """tail2's cone loops planned on the model's body and flown by both: on the quadruped the
    dropped products of inertia (in T) leave the full robot ~0.013 rad from the 10 deg roll
    target, so the run finishes but is not feasible (exit 1), the difference reported."""
    code = main(["spatial", "reorient", "--appendage", "tail2", "--robot",
                 str(shipped_robot_path("quadruped")), "--plant", "full", "--legs", "weld",
                 "--rpy-deg", "10,0,0", "--json"])
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert data["plan"]["feasible"] and data["plant"] == "full" and not data["clipped"]
    assert data["template"]["final_attitude_error"] < 1e-6
    difference = data["template_error"]["final_attitude_difference"]
    assert 1e-4 < difference < 0.05
    assert code == 1 and not data["feasible"]


def test_cli_spatial_template_inputs_name_the_plant(capsys):
    code = main(["spatial", "cone", "--period", "0.2", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(out)["inputs"]["plant"] == {"value": "template", "unit": "",
                                                  "source": "default"}


BRICK = """<?xml version="1.0"?>
<robot name="brick"><link name="trunk"><inertial><origin xyz="0 0 0"/><mass value="10"/>
<inertia ixx="0.2" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.6"/></inertial>
<visual><geometry><box size="0.6 0.3 0.15"/></geometry></visual></link></robot>
"""


@pytest.mark.parametrize("kind,mount", [("cone", (-0.3, 0.0, 0.0)),
                                        ("reorient-tail2", (-0.3, 0.0, 0.0)),
                                        ("reorient-wheels3", (-0.3, 0.0, 0.05))])
def test_a_principal_axis_brick_is_the_template_in_3d(tmp_path, kind, mount):
    path = tmp_path / "brick.urdf"
    path.write_text(BRICK)
    source, spec = prepare_model(path), ModelSpec(path=str(path), mount=list(mount))
    if kind == "cone":
        run = simulate_full_spatial("cone", TAIL, source, spec, legs="weld",
                                    cone_angle=math.radians(30), cycles=1, period=0.5)
    elif kind == "reorient-tail2":
        R = RotationMatrix(RollPitchYaw([0.17, 0.0, 0.0])).matrix()
        run = simulate_full_spatial("reorient", TAIL, source, spec, legs="weld",
                                    target=[0.17, 0.0, 0.0], duration=1.0,
                                    planner=lambda p: plan_cone_reorientation(p, R).loop)
        assert run.summary()["final_attitude_error"] < 1e-6
    else:
        run = simulate_full_spatial("reorient", WHEELS, source, spec, legs="weld",
                                    target=[0.2, -0.1, 0.3], duration=0.5)
        assert run.template_params.wheel_offset == pytest.approx(mount, abs=1e-15)
    summary = run.summary()
    assert summary["template_error"]["final_attitude_difference"] < 1e-9
    assert abs(summary["template_error"]["net_rotation_deg"]) < 1e-9
    assert summary["momentum_drift"] < 1e-8
