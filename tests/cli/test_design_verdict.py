"""``drake-tail design`` says first whether the request can be met, then which numbers it was
given, which it took from the paper's defaults and which it sized (issue 17 item 6)."""

import json

from drake_tail.cli import main
from drake_tail.io.robot_file import shipped_robot_path


def _run(capsys, *argv, code=0):
    assert main(["design", *argv]) == code
    return capsys.readouterr().out.splitlines()


def test_infeasible_wheel_says_so_first_and_names_the_defaults(capsys):
    lines = _run(capsys, "--appendage", "wheel", "--torque-limit", "20", "--speed-limit", "30",
                 code=1)
    assert lines[0].startswith("verdict: INFEASIBLE: no wheel meets the limits: torque limit")
    assert lines[1] == ("paper defaults (not given): m0 = 40 kg, I0 = 2 kg m^2, m1 = 2 kg, "
                        "r = 0.4 m, rho = 0.25 m")
    assert lines[2] == "derived: I1 = 0.125 kg m^2 (m1 rho^2)"
    assert "(paper default)" in lines[3] and "(given)" not in "\n".join(lines)


def test_given_and_sized_numbers(capsys):
    lines = _run(capsys, "--appendage", "wheel", "--m1", "1", "--rho", "0.2",
                 "--torque-limit", "60", "--speed-limit", "100")
    assert lines[0].startswith("verdict: feasible: the lightest wheel that meets the limits")
    assert lines[1] == "given: m1 = 1 kg (--m1), rho = 0.2 m (--rho)"
    assert "m1 = 1 kg (--m1)" in lines[4]
    lines = _run(capsys)                                   # the tail: eq. (14) sizes its mass
    assert lines[0].startswith("verdict: no limits given, nothing sized")
    assert "sized: m1 = 0.4762 kg (eq. (14))" in lines


def test_json_carries_the_sources_and_the_verdict(capsys):
    assert main(["design", "--appendage", "wheel", "--mass-budget", "0.5", "--speed-limit",
                 "20", "--json"]) == 1  # infeasible
    result = json.loads(capsys.readouterr().out)
    assert result["sources"] == {"m0": "paper default", "I0": "paper default",
                                 "m1": "paper default", "I1": "m1 rho^2",
                                 "r": "paper default", "rho": "paper default"}
    assert result["verdict"].startswith("INFEASIBLE: no wheel meets the limits")


def test_infeasible_sizing_says_when_the_evaluated_design_meets_the_limits(capsys):
    """The 12 kg robot's motor cannot give the speed of a full 200 deg sweep (the sizing's
    request), but its own tail needs a 38 deg sweep and meets the limits: the verdict says both,
    and it says nothing of the kind for a design that fails too."""
    robot = str(shipped_robot_path("tail_12kg"))
    lines = _run(capsys, "--robot", robot, "--dtheta-deg", "-15", "--duration", "0.25")
    assert lines[0].startswith("verdict: INFEASIBLE: no tail meets the limits: speed limit")
    assert lines[0].endswith("the evaluated design (its own eq. 12-15 sweep) meets them")
    lines = _run(capsys, "--appendage", "wheel", "--torque-limit", "20", "--speed-limit", "30",
                 code=1)
    assert "the evaluated design" not in lines[0]
