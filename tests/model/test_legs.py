"""The robot file's ``legs`` section: defaults scaled from the body, strict keys, ranges."""

import pytest

from drake_tail.io.robot_file import load_robot
from drake_tail.model.errors import DrakeTailError

BASE = "body: {m0: 40.0, I0: 2.0}\nappendage: {type: tail, m1: 0.5, l: 0.5, I1: 0.0, r: 0.4}\n"


def test_default_legs_are_light_and_stated():
    legs = load_robot(data=BASE).legs_model()
    assert legs.mass == pytest.approx(0.075 * 40.0)  # 7.5 % of the body, as documented
    assert legs.thigh == legs.shank == pytest.approx(0.24)
    assert legs.hip_spacing == pytest.approx(0.64)


def test_legs_keys_override_and_are_checked():
    robot = load_robot(data=BASE + "legs: {thigh: 0.3, m_thigh: 2.0, "
                       "landing_pose: {front_hip_deg: -20.0}}\n")
    legs = robot.legs_model()
    assert legs.thigh == 0.3 and legs.m_thigh == 2.0
    assert robot.params().m0 == 40.0  # the body keeps its own mass
    for bad, field in (("legs: {thigh: -1.0}", "legs.thigh"),
                       ("legs: {landing_pose: {front_knee_deg: 170.0}}",
                        "legs.landing_pose.front_knee_deg"),
                       ("legs: {wings: 2}", "legs.wings")):
        with pytest.raises(DrakeTailError) as err:
            load_robot(data=BASE + bad + "\n")
        assert err.value.field == field
