"""Maneuvers as typed YAML documents, read with Drake's ``yaml_load_typed``."""

import dataclasses
import math
import os
from dataclasses import dataclass, field

from pydrake.systems.analysis import SimulatorConfig

from drake_tail.drake.diagrams import CONTROLLERS
from drake_tail.drake.maneuver import maneuver_simulator_config, simulate
from drake_tail.drake.maneuver_result import ManeuverResult
from drake_tail.io.yaml_typed import YamlError, load_typed
from drake_tail.model import bounds
from drake_tail.model.params import ParameterError, TemplateParams, paper_tail

__all__ = ["ManeuverScenario", "load_scenario"]

_DESIGN_FIELDS = {f.name for f in dataclasses.fields(TemplateParams)}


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
    hinge_sweep_deg: float = -180.0
    torque_limit: float | None = None
    settle_time: float | None = None
    simulator_config: SimulatorConfig = field(default_factory=maneuver_simulator_config)

    def simulate(self, **overrides) -> ManeuverResult:
        """Run this scenario through :func:`drake_tail.drake.maneuver.simulate`."""
        kwargs = dict(params=self.design, controller=self.controller,
                      dtheta=math.radians(self.dtheta_deg), duration=self.duration,
                      q0=math.radians(self.q0_deg), body_rate=self.body_rate,
                      hinge_sweep=math.radians(self.hinge_sweep_deg),
                      torque_limit=self.torque_limit, settle_time=self.settle_time,
                      simulator_config=self.simulator_config)
        kwargs.update(overrides)
        return simulate(**kwargs)


def load_scenario(*, filename: "str | None" = None, data: "str | None" = None
                  ) -> ManeuverScenario:
    """Load a :class:`ManeuverScenario` with :func:`drake_tail.io.yaml_typed.load_typed` (Drake's
    ``yaml_load_typed`` after a strict read: unknown or duplicate keys are errors naming the
    dotted key; the design and the simulator settings are validated)."""
    if filename is not None and not os.path.lexists(filename):
        raise ParameterError(f"scenario file {filename!r} does not exist", field="scenario")
    # load_typed: a key given twice, an unknown key or a non-number is an error naming its
    # dotted key (then Drake's yaml_load_typed builds the object)
    try:
        scenario = load_typed(ManeuverScenario, filename=filename, data=data, what="scenario")
    except YamlError as err:
        field = "scenario" if err.field in (None, "filename") else err.field
        raise ParameterError(f"bad scenario YAML: {err}", field=field) from None
    except ParameterError as err:  # the design's own validation: name its key
        if err.field in _DESIGN_FIELDS:
            raise ParameterError(f"design.{err}", field=f"design.{err.field}") from None
        raise
    config = scenario.simulator_config
    for key in ("accuracy", "max_step_size"):
        value = getattr(config, key)
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"simulator_config.{key} = {value:g}: accepted range > 0",
                                 field=f"simulator_config.{key}")
    if config.target_realtime_rate < 0 or not math.isfinite(config.target_realtime_rate):
        raise ParameterError(f"simulator_config.target_realtime_rate = "
                             f"{config.target_realtime_rate:g}: accepted range >= 0",
                             field="simulator_config.target_realtime_rate")
    try:
        scenario.design.validate()
    except ParameterError as err:
        if err.field in _DESIGN_FIELDS:
            raise ParameterError(f"design.{err}", field=f"design.{err.field}") from None
        raise
    # the plausibility bounds (drake_tail.model.bounds), named by their keys
    bounds.check_design(scenario.design, name=lambda f: f"design.{f}", error=ParameterError)
    for key, field, degrees in (("duration", "duration", False),
                                ("settle_time", "settle_time", False),
                                ("dtheta_deg", "dtheta", True), ("q0_deg", "q0", True),
                                ("body_rate", "body_rate", False),
                                ("hinge_sweep_deg", "hinge_sweep", True),
                                ("torque_limit", "torque_limit", False)):
        value = getattr(scenario, key)
        if value is not None and not (key == "torque_limit" and math.isinf(value)):
            bounds.check(field, value, name=key, degrees=degrees, error=ParameterError)
    if scenario.controller not in CONTROLLERS:
        raise ParameterError(f"controller: unknown controller {scenario.controller!r}; "
                             f"accepted: {', '.join(CONTROLLERS)}", field="controller")
    return scenario
