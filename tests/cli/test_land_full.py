"""``drake-tail land --plant full``: the full robot in 3D keeps ``land``'s contract (the
--json keys, exit 0/1/2, the inputs block) and writes a replay with the ground."""

import base64
import json
import math
import re

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot_path

QUADRUPED = str(shipped_robot_path("quadruped"))
KEYS = ("success", "failure_causes", "first_contact_time", "contact_order", "touchdown",
        "peak_foot_force", "peak_joint_torque", "final_normal_force", "weight", "units",
        "inputs", "warnings")
HOP = ("--flight-time", "0.15", "--q0-deg=-60", "--settle-time", "0.2")


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_land_full_json_keys_exit_0_and_the_replay(capsys, tmp_path):
    html = tmp_path / "land.html"
    code, out, err = _run(capsys, "land", "--robot", QUADRUPED, "--plant", "full", *HOP,
                          "--html", str(html), "--json")
    if code == 2 and "Meshcat could not start" in err:
        pytest.skip("Meshcat cannot start here")
    data = json.loads(out)
    for key in KEYS:
        assert key in data
    assert code == 0 and data["success"], data["failure_causes"]
    assert set(data["touchdown"]) >= {"pitch", "pitch_rate", "hinge"}
    assert len(data["contact_order"]) == 4 and all(f.endswith("foot")
                                                   for f in data["contact_order"])
    assert data["inputs"]["plant"] == {"value": "full", "unit": "", "source": "flag"}
    assert data["inputs"]["flight_time"]["source"] == "flag"
    assert data["inputs"]["landing_pose"]["source"] == "robot file"
    assert data["units"]["peak_foot_force"] == "N" and data["units"]["weight"] == "N"
    assert data["final_roll"] is not None and data["plant"] == "full"
    text = html.read_text()
    assert "<html" in text.lower() and "meshcat" in text.lower()
    assert not re.search(r"<script[^>]+src=\"https?:", text)  # plays offline
    scene = b"".join(base64.b64decode(c) for c in re.findall(r"base64,([A-Za-z0-9+/=]+)", text))
    assert b"ground" in scene and b"trunk" in scene and b"fl_shank" in scene


def test_land_full_failed_landing_exits_1(capsys):
    code, out, _ = _run(capsys, "land", "--robot", QUADRUPED, "--plant", "full",
                        "--appendage", "none", "--rate-error=-6", "--flight-time", "0.3",
                        "--settle-time", "0.1", "--json")
    data = json.loads(out)
    assert code == 1 and "body_strike" in data["failure_causes"]
    assert data["inputs"]["appendage"]["value"] == "none"


@pytest.mark.parametrize("argv, flag", [
    (("--plant", "full"), "--plant full"),
    (("--robot", str(shipped_robot_path("paper_tail")), "--plant", "full"), "--plant full"),
    (("--robot", QUADRUPED, "--leg-kp", "100"), "--leg-kp"),
    (("--robot", QUADRUPED, "--plant", "full", "--leg-kp", "-1"), "--leg-kp"),
    (("--robot", QUADRUPED, "--plant", "full", "--contact-model",
      "hydroelastic_with_fallback"), "--contact-model"),
    (("--robot", QUADRUPED, "--plant", "full", "--leg-policy", "world"), "--leg-policy"),
    (("--robot", QUADRUPED, "--plant", "full", "--time-step", "1e-5", "--settle-time", "10"),
     "--time-step"),
])
def test_land_full_bad_input_exits_2(capsys, argv, flag):
    code, _, err = _run(capsys, "land", *argv)
    assert code == 2 and flag in err


@pytest.mark.parametrize("extra, q0_deg", [
    ((), 0.0),  # the rule's +90 deg would start the 0.5 m tail's tip in the ground: straight back
    (("--pitch-error-deg", "10"), -90.0),  # a nose-down correction: the tail starts up
])
def test_land_full_default_q0_is_the_landing_rule(capsys, extra, q0_deg):
    code, out, _ = _run(capsys, "land", "--robot", QUADRUPED, "--plant", "full",
                        "--flight-time", "0.15", "--settle-time", "0.05", *extra, "--json")
    data = json.loads(out)
    assert code in (0, 1)
    entry = data["inputs"]["q0_deg"]
    assert entry["source"] == "default" and "landing" in entry["rule"]
    assert entry["value"] == pytest.approx(q0_deg, abs=1e-9)
    assert data["full_robot"]["q0"] == pytest.approx(math.radians(q0_deg), abs=1e-12)


def test_landing_study_full_rows_are_the_full_landings_and_reproducible(capsys, tmp_path):
    """``landing-study --plant full``: the robot's own appendage and none by default, each
    row's verdict that of ``land --plant full`` at the same lift-off (no rate jitter: the
    landing is the study's), no model error drawn, and a rerun bitwise identical."""
    argv = ("landing-study", "--plant", "full", "--robot", QUADRUPED, "--samples", "1",
            "--rate-errors=-1,0", "--rate-jitter", "0", *HOP, "--processes", "1", "--json",
            "--no-progress")
    code, out, _ = _run(capsys, *argv, "--out", str(tmp_path / "a"))
    data = json.loads(out)
    assert code == 0
    assert [(r["appendage"], r["rate_error"]) for r in data["rows"]] == [
        ("tail", -1.0), ("tail", 0.0), ("none", -1.0), ("none", 0.0)]
    assert data["inputs"]["plant"]["value"] == "full"
    assert data["inputs"]["model_error"] == {"value": 0.0, "unit": "1", "source": "default"}
    for row in data["rows"]:
        extra = ("--appendage", "none") if row["appendage"] == "none" else ()
        _, single, _ = _run(capsys, "land", "--robot", QUADRUPED, "--plant", "full", *HOP,
                            f"--rate-error={row['rate_error']}", *extra, "--json")
        verdict = json.loads(single)
        assert row["success_rate"] == (1.0 if verdict["success"] else 0.0), row
        assert set(row["failure_causes"]) == set(verdict["failure_causes"]), row
    assert any(r["success_rate"] == 1.0 for r in data["rows"])
    assert any(r["success_rate"] == 0.0 for r in data["rows"])
    _, again, _ = _run(capsys, *argv, "--out", str(tmp_path / "b"))
    assert json.loads(again)["rows"] == data["rows"]


@pytest.mark.parametrize("argv, flag", [
    (("--appendages", "wheel"), "--appendages"),
    (("--model-error", "0.1"), "--model-error"),
    (("--leg-kd", "1e300"), "--leg-kd"),
])
def test_landing_study_full_bad_input_exits_2(capsys, tmp_path, argv, flag):
    code, _, err = _run(capsys, "landing-study", "--plant", "full", "--robot", QUADRUPED,
                        *argv, "--out", str(tmp_path / "out"))
    assert code == 2 and flag in err
    assert not (tmp_path / "out").exists()
