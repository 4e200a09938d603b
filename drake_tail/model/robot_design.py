"""The robot file's design inputs beyond the hardware: the ``flight`` to fly (lift-off and
maneuver), the ``budget`` of the appendage a design may have, and the loop that flies it: the
``controller``'s gains, the ``sensor``'s noise and the ``estimator`` between the sensors and the
controller.

All optional: with a robot file nothing here defaults to the paper's cheetah (a missing lift-off
body rate is 0). Each section's keys are checked by
:meth:`drake_tail.model.robot.Robot.validate` (the flight's ``q0_deg`` against the hinge range,
hence there); :meth:`EstimatorSpec.validate` also serves the command line's estimator flags.
"""

from dataclasses import dataclass
from typing import Optional

from drake_tail.model import bounds
from drake_tail.model.constants import ESTIMATOR_TYPES
from drake_tail.model.robot_hardware import RobotError

__all__ = ["FlightSpec", "BudgetSpec", "ControllerSpec", "SensorSpec", "EstimatorSpec"]


@dataclass
class FlightSpec:
    """The robot's flight (all optional; SI, ``_deg`` keys in degrees): ``flight_time`` [s] or
    ``vz`` [m/s] (lift-off vertical CoM speed; give one), ``body_rate`` (lift-off pitch rate
    [rad/s], default 0), ``pitch_error_deg`` (lift-off pitch error to correct), ``q0_deg``
    (lift-off hinge angle, inside the hinge range; default
    :func:`~drake_tail.model.hinge_start.default_q0`) and ``maneuver_time`` [s] (at most the
    flight time)."""

    flight_time: Optional[float] = None
    vz: Optional[float] = None
    body_rate: Optional[float] = None
    pitch_error_deg: Optional[float] = None
    q0_deg: Optional[float] = None
    maneuver_time: Optional[float] = None


@dataclass
class BudgetSpec:
    """The appendage a design of this robot may have (all optional, > 0): ``m1_max`` [kg],
    ``l_max`` (a tail's CoM distance) [m], ``rho_max`` (a wheel's radius) [m], ``r_max`` (the
    hinge offset) [m]. ``drake-tail sweep --robot`` samples within it."""

    m1_max: Optional[float] = None
    l_max: Optional[float] = None
    rho_max: Optional[float] = None
    r_max: Optional[float] = None


@dataclass
class ControllerSpec:
    """The body-angle controller's gains: ``kp`` [1/s^2] and ``kv`` [1/s] (both, >= 0), or a
    ``bandwidth`` wn T (> 0, dimensionless: kp = (bandwidth / T)^2, kv = 2 bandwidth / T for a
    maneuver of T seconds); neither: the default bandwidth 10."""

    kp: Optional[float] = None
    kv: Optional[float] = None
    bandwidth: Optional[float] = None


@dataclass
class SensorSpec:
    """The robot's sensors: ``rate_noise_scale`` [1/s], the measured rates' noise std over the
    measured angles' (a flight's rate noise std is ``noise x rate_noise_scale``; within
    :data:`~drake_tail.model.bounds.BOUNDS`' ``rate_noise_scale``, 0 .. 1e3). Omitted: the
    flown loop's natural frequency sqrt(kp). ``drake-tail codesign`` writes it when it holds the
    rate noise at one value for every candidate (the searched loop must not buy a better
    gyro), so that ``drake-tail montecarlo --robot`` re-flies the design under the same noise;
    ``--rate-noise-scale`` overrides it."""

    rate_noise_scale: Optional[float] = None



@dataclass
class EstimatorSpec:
    """The state estimator between the sensors and the controller: ``type`` ``none``,
    ``lowpass`` (Drake's first-order low-pass filter of cut-off ``cutoff_hz`` [Hz] on every
    measured channel) or ``kalman`` (a discrete steady-state Kalman filter on the template's
    linearization, acceleration-noise std ``process_std`` [rad/s^2]); see
    :mod:`drake_tail.drake.estimator`."""

    type: str = "none"
    cutoff_hz: float = 50.0
    process_std: float = 200.0

    def validate(self, prefix: str = "estimator") -> "EstimatorSpec":
        """Raise :class:`~drake_tail.model.robot_hardware.RobotError` naming the first bad key
        (``estimator.cutoff_hz``)."""
        if self.type not in ESTIMATOR_TYPES:
            raise RobotError(f"{prefix}.type: {self.type!r}; accepted: "
                             f"{', '.join(ESTIMATOR_TYPES)}", field=f"{prefix}.type")
        for key in ("cutoff_hz", "process_std"):
            bounds.check(key, getattr(self, key), name=f"{prefix}.{key}", error=RobotError)
        return self

