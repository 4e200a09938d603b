"""``drake-tail spatial cone | maneuver | reorient``: documented JSON fields (SI, with units),
bad flags exit 2 naming the flag."""

import json
import math
from importlib.resources import files

import numpy as np
import pytest

from drake_tail.cli import main


def run_json(capsys, *argv, code=0):
    assert main(["spatial", *argv, "--json"]) == code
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


ROBOTS = files("drake_tail.data").joinpath("robots")
GEARED = str(ROBOTS.joinpath("geared_tail.yaml"))
ACTUATOR_KEYS = ("peak_commanded_torques", "peak_torques", "saturated",
                 "motor_envelope_exceeded", "clipped", "peak_shape_rates", "peak_rotor_speeds",
                 "gear_ratio", "reflected_inertia", "torque_limit", "motor")


@pytest.mark.parametrize("argv, joints", [
    (["cone", "--period", "1"], 2),
    (["maneuver"], 2),
    (["reorient", "--appendage", "wheels3"], 3),
    (["reorient", "--appendage", "tail2", "--rpy-deg", "10,0,0"], 2),
])
def test_robot_file_on_every_subcommand(capsys, argv, joints):
    """geared_tail.yaml: the 12 kg body (Iy = I0 = 0.35, Ix and Iz in the default proportions),
    the tail on tail2, its 15:1 motor at every joint (reflected inertia 15^2 x 1e-5)."""
    data = run_json(capsys, *argv, "--robot", GEARED)
    for key in ACTUATOR_KEYS:
        assert key in data, key
        assert isinstance(data[key], bool) or key in data["units"], key  # flags have no unit
    assert data["robot"] == GEARED
    assert data["gear_ratio"] == 15.0
    assert data["reflected_inertia"] == pytest.approx(15 ** 2 * 1e-5, rel=1e-12)
    assert data["motor"]["stall_torque"] == 1.0 and data["motor"]["free_speed"] == 600.0
    assert data["parameters"]["m0"] == 12.0 and data["parameters"]["Iy"] == 0.35
    assert data["parameters"]["Ix"] == pytest.approx(0.0875, rel=1e-12)
    if data["parameters"]["appendage"] == "tail2":
        assert (data["parameters"]["m1"], data["parameters"]["r"]) == (0.13, 0.3)
    else:  # a tail file on wheels3: its body and motor only
        assert data["parameters"]["Iw"] == 0.01
    assert len(data["peak_commanded_torques"]) == len(data["peak_torques"]) == joints
    np.testing.assert_allclose(data["peak_rotor_speeds"],
                               15.0 * np.array(data["peak_shape_rates"]), rtol=1e-12)
    assert data["clipped"] is False and data["peak_torques"] == data["peak_commanded_torques"]
    if "feasible" in data:
        assert data["feasible"] is True


def test_flags_override_the_robot_file(capsys):
    data = run_json(capsys, "maneuver", "--robot", GEARED, "--gear-ratio", "10", "--m0", "20",
                    "--Ix", "0.1")
    assert data["gear_ratio"] == 10.0
    assert data["reflected_inertia"] == pytest.approx(1e-3, rel=1e-12)
    assert (data["parameters"]["m0"], data["parameters"]["Ix"]) == (20.0, 0.1)
    # motor flags alone (no file) make a motor on the default design
    data = run_json(capsys, "maneuver", "--gear-ratio", "20", "--motor-stall-torque", "5",
                    "--motor-free-speed", "2000")
    assert data["robot"] is None and data["parameters"]["m0"] == 40.0
    assert data["gear_ratio"] == 20.0 and data["motor"]["stall_torque"] == 5.0


def test_clipped_maneuver_says_so(capsys):
    """A 20 deg pitch with geared_tail.yaml asks 27 N m of a 15 N m motor line: the summary and
    the table say it was clipped and the maneuver is not feasible."""
    data = run_json(capsys, "maneuver", "--robot", GEARED, "--pitch-deg", "20", code=1)
    assert data["motor_envelope_exceeded"] is True and data["clipped"] is True
    assert data["feasible"] is False and data["saturated"] is False
    assert data["peak_commanded_torques"][1] > data["peak_torques"][1]
    assert main(["spatial", "maneuver", "--robot", GEARED, "--pitch-deg", "20",
                 "--torque-limit", "12"]) == 1
    out = capsys.readouterr().out
    assert "MOTOR ENVELOPE EXCEEDED" in out and "TORQUE LIMIT HIT" in out


