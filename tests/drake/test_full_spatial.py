"""The 2-DOF tail on the full robot (the example quadruped) beside the spatial template.

* legs welded, the mount on the sagittal plane: a pitch-only maneuver keeps the robot in its
  plane of symmetry, where the full robot is exactly the template (the dropped product Ixz does
  not act on a rotation about y): the final attitudes agree within 1e-6 rad (~1e-14 measured);
* a cone loop is 3D: the full robot conserves its (zero) angular momentum about the system CoM
  to the integrator's accuracy (< 1e-8 kg m^2/s), and its net rotation differs from the
  template's by what the dropped products make, reported (not zero, under 1 deg here).
"""

import json
import math

import numpy as np
import pytest

from drake_tail.cli import main
from drake_tail.drake.robot_model.full_spatial import simulate_full_spatial, spatial_template
from drake_tail.io.model_import import model_file, prepare_model
from drake_tail.io.robot_file import shipped_robot, shipped_robot_path
from drake_tail.model.spatial_params import paper_spatial_tail

TAIL = paper_spatial_tail().replace(m1=1.0, l=0.5, I1=0.0)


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
