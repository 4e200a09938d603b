"""The result of one spatial simulation: :class:`SpatialResult` (numpy logs, SI units) and its
``summary()`` with every limit hit (clipping by the effort limit or the motor's envelope, the
tail's hinge range), plus the attitude helper :func:`rotation_vector`. The simulations are in
:mod:`drake_tail.drake.spatial_sim`.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RollPitchYaw, RotationMatrix

from drake_tail.drake.motor import CLIP_REPORT_RTOL, electrical_energy, motor_state_column
from drake_tail.model import spatial_kinematics as sk
from drake_tail.model.actuator import Motor, exceeds_envelope
from drake_tail.model.robot_hardware import HINGE_RANGE_TOL, HingeRange
from drake_tail.model.spatial_params import SpatialParams

__all__ = ["FEASIBLE_ATTITUDE_ERROR", "SUMMARY_UNITS", "SpatialResult", "rotation_vector"]

#: A run is ``feasible`` when its final attitude is within this angle [rad] of the target and no
#: request was clipped.
FEASIBLE_ATTITUDE_ERROR = 1e-4

#: The units of :meth:`SpatialResult.summary`'s numeric fields (its ``units`` block).
SUMMARY_UNITS = {
    "net_rotation_vector": "rad (rotation vector of R_WB(end) R_WB(0)^T, world frame)",
    "net_rotation_deg": "deg", "momentum_drift": "kg m^2/s", "initial_momentum": "kg m^2/s",
    "peak_torque": "N m", "peak_torques": "N m (applied, per actuator)",
    "peak_commanded_torque": "N m", "peak_commanded_torques": "N m (requested, per actuator)",
    "peak_hinge_rate": "rad/s", "peak_shape_rates": "rad/s (per joint)",
    "peak_rotor_speed": "rad/s", "peak_rotor_speeds": "rad/s (at the motor shaft, per joint)",
    "peak_currents": "A (per motor)", "energy": "J (all motors)",
    "final_attitude_error": "rad", "final_tail_direction_error": "rad", "simulated_time": "s",
    "wall_time": "s", "cone_angle": "rad", "period": "s", "duration": "s", "pitch": "rad",
    "yaw": "rad", "q0": "rad", "tilt_pitch": "rad", "tilt_yaw": "rad", "rotation_angle": "rad",
    "torque_limit": "N m", "cycles": "loops", "gear_ratio": "1",
    "reflected_inertia": "kg m^2 (per joint)", "hinge_angle_min": "rad (tail pitch joint)",
    "hinge_angle_max": "rad (tail pitch joint)", "q_min": "rad", "q_max": "rad",
    "motor": "SI at the motor shaft (N m, rad/s, kg m^2, N m/A, ohm, V, A)",
}


def rotation_vector(R) -> np.ndarray:
    """Axis x angle [rad] of a rotation matrix (Drake's AngleAxis), angle in [0, pi]."""
    angle_axis = RotationMatrix(np.asarray(R, dtype=float)).ToAngleAxis()
    return angle_axis.angle() * np.asarray(angle_axis.axis())


@dataclasses.dataclass
class SpatialResult:
    """Logs of one spatial simulation (numpy, SI units) and its summary.

    Attributes:
        kind: ``"cone"``, ``"reorientation"`` or ``"maneuver"``.
        params: the plant's design.
        time: sample times [s]; quaternion: R_WB as [qw, qx, qy, qz] per sample; shape, shape_rate:
            the appendage's joint angles [rad] and rates [rad/s]; torque: the applied actuation
            (the plant's net_actuation) [N m]; momentum: angular momentum about the system CoM in W
            [kg m^2/s]; com: system CoM [m].
        commanded_torque: the controller's request per actuator [N m] (before the motor's
            envelope and the effort limit).
        target: R_WB asked for at the end (None for a cone).
        wall_time: simulation wall time [s].
        torque_limit: the effort limit of every actuator [N m] (None: unlimited).
        motor: the motor and gearbox of every actuated joint (None: an ideal actuator).
        motor_state: the MotorSystem's log (N, 8 n), layout of
            :func:`~drake_tail.drake.motor.motor_state_column` (None without a motor).

    Columns of ``torque``, ``commanded_torque``, ``shape`` and ``shape_rate`` follow the
    actuators (tail2: yaw, pitch; wheels3: x, y, z).
    """

    kind: str
    params: SpatialParams
    time: np.ndarray
    quaternion: np.ndarray
    shape: np.ndarray
    shape_rate: np.ndarray
    torque: np.ndarray
    momentum: np.ndarray
    com: np.ndarray
    target: "np.ndarray | None" = None
    info: dict = dataclasses.field(default_factory=dict)
    wall_time: float = 0.0
    commanded_torque: "np.ndarray | None" = None
    torque_limit: "float | None" = None
    motor: "Motor | None" = None
    motor_state: "np.ndarray | None" = None
    hinge: "HingeRange | None" = None

    @property
    def hinge_range_exceeded(self) -> bool:
        """tail2: the tail's pitch joint (the planar hinge angle q) left :attr:`hinge`, the
        robot's hinge range, by more than
        :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL` [rad] (checked, not enforced: the
        plant has no stops); False without a range."""
        if self.hinge is None or self.params.appendage != "tail2":
            return False
        return not bool(np.all(self.hinge.contains(self.shape[:, 1], tol=HINGE_RANGE_TOL)))

    @property
    def gear_ratio(self) -> float:
        return 1.0 if self.motor is None else self.motor.gear_ratio

    @property
    def rotor_speed(self) -> np.ndarray:
        """Shaft speeds = gear_ratio x joint rates [rad/s] (the joint rates without a motor)."""
        return self.gear_ratio * self.shape_rate

    @property
    def saturated(self) -> bool:
        """Some request exceeded the effort limit ``torque_limit`` (so Drake clamped it)."""
        return bool(self.torque_limit is not None and np.any(
            np.abs(self.commanded_torque) > self.torque_limit * (1 + 1e-12)))

    @property
    def motor_envelope_exceeded(self) -> bool:
        """Some request left the motor's envelope at its joint's logged rate by more than
        :data:`~drake_tail.drake.motor.CLIP_REPORT_RTOL` of the joint stall torque (so the
        applied torque was clipped); without a motor, as in the planar
        :class:`~drake_tail.drake.maneuver_result.ManeuverResult`, :attr:`saturated`."""
        if self.motor is None:
            return self.saturated
        return bool(np.any(exceeds_envelope(self.motor, self.commanded_torque, self.shape_rate,
                                            rtol=CLIP_REPORT_RTOL)))

    @property
    def clipped(self) -> bool:
        """The applied torque was not what the controller asked for (:attr:`saturated` or
        :attr:`motor_envelope_exceeded`): the run is not the planned one."""
        return self.saturated or self.motor_envelope_exceeded

    def _electrical(self):
        """``(peak current per motor [A], energy drawn by all motors [J])``, or None each without
        the motor's electrical keys."""
        if self.motor is None or not self.motor.has_electrical or self.motor_state is None:
            return None, None
        n = self.torque.shape[1]
        current = [motor_state_column(self.motor_state, "current", j, n) for j in range(n)]
        energy = sum(electrical_energy(self.time, motor_state_column(
            self.motor_state, "electrical_power", j, n)) for j in range(n))
        return [float(np.max(np.abs(c))) for c in current], float(energy)

    def rotation(self, k: int) -> np.ndarray:
        """R_WB at sample ``k``."""
        q = self.quaternion[k]
        return RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()

    @property
    def net_rotation_vector(self) -> np.ndarray:
        """Rotation vector of R_WB(end) R_WB(0)^T, in W [rad]."""
        return rotation_vector(self.rotation(-1) @ self.rotation(0).T)

    @property
    def momentum_drift(self) -> float:
        """max_t |h(t) - h(0)| [kg m^2/s]."""
        return float(np.max(np.linalg.norm(self.momentum - self.momentum[0], axis=1)))

    def rpy(self) -> np.ndarray:
        """Roll, pitch, yaw [rad] of R_WB = Rz(yaw) Ry(pitch) Rx(roll) per sample (Drake)."""
        return np.array([RollPitchYaw(RotationMatrix(self.rotation(k))).vector()
                         for k in range(len(self.time))])

    def summary(self) -> dict:
        """Scalars and vectors of the run (radians, N m, rad/s, kg m^2/s, s)."""
        out = {
            "kind": self.kind,
            "simulated_time": float(self.time[-1]),
            "net_rotation_vector": self.net_rotation_vector.tolist(),
            "net_rotation_deg": float(math.degrees(np.linalg.norm(self.net_rotation_vector))),
            "momentum_drift": self.momentum_drift,
            "initial_momentum": float(np.linalg.norm(self.momentum[0])),
            "peak_torques": np.max(np.abs(self.torque), axis=0).tolist(),
            "peak_torque": float(np.max(np.abs(self.torque))),
            "peak_commanded_torques": np.max(np.abs(self.commanded_torque), axis=0).tolist(),
            "peak_commanded_torque": float(np.max(np.abs(self.commanded_torque))),
            "peak_shape_rates": np.max(np.abs(self.shape_rate), axis=0).tolist(),
            "peak_rotor_speeds": np.max(np.abs(self.rotor_speed), axis=0).tolist(),
            "peak_rotor_speed": float(np.max(np.abs(self.rotor_speed))),
            "torque_limit": self.torque_limit,
            "saturated": self.saturated,
            "motor_envelope_exceeded": self.motor_envelope_exceeded,
            "clipped": self.clipped,
            "motor": None if self.motor is None else dataclasses.asdict(self.motor),
            "gear_ratio": self.gear_ratio,
            "reflected_inertia": 0.0 if self.motor is None else self.motor.reflected_inertia,
            "wall_time": self.wall_time,
        }
        out["peak_currents"], out["energy"] = self._electrical()
        if self.target is not None:
            err = rotation_vector(self.target.T @ self.rotation(-1))
            out["final_attitude_error"] = float(np.linalg.norm(err))
        if self.params.appendage == "tail2":
            u0 = sk.tail_direction(*self.shape[0])
            u1 = sk.tail_direction(*self.shape[-1])
            out["final_tail_direction_error"] = float(
                math.atan2(np.linalg.norm(np.cross(u0, u1)), float(u0 @ u1)))
            out["peak_hinge_rate"] = float(np.max(np.abs(self.shape_rate[:, 1])))
            hinge = self.hinge or HingeRange()
            out.update(hinge_angle_min=float(np.min(self.shape[:, 1])),
                       hinge_angle_max=float(np.max(self.shape[:, 1])),
                       q_min=hinge.q_min if math.isfinite(hinge.q_min) else None,
                       q_max=hinge.q_max if math.isfinite(hinge.q_max) else None,
                       hinge_range_exceeded=self.hinge_range_exceeded)
        out.update(self.info)
        out["units"] = {k: v for k, v in SUMMARY_UNITS.items() if k in out}
        return out
