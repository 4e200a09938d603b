"""The one contract of every command, table-driven over all of them with two robots of a user's
own (a 4.5 kg tail robot and a 30 kg wheel robot, written here):

* with ``--robot`` and no lift-off flags nothing comes from the paper's cheetah: the resolved
  body rate is 0 and q0 follows the one rule, inside the hinge range (checked against the rule's
  hand value and, where the run logs it, against the simulated initial state);
* every ``--json`` holds ``inputs`` (value, unit, source per input), ``units`` and
  ``warnings``;
* exit code 0 = finished and passed every check, 1 = finished but a check failed (one case per
  failure kind), 2 = bad input (a robot file's unknown key, named by its dotted key).

Every run is sized small (short maneuvers, few samples, coarse optimizations) to check, not to
impress.
"""

import csv
import json
import math

import pytest

from drake_tail.io.robot_file import SHIPPED_ROBOTS, shipped_robot_path
from drake_tail.model.hinge_start import default_q0, rotation_to_produce
from tests.cli.runner import run

# A 4.5 kg robot with a 0.3 kg tail and a +-60 deg hinge: the paper's +90 deg start is outside
# the range, so the rule gives its middle, 0 deg. An ideal actuator (the flights with a motor
# integrate ~10x slower); "tail45_motor" adds a geared motor (10 N m, 75 rad/s at the hinge).
TAIL45 = """\
body: {m0: 4.5, I0: 0.05}
appendage: {type: tail, m1: 0.3, l: 0.25, I1: 0.0, r: 0.1}
hinge: {q_min_deg: -60.0, q_max_deg: 60.0}
budget: {m1_max: 0.3, l_max: 0.3}
"""
MOTOR = "motor: {stall_torque: 0.5, free_speed: 1500.0, rotor_inertia: 2.0e-6, gear_ratio: 20.0}\n"
# A 30 kg robot with a 1.5 kg reaction wheel (no hinge stops): the rule gives 0 deg.
WHEEL30 = """\
body: {m0: 30.0, I0: 1.2}
appendage: {type: wheel, m1: 1.5, rho: 0.15, r: 0.2}
"""
BAD = TAIL45 + "flight: {flight_time: 0.2, bodyrate: 0.0}\n"


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    folder = tmp_path_factory.mktemp("robots")
    paths = {}
    for name, text in (("tail45", TAIL45), ("tail45_motor", TAIL45 + MOTOR),
                       ("wheel30", WHEEL30), ("bad", BAD)):
        paths[name] = folder / f"{name}.yaml"
        paths[name].write_text(text)
    return paths


def run_json(capsys, *argv, code=0):
    got, out, err = run(capsys, *argv, "--json")
    assert got == code, err
    data = json.loads(out)
    for block in ("inputs", "units"):
        assert isinstance(data[block], dict), block
    assert isinstance(data["warnings"], list)
    for name, entry in data["inputs"].items():
        assert set(entry) == {"value", "unit", "source"}, name
        assert entry["source"] in ("flag", "robot file", "scenario", "default"), name
    return data


def value(data, name):
    return data["inputs"][name]["value"]


def source(data, name):
    return data["inputs"][name]["source"]


# ----------------------------------------------------------------------------- the q0 rule
def test_the_q0_rule_by_hand():
    """+-90 deg by the sign of the rotation the hinge must produce (dtheta - body rate x T),
    else the middle of the range; the paper's defaults come out of it."""
    deg = math.radians
    assert rotation_to_produce(0.0, -3.05, 0.08) == pytest.approx(0.244)  # extended: nose-up
    assert default_q0("tail", 0.244, deg(-100), deg(100)) == pytest.approx(deg(90))
    assert default_q0("tail", rotation_to_produce(0.0, 1.83, 0.06)) == pytest.approx(deg(-90))
    assert default_q0("tail", deg(10)) == pytest.approx(deg(90))         # the paper's maneuver
    assert default_q0("tail", 0.0) == pytest.approx(deg(90))             # nothing to do
    assert default_q0("tail", deg(-15), deg(-100), deg(100)) == pytest.approx(deg(-90))
    assert default_q0("tail", deg(10), deg(-60), deg(60)) == pytest.approx(0.0)  # 90 outside
    assert default_q0("tail", deg(10), deg(0), deg(80)) == pytest.approx(deg(40))
    assert default_q0("wheel", deg(10)) == 0.0
    assert default_q0("wheel", deg(10), deg(10), deg(50)) == pytest.approx(deg(30))
    assert default_q0("tail", deg(10), deg(100), math.inf) == pytest.approx(deg(100))


