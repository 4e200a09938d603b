"""``drake-tail maneuver``: flags, JSON, YAML scenarios (flags override), errors, --plot, --html."""
import base64
import json
import math
import os
import re
import subprocess
import sys

import matplotlib.image
import numpy as np
import pytest

from drake_tail.cli import main
from drake_tail.drake.maneuver import simulate
from drake_tail.model.params import paper_tail, paper_wheel

SUMMARY_FIELDS = ("peak_torque", "peak_rotor_speed", "peak_power", "hinge_sweep", "body_rotation",
                  "final_body_angle_error", "momentum_drift", "saturated")


def run(capsys, *argv):
    """Run the CLI in-process; returns (exit code, stdout, stderr)."""
    try:
        code = main(["maneuver", *argv])
    except SystemExit as exit_:  # argparse's own errors
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv, code=0):
    got, out, err = run(capsys, "--json", *argv)
    assert got == code, err
    return json.loads(out)


def given(data, name):
    """The resolved value of input ``name`` (the ``inputs`` block: value, unit, source)."""
    return data["inputs"][name]["value"]


# ----------------------------------------------------------------------------- output
def test_json_fields_consistent_with_simulate(capsys):
    data = run_json(capsys)
    for key in SUMMARY_FIELDS:
        assert key in data, key
    assert data["parameters"] == paper_tail(0.4).as_dict()
    assert given(data, "controller") == "body-angle" and given(data, "dtheta_deg") == 10.0
    assert given(data, "duration") == 0.2 and given(data, "q0_deg") == 90.0
    assert given(data, "body_rate") == 0.0 and given(data, "torque_limit") is None
    assert "scenario" not in data["inputs"]
    assert {entry["source"] for entry in data["inputs"].values()} == {"default"}
    # The paper's maneuver: 10 deg body rotation at rest, tracked to integration accuracy.
    assert data["body_rotation"] == pytest.approx(math.radians(10.0), abs=1e-8)
    assert abs(data["final_body_angle_error"]) < 1e-8
    assert data["saturated"] is False
    assert data["simulated_time"] > 0.2  # slightly past the end (default settle time)
    reference = simulate().summary()
    for key in SUMMARY_FIELDS:
        assert data[key] == pytest.approx(reference[key], rel=1e-9, abs=1e-12), key


def test_human_table(capsys):
    code, out, err = run(capsys, "--controller", "bang-bang", "--duration", "0.1")
    assert code == 0, err
    assert "bang-bang" in out
    for name, unit in (("peak_torque", "N m"), ("peak_rotor_speed", "rad/s"), ("peak_power", "W"),
                       ("momentum_drift", "kg m^2/s")):
        assert re.search(rf"{name}\s+\S+ {re.escape(unit)}", out), (name, out)


def test_flags_reach_the_simulation(capsys):
    data = run_json(capsys, "--appendage", "wheel", "--controller", "tail-angle",
                    "--hinge-sweep-deg", "-90", "--duration", "0.1", "--q0-deg", "30",
                    "--torque-limit", "5", "--body-rate", "0.5", code=1)  # clipped
    assert data["parameters"] == paper_wheel(0.4).as_dict()
    assert data["controller"] == "tail-angle" and data["duration"] == 0.1
    assert data["torque_limit"] == 5.0 and data["saturated"] is True
    assert data["peak_torque"] <= 5.0 * (1 + 1e-9)
    assert data["initial_momentum"] == pytest.approx(
        float(paper_wheel(0.4).M11(math.radians(30.0))) * 0.5)
    assert given(data, "hinge_sweep_deg") == -90.0 and given(data, "q0_deg") == 30.0
    assert data["inputs"]["q0_deg"]["source"] == "flag"


# ----------------------------------------------------------------------------- scenarios
def test_scenario_with_flag_overrides(capsys, tmp_path):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("design: {appendage: tail, m1: 0.8, l: 0.45, r: 0.3}\n"
                        "controller: body-angle\n"
                        "dtheta_deg: 5.0\n"
                        "duration: 0.15\n"
                        "q0_deg: 80.0\n")
    data = run_json(capsys, "--scenario", str(scenario), "--dtheta-deg", "8", "--m1", "0.6")
    assert data["parameters"] == paper_tail(0.3).replace(m1=0.6, l=0.45).as_dict()
    assert given(data, "dtheta_deg") == 8.0  # flag wins
    assert given(data, "duration") == 0.15 and given(data, "q0_deg") == 80.0  # scenario
    assert data["inputs"]["q0_deg"]["source"] == "scenario"
    assert data["inputs"]["m1"]["source"] == "flag" and data["inputs"]["l"]["source"] == "scenario"
    assert given(data, "scenario") == str(scenario)
    assert data["body_rotation"] == pytest.approx(math.radians(8.0), abs=1e-8)
    assert data["duration"] == 0.15


