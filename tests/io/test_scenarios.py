"""Maneuver scenarios as typed YAML (drake_tail.io.scenarios)."""
import math

import pytest

from drake_tail.drake.diagrams import default_simulator_config
from drake_tail.io.scenarios import ManeuverScenario, load_scenario
from drake_tail.model.params import ParameterError

DTHETA = math.radians(10)


def test_scenario_yaml(tmp_path):
    path = tmp_path / "wheel.yaml"
    path.write_text(
        "design: {appendage: wheel, m1: 2.0, I1: 0.125, l: 0.0, rho: 0.25, r: 0.0}\n"
        "controller: bang-bang\ndtheta_deg: 10.0\nduration: 0.2\n")
    scenario = load_scenario(filename=str(path))
    assert isinstance(scenario, ManeuverScenario) and scenario.design.appendage == "wheel"
    s = scenario.simulate(simulator_config=default_simulator_config()).summary()
    assert s["body_rotation"] == pytest.approx(DTHETA, abs=1e-9)
    with pytest.raises(ParameterError, match="gains"):
        load_scenario(data="gains: 3\n")
    with pytest.raises(ParameterError, match="m1 = -1"):
        load_scenario(data="design: {m1: -1.0}\n")
    with pytest.raises(ParameterError, match="controller"):
        load_scenario(data="controller: pid\n")