def test_the_rule_picks_the_start_that_can_make_it(capsys, tmp_path):
    """A 15 deg nose-down correction (lift-off 15 deg nose-up) on a +-100 deg tail robot starts
    at -90 deg and sweeps up: in range; the paper's +90 deg start would sweep past +100."""
    path = tmp_path / "wide.yaml"
    path.write_text(TAIL45.replace("-60.0", "-100.0").replace("q_max_deg: 60.0",
                                                               "q_max_deg: 100.0"))
    data = run_json(capsys, "flight", "--robot", path, "--flight-time", "0.2",
                    "--pitch-error-deg", "15")
    assert value(data, "q0_deg") == -90.0 and data["hinge_in_range"] and data["success"]
    code, out, _ = run(capsys, "flight", "--robot", path, "--flight-time", "0.2",
                       "--pitch-error-deg", "15", "--q0-deg", "90", "--json")
    assert code == 1 and not json.loads(out)["hinge_in_range"]


# ----------------------------------------------------------------------------- every command
# (command argv with the robot, expected q0 [deg] of that robot or None where the command has
# no hinge start, the inputs name of the body rate or None)
ROBOT_RUNS = {
    "holonomy": (["holonomy"], None, None),
    "maneuver": (["maneuver"], 0.0, "body_rate"),
    "design": (["design"], 0.0, None),
    "sweep": (["sweep", "--samples", "3", "--appendage", "tail", "--no-progress"], 0.0, None),
    "optimize": (["optimize", "--knots", "9", "--refine-knots", "0", "--no-check",
                  "--torque-limit", "5"], 0.0, "body_rate"),
    "flight": (["flight", "--flight-time", "0.1"], 0.0, "body_rate"),
    "montecarlo": (["montecarlo", "--samples", "2", "--noise-levels", "0", "--processes", "1",
                    "--no-progress", "--flight-time", "0.1"], 0.0, "body_rate"),
    "spatial cone": (["spatial", "cone", "--period", "0.1", "--cone-deg", "10"], None, None),
    "spatial maneuver": (["spatial", "maneuver", "--duration", "0.1"], 0.0, None),
    "spatial reorient": (["spatial", "reorient", "--duration", "0.1", "--rpy-deg", "5,0,0"],
                         None, None),
}


def _out(argv, tmp_path):
    return ["--out", tmp_path / "out"] if argv[0] in ("sweep", "montecarlo") else []


@pytest.mark.parametrize("command", sorted(ROBOT_RUNS))
def test_every_command_with_a_robot_file(capsys, robots, tmp_path, command):
    argv, q0_deg, rate = ROBOT_RUNS[command]
    data = run_json(capsys, *argv, "--robot", robots["tail45"], *_out(argv, tmp_path))
    assert source(data, "m0") == "robot file" and value(data, "m0") == 4.5
    if q0_deg is not None:
        assert value(data, "q0_deg") == pytest.approx(q0_deg, abs=1e-9)
        assert -60.0 <= value(data, "q0_deg") <= 60.0
        assert source(data, "q0_deg") == "default"
    if rate is not None:
        assert value(data, rate) == 0.0 and source(data, rate) == "default"


