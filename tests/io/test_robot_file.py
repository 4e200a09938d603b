"""Robot files (drake_tail.io.robot_file): every documented key, the shipped files, and clear
errors naming the dotted key for bad keys and bad values."""
import dataclasses
import math

import pytest

from drake_tail.io.robot_file import SHIPPED_ROBOTS, load_robot, robot_yaml, shipped_robot
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import paper_tail, paper_wheel
from drake_tail.model.robot_design import SensorSpec

FULL = """
body: {m0: 12.0, I0: 0.35}
appendage: {type: tail, m1: 0.13, l: 0.5, I1: 0.001, r: 0.3}
hinge: {q_min_deg: -100.0, q_max_deg: 100.0, enforce: true}
motor: {stall_torque: 1.0, free_speed: 600.0, rotor_inertia: 1.0e-5, gear_ratio: 15.0,
        torque_constant: 0.1, resistance: 0.5, voltage: 30.0, peak_current: 10.0}
"""


def test_every_documented_key_is_read():
    robot = load_robot(data=FULL)
    p = robot.params()
    assert (p.appendage, p.m0, p.I0, p.m1, p.l, p.I1, p.r) == ("tail", 12.0, 0.35, 0.13, 0.5,
                                                               0.001, 0.3)
    hinge = robot.hinge_range()
    assert hinge.q_min == pytest.approx(math.radians(-100)) and hinge.enforce
    m = robot.motor_model()
    assert (m.stall_torque, m.free_speed, m.rotor_inertia, m.gear_ratio) == (1.0, 600.0, 1e-5, 15.0)
    assert (m.torque_constant, m.resistance, m.voltage, m.peak_current) == (0.1, 0.5, 30.0, 10.0)


def test_wheel_needs_no_l_or_I1():
    robot = load_robot(data="appendage: {type: wheel, m1: 1.0, rho: 0.12, r: 0.3}")
    p = robot.params()
    assert p.l == 0.0 and p.I1 == pytest.approx(1.0 * 0.12 ** 2)
    assert not robot.hinge_range().limited and robot.motor_model() is None


def test_shipped_robots_are_the_presets():
    assert set(SHIPPED_ROBOTS) >= {"paper_tail", "paper_wheel"}
    assert shipped_robot("paper_tail").params() == paper_tail()
    assert shipped_robot("paper_wheel").params() == paper_wheel()
    geared = shipped_robot("geared_tail")
    assert geared.motor_model().gear_ratio > 1


@pytest.mark.parametrize("text, key", [
    ("body: {m0: 12, mass: 3}", "body.mass"),
    ("bodyy: {m0: 12}", "bodyy"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5, lenght: 2}", "appendage.lenght"),
    ("motor: {stall_torque: 1, gear: 2}\nappendage: {type: tail, m1: 0.1, l: 0.5}", "motor.gear"),
    ("body: {m0: 1}\nbody: {m0: 2}", "body"),
    ("body: {m0: -12}\nappendage: {type: tail, m1: 0.1, l: 0.5}", "body.m0"),
    ("body: {I0: abc}", "body.I0"),
    ("appendage: {type: tail, m1: 0, l: 0.5}", "appendage.m1"),
    ("appendage: {type: tail, m1: 0.1}", "appendage.l"),
    ("appendage: {type: wheel, m1: 1.0}", "appendage.rho"),
    ("appendage: {type: wheel, m1: 1.0, rho: 0.1, l: 0.2}", "appendage.l"),
    ("appendage: {type: wheel, m1: 1.0, rho: 0.1, I1: 0.2}", "appendage.I1"),
    ("appendage: {type: tail, m1: 1.0, l: 0.3, rho: 0.1}", "appendage.rho"),
    ("appendage: {type: leg, m1: 1.0, l: 0.3}", "appendage.type"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nhinge: {q_min_deg: 10, q_max_deg: -10}",
     "hinge.q_min_deg"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nhinge: {enforce: 3}", "hinge.enforce"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nmotor: {gear_ratio: 0}", "motor.gear_ratio"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nmotor: {free_speed: .inf}", "motor.free_speed"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nmotor: {rotor_inertia: -1}",
     "motor.rotor_inertia"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nmotor: {peak_current: .nan}", "motor.peak_current"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nsensor: {gyro: 1}", "sensor.gyro"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nsensor: {rate_noise_scale: 1001}",
     "sensor.rate_noise_scale"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nsensor: {rate_noise_scale: -1}",
     "sensor.rate_noise_scale"),
    ("appendage: {type: tail, m1: 0.1, l: 0.5}\nsensor: {rate_noise_scale: abc}",
     "sensor.rate_noise_scale"),
])
def test_bad_keys_and_values_name_the_key(text, key):
    with pytest.raises(DrakeTailError) as err:
        load_robot(data=text)
    assert err.value.field == key
    assert key in str(err.value)