def test_robot_hinge_range_is_checked_on_the_tail_pitch_joint(capsys):
    """geared_tail.yaml's -100 .. 100 deg: a 10 deg pitch keeps the tail inside, a 30 deg pitch
    in 0.2 s winds it past the stop; the JSON and the table say so, and wheels3 has no range."""
    inside = run_json(capsys, "maneuver", "--robot", GEARED, "--pitch-deg", "10")
    assert inside["hinge_range_exceeded"] is False
    assert inside["q_max"] == pytest.approx(math.radians(100), rel=1e-12)
    assert math.radians(-100) <= inside["hinge_angle_min"] <= inside["hinge_angle_max"]
    past = run_json(capsys, "maneuver", "--robot", GEARED, "--pitch-deg", "30", code=1)
    assert past["hinge_range_exceeded"] is True and past["feasible"] is False
    assert past["hinge_angle_min"] < math.radians(-100)
    assert main(["spatial", "maneuver", "--robot", GEARED, "--pitch-deg", "30"]) == 1
    assert "HINGE RANGE EXCEEDED" in capsys.readouterr().out
    wheels = run_json(capsys, "reorient", "--appendage", "wheels3", "--robot", GEARED)
    assert "hinge_range_exceeded" not in wheels
    free = run_json(capsys, "maneuver", "--pitch-deg", "30")  # no robot file: no range
    assert free["hinge_range_exceeded"] is False and free["q_min"] is None


@pytest.mark.parametrize("argv, flag", [
    (["cone", "--robot", GEARED, "--gear-ratio", "0"], "--gear-ratio"),
    (["maneuver", "--robot", GEARED, "--rotor-inertia", "-1"], "--rotor-inertia"),
    (["reorient", "--robot", GEARED, "--motor-stall-torque", "0"], "--motor-stall-torque"),
    (["cone", "--robot", GEARED, "--motor-free-speed", "nan"], "--motor-free-speed"),
    (["maneuver", "--gear-ratio", "5", "--motor-stall-torque", "1"], "--motor-free-speed"),
    (["maneuver", "--robot", "/nonexistent/robot.yaml"], "--robot"),
    (["maneuver", "--torque-limit", "0"], "--torque-limit"),
    (["cone", "--robot", GEARED, "--Iz", "9"], "--Iz"),
])
def test_bad_actuator_flags_exit_2_and_write_nothing(capsys, tmp_path, argv, flag):
    html = tmp_path / "replay.html"
    assert main(["spatial", *argv, "--html", str(html)]) == 2
    err = capsys.readouterr().err
    assert flag in err
    # the accepted range (or what is missing / unreadable) is said
    assert any(word in err for word in ("accepted", "finite", "cannot read", "needs"))
    assert not html.exists() and list(tmp_path.iterdir()) == []


def test_spatial_plot_states_the_rpy_sign(tmp_path):
    """``plot_spatial``: a nose-up pitch of 10 deg (the planar theta, what ``--pitch-deg`` asks
    for) ends at a Drake roll-pitch-yaw pitch of -10 deg (docs/spatial.md's convention: R_WB
    about the body's +y = left), roll and yaw stay 0; every panel has units and a legend."""
    from drake_tail.drake.spatial_sim import simulate_spatial_maneuver
    from drake_tail.viz.spatial import attitude_rpy, plot_spatial
    result = simulate_spatial_maneuver(pitch=math.radians(10.0), duration=0.2)
    rpy = np.degrees(attitude_rpy(result))
    assert rpy[-1, 1] == pytest.approx(-10.0, abs=1e-4)  # final attitude error ~1e-9 rad
    assert np.max(np.abs(rpy[:, [0, 2]])) < 1e-6
    path = tmp_path / "spatial.png"
    figure = plot_spatial(result, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for ax in figure.axes:
        assert "[" in ax.get_ylabel() and "[s]" in ax.get_xlabel()
        assert ax.get_legend() is not None


@pytest.mark.parametrize("sub", ["cone", "maneuver", "reorient"])
def test_spatial_commands_list_only_flags_they_accept(sub, capsys):
    """The spatial plant has no hinge stops: ``--enforce-hinge-range`` is not offered (argparse
    refuses it, exit 2) rather than listed and then refused; ``--plot`` is offered."""
    with pytest.raises(SystemExit) as info:
        main(["spatial", sub, "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert "--enforce-hinge-range" not in text and "--plot FILE.png" in text
    with pytest.raises(SystemExit) as info:
        main(["spatial", sub, "--enforce-hinge-range"])
    assert info.value.code == 2


def test_spatial_cone_plot_flag(tmp_path, capsys):
    bad = tmp_path / "figure.txt"
    assert main(["spatial", "cone", "--cycles", "1", "--period", "0.8", "--plot", str(bad)]) == 2
    assert "--plot" in capsys.readouterr().err and not bad.exists()
    png = tmp_path / "cone.png"
    assert main(["spatial", "cone", "--cycles", "1", "--period", "0.8", "--plot", str(png)]) == 0
    assert png.is_file() and f"wrote {png}" in capsys.readouterr().out
