"""``drake-tail land`` and ``landing-study``: the exit-code contract and the JSON keys."""

import json

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot_path

KEYS = ("success", "failure_causes", "first_contact_time", "contact_order", "touchdown",
        "peak_foot_force", "peak_joint_torque", "final_normal_force", "weight", "units",
        "inputs", "warnings")


def test_land_json_keys_and_exit_code(capsys, tmp_path):
    code = main(["land", "--json", "--flight-time", "0.2", "--settle-time", "0.1",
                 "--csv", str(tmp_path / "land.csv")])
    out = json.loads(capsys.readouterr().out)
    for key in KEYS:
        assert key in out
    assert code == (0 if out["success"] else 1)
    assert set(out["touchdown"]) >= {"pitch", "pitch_rate", "hinge"}
    assert out["inputs"]["flight_time"]["source"] == "flag"
    assert (tmp_path / "land.csv").is_file()


def test_land_failed_landing_exits_1(capsys):
    code = main(["land", "--appendage", "none", "--rate-error=-6", "--flight-time", "0.3",
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 1 and "body_strike" in out["failure_causes"]


def test_land_bad_input_exits_2(capsys):
    assert main(["land", "--mu", "-1"]) == 2
    assert "--mu" in capsys.readouterr().err


def test_landing_study_json_keys(capsys, tmp_path):
    code = main(["landing-study", "--samples", "1", "--rate-errors", "-0.5,0", "--appendages",
                 "none", "--flight-time", "0.2", "--settle-time", "0.1", "--processes", "1",
                 "--out", str(tmp_path / "study"), "--json", "--no-progress"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert [row["rate_error"] for row in out["rows"]] == [-0.5, 0.0]  # no "=" needed
    for row in out["rows"]:
        assert set(row) >= {"appendage", "rate_error", "landings", "success_rate", "ci_low",
                            "ci_high"}
    assert "none" in out["surviving_range"]
    assert {"inputs", "units", "warnings"} <= set(out)
    inputs = out["inputs"]
    for name in ("samples", "rate_errors", "appendages", "flight_time", "settle_time"):
        assert inputs[name]["source"] == "flag", name
    for name in ("seed", "model_error", "rate_jitter", "noise", "mu", "time_step", "m0",
                 "leg_mass", "robot"):
        assert inputs[name]["source"] == "default", name
    assert inputs["seed"]["value"] == 0 and inputs["rate_errors"]["value"] == [-0.5, 0.0]
    assert any("default light legs" in w for w in out["warnings"])


def test_land_gear_ratio_without_robot(capsys):
    """--gear-ratio without --robot: a new motor needs its stall torque and free speed (exit 2
    naming them); with them, the paper's tail lands on that motor and the inputs say so."""
    assert main(["land", "--gear-ratio", "20"]) == 2
    assert "--motor-" in capsys.readouterr().err
    code = main(["land", "--gear-ratio", "20", "--motor-stall-torque", "2",
                 "--motor-free-speed", "600", "--flight-time", "0.2", "--settle-time", "0.1",
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["success"] else 1)
    assert out["inputs"]["motor.gear_ratio"] == {"value": 20.0, "unit": "1", "source": "flag"}
    assert out["inputs"]["motor.stall_torque"]["source"] == "flag"
    assert out["inputs"]["m0"]["source"] == "default"


def test_land_flight_keeps_its_momentum_and_stance_policy_flag(capsys):
    """A 1 rad/s nose-down error from rest spins the paper's tail to ~100 rad/s: the continuous
    flight keeps the angular momentum about the CoM within 1e-6 of its scale (no drift warning;
    on the discrete 1 ms plant it drifted 3.7 %); --stance-policy reaches the scenario and the
    inputs block."""
    main(["land", "--body-rate", "0", "--rate-error=-1", "--flight-time", "0.3",
          "--settle-time", "0.05", "--stance-policy", "stabilize", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert out["momentum_drift_flight"] <= 1e-6 * out["momentum_scale"]
    assert out["momentum_scale"] > 5.0
    assert not any("angular momentum drifted" in w for w in out["warnings"])
    assert out["stance_policy"] == "stabilize"
    assert out["inputs"]["stance_policy"] == {"value": "stabilize", "unit": "",
                                              "source": "flag"}
    with pytest.raises(SystemExit) as exit_info:
        main(["land", "--stance-policy", "brake"])
    assert exit_info.value.code == 2


def test_land_q0_follows_the_rule_with_the_landing_clause(capsys):
    """Without --q0-deg the landing's q0 is the one rule's with the landing clause, and the
    inputs say so: a zero correction asks the rule for +90 deg (straight down), which would put
    the paper tail's tip (0.54 m below the hinge) into the ground under its 0.44 m high hinge,
    so 0; a nose-up pitch error (a nose-down correction) keeps the rule's -90 deg."""
    for flags, expected in (([], 0.0), (["--pitch-error-deg", "10"], -90.0)):
        main(["land", "--body-rate", "0", "--flight-time", "0.2", "--settle-time", "0.02",
              "--json", *flags])
        entry = json.loads(capsys.readouterr().out)["inputs"]["q0_deg"]
        assert entry["value"] == expected and entry["source"] == "default"
        assert "landing" in entry["rule"]
    main(["land", "--q0-deg", "30", "--flight-time", "0.2", "--settle-time", "0.02", "--json"])
    entry = json.loads(capsys.readouterr().out)["inputs"]["q0_deg"]
    assert entry == {"value": 30.0, "unit": "deg", "source": "flag"}


def test_land_with_a_robot_file_keeps_the_contract(capsys):
    """With --robot nothing comes from the paper's cheetah: the body leaves at rest (body rate
    0, source default), the design's sources are the robot file, the hinge starts straight back
    (q0 = 0: the landing's clause, a tail hanging down would touch the ground), and the inputs
    block has value, unit and source for every entry (the default q0 its rule too)."""
    robot = str(shipped_robot_path("geared_tail"))
    code = main(["land", "--robot", robot, "--flight-time", "0.2", "--settle-time", "0.05",
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["success"] else 1)
    inputs = out["inputs"]
    for name, entry in inputs.items():
        assert set(entry) == {"value", "unit", "source"} | ({"rule"} if name == "q0_deg"
                                                              else set()), name
        assert entry["source"] in ("flag", "robot file", "scenario", "default"), name
    assert inputs["m0"]["source"] == "robot file"
    assert inputs["motor.gear_ratio"]["source"] == "robot file"
    assert inputs["body_rate"] == {"value": 0.0, "unit": "rad/s", "source": "default"}
    assert inputs["q0_deg"]["value"] == 0.0 and inputs["q0_deg"]["source"] == "default"
    assert inputs["flight_time"]["source"] == "flag"


def test_planar_landing_of_an_imported_robot_warns_of_its_legs_twice(capsys):
    """An imported robot file (a model: section, its body derived from the whole model) without
    a legs: section: the planar landing's default legs come on top of a body that already holds
    the model's legs, and the JSON's warnings say so (with the masses); a legs-free file without
    a model does not get that warning."""
    for name, expected in (("quadruped", True), ("geared_tail", False)):
        main(["land", "--robot", str(shipped_robot_path(name)), "--flight-time", "0.15",
              "--settle-time", "0.02", "--json"])
        warnings = json.loads(capsys.readouterr().out)["warnings"]
        twice = [w for w in warnings if "already holds the model's legs" in w]
        assert bool(twice) == expected, (name, warnings)
        if expected:
            assert "m0 = 13.2 kg" in twice[0] and "--plant full" in twice[0]
