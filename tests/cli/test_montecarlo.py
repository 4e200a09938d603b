"""``drake-tail montecarlo``: tables and plots, errors (exit code 2)."""

import json
import math

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot_path
from drake_tail.io.tables import read_table


def test_cli_montecarlo(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["montecarlo", "--samples", "2", "--appendage", "wheel", "--noise-levels",
                 "0,0.02", "--processes", "1", "--no-progress", "--seed", "3", "--out",
                 str(out), "--control-rate", "500"]) == 0
    text = capsys.readouterr().out
    assert "4 flights" in text and "wheel, noise 0.02 rad" in text
    table = read_table(out / "flights.csv")
    assert len(table) == 4 and {r["appendage"] for r in table} == {"wheel"}
    assert {r["control_rate"] for r in table} == {500.0}
    assert (out / "success_rate.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "touchdown_error_histogram.png").stat().st_size > 1000


@pytest.mark.parametrize("argv", [
    ["montecarlo", "--samples", "0"], ["montecarlo", "--noise-levels", "a,b"],
    ["montecarlo", "--noise-levels", "-1"], ["montecarlo", "--model-error", "-0.1"],
    ["montecarlo", "--control-rate", "1000", "--delay", "0.0005"],
    ["montecarlo", "--appendage", "fish"],
])
def test_cli_montecarlo_bad_flags_exit_2(argv, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(argv + ["--out", str(tmp_path / "x"), "--no-progress"]))
    assert info.value.code == 2
    assert not (tmp_path / "x").exists()


def test_cli_montecarlo_batch_engine_verifies_against_drake(tmp_path, capsys):
    import json
    assert main(["montecarlo", "--samples", "3", "--appendage", "tail", "--noise-levels",
                 "0.005", "--verify", "2", "--json", "--processes", "1", "--no-progress",
                 "--out", str(tmp_path / "mc"), "--rate-error-abs", "0.1"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"] == "batch"
    v = data["verification"]
    assert v["samples"] == 2 and v["max_pitch_difference"] <= 1e-6
    assert v["max_hinge_difference"] <= 1e-5 and v["max_peak_torque_difference"] >= 0
    group = data["statistics"][0]
    for key in ("success_rate", "hinge_out_of_range", "motor_envelope_exceeded",
                "pitch_out_of_tolerance", "rate_out_of_tolerance"):
        assert key in group
    assert group["samples"] == 3
    assert (tmp_path / "mc" / "verification.csv").is_file()


def _assert_exit_2_naming(argv, flag, tmp_path, capsys):
    """``montecarlo argv`` exits 2, names ``flag`` and writes nothing."""
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["montecarlo"] + argv + ["--out", str(tmp_path / "x"),
                                                        "--no-progress"]))
    assert info.value.code == 2
    assert flag in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("argv, flag", [
    (["--engine", "fish"], "--engine"), (["--verify", "-1"], "--verify"),
    (["--verify", "2", "--engine", "drake"], "--verify"), (["--chunk-size", "0"], "--chunk-size"),
    (["--rate-error-abs", "-0.1"], "--rate-error-abs"),
    (["--rate-tolerance", "0"], "--rate-tolerance"), (["--verify", "two"], "--verify"),
])
def test_cli_montecarlo_new_flags_exit_2_naming_the_flag(argv, flag, tmp_path, capsys):
    _assert_exit_2_naming(argv, flag, tmp_path, capsys)


def test_cli_montecarlo_robot_file(tmp_path, capsys):
    """The shipped geared robot: its tail, motor (15:1) and hinge range in every flight; the
    hinge flags override the file's range."""
    import json

    from drake_tail.io.robot_file import shipped_robot_path
    out = tmp_path / "mc"
    assert main(["montecarlo", "--robot", str(shipped_robot_path("geared_tail")),
                 "--flight-time", "0.08", "--samples", "2", "--noise-levels", "0", "--json",
                 "--processes", "1", "--no-progress", "--out", str(out),
                 "--q-max-deg", "120"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [g["appendage"] for g in data["statistics"]] == ["tail"]
    table = read_table(out / "flights.csv")
    assert {r["plant_m0"] for r in table} == {12.0} and {r["motor_gear_ratio"] for r in table} == {
        15.0}
    assert all(r["q_max"] == pytest.approx(math.radians(120.0)) for r in table)
    assert all(r["reflected_inertia"] == pytest.approx(15 ** 2 * 1e-5) for r in table)


ROBOT = "appendage: {type: tail, m1: 0.5, l: 0.5, r: 0.4}\n"


@pytest.mark.parametrize("text, flag", [
    (None, "--robot"), (ROBOT + "body: {m0: -1.0, I0: 2.0}\n", "body.m0"),
    (ROBOT + "motor: {gear: 2}\n", "motor.gear")])
def test_cli_montecarlo_bad_robot_exits_2(text, flag, tmp_path, capsys):
    path = tmp_path / "robot.yaml"
    if text is not None:
        path.write_text(text)
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["montecarlo", "--robot", str(path), "--out", str(tmp_path / "x"),
                               "--no-progress"]))
    assert info.value.code == 2
    assert flag in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_cli_montecarlo_flight_flags(tmp_path, capsys):
    """A 0.25 s flight with a 10 deg lift-off pitch error corrected in 0.2 s, the body held
    after: every flight carries them; the batch engine agrees with the Diagram (--verify)."""
    import json
    out = tmp_path / "mc"
    assert main(["montecarlo", "--samples", "2", "--appendage", "tail", "--noise-levels", "0",
                 "--flight-time", "0.25", "--pitch-error-deg", "10", "--maneuver-time", "0.2",
                 "--body-rate", "-2", "--rate-error-abs", "0.2", "--verify", "1", "--json",
                 "--processes", "1", "--no-progress", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verification"]["max_pitch_difference"] <= 1e-6
    table = read_table(out / "flights.csv")
    for row in table:
        assert row["flight_time"] == pytest.approx(0.25, rel=1e-12)
        assert row["maneuver_time"] == 0.2 and row["theta0"] == pytest.approx(math.radians(10))
        assert row["touchdown_pitch"] == 0.0 and row["body_rate"] == -2.0
        assert abs(row["e_rate_abs"]) <= 0.2 and row["liftoff_rate_offset"] == row["e_rate_abs"]


@pytest.mark.parametrize("argv, flag", [
    (["--flight-time", "-1"], "--flight-time"), (["--maneuver-time", "0"], "--maneuver-time"),
    (["--maneuver-time", "0.5"], "--maneuver-time"), (["--flight-time", "0.2", "--vz", "1"],
                                                      "--flight-time"),
    (["--pitch-error-deg", "nan"], "--pitch-error-deg"),
    (["--gear-ratio", "-2", "--motor-stall-torque", "1", "--motor-free-speed", "600"],
     "--gear-ratio"),
    (["--motor-stall-torque", "1"], "--motor-free-speed"),
    (["--enforce-hinge-range", "--appendage", "tail"], "--enforce-hinge-range"),
])
def test_cli_montecarlo_flight_and_robot_flags_exit_2(argv, flag, tmp_path, capsys):
    _assert_exit_2_naming(argv, flag, tmp_path, capsys)


def test_cli_montecarlo_lift_off_hinge_angle(tmp_path, capsys):
    """The shipped 12 kg robot's tail hits its +100 deg stop when it starts hanging straight down
    (+90 deg: a 10 deg nose-down correction needs the tail to swing up, toward the stop); the
    one q0 rule starts it straight up (-90 deg, the correction being nose-down) and, like a start
    at -30 deg, every noise-free flight then lands inside the range and within tolerance.
    Checked on the hinge-range counts of the statistics rows."""
    def stats(q0, out):
        argv = ["montecarlo", "--robot", str(shipped_robot_path("tail_12kg")), "--flight-time",
                "0.25", "--body-rate", "0", "--pitch-error-deg", "10", "--samples", "20",
                "--noise-levels", "0", "--processes", "1", "--no-progress", "--json",
                "--out", str(tmp_path / out)]
        if q0 is not None:
            argv += ["--q0-deg", str(q0)]
        assert main(argv) == 0
        data = json.loads(capsys.readouterr().out)
        return data["statistics"][0], data["inputs"]["q0_deg"]

    (down, _), (default, q0), (started_back, _) = (stats(90, "a"), stats(None, "d"),
                                                   stats(-30, "b"))
    assert down["hinge_out_of_range"] == 20 and down["success_rate"] == 0.0
    assert q0 == {"value": -90.0, "unit": "deg", "source": "default"}
    for good in (default, started_back):
        assert good["hinge_out_of_range"] == 0 and good["success_rate"] == 1.0
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["montecarlo", "--q0-deg", "nan", "--out", str(tmp_path / "c"),
                               "--no-progress"]))
    assert info.value.code == 2 and "--q0-deg" in capsys.readouterr().err