@pytest.mark.parametrize("command", ["maneuver", "flight", "design", "optimize"])
def test_the_wheel_robot_starts_at_zero(capsys, robots, command):
    argv, _, rate = ROBOT_RUNS[command]
    data = run_json(capsys, *argv, "--robot", robots["wheel30"])
    assert value(data, "appendage") == "wheel" and source(data, "appendage") == "robot file"
    assert value(data, "q0_deg") == 0.0
    if rate is not None:
        assert value(data, rate) == 0.0


def test_reproduce_keeps_the_contract(capsys, monkeypatch, tmp_path):
    """reproduce (the whole paper, minutes) with its study replaced by a stub: the command's own
    contract is what is tested here, the study has its own tests."""
    import drake_tail.cli.reproduce as command

    claims = {"VI.1": {"confirmed": True}, "VI.2": {"confirmed": True}}
    monkeypatch.setattr(command, "reproduce",
                        lambda out, quiet, html: {"claims": claims, "elapsed_s": 0.0})
    data = run_json(capsys, "reproduce", "--out", tmp_path / "r")
    assert value(data, "out") == str(tmp_path / "r") and source(data, "out") == "flag"
    claims["VI.2"] = {"confirmed": False}
    run_json(capsys, "reproduce", "--out", tmp_path / "r", code=1)
    code, out, _ = run(capsys, "reproduce", "--out", tmp_path / "r")
    assert code == 1 and "NOT confirmed" in out


# ----------------------------------------------------------------------------- no cheetah
def _column(path, name):
    with open(path, newline="") as file:
        rows = list(csv.reader(file))
    k = [c.split(" [")[0] for c in rows[0]].index(name)
    return [float(r[k]) for r in rows[1:]]


def test_a_robot_flight_starts_at_rest_not_with_the_cheetahs_rate(capsys, robots, tmp_path):
    """The logged initial pitch rate is 0 (not Table I's -3.05 rad/s) and q0 the rule's 0 deg;
    with nothing to correct the body stays level. Given explicitly, the cheetah's rate is what
    the plant starts with (so the check can fail)."""
    csv_path = tmp_path / "f.csv"
    data = run_json(capsys, "flight", "--robot", robots["tail45"], "--flight-time", "0.1",
                    "--csv", csv_path)
    assert _column(csv_path, "thetadot")[0] == 0.0
    assert _column(csv_path, "q")[0] == 0.0
    assert abs(data["touchdown_pitch_error"]) < 1e-9  # zero momentum, zero error: no motion
    _, out, _ = run(capsys, "flight", "--robot", robots["tail45"], "--flight-time", "0.1",
                    "--body-rate", "-0.5", "--csv", csv_path, "--json")
    data = json.loads(out)
    assert source(data, "body_rate") == "flag" and value(data, "body_rate") == -0.5
    assert _column(csv_path, "thetadot")[0] == pytest.approx(-0.5, abs=1e-12)


def test_the_robot_files_flight_section_is_used(capsys, robots, tmp_path):
    path = tmp_path / "with_flight.yaml"
    path.write_text(TAIL45 + "flight: {flight_time: 0.12, body_rate: 0.4, q0_deg: -20.0, "
                             "pitch_error_deg: 2.0}\n")
    _, out, _ = run(capsys, "flight", "--robot", path, "--json")
    data = json.loads(out)
    for name, expected in (("flight_time", 0.12), ("body_rate", 0.4), ("q0_deg", -20.0),
                           ("pitch_error_deg", 2.0)):
        assert value(data, name) == pytest.approx(expected, rel=1e-12), name
        assert source(data, name) == "robot file", name
    assert data["warnings"] == []  # the flight time is the robot's, not the cheetah's
    data = run_json(capsys, "maneuver", "--robot", path, "--duration", "0.1")
    assert value(data, "q0_deg") == -20.0 and value(data, "body_rate") == 0.4
    assert source(data, "q0_deg") == "robot file"


