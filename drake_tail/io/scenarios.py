"""Maneuvers as typed YAML documents, read with Drake's ``yaml_load_typed``."""

import math
from dataclasses import dataclass, field

from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import SimulatorConfig

from drake_tail.drake.diagrams import CONTROLLERS, default_simulator_config
from drake_tail.drake.maneuver import ManeuverResult, simulate
from drake_tail.model.params import ParameterError, TemplateParams, paper_tail

__all__ = ["ManeuverScenario", "load_scenario"]


@dataclass
class ManeuverScenario:
    """A maneuver as a typed YAML document (``yaml_load_typed``); angles in degrees.

    Example::

        design: {appendage: wheel, m1: 2.0, I1: 0.125, l: 0.0, rho: 0.25, r: 0.4}
        controller: body-angle
        dtheta_deg: 10.0
        duration: 0.2
        torque_limit: 5.0
    """

    design: TemplateParams = field(default_factory=paper_tail)
    controller: str = "body-angle"
    dtheta_deg: float = 10.0
    duration: float = 0.2
    q0_deg: float = 90.0
    body_rate: float = 0.0
    tail_sweep_deg: float = -180.0
    torque_limit: float | None = None
    settle_time: float | None = None
    simulator_config: SimulatorConfig = field(default_factory=default_simulator_config)

    def simulate(self, **overrides) -> ManeuverResult:
        """Run this scenario through :func:`drake_tail.drake.maneuver.simulate`."""
        kwargs = dict(params=self.design, controller=self.controller,
                      dtheta=math.radians(self.dtheta_deg), duration=self.duration,
                      q0=math.radians(self.q0_deg), body_rate=self.body_rate,
                      tail_sweep=math.radians(self.tail_sweep_deg),
                      torque_limit=self.torque_limit, settle_time=self.settle_time,
                      simulator_config=self.simulator_config)
        kwargs.update(overrides)
        return simulate(**kwargs)


def load_scenario(*, filename: "str | None" = None, data: "str | None" = None
                  ) -> ManeuverScenario:
    """Load a :class:`ManeuverScenario` with Drake's ``yaml_load_typed`` (unknown keys are an
    error; the design is validated)."""
    try:
        scenario = yaml_load_typed(schema=ManeuverScenario, filename=filename, data=data)
    except FileNotFoundError:
        raise ParameterError(f"scenario file {filename!r} does not exist",
                             field="scenario") from None
    except Exception as err:  # yaml syntax errors, schema errors (Drake raises several types)
        raise ParameterError(f"bad scenario YAML: {err}", field="scenario") from None
    scenario.design.validate()
    if scenario.controller not in CONTROLLERS:
        raise ParameterError(f"controller: unknown controller {scenario.controller!r}; "
                             f"accepted: {', '.join(CONTROLLERS)}", field="controller")
    return scenario
