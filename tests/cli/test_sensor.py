"""The robot file's ``sensor:`` section (``rate_noise_scale`` [1/s]): read by ``flight``,
``montecarlo`` and ``codesign`` (``--rate-noise-scale`` overrides it; the ``inputs`` block names
the source), refused with exit 2 naming ``sensor.rate_noise_scale`` when out of range."""

import dataclasses
import json

import pytest

from drake_tail.cli import main
from drake_tail.io.robot_file import load_robot, shipped_robot, shipped_robot_path, write_robot
from drake_tail.io.tables import read_table
from drake_tail.model.robot_design import SensorSpec

#: A scale that no short decimal writes: the YAML round trip must keep it to the bit.
SCALE = 200.0 / 3.0
FLIGHT = ["--flight-time", "0.08", "--pitch-error-deg", "5", "--q0-deg", "-30",
          "--noise", "0.01", "--control-rate", "1000", "--seed", "3"]


def _robot_file(path, scale):
    robot = shipped_robot("tail_12kg")
    if scale is not None:
        robot = dataclasses.replace(robot, sensor=SensorSpec(rate_noise_scale=scale))
    return str(write_robot(robot, path))


def _flight(capsys, tmp_path, name, robot, *extra):
    csv = tmp_path / f"{name}.csv"
    code = main(["flight", "--robot", robot, *FLIGHT, *extra, "--csv", str(csv), "--json"])
    assert code in (0, 1)
    return json.loads(capsys.readouterr().out), csv.read_bytes()


def test_the_files_rate_noise_scale_is_the_flags_to_the_bit(capsys, tmp_path):
    """The file's sensor.rate_noise_scale flies the flag's noise: the logged torque requests
    (which the measured rates drive) are byte for byte the same; another scale changes them."""
    assert load_robot(_robot_file(tmp_path / "s.yaml", SCALE)).sensor.rate_noise_scale == SCALE
    plain = _robot_file(tmp_path / "plain.yaml", None)
    flag, flag_log = _flight(capsys, tmp_path, "flag", plain, "--rate-noise-scale", repr(SCALE))
    file, file_log = _flight(capsys, tmp_path, "file", _robot_file(tmp_path / "s.yaml", SCALE))
    assert flag["inputs"]["rate_noise_scale"] == {"value": SCALE, "unit": "1/s",
                                                  "source": "flag"}
    assert file["inputs"]["rate_noise_scale"] == {"value": SCALE, "unit": "1/s",
                                                  "source": "robot file"}
    assert file_log == flag_log
    assert file["touchdown_pitch_error"] == flag["touchdown_pitch_error"]
    other, other_log = _flight(capsys, tmp_path, "other",
                               _robot_file(tmp_path / "o.yaml", 2 * SCALE))
    assert other_log != file_log
    requests = [r["torque_request [N m]"] for r in read_table(tmp_path / "other.csv")]
    assert requests != [r["torque_request [N m]"] for r in read_table(tmp_path / "file.csv")]
    # the default: the flown loop's sqrt(kp), bandwidth 10 over the 0.08 s maneuver
    default, _ = _flight(capsys, tmp_path, "default", plain)
    assert default["inputs"]["rate_noise_scale"]["source"] == "default"
    assert default["inputs"]["rate_noise_scale"]["value"] == pytest.approx(10.0 / 0.08)


def test_montecarlo_reads_the_sensor_and_the_flag_overrides_it(capsys, tmp_path):
    robot = _robot_file(tmp_path / "s.yaml", SCALE)
    base = ["montecarlo", "--robot", robot, *FLIGHT[:6], "--samples", "4", "--noise-levels",
            "0.01", "--processes", "1", "--no-progress", "--appendage", "tail", "--json"]
    runs = {}
    for name, extra in (("file", []), ("flag", ["--rate-noise-scale", "5"]),
                        ("same", ["--rate-noise-scale", repr(SCALE)])):
        assert main([*base, *extra, "--out", str(tmp_path / name)]) in (0, 1)
        runs[name] = json.loads(capsys.readouterr().out)
    assert runs["file"]["inputs"]["rate_noise_scale"] == {"value": SCALE, "unit": "1/s",
                                                          "source": "robot file"}
    assert runs["flag"]["inputs"]["rate_noise_scale"] == {"value": 5.0, "unit": "1/s",
                                                          "source": "flag"}
    rows = {name: read_table(tmp_path / name / "flights.csv") for name in runs}
    pitch = {name: [r["touchdown_pitch_error"] for r in table] for name, table in rows.items()}
    assert pitch["same"] == pitch["file"] and pitch["flag"] != pitch["file"]


@pytest.mark.parametrize("command", ["flight", "montecarlo", "codesign"])
@pytest.mark.parametrize("section, named", [
    ("sensor: {rate_noise: 50.0}", "sensor.rate_noise"),
    ("sensor: {rate_noise_scale: 5000.0}", "sensor.rate_noise_scale"),
    ("sensor: {rate_noise_scale: -1.0}", "sensor.rate_noise_scale"),
    ("sensor: {rate_noise_scale: .nan}", "sensor.rate_noise_scale"),
])
def test_a_bad_sensor_section_exits_2_naming_the_key(command, section, named, capsys,
                                                     tmp_path):
    text = shipped_robot_path("tail_12kg").read_text() + "\n" + section + "\n"
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "out"
    extra = [] if command == "flight" else ["--out", str(out), "--no-progress"]
    assert main([command, "--robot", str(bad), *FLIGHT[:6], *extra]) == 2
    err = capsys.readouterr().err
    assert named in err
    if named == "sensor.rate_noise":
        assert "rate_noise_scale" in err  # the accepted key
    else:
        assert "accepted" in err
    assert not out.exists()