def test_without_a_robot_the_cheetah_stays_the_default(capsys):
    data = run_json(capsys, "flight")
    assert value(data, "body_rate") == -3.05 and value(data, "q0_deg") == 90.0
    assert value(data, "flight_time") == pytest.approx(0.08)
    assert source(data, "body_rate") == "default"


@pytest.mark.parametrize("command", ["flight", "montecarlo", "codesign"])
def test_a_robot_without_flight_time_is_refused(capsys, robots, tmp_path, command):
    """The cheetah's 0.08 s is never borrowed: without --flight-time, --vz or the file's
    flight.flight_time the command stops before any work, naming the flag and the key."""
    extra = ["--out", str(tmp_path / "out")] if command != "flight" else []
    code, out, err = run(capsys, command, "--robot", robots["tail45"], *extra)
    assert code == 2
    assert "--flight-time" in err and "flight.flight_time" in err and "cheetah" in err
    assert not (tmp_path / "out").exists()


def test_a_robot_with_flight_time_names_the_robot(capsys, robots):
    code, out, err = run(capsys, "flight", "--robot", robots["tail45"], "--flight-time", "0.08")
    assert code == 0
    assert "robot: tail45.yaml" in out and "None" not in out


# ----------------------------------------------------------------------------- exit 1
# (argv with the tail robot that finishes but fails one check, the check in its JSON)
FAILURES = {
    "maneuver: hinge range": (["maneuver", "--dtheta-deg", "30", "--duration", "0.4"],
                              lambda d: d["hinge_range_exceeded"]),
    "maneuver: motor envelope": (["maneuver", "--duration", "0.05", "--robot", "tail45_motor"],
                                 lambda d: d["motor_envelope_exceeded"]),
    "maneuver: torque limit clipped": (["maneuver", "--torque-limit", "0.01"],
                                       lambda d: d["saturated"]),
    "flight: touchdown tolerance": (["flight", "--flight-time", "0.1", "--pitch-error-deg", "20",
                                     "--torque-limit", "0.01"],
                                    lambda d: "pitch" in d["failure_causes"]),
    "design: infeasible sizing": (["design", "--torque-limit", "0.001"],
                                  lambda d: not d["sizing"]["feasible"]),
    "design: no gear ratio meets the duration": (
        ["design", "--select-gear", "--gear-ratios", "2", "--duration", "0.05", "--robot",
         "tail45_motor"], lambda d: not d["gear_selection"]["requirement"]["met"]),
    "optimize: infeasible plan": (["optimize", "--dtheta-deg", "80", "--knots", "9",
                                   "--torque-limit", "5", "--refine-knots", "0"],
                                  lambda d: not d["feasible"]),
    "holonomy: sweep past the hinge": (["holonomy", "--q-from-deg", "0", "--q-to-deg", "90"],
                                       lambda d: d["hinge_range_exceeded"]),
    "spatial cone: clipped loop": (["spatial", "cone", "--period", "0.1", "--cone-deg", "10",
                                    "--torque-limit", "1e-4"], lambda d: d["saturated"]),
    "spatial maneuver: clipped": (["spatial", "maneuver", "--duration", "0.1", "--torque-limit",
                                   "1e-4"], lambda d: not d["feasible"] and d["saturated"]),
    "spatial reorient: infeasible": (["spatial", "reorient", "--duration", "0.1", "--rpy-deg",
                                      "5,0,0", "--torque-limit", "1e-4"],
                                     lambda d: not d["feasible"]),
}


@pytest.mark.parametrize("case", sorted(FAILURES))
def test_a_failed_check_exits_1(capsys, robots, case):
    argv, check = FAILURES[case]
    if "--robot" in argv:
        k = argv.index("--robot")
        argv = argv[:k] + argv[k + 2:] + ["--robot", robots[argv[k + 1]]]
    else:
        argv = argv + ["--robot", robots["tail45"]]
    data = run_json(capsys, *argv, code=1)
    assert check(data)
    assert source(data, "m0") == "robot file"
    if argv[0] != "spatial":  # (the 3D runs share one exit status for text and JSON)
        code, out, err = run(capsys, *argv)
        assert code == 1, (out, err)


