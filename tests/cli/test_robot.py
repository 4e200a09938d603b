"""One robot file through every command: ``--robot`` with flag overrides, ``--csv``, the hinge
range in the exit code, bad keys and values exiting 2 with the key or flag named.

Independent truths: the robot file's own numbers (gear ratio, rotor inertia, body), N^2 J_m, the
parabola's flight time, the CSV read back against the JSON peaks."""

import json
import math

import numpy as np
import pytest

from drake_tail.io.robot_file import shipped_robot_path
from drake_tail.io.timeseries import read_timeseries
from tests.cli.runner import run

GEARED = str(shipped_robot_path("geared_tail"))

HEAVY_TAIL = """
body: {m0: 12.0, I0: 0.35}
appendage: {type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}
hinge: {q_min_deg: -100.0, q_max_deg: 100.0}
motor: {stall_torque: 1.0, free_speed: 600.0, rotor_inertia: 1.0e-5, gear_ratio: 15.0,
        torque_constant: 0.1, resistance: 0.5}
"""


def run_json(capsys, *argv, expect=0):
    code, out, err = run(capsys, *argv, "--json")
    assert code == expect, err
    return json.loads(out)


@pytest.fixture
def heavy_tail(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text(HEAVY_TAIL)
    return str(path)


def test_maneuver_robot_file_and_overrides(capsys, tmp_path):
    csv = tmp_path / "run.csv"
    data = run_json(capsys, "maneuver", "--robot", GEARED, "--m1", "0.2", "--gear-ratio", "20",
                    "--csv", str(csv), "--csv-dt", "0")  # the logged samples
    assert data["parameters"]["m0"] == 12.0 and data["parameters"]["m1"] == 0.2
    assert data["gear_ratio"] == 20.0 and data["motor"]["rotor_inertia"] == 1e-5
    assert data["reflected_inertia"] == pytest.approx(20.0 ** 2 * 1e-5, rel=1e-14)
    assert data["units"]["peak_rotor_speed"] == "rad/s" and "tail_sweep" not in data
    assert "peak_motor_speed" not in data  # one key per meaning: peak_rotor_speed
    columns = read_timeseries(csv)
    assert data["peak_rotor_speed"] == pytest.approx(np.max(np.abs(columns["rotor_speed"])))
    assert np.allclose(columns["rotor_speed"], 20.0 * columns["qdot"], rtol=1e-12)
    assert data["energy"] > 0 and "current" in columns
    assert data["outputs"]["csv"] == str(csv)


def test_maneuver_past_the_stop_exits_1(capsys):
    argv = ("maneuver", "--robot", GEARED, "--controller", "tail-angle", "--q0-deg", "90",
            "--hinge-sweep-deg", "-250", "--duration", "0.3")
    code, out, err = run(capsys, *argv)
    assert code == 1 and "HINGE RANGE EXCEEDED" in out
    data = run_json(capsys, *argv, "--enforce-hinge-range", expect=1)
    assert data["hinge_range_enforced"] and data["hinge_stop_hit"]
    assert data["hinge_angle_min"] >= math.radians(-100.0) - 1e-3


@pytest.mark.parametrize("argv, named", [
    (("maneuver", "--gear-ratio", "-2", "--motor-stall-torque", "1", "--motor-free-speed", "9"),
     "--gear-ratio"),
    (("maneuver", "--robot", GEARED, "--rotor-inertia", "-1"), "--rotor-inertia"),
    (("maneuver", "--robot", GEARED, "--m0", "-3"), "--m0"),
    (("maneuver", "--gear-ratio", "3"), "--motor-"),
    (("flight", "--robot", "BAD"), "motor.gear"),
    (("design", "--robot", "BAD", "--select-gear"), "motor.gear"),
    (("optimize", "--robot", "BAD"), "motor.gear"),
    (("sweep", "--robot", "BAD"), "motor.gear"),
    (("maneuver", "--robot", "MISSING"), "cannot read the robot file"),
    (("design", "--select-gear"), "needs a motor"),
])
def test_bad_robot_input_exits_2_naming_it(capsys, tmp_path, argv, named):
    bad = tmp_path / "bad.yaml"
    bad.write_text("appendage: {type: tail, m1: 0.1, l: 0.5}\nmotor: {stall_torque: 1, gear: 2}")
    csv = tmp_path / "never.csv"
    argv = [str(bad) if a == "BAD" else str(tmp_path / "missing.yaml") if a == "MISSING" else a
            for a in argv]
    code, out, err = run(capsys, *argv, *(["--csv", str(csv)] if argv[0] == "maneuver" else []))
    assert code == 2, (out, err)
    assert named in err
    assert not csv.exists()


def test_flight_with_the_robot(capsys, heavy_tail, tmp_path):
    """The 12 kg robot's 15 deg lift-off pitch error corrected in a 0.25 s flight."""
    csv = tmp_path / "flight.csv"
    data = run_json(capsys, "flight", "--robot", heavy_tail, "--flight-time", "0.25",
                    "--body-rate", "0", "--pitch-error-deg", "15", "--q0-deg", "-30",
                    "--csv", str(csv))
    assert data["flight_time"] == pytest.approx(0.25, abs=1e-12)
    assert data["success"] and data["failure_causes"] == []
    assert data["gear_ratio"] == 15.0 and not data["motor_envelope_exceeded"]
    assert abs(data["touchdown_pitch_error"]) < 1e-6
    assert read_timeseries(csv)["time"][-1] == pytest.approx(0.25, abs=1e-9)
    # 80 % of the flight for the correction (the quintic then needs 1/0.8^2 = 1.56 times the
    # torque, 9 N m of the motor's 15), the attitude held afterwards
    data = run_json(capsys, "flight", "--robot", heavy_tail, "--flight-time", "0.25",
                    "--body-rate", "0", "--pitch-error-deg", "15", "--q0-deg", "-30",
                    "--maneuver-time", "0.2")
    assert data["maneuver_time"] == 0.2 and data["success"], data["failure_causes"]
    # half of it needs 4 times the torque: more than the motor gives, so the flight fails on it
    data = run_json(capsys, "flight", "--robot", heavy_tail, "--flight-time", "0.25",
                    "--body-rate", "0", "--pitch-error-deg", "15", "--q0-deg", "-30",
                    "--maneuver-time", "0.125", expect=1)
    assert not data["success"] and "motor" in data["failure_causes"]


def test_optimize_and_design_with_the_robot(capsys, heavy_tail):
    data = run_json(capsys, "optimize", "--robot", heavy_tail, "--dtheta-deg", "15",
                    "--q0-deg", "-30", "--knots", "21", "--refine-knots", "0")
    assert data["feasible"] and data["gear_ratio"] == 15.0
    assert data["limits"]["hinge_stall_torque"] == 15.0
    assert data["limits"]["hinge_free_speed"] == 40.0
    assert data["simulation"]["limits_held"]
    data = run_json(capsys, "design", "--robot", heavy_tail, "--dtheta-deg", "15",
                    "--duration", "0.25", "--select-gear", "--gear-ratios", "10,20,40,80")
    assert {"best_gear_ratio", "best_time", "gear_table"} <= set(data)
    assert data["units"]["best_time"] == "s"
    times = {row["gear_ratio"]: row["min_time"] for row in data["gear_table"]}
    assert data["best_time"] == min(times.values())
    assert 20.0 <= data["best_gear_ratio"] <= 80.0


def test_sweep_takes_the_robots_body_and_motor(capsys, tmp_path):
    out = tmp_path / "sweep"
    data = run_json(capsys, "sweep", "--robot", GEARED, "--samples", "8", "--out", str(out),
                    "--no-progress")
    assert data["designs"] == 16
    header, first = (out / "screening.csv").read_text().splitlines()[:2]
    row = dict(zip(header.split(","), first.split(",")))
    assert float(row["m0"]) == 12.0 and float(row["I0"]) == 0.35
