"""The records of one planar maneuver: what it asks (:class:`ManeuverPlan`: controller, targets,
the plan, gains) and what happened (:class:`ManeuverResult`: the logs, their summary with every
limit hit, :data:`SUMMARY_UNITS`). The simulation is :mod:`drake_tail.drake.maneuver`.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from drake_tail.drake.controllers import Gains
from drake_tail.drake.motor import CLIP_REPORT_RTOL, MOTOR_STATE_NAMES, electrical_energy
from drake_tail.model.actuator import Motor, exceeds_envelope
from drake_tail.model.params import TemplateParams
from drake_tail.model.robot_hardware import HINGE_RANGE_TOL, HingeRange

__all__ = ["SUMMARY_UNITS", "ManeuverPlan", "ManeuverResult"]

#: The units of :meth:`ManeuverResult.summary`'s numeric fields (the ``units`` block of
#: ``--json``).
SUMMARY_UNITS = {
    "duration": "s", "simulated_time": "s", "initial_momentum": "kg m^2/s", "peak_torque": "N m",
    "peak_commanded_torque": "N m", "peak_shaft_torque": "N m", "peak_hinge_rate": "rad/s",
    "peak_rotor_speed": "rad/s", "peak_power": "W",
    "hinge_sweep": "rad", "body_rotation": "rad",
    "final_body_angle_error": "rad", "final_hinge_angle_error": "rad", "final_body_rate": "rad/s",
    "final_hinge_rate": "rad/s", "tracking_error": "rad", "momentum_drift": "kg m^2/s",
    "hinge_angle_min": "rad", "hinge_angle_max": "rad", "q_min": "rad", "q_max": "rad",
    "torque_limit": "N m", "gear_ratio": "1", "reflected_inertia": "kg m^2",
    "peak_current": "A", "energy": "J",
}


@dataclass
class ManeuverPlan:
    """What a maneuver asks, resolved: controller kind, targets, trajectories and gains."""

    controller: str
    duration: float
    theta0: float
    q0: float
    body_rate: float
    h0: float
    theta_target: "float | None"
    q_target: "float | None"
    trajectory: object = None
    gains: "Gains | None" = None
    bang_bang_torque: "float | None" = None


@dataclass
class ManeuverResult:
    """Time series (numpy arrays, SI units) and summary of one simulated maneuver.

    ``desired`` is the logged plan ``[y_d, ydot_d, yddot_d]`` (theta_d for body-angle control,
    q_d for tail-angle control; ``None`` for bang-bang). ``momentum`` (about the system CoM,
    [kg m^2/s]), ``com`` ([x, z], [m]) and ``com_velocity`` ([m/s]) are Drake's read-outs of the
    logged states (:meth:`~drake_tail.drake.plant.TemplateModel.readouts`).
    """

    params: TemplateParams
    plan: ManeuverPlan
    torque_limit: "float | None"
    time: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    thetadot: np.ndarray
    qdot: np.ndarray
    x: np.ndarray
    z: np.ndarray
    commanded_torque: np.ndarray
    applied_torque: np.ndarray
    momentum: np.ndarray
    com: np.ndarray
    com_velocity: "np.ndarray | None" = None
    desired: "np.ndarray | None" = None
    singular: "np.ndarray | None" = None
    wall_time: float = 0.0
    model_params: "TemplateParams | None" = None  # the controller's model (default: params)
    motor: "Motor | None" = None
    hinge: HingeRange = dataclasses.field(default_factory=HingeRange)
    motor_state: "np.ndarray | None" = None  # (N, 8), columns MOTOR_STATE_NAMES

    @property
    def power(self) -> np.ndarray:
        """Mechanical power at the hinge tau * qdot [W]."""
        return self.applied_torque * self.qdot

    @property
    def gear_ratio(self) -> float:
        return 1.0 if self.motor is None else self.motor.gear_ratio

    @property
    def rotor_speed(self) -> np.ndarray:
        """Motor shaft speed = gear_ratio x hinge rate [rad/s] (the hinge rate without a
        motor)."""
        return self.gear_ratio * self.qdot

    @property
    def current(self) -> "np.ndarray | None":
        """Motor current [A] (``None`` without the motor's electrical keys)."""
        if self.motor is None or not self.motor.has_electrical or self.motor_state is None:
            return None
        return self.motor_state[:, MOTOR_STATE_NAMES.index("current")]

    @property
    def motor_envelope_exceeded(self) -> bool:
        """The torque asked for left the motor's envelope at the measured speed (so the applied
        torque was clipped) by more than :data:`~drake_tail.drake.motor.CLIP_REPORT_RTOL` of the
        hinge stall torque at some logged sample; without a motor, the request exceeded the URDF
        effort limit."""
        if self.motor is not None:
            return bool(np.any(exceeds_envelope(self.motor, self.commanded_torque, self.qdot,
                                                rtol=CLIP_REPORT_RTOL)))
        return self.saturated

    @property
    def saturated(self) -> bool:
        """The request exceeded the URDF effort limit ``torque_limit``."""
        return bool(self.torque_limit is not None
                    and np.any(np.abs(self.commanded_torque) > self.torque_limit * (1 + 1e-12)))

    @property
    def hinge_range_exceeded(self) -> bool:
        """The hinge left its range by more than
        :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL` [rad]."""
        return not bool(np.all(self.hinge.contains(self.q, tol=HINGE_RANGE_TOL)))

    @property
    def hinge_stop_hit(self) -> bool:
        """An enforced hinge stop was reached (the hinge came within
        :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL` [rad] of a limit of an enforced
        range): the motion asked for went past it."""
        h = self.hinge
        if not (h.enforce and h.limited):
            return False
        return bool(np.min(self.q) <= h.q_min + HINGE_RANGE_TOL
                    or np.max(self.q) >= h.q_max - HINGE_RANGE_TOL)

    @property
    def energy(self) -> "float | None":
        """Electrical energy drawn over the run [J] (``None`` without electrical keys)."""
        if self.current is None:
            return None
        return electrical_energy(self.time,
                                 self.motor_state[:, MOTOR_STATE_NAMES.index("electrical_power")])

    def timeseries(self) -> dict:
        """The time history as columns for :func:`drake_tail.io.timeseries.write_timeseries`
        (SI units): time, theta, q, their rates, the plan, the torque asked for and applied, the
        rotor speed and (with the motor's electrical keys) current, voltage, electrical power
        and copper loss."""
        columns = {"time": self.time, "theta": self.theta, "q": self.q,
                   "thetadot": self.thetadot, "qdot": self.qdot}
        if self.desired is not None:
            key = "q_desired" if self.plan.controller == "tail-angle" else "theta_desired"
            columns[key] = self.desired[:, 0]
        columns.update(torque_request=self.commanded_torque, torque_applied=self.applied_torque,
                       rotor_speed=self.rotor_speed)
        if self.current is not None:
            for name in ("current", "voltage", "electrical_power", "copper_loss"):
                columns[name] = self.motor_state[:, MOTOR_STATE_NAMES.index(name)]
        return columns

    def summary(self) -> dict:
        """The fields of ``drake-tail maneuver --json`` (radians, N m, rad/s, W, kg m^2/s)."""
        plan = self.plan
        if plan.controller == "tail-angle":
            tracking = float(np.max(np.abs(self.q - self.desired[:, 0])))
        elif plan.controller == "body-angle":
            tracking = float(np.max(np.abs(self.theta - self.desired[:, 0])))
        else:
            tracking = None
        hinge_sweep = float(self.q[-1] - self.q[0])
        current = self.current
        return {
            "controller": plan.controller,
            "duration": plan.duration,
            "simulated_time": float(self.time[-1]),
            "initial_momentum": plan.h0,
            "peak_torque": float(np.max(np.abs(self.applied_torque))),
            "peak_commanded_torque": float(np.max(np.abs(self.commanded_torque))),
            "peak_shaft_torque": float(np.max(np.abs(self.applied_torque))) / self.gear_ratio,
            "peak_hinge_rate": float(np.max(np.abs(self.qdot))),
            "peak_rotor_speed": float(np.max(np.abs(self.rotor_speed))),
            "peak_power": float(np.max(np.abs(self.power))),
            "hinge_sweep": hinge_sweep,
            "body_rotation": float(self.theta[-1] - self.theta[0]),
            "final_body_angle_error": (None if plan.theta_target is None
                                       else float(self.theta[-1] - plan.theta_target)),
            "final_hinge_angle_error": (None if plan.q_target is None
                                        else float(self.q[-1] - plan.q_target)),
            "final_body_rate": float(self.thetadot[-1]),
            "final_hinge_rate": float(self.qdot[-1]),
            "tracking_error": tracking,
            "momentum_drift": float(np.max(np.abs(self.momentum - self.momentum[0]))),
            "hinge_angle_min": float(np.min(self.q)),
            "hinge_angle_max": float(np.max(self.q)),
            "q_min": self.hinge.q_min if math.isfinite(self.hinge.q_min) else None,
            "q_max": self.hinge.q_max if math.isfinite(self.hinge.q_max) else None,
            "hinge_range_enforced": bool(self.hinge.enforce and self.hinge.limited),
            "hinge_range_exceeded": self.hinge_range_exceeded,
            "hinge_stop_hit": self.hinge_stop_hit,
            "torque_limit": self.torque_limit,
            "saturated": self.saturated,
            "motor": None if self.motor is None else dataclasses.asdict(self.motor),
            "gear_ratio": self.gear_ratio,
            "reflected_inertia": float(self.params.Jr),
            "motor_envelope_exceeded": self.motor_envelope_exceeded,
            "peak_current": None if current is None else float(np.max(np.abs(current))),
            "energy": self.energy,
            "singular": self._touched_singularity(),
            "units": dict(SUMMARY_UNITS),
        }

    def _touched_singularity(self) -> bool:
        """The body-angle controller met its D* singularity: flagged at a logged sample, or
        M12(q) of the controller's model changed sign between two samples."""
        if self.plan.controller != "body-angle":
            return False
        if self.singular is not None and np.any(self.singular > 0.5):
            return True
        m12 = (self.model_params or self.params).M12(self.q)
        return bool(np.any(np.sign(m12[1:]) != np.sign(m12[:-1])))