# ----------------------------------------------------------------------------- exit 2
BAD_INPUT_COMMANDS = ("holonomy", "maneuver", "design", "sweep", "optimize", "flight",
                      "montecarlo", "spatial cone", "spatial maneuver", "spatial reorient")


@pytest.mark.parametrize("command", BAD_INPUT_COMMANDS)
def test_a_bad_robot_file_exits_2_naming_the_key(capsys, robots, tmp_path, command):
    argv = ROBOT_RUNS[command][0]
    code, out, err = run(capsys, *argv, "--robot", robots["bad"], *_out(argv, tmp_path))
    assert code == 2 and "flight.bodyrate" in err, err
    assert out == ""


@pytest.mark.parametrize("argv, flag", [
    (["flight", "--flight-time", "0.1", "--kp", "100"], "--kp"),
    (["maneuver", "--kp", "1", "--kv", "1", "--bandwidth", "3"], "--bandwidth"),
    (["montecarlo", "--flight-time", "0.1", "--bandwidth", "-1", "--samples", "1"],
     "--bandwidth"),
    (["design", "--select-gear", "--gear-margin", "1.5"], "--gear-margin"),
])
def test_bad_flags_exit_2(capsys, robots, argv, flag):
    code, out, err = run(capsys, *argv, "--robot", robots["tail45"])
    assert code == 2 and flag in err, err


def test_reproduce_bad_out_exits_2(capsys, tmp_path):
    (tmp_path / "a_file").write_text("")
    code, out, err = run(capsys, "reproduce", "--out", tmp_path / "a_file" / "sub", "--json")
    assert code == 2 and "--out" in err and out == "", err


def test_a_q0_in_the_file_outside_its_range_is_named(capsys, tmp_path):
    path = tmp_path / "r.yaml"
    path.write_text(TAIL45 + "flight: {q0_deg: 90.0}\n")
    code, _, err = run(capsys, "flight", "--robot", path)
    assert code == 2 and "flight.q0_deg = 90: outside the hinge range -60 .. 60 deg" in err


# ----------------------------------------------------------------------------- the gains
def test_gains_from_flags_and_the_robot_file_reach_the_controller(capsys, tmp_path, robots):
    """With a 30 % model error the touchdown error depends on the gains: kp = kv = 0 (no
    feedback) lands worse than the default bandwidth 10, and the robot file's controller gains
    give the very run the same flags give."""
    common = ["flight", "--robot", robots["tail45"], "--flight-time", "0.15",
              "--pitch-error-deg", "5", "--model-error", "0.3"]
    default = run_json(capsys, *common)
    assert value(default, "kp") == pytest.approx((10 / 0.15) ** 2, rel=1e-12)
    assert value(default, "kv") == pytest.approx(2 * 10 / 0.15, rel=1e-12)
    got, out, _ = run(capsys, *common, "--kp", "0", "--kv", "0", "--json")
    none = json.loads(out)
    assert source(none, "kp") == "flag" and value(none, "kp") == 0.0
    assert abs(none["touchdown_pitch_error"]) > 10 * abs(default["touchdown_pitch_error"])
    path = tmp_path / "gains.yaml"
    path.write_text(TAIL45 + "controller: {kp: 400.0, kv: 40.0}\n")
    common[2] = path
    got, out, _ = run(capsys, *common, "--json")
    from_file = json.loads(out)
    got, out, _ = run(capsys, *common, "--kp", "400", "--kv", "40", "--json")
    from_flags = json.loads(out)
    assert source(from_file, "kp") == "robot file" and value(from_file, "kv") == 40.0
    assert from_file["touchdown_pitch_error"] == from_flags["touchdown_pitch_error"]
    assert from_file["touchdown_pitch_error"] != default["touchdown_pitch_error"]
    bandwidth = run_json(capsys, "maneuver", "--robot", robots["tail45"], "--bandwidth", "4")
    assert value(bandwidth, "kp") == pytest.approx(400.0) and value(bandwidth, "kv") == 40.0


