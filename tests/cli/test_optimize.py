"""``drake-tail optimize`` (drake_tail.cli.optimize): JSON fields, the closed-loop check, exit
codes 1 (infeasible) and 2 (bad flags)."""

import json

import pytest

from drake_tail.cli import main


# ------------------------------------------------------------------------------- CLI
def _run(capsys, *argv):
    code = main(["optimize", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_json_fields_and_closed_loop_check(capsys, tmp_path):
    plot = tmp_path / "plan.png"
    code, out, _ = _run(capsys, "--torque-limit", "5", "--speed-limit", "12", "--knots", "21",
                        "--refine-knots", "0", "--json", "--plot", str(plot))
    assert code == 0
    data = json.loads(out)
    for key in ("feasible", "duration", "peak_torque", "peak_hinge_rate", "energy",
                "active_limits", "limits", "simulation", "quintic_time", "bang_bang_time"):
        assert key in data, key
    assert data["feasible"] is True and data["active_limits"] == ["torque"]
    assert data["limits"]["torque_limit"] == 5.0 and data["limits"]["speed_limit"] == 12.0
    assert data["peak_torque"] == pytest.approx(5.0, rel=1e-6)
    assert data["duration"] < data["quintic_time"]
    sim = data["simulation"]
    assert sim["limits_held"] is True and abs(sim["final_body_angle_error"]) < 1e-6
    assert sim["applied_torque_peak"] <= 5.0 * (1 + 1e-9)
    assert data["outputs"]["plot"] == str(plot) and plot.read_bytes()[:4] == b"\x89PNG"


def test_cli_infeasible_exit_1_with_reason(capsys):
    code, out, _ = _run(capsys, "--torque-limit", "5", "--q-min-deg", "-90", "--q-max-deg", "90",
                        "--dtheta-deg", "40", "--json")
    assert code == 1
    data = json.loads(out)
    assert data["feasible"] is False and "hinge range" in data["reason"]
    assert data["duration"] is None and data["simulation"] is None


@pytest.mark.parametrize("argv, message", [
    ([], "min-time needs --torque-limit"),
    (["--speed-limit", "10"], "min-time needs --torque-limit"),
    (["--torque-limit", "-1"], "--torque-limit = -1"),
    (["--torque-limit", "5", "--hinge-stall-torque", "5"], "motor line needs both"),
    (["--torque-limit", "5", "--q-min-deg", "10", "--q-max-deg", "0"], "need q-min < q-max"),
    (["--torque-limit", "5", "--knots", "3"], "--knots = 3"),
    (["--torque-limit", "5", "--duration", "0.3"], "only for --objective min-energy"),
    (["--objective", "min-energy", "--duration", "0"], "--duration = 0"),
    (["--torque-limit", "5", "--html", "x.html", "--no-check"], "drop --no-check"),
    (["--torque-limit", "nan"], "--torque-limit = nan"),
])
def test_cli_bad_flags_exit_2(capsys, argv, message):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert "drake-tail optimize: error:" in err and message in err, err