def test_the_sensor_section_reads_back_to_the_bit(tmp_path):
    text = "appendage: {type: tail, m1: 0.1, l: 0.5}\nsensor: {rate_noise_scale: 0}"
    assert load_robot(data=text).sensor.rate_noise_scale == 0.0  # a noise-free gyro
    scale = 100.0 / 3.0
    robot = dataclasses.replace(load_robot(data=text), sensor=SensorSpec(rate_noise_scale=scale))
    assert load_robot(data=robot_yaml(robot)).sensor.rate_noise_scale == scale
    assert load_robot(data=FULL).sensor is None


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(DrakeTailError, match="cannot read the robot file"):
        load_robot(tmp_path / "nope.yaml")


def test_robot_params_carry_the_reflected_inertia():
    geared = shipped_robot("geared_tail")
    assert geared.params().Jr == pytest.approx(15.0 ** 2 * 1.0e-5, rel=1e-14)
    assert geared.params().M22 == pytest.approx(0.13 * 12 / 12.13 * 0.25 + 15.0 ** 2 * 1.0e-5)
    assert shipped_robot("paper_tail").params().Jr == 0.0


def test_override_changes_dotted_keys_and_validates():
    geared = shipped_robot("geared_tail")
    robot = geared.override({"body.m0": 20.0, "motor.gear_ratio": 20.0, "hinge.enforce": True,
                             "appendage.l": None})
    assert robot.body.m0 == 20.0 and robot.motor.gear_ratio == 20.0
    assert robot.hinge_range().enforce and robot.appendage.l == 0.5
    assert geared.body.m0 == 12.0  # a copy
    wheel = geared.override({"appendage.type": "wheel", "appendage.rho": 0.2})
    assert wheel.params().appendage == "wheel" and wheel.params().l == 0.0
    new_motor = shipped_robot("paper_wheel").override({"motor.stall_torque": 2.0,
                                                       "motor.free_speed": 50.0})
    assert new_motor.motor_model().stall_torque == 2.0


@pytest.mark.parametrize("changes, key", [
    ({"motor.gear": 2.0}, "motor.gear"),
    ({"body.m0": -1.0}, "body.m0"),
    ({"motor.gear_ratio": -3.0}, "motor.gear_ratio"),
])
def test_override_errors_name_the_key(changes, key):
    with pytest.raises(DrakeTailError) as err:
        shipped_robot("geared_tail").override(changes)
    assert err.value.field == key


def test_a_new_motor_needs_its_line():
    with pytest.raises(DrakeTailError) as err:
        shipped_robot("paper_wheel").override({"motor.gear_ratio": 3.0})
    assert err.value.field in ("motor.stall_torque", "motor.free_speed")


def test_every_shipped_robot_carries_its_reflected_inertia():
    for name in SHIPPED_ROBOTS:
        robot = shipped_robot(name)
        motor = robot.motor_model()
        assert robot.params().Jr == (0.0 if motor is None else motor.reflected_inertia)


def test_model_section_paths_resolve_against_the_robot_file(tmp_path):
    (tmp_path / "sub").mkdir()
    robot_file = tmp_path / "sub" / "robot.yaml"
    robot_file.write_text(
        "body: {m0: 12.0, I0: 0.35}\n"
        "appendage: {type: tail, m1: 1.0, l: 0.5, I1: 0.0, r: 0.3}\n"
        "model: {path: ../robot.urdf, mount: [-0.3, 0, 0], flight_pose: {knee: -1.0},\n"
        "        package_paths: {vendor: ../meshes}}\n")
    robot = load_robot(robot_file)
    assert robot.model.path == str(tmp_path / "robot.urdf")
    assert robot.model.package_paths == {"vendor": str(tmp_path / "meshes")}
    assert robot.model.flight_pose == {"knee": -1.0} and robot.model.forward == "+x"
    assert robot.override({"motor.stall_torque": 1.0, "motor.free_speed": 60.0}).model \
        == robot.model
    for text, field in (("model: {path: r.urdf, forward: up}", "model.forward"),
                        ("model: {path: r.urdf, mount: [1, 2]}", "model.mount"),
                        ("model: {path: r.urdf, colour: red}", "model.colour"),
                        ("model: {mount: [0, 0, 0]}", "model.path")):
        with pytest.raises(DrakeTailError) as err:
            load_robot(data="body: {m0: 12.0, I0: 0.35}\n"
                            "appendage: {type: tail, m1: 1.0, l: 0.5, r: 0.3}\n" + text)
        assert err.value.field == field, (text, err.value)
