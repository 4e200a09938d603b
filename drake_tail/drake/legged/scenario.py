"""The landing's settings as one typed record, read with Drake's ``yaml_load_typed``
(:func:`drake_tail.io.yaml_typed.load_typed`): the discrete plant (``MultibodyPlantConfig``),
the simulator (``SimulatorConfig``), the contact material, the policies and the verdict's
tolerances.

Example (every key optional)::

    plant: {time_step: 0.001, contact_model: point, discrete_contact_approximation: lagged}
    contact: {mu: 0.8, point_stiffness: 1.0e6, dissipation: 50.0}
    simulator: {integration_scheme: runge_kutta3, accuracy: 1.0e-4, max_step_size: 0.001}
    settle_time: 0.5
    leg_policy: body
    stance_policy: hold
    pitch_tolerance_deg: 10.0
"""

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional

from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_tail.drake.legged.plant import ContactSettings
from drake_tail.model.constants import (
    CONTACT_MODELS,
    DEFAULT_TIME_STEP,
    LEG_POLICIES,
    STANCE_POLICIES,
)
from drake_tail.model.errors import DrakeTailError

__all__ = ["CONTACT_MODELS", "DEFAULT_TIME_STEP", "LandingScenario", "default_plant_config",
           "default_flight_integrator"]



def default_plant_config() -> MultibodyPlantConfig:
    """A discrete plant at :data:`DEFAULT_TIME_STEP` with point contact solved by SAP (the
    ``lagged`` approximation: SAP's convex solver with Hunt-Crossley dissipation)."""
    return MultibodyPlantConfig(time_step=DEFAULT_TIME_STEP, contact_model="point",
                                discrete_contact_approximation="lagged")


def default_flight_integrator() -> SimulatorConfig:
    """The flight phase's integrator: Drake's error-controlled RK3 at accuracy 1e-4, steps of
    at most 1 ms (the angular momentum about the CoM kept to ~1e-8 of its scale, the touchdown
    pitch to ~1e-9 rad of RK3's at 1e-6; tests/drake/test_landing.py)."""
    return SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-4,
                           max_step_size=1e-3, use_error_control=True)


@dataclass
class LandingScenario:
    """The landing's settings (SI; angles in degrees where the key says so).

    Attributes:
        plant: Drake's MultibodyPlantConfig (time step > 0; contact model in
            :data:`CONTACT_MODELS`; a SAP approximation: ``lagged``, ``similar`` or ``sap``).
        simulator: Drake's SimulatorConfig of the flight phase's continuous plant (default
            :func:`default_flight_integrator`; the stance's discrete plant steps at its own
            time step).
        contact: the ground's friction ``mu`` and the contact stiffness.
        settle_time: time after the first contact at which the settled state is judged [s].
        leg_policy: ``body`` (pose held in the body frame) or ``world`` (hips turned by the
            measured pitch).
        stance_policy: ``hold`` (the hinge held at its first-contact angle) or ``stabilize``
            (the flight's pitch controller kept on, driving the body pitch to the touchdown
            target through the motor's envelope).
        leg_transition: time [s] the legs take from the flight pose to the landing pose
            (default: half the flight time, at most 0.1 s).
        pitch_tolerance_deg, rate_tolerance: |pitch| [deg] and |pitch rate| [rad/s] allowed
            after settling.
        height_fraction: the body must stay above this fraction of its standing height.
        slip_tolerance: largest foot slip [m] (the foot's material point sliding on the
            ground while in contact).
        max_foot_force: largest foot normal force [robot weights].
        bounce_grace: a foot may lose contact only within this time after its first contact
            [s]; later, any loss of contact is a bounce.
    """

    plant: MultibodyPlantConfig = field(default_factory=default_plant_config)
    simulator: SimulatorConfig = field(default_factory=default_flight_integrator)
    contact: ContactSettings = field(default_factory=ContactSettings)
    settle_time: float = 0.5
    leg_policy: str = "body"
    stance_policy: str = "hold"
    leg_transition: Optional[float] = None
    pitch_tolerance_deg: float = 10.0
    rate_tolerance: float = 0.5
    height_fraction: float = 0.5
    slip_tolerance: float = 0.05
    max_foot_force: float = 10.0
    bounce_grace: float = 0.05

    def replace(self, **changes) -> "LandingScenario":
        return dataclasses.replace(self, **changes)

    def validate(self) -> "LandingScenario":
        """Raise :class:`DrakeTailError` naming the first bad setting."""
        p = self.plant
        if not (math.isfinite(p.time_step) and 1e-5 <= p.time_step <= 1e-2):
            raise DrakeTailError(f"plant.time_step = {p.time_step}: accepted range 1e-5 .. 1e-2 "
                                 "s (a discrete plant)", field="plant.time_step")
        if p.contact_model not in CONTACT_MODELS:
            raise DrakeTailError(f"plant.contact_model: {p.contact_model!r}; accepted: "
                                 f"{', '.join(CONTACT_MODELS)}", field="plant.contact_model")
        if p.discrete_contact_approximation not in ("lagged", "similar", "sap"):
            raise DrakeTailError(f"plant.discrete_contact_approximation: "
                                 f"{p.discrete_contact_approximation!r}; accepted: lagged, "
                                 "similar, sap (SAP's)",
                                 field="plant.discrete_contact_approximation")
        sim = self.simulator
        if not (math.isfinite(sim.accuracy) and 0 < sim.accuracy <= 0.1):
            raise DrakeTailError(f"simulator.accuracy = {sim.accuracy}: accepted range "
                                 "0 < accuracy <= 0.1 (the flight's integrator)",
                                 field="simulator.accuracy")
        if not (math.isfinite(sim.max_step_size) and 0 < sim.max_step_size <= 0.1):
            raise DrakeTailError(f"simulator.max_step_size = {sim.max_step_size}: accepted "
                                 "range 0 < step <= 0.1 s", field="simulator.max_step_size")
        self.contact.validate()
        if self.leg_policy not in LEG_POLICIES:
            raise DrakeTailError(f"leg_policy: {self.leg_policy!r}; accepted: "
                                 f"{', '.join(LEG_POLICIES)}", field="leg_policy")
        if self.stance_policy not in STANCE_POLICIES:
            raise DrakeTailError(f"stance_policy: {self.stance_policy!r}; accepted: "
                                 f"{', '.join(STANCE_POLICIES)}", field="stance_policy")
        for name, low, high in (("settle_time", 0.01, 10.0), ("pitch_tolerance_deg", 0.0, 90.0),
                                ("rate_tolerance", 0.0, 100.0), ("height_fraction", 0.0, 1.0),
                                ("slip_tolerance", 0.0, 10.0), ("max_foot_force", 0.0, 1e3),
                                ("bounce_grace", 0.0, 1.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high) or (
                    value == 0 and name not in ("bounce_grace", "height_fraction")):
                raise DrakeTailError(f"{name} = {value}: accepted range {low:g} .. {high:g}"
                                     + (" (> 0)" if low == 0 else ""), field=name)
        if self.leg_transition is not None and not (math.isfinite(self.leg_transition)
                                                    and 0 < self.leg_transition <= 10.0):
            raise DrakeTailError(f"leg_transition = {self.leg_transition}: accepted range "
                                 "0 < t <= 10 s", field="leg_transition")
        return self