def test_montecarlo_takes_the_gains(capsys, robots, tmp_path):
    data = run_json(capsys, *ROBOT_RUNS["montecarlo"][0], "--robot", robots["tail45"],
                    "--kp", "0", "--kv", "0", "--model-error", "0.3", "--pitch-error-deg", "5",
                    "--out", tmp_path / "mc")
    assert source(data, "kp") == "flag"
    assert data["statistics"][0]["success_rate"] < 1.0  # no feedback: a 30 % model error lands
    assert "simulation stopped with an error" in data["units"]["failed_flights"]


# ----------------------------------------------------------------------------- warnings
def test_an_implausible_robot_is_warned_not_refused(capsys, tmp_path):
    path = tmp_path / "slip.yaml"
    path.write_text(TAIL45.replace("l: 0.25", "l: 25.0").replace("m1: 0.3", "m1: 3.0")
                    .replace("budget: {m1_max: 0.3, l_max: 0.3}\n", ""))
    data = run_json(capsys, "holonomy", "--robot", path)
    text = " ".join(data["warnings"])
    assert "tail CoM distance l = 25 m" in text and "m1 = 3 kg is over 0.5" in text
    code, _, err = run(capsys, "holonomy", "--robot", path)
    assert code == 0 and "warning: tail CoM distance l = 25 m" in err


def test_the_body_radius_of_gyration_band(capsys, tmp_path):
    path = tmp_path / "grams.yaml"
    path.write_text(TAIL45.replace("I0: 0.05", "I0: 50.0"))  # k0 = 3.3 m
    data = run_json(capsys, "holonomy", "--robot", path)
    assert any("radius of gyration" in w for w in data["warnings"])
    for name in SHIPPED_ROBOTS:  # the shipped robots are plausible
        data = run_json(capsys, "holonomy", "--robot", shipped_robot_path(name))
        assert data["warnings"] == [], name


# ----------------------------------------------------------------------------- sweep budget
def test_sweep_samples_within_the_robots_budget(capsys, robots, tmp_path):
    data = run_json(capsys, "sweep", "--robot", robots["tail45"], "--samples", "20",
                    "--appendage", "tail", "--no-progress", "--out", tmp_path / "s")
    assert value(data, "range_m1") == [pytest.approx(0.01125), 0.3]
    assert value(data, "range_tail_length")[1] == 0.3
    with open(tmp_path / "s" / "screening.csv", newline="") as file:
        rows = list(csv.DictReader(file))
    assert len(rows) == 20
    assert max(float(r["m1"]) for r in rows) <= 0.3
    assert max(float(r["l"]) for r in rows) <= 0.3
    assert all(float(r["m0"]) == 4.5 for r in rows)


def test_montecarlo_exits_1_when_a_flight_stopped_with_an_error(capsys, robots, tmp_path,
                                                                 monkeypatch):
    """A flight whose simulation raised (counted in failed_flights, no verdict) leaves the study
    unfinished: exit 1. The study is real; one of its counts is then set as a raising flight
    would set it (no input makes the reduced model raise on purpose)."""
    import drake_tail.cli.montecarlo as command

    real = command.run_monte_carlo

    def one_errored(*args, **kwargs):
        result = real(*args, **kwargs)
        result.statistics[0]["failed_flights"] = 1
        return result

    argv = [*ROBOT_RUNS["montecarlo"][0], "--robot", robots["tail45"], "--out", tmp_path / "mc"]
    run_json(capsys, *argv)
    monkeypatch.setattr(command, "run_monte_carlo", one_errored)
    data = run_json(capsys, *argv, code=1)
    assert data["statistics"][0]["failed_flights"] == 1
    code, out, _ = run(capsys, *argv)
    assert code == 1 and "stopped with an error" in out
