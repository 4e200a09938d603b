"""``drake-tail codesign``: the result set, the JSON contract (best, nominal, inputs, units,
warnings), exit codes 0 / 1 / 2 and the estimator flags."""

import json

import pytest

from drake_tail.cli import main
from drake_tail.io.files import read_manifest
from drake_tail.io.robot_file import load_robot, shipped_robot_path
from drake_tail.io.tables import read_table

ROBOT = str(shipped_robot_path("tail_12kg"))
FLIGHT = ["--flight-time", "0.2", "--pitch-error-deg", "8", "--q0-deg", "-30"]
SMALL = ["--samples", "100", "--target-success", "0.95", "--max-candidates", "12",
         "--population", "4", "--processes", "1", "--no-progress"]


def test_cli_codesign_writes_the_result_set(tmp_path, capsys):
    out = tmp_path / "cd"
    code = main(["codesign", "--robot", ROBOT, *FLIGHT, *SMALL, "--estimator", "lowpass",
                 "--estimator-cutoff-hz", "30", "--verify", "2", "--out", str(out), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == (0 if data["best"] is not None else 1)
    for key in ("success_rate", "ci_low", "ci_high", "appendage_mass", "gear_ratio",
                "peak_shaft_torque", "peak_rotor_speed"):
        assert key in data["nominal"]
        assert key in data["units"]
    assert data["inputs"]["robot"]["source"] == "flag"
    assert data["inputs"]["mass_budget"] == {"value": 1.0, "unit": "kg", "source": "robot file"}
    assert data["inputs"]["samples"]["source"] == "flag"
    assert data["inputs"]["estimator"]["value"] == "lowpass"
    assert isinstance(data["warnings"], list)
    assert data["optimizer"]["evaluated"] <= 12
    assert len(read_table(out / "candidates.csv")) == data["optimizer"]["evaluated"]
    assert "log10_bandwidth" in data["optimizer"]["variables"]
    for record in (data["nominal"], data["best"]):
        if record is not None:
            for key in ("bandwidth", "kp", "kv", "estimator_type", "estimator_cutoff_hz"):
                assert key in record and key in data["units"]
    assert data["nominal"]["bandwidth"] == pytest.approx(10.0)  # the default loop
    # the sensor's rate noise while the bandwidth is searched: the nominal loop's sqrt(kp)
    assert data["inputs"]["rate_noise_scale"]["value"] == pytest.approx(10.0 / 0.2)
    assert any("--rate-noise-scale" in w for w in data["warnings"])
    assert (out / "pareto.png").read_bytes()[:4] == b"\x89PNG"
    assert read_manifest(out) is not None
    if data["best"] is not None:
        robot = load_robot(out / "best_robot.yaml")
        assert robot.appendage.m1 == pytest.approx(data["best"]["appendage_mass"])
        assert robot.estimator.type == "lowpass"
        v = data["verification"]
        assert v["samples"] == 2 and v["max_pitch_difference"] <= 1e-6
        assert v["verdict_mismatches"] == 0


def test_cli_codesign_exit_1_when_no_design_meets_the_target(tmp_path, capsys):
    """A 20 g budget cannot correct 8 deg: exit 1, a warning, no best_robot.yaml."""
    out = tmp_path / "cd"
    code = main(["codesign", "--robot", ROBOT, *FLIGHT, *SMALL, "--mass-budget", "0.02",
                 "--max-candidates", "8", "--population", "2", "--out", str(out), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1 and data["best"] is None
    assert any("no candidate met" in w for w in data["warnings"])
    assert data["inputs"]["mass_budget"]["source"] == "flag"
    assert not (out / "best_robot.yaml").exists() and (out / "candidates.csv").is_file()


@pytest.mark.parametrize("argv, flag", [
    (["--samples", "50"], "--samples"),
    (["--noise-levels", "0,0.01"], "--noise-levels"),
    (["--target-success", "1.5"], "--target-success"),
    (["--gear-range", "30,5"], "--gear-range"),
    (["--max-candidates", "1"], "--max-candidates"),
    (["--estimator-cutoff-hz", "-3", "--estimator", "lowpass"], "--estimator-cutoff-hz"),
    (["--catalog", "no_such_file.csv"], "--catalog"),
])
def test_cli_codesign_bad_flags_exit_2(argv, flag, tmp_path, capsys):
    out = tmp_path / "x"
    base = ["codesign", "--robot", ROBOT, *FLIGHT, "--samples", "100", "--target-success",
            "0.95", "--out", str(out), "--no-progress"]
    assert main(base + argv) == 2
    err = capsys.readouterr().err
    assert flag in err
    assert not out.exists()


def test_cli_codesign_needs_a_robot_and_a_flight_time(tmp_path, capsys):
    assert main(["codesign", "--out", str(tmp_path / "x")]) == 2
    assert "--robot" in capsys.readouterr().err
    assert main(["codesign", "--robot", ROBOT, "--out", str(tmp_path / "x")]) == 2
    assert "--flight-time" in capsys.readouterr().err


def test_cli_montecarlo_re_flies_best_robot_yaml_identically(tmp_path, capsys):
    """codesign's best_robot.yaml (its searched bandwidth in controller:, its cut-off in
    estimator:) flown by `montecarlo --robot` with the same uncertainty, loop and lift-off
    flags: the same successes and failure counts as the search reported. Bitwise at the same
    RK4 step (montecarlo's 0.25 ms, given to codesign as --max-step)."""
    out = tmp_path / "cd"
    flags = [*FLIGHT, "--samples", "100", "--seed", "4", "--noise-levels", "0.005",
             "--control-rate", "1000", "--rate-noise-scale", "50"]
    code = main(["codesign", "--robot", ROBOT, *flags, "--target-success", "0.95",
                 "--max-candidates", "10", "--population", "2", "--estimator", "lowpass",
                 "--estimator-cutoff-hz", "30", "--max-step", "0.00025", "--processes", "1",
                 "--no-progress", "--out", str(out), "--json"])
    best = json.loads(capsys.readouterr().out)["best"]
    assert code == 0 and best is not None
    robot = load_robot(out / "best_robot.yaml")
    assert robot.controller.bandwidth == best["bandwidth"]
    assert robot.estimator.cutoff_hz == best["estimator_cutoff_hz"]
    assert main(["montecarlo", "--robot", str(out / "best_robot.yaml"), *flags,
                 "--appendage", "tail", "--processes", "1", "--no-progress",
                 "--out", str(tmp_path / "mc"), "--json"]) in (0, 1)
    data = json.loads(capsys.readouterr().out)
    stats = data["statistics"][0]
    assert data["inputs"]["bandwidth"] == {"value": best["bandwidth"], "unit": "1",
                                           "source": "robot file"}
    assert stats["successes"] == best["successes"]
    for key in ("motor_envelope_exceeded", "pitch_out_of_tolerance", "rate_out_of_tolerance"):
        assert stats[key] == best[key]