def test_scenario_torque_limit_and_override(capsys, tmp_path):
    scenario = tmp_path / "limited.yaml"
    scenario.write_text("torque_limit: 20.0\nsettle_time: 0.01\n")
    data = run_json(capsys, "--scenario", str(scenario), code=1)  # clipped
    assert data["torque_limit"] == 20.0 and data["saturated"] is True
    assert data["simulated_time"] == pytest.approx(0.21)
    data = run_json(capsys, "--scenario", str(scenario), "--torque-limit", "none")
    assert data["torque_limit"] is None and data["saturated"] is False


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize("argv, message", [
    (["--m0", "-1"], "--m0 = -1"),
    (["--duration", "0"], "--duration"),
    (["--dtheta-deg", "nan"], "--dtheta-deg"),
    (["--torque-limit", "-3"], "--torque-limit"),
    (["--rho", "0.2"], "--rho"),
    (["--dtheta-deg", "abc"], "--dtheta-deg"),
    (["--controller", "sideways"], "--controller"),
    # A light, short tail far behind the CoM: the plan crosses the D* singularity
    # (docs/errata.md item 4).
    (["--m1", "0.1", "--l", "0.1", "--r", "0.5", "--dtheta-deg", "30"], "--dtheta-deg"),
])
def test_bad_flags_exit_2(capsys, tmp_path, argv, message):
    plot = tmp_path / "never.png"
    code, out, err = run(capsys, *argv, "--plot", str(plot))
    assert code == 2
    assert message in err
    assert "Traceback" not in err
    assert not plot.exists()  # nothing half-written
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("text, message", [
    ("dtheta_deg: 5\nwobble: 1\n", "wobble"),
    ("design: {m0: -2.0}\n", "design.m0 = -2"),
    ("controller: sideways\n", "controller"),
    ("duration: [1, 2\n", "bad scenario YAML"),
])
def test_bad_scenarios_exit_2(capsys, tmp_path, text, message):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    code, out, err = run(capsys, "--scenario", str(scenario))
    assert code == 2
    assert "--scenario" in err and message in err
    assert out == ""


def test_missing_scenario_exit_2(capsys, tmp_path):
    code, _, err = run(capsys, "--scenario", str(tmp_path / "nope.yaml"))
    assert code == 2 and "--scenario" in err and "no such file" in err


@pytest.mark.parametrize("flag, name", [("--plot", "x.png"), ("--html", "x.html")])
def test_bad_output_paths_exit_2(capsys, tmp_path, flag, name):
    code, _, err = run(capsys, flag, str(tmp_path / "missing" / name))
    assert code == 2 and flag in err and "does not exist" in err
    code, _, err = run(capsys, flag, str(tmp_path / "x.unknown"))
    assert code == 2 and flag in err and "unknown file type" in err


def test_console_exit_code(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "drake_tail.cli", "maneuver", "--I0", "0"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert "drake-tail maneuver: error: --I0 = 0" in proc.stderr


# ----------------------------------------------------------------------------- files
def test_plot_writes_png(capsys, tmp_path):
    path = tmp_path / "maneuver.png"
    code, out, err = run(capsys, "--plot", str(path), "--duration", "0.1")
    assert code == 0, err
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 400
    assert image.std() > 0.01
    assert f"wrote {path}" in out
    assert os.listdir(tmp_path) == ["maneuver.png"]


def _meshcat_commands(html: str):
    """The msgpack command blobs embedded in Meshcat's static HTML, decoded from base64."""
    return [base64.b64decode(blob) for blob in
            re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)]


def test_html_replay_contains_recording(capsys, tmp_path):
    from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat
    try:
        start_meshcat()
    except MeshcatUnavailable as err:
        pytest.skip(f"Meshcat cannot start here: {err}")
    path = tmp_path / "replay.html"
    data = run_json(capsys, "--html", str(path), "--duration", "0.1")
    assert data["outputs"]["html"] == str(path)
    html = path.read_text(encoding="utf-8")
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:500].lower()
    commands = _meshcat_commands(html)
    animations = [c for c in commands if b"set_animation" in c]
    assert len(animations) == 1, "the recording is embedded"
    assert b"tail" in animations[0] and b"body" in animations[0]
    assert os.listdir(tmp_path) == ["replay.html"]


def test_csv_is_on_a_uniform_grid(tmp_path, capsys):
    """--csv rows every --csv-dt (default: the log's own spacing), each signal interpolated;
    a negative --csv-dt exits 2 before anything runs."""
    from drake_tail.io.timeseries import read_timeseries
    path = tmp_path / "run.csv"
    code, _, err = run(capsys, "--duration", "0.1", "--csv", str(path), "--csv-dt", "0.002")
    assert code == 0, err
    data = read_timeseries(path)
    assert np.allclose(np.diff(data["time"]), 0.002, rtol=0, atol=1e-12)
    assert len(data["time"]) >= 50  # 0.1 s and the settling after it
    code, _, err = run(capsys, "--duration", "0.1", "--csv", str(tmp_path / "x.csv"),
                       "--csv-dt", "-1")
    assert code == 2 and "--csv-dt" in err and not (tmp_path / "x.csv").exists()
