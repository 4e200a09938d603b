"""One landing's logs and its verdict: :class:`LandingResult`.

**The verdict** (:meth:`LandingResult.failure_causes`, every cause in :data:`LANDING_CAUSES`;
success needs none):

* ``no_touchdown``: nothing touched the ground;
* ``body_strike``: the body's box touched the ground at any time;
* ``tail_strike`` / ``wheel_strike``: the appendage (tail tip, wheel rim) touched the ground;
* ``bounce``: a foot that touched lost contact again later than ``bounce_grace`` (50 ms) after
  its own first contact;
* ``pitch`` / ``pitch_rate``: ``settle_time`` (0.5 s) after the first contact, |pitch| or
  |pitch rate| beyond its tolerance (10 deg, 0.5 rad/s; the ground is level, so upright is pitch 0);
* ``roll`` / ``roll_rate`` (a robot in 3D): the same for the roll, with the same tolerances;
* ``height``: the body frame (its CoM) below ``height_fraction`` (0.5) of its standing height at
  any time after the first contact;
* ``foot_slip``: a foot's material point slid farther than ``slip_tolerance`` (5 cm) while in
  contact;
* ``foot_force``: a foot's normal force beyond ``max_foot_force`` robot weights;
* ``joint_torque``: a leg joint's PD asked for more than its effort limit (Drake clamped it:
  the landing needed stronger legs);
* ``motor`` / ``hinge``: the appendage's motor left its envelope (a request was clipped) or the
  hinge left its range.

Forces are Drake's ``ContactResults`` (summarized each step by
:class:`~drake_tail.drake.legged.systems.LandingSupervisor`); torques the plant's
``net_actuation`` (after Drake's clamp at the effort limit).

One verdict for every robot: the planar quadruped's two feet and four leg joints are the
defaults of ``feet``, ``joint_names`` and ``contact_columns``; the full 3D robot
(:mod:`drake_tail.drake.robot_model.full_landing`) logs its own feet and joints in the same
columns (:func:`~drake_tail.drake.legged.systems.contact_columns`) and adds its roll.
"""

import math
from dataclasses import dataclass

import numpy as np

from drake_tail.drake.legged.scenario import LandingScenario
from drake_tail.drake.legged.systems import CONTACT_COLUMNS
from drake_tail.drake.motor import CLIP_REPORT_RTOL
from drake_tail.model.actuator import exceeds_envelope
from drake_tail.model.legs import LEG_JOINTS
from drake_tail.model.robot_hardware import HINGE_RANGE_TOL

__all__ = ["LANDING_CAUSES", "LANDING_UNITS", "LandingResult", "appendage_limits"]

LANDING_CAUSES = ("no_touchdown", "body_strike", "tail_strike", "wheel_strike", "bounce",
                  "pitch", "pitch_rate", "roll", "roll_rate", "height", "foot_slip",
                  "foot_force", "joint_torque", "motor", "hinge")

#: Units of the numeric fields of :meth:`LandingResult.summary`.
LANDING_UNITS = {
    "first_contact_time": "s", "flight_time": "s", "settle_time": "s",
    "touchdown.pitch": "rad", "touchdown.pitch_rate": "rad/s", "touchdown.hinge": "rad",
    "touchdown.hinge_rate": "rad/s", "touchdown.com_height": "m",
    "peak_foot_force": "N", "peak_foot_force_weights": "robot weights",
    "peak_joint_torque": "N m", "joint_torque_limits": "N m", "final_normal_force": "N",
    "weight": "N", "mass": "kg", "final_pitch": "rad", "final_pitch_rate": "rad/s",
    "final_height": "m", "min_height_after_contact": "m", "standing_height": "m",
    "foot_slip": "m", "peak_hinge_torque": "N m", "max_penetration": "m",
    "momentum_drift_flight": "kg m^2/s",
    "momentum_scale": "kg m^2/s", "energy_excess": "J", "wall_time": "s",
    "time_step": "s", "mu": "1", "pitch_tolerance": "rad", "rate_tolerance": "rad/s",
    "slip_tolerance": "m", "max_foot_force": "robot weights",
    "final_roll": "rad", "final_roll_rate": "rad/s",
}


@dataclass
class LandingResult:
    """Time series (one row per plant step, SI) and read-outs of one landing.

    ``contact`` has the columns ``contact_columns`` (default
    :data:`~drake_tail.drake.legged.systems.CONTACT_COLUMNS`); ``leg_torque`` (N, n) and
    ``leg_desired`` (N, 2 n) follow ``joint_names`` (default
    :data:`~drake_tail.model.legs.LEG_JOINTS`), ``foot_slip`` ``feet``; ``roll`` and
    ``roll_rate`` (a 3D robot's, else None) enter the verdict like the pitch;
    ``hinge_torque`` is the torque the plant applied at the hinge (zeros without an
    appendage); ``energy`` the mechanical energy [J] and
    ``actuator_work`` the actuators' cumulative work [J] since lift-off; ``hinge_inertia`` the
    appendage's inertia about the hinge ``I1 + m1 l^2`` [kg m^2] (0 without an appendage).
    """

    scenario: LandingScenario
    appendage: str
    robot_mass: float
    standing_height: float
    flight_time: float
    first_contact_time: "float | None"
    time: np.ndarray
    x: np.ndarray
    z: np.ndarray
    theta: np.ndarray
    thetadot: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    leg_q: np.ndarray
    leg_v: np.ndarray
    com: np.ndarray
    momentum: np.ndarray
    energy: np.ndarray
    actuator_work: np.ndarray
    contact: np.ndarray
    leg_torque: np.ndarray
    leg_desired: np.ndarray
    hinge_request: np.ndarray
    hinge_torque: np.ndarray
    foot_slip: tuple
    torque_limits: tuple
    feet: tuple = ("front_foot", "hind_foot")
    joint_names: tuple = LEG_JOINTS
    contact_columns: tuple = CONTACT_COLUMNS
    roll: "np.ndarray | None" = None
    roll_rate: "np.ndarray | None" = None
    motor_envelope_exceeded: bool = False
    hinge_in_range: bool = True
    wall_time: float = 0.0
    hinge_inertia: float = 0.0
    #: The state at the first contact (the continuous flight's witnessed instant): ``time``
    #: [s], ``pitch`` [rad], ``pitch_rate`` [rad/s], ``hinge`` [rad], ``hinge_rate`` [rad/s],
    #: ``com_height`` [m], ``momentum`` about the CoM [kg m^2/s]; ``None`` without a contact.
    touchdown_state: "dict | None" = None

    # ---------------------------------------------------------------- read-outs
    @property
    def weight(self) -> float:
        """The robot's weight [N]."""
        return self.robot_mass * 9.81

    def _col(self, name: str) -> int:
        return self.contact_columns.index(name)

    def _after_contact(self) -> np.ndarray:
        if self.first_contact_time is None:
            return np.zeros(len(self.time), dtype=bool)
        return self.time >= self.first_contact_time - 1e-12

    def contact_index(self) -> "int | None":
        """The first log row at or after the first contact."""
        if self.first_contact_time is None:
            return None
        return int(np.argmax(self._after_contact()))

    def contact_order(self) -> list:
        """The roles (the feet, ``body``, ``appendage``) in the order of their first contact
        (ties in the order of that list)."""
        firsts = []
        for role in (*self.feet, "body", "appendage"):
            touching = np.nonzero(self.contact[:, self._col(f"{role}_contacts")] > 0)[0]
            if touching.size:
                firsts.append((touching[0], role))
        return [role for _, role in sorted(firsts, key=lambda item: item[0])]

    def touched(self, role: str) -> bool:
        return bool(np.any(self.contact[:, self._col(f"{role}_contacts")] > 0))

    def bounced(self) -> bool:
        """A foot that touched lost contact later than ``bounce_grace`` after its own first
        contact."""
        grace = self.scenario.bounce_grace
        for role in self.feet:
            touching = self.contact[:, self._col(f"{role}_contacts")] > 0
            if not touching.any():
                continue
            first = self.time[np.argmax(touching)]
            late = self.time > first + grace
            if np.any(late & ~touching):
                return True
        return False

    @property
    def peak_foot_force(self) -> float:
        """Largest normal force of one foot [N]."""
        return float(np.max(self.contact[:, [self._col(f"{foot}_normal") for foot in self.feet]],
                            initial=0.0))

    @property
    def peak_joint_torque(self) -> float:
        """Largest |leg joint torque| the plant applied [N m]."""
        return float(np.max(np.abs(self.leg_torque), initial=0.0))

    def clipped_joints(self) -> list:
        """The leg joints whose applied torque reached its effort limit (Drake's clamp)."""
        return [name for k, name in enumerate(self.joint_names)
                if np.any(np.abs(self.leg_torque[:, k]) >= self.torque_limits[k] * (1 - 1e-9))]

    @property
    def final_normal_force(self) -> float:
        """The feet's summed normal force at the end [N]."""
        return float(sum(self.contact[-1, self._col(f"{foot}_normal")] for foot in self.feet))

    @property
    def momentum_drift_flight(self) -> float:
        """Largest change of the angular momentum about the CoM before the first contact, the
        first contact's state included [kg m^2/s] (the continuous flight: its integrator's
        error, nothing else acts)."""
        flight = self.momentum[self._flight_rows()]
        drift = float(np.max(np.abs(flight - self.momentum[0])))
        if self.touchdown_state is not None:
            drift = max(drift, abs(self.touchdown_state["momentum"] - float(self.momentum[0])))
        return drift

    def _flight_rows(self) -> slice:
        k = self.contact_index()
        return slice(0, len(self.time) if k is None else max(k, 1))

    @property
    def momentum_scale(self) -> float:
        """The flight's momentum scale [kg m^2/s]: the larger of the lift-off momentum about
        the CoM and the appendage's peak momentum about the hinge ``(I1 + m1 l^2) max|qdot|``."""
        qdot = self.qdot[self._flight_rows()]
        return max(abs(float(self.momentum[0])),
                   self.hinge_inertia * float(np.max(np.abs(qdot), initial=0.0)))

    def energy_excess(self) -> float:
        """Largest ``E(t) - E(t_c) - W(t_c -> t)`` after the first contact ``t_c`` [J]: the
        energy the plant created beyond the actuators' work (<= 0 for a sound step)."""
        k = self.contact_index()
        if k is None:
            return 0.0
        gain = (self.energy[k:] - self.energy[k]) - (self.actuator_work[k:]
                                                     - self.actuator_work[k])
        return float(np.max(gain))

    def touchdown(self) -> dict:
        """Pitch, pitch rate, hinge angle and rate and CoM height at the first contact (the
        witnessed instant of :attr:`touchdown_state`; else the first log row after it)."""
        if self.touchdown_state is not None:
            return {key: self.touchdown_state[key] for key in
                    ("pitch", "pitch_rate", "hinge", "hinge_rate", "com_height")}
        k = self.contact_index()
        if k is None:
            return {"pitch": None, "pitch_rate": None, "hinge": None, "hinge_rate": None,
                    "com_height": None}
        return {"pitch": float(self.theta[k]), "pitch_rate": float(self.thetadot[k]),
                "hinge": float(self.q[k]), "hinge_rate": float(self.qdot[k]),
                "com_height": float(self.com[k, 1])}

    # ---------------------------------------------------------------- verdict
    def failure_causes(self) -> tuple:
        """The :data:`LANDING_CAUSES` this landing fails (module docstring)."""
        s = self.scenario
        if self.first_contact_time is None:
            return ("no_touchdown",)
        causes = []
        if self.touched("body"):
            causes.append("body_strike")
        if self.touched("appendage"):
            causes.append("wheel_strike" if self.appendage == "wheel" else "tail_strike")
        if self.bounced():
            causes.append("bounce")
        if not abs(self.theta[-1]) <= math.radians(s.pitch_tolerance_deg):
            causes.append("pitch")
        if not abs(self.thetadot[-1]) <= s.rate_tolerance:
            causes.append("pitch_rate")
        if self.roll is not None and not abs(self.roll[-1]) <= math.radians(
                s.pitch_tolerance_deg):
            causes.append("roll")
        if self.roll_rate is not None and not abs(self.roll_rate[-1]) <= s.rate_tolerance:
            causes.append("roll_rate")
        after = self._after_contact()
        if np.any(self.z[after] < s.height_fraction * self.standing_height):
            causes.append("height")
        if max(self.foot_slip) > s.slip_tolerance:
            causes.append("foot_slip")
        if self.peak_foot_force > s.max_foot_force * self.weight:
            causes.append("foot_force")
        if self.clipped_joints():
            causes.append("joint_torque")
        if self.motor_envelope_exceeded:
            causes.append("motor")
        if not self.hinge_in_range:
            causes.append("hinge")
        return tuple(causes)

    def success(self) -> bool:
        return not self.failure_causes()

    def summary(self) -> dict:
        """The outputs of ``drake-tail land --json`` (SI; ``units`` names each)."""
        s = self.scenario
        causes = self.failure_causes()
        after = self._after_contact()
        return {
            "success": not causes,
            "failure_causes": list(causes),
            "appendage": self.appendage,
            "flight_time": self.flight_time,
            "first_contact_time": self.first_contact_time,
            "contact_order": self.contact_order(),
            "touchdown": self.touchdown(),
            "peak_foot_force": self.peak_foot_force,
            "peak_foot_force_weights": self.peak_foot_force / self.weight,
            "peak_joint_torque": self.peak_joint_torque,
            "joint_torque_limits": dict(zip(self.joint_names, self.torque_limits)),
            "clipped_joints": self.clipped_joints(),
            "final_normal_force": self.final_normal_force,
            "weight": self.weight,
            "mass": self.robot_mass,
            "final_pitch": float(self.theta[-1]),
            "final_pitch_rate": float(self.thetadot[-1]),
            "final_roll": None if self.roll is None else float(self.roll[-1]),
            "final_roll_rate": None if self.roll_rate is None else float(self.roll_rate[-1]),
            "final_height": float(self.z[-1]),
            "min_height_after_contact": (float(np.min(self.z[after])) if after.any()
                                         else None),
            "standing_height": self.standing_height,
            "foot_slip": dict(zip(self.feet, self.foot_slip)),
            "body_strike": self.touched("body"),
            "appendage_strike": self.touched("appendage"),
            "bounce": self.bounced(),
            "peak_hinge_torque": float(np.max(np.abs(self.hinge_torque), initial=0.0)),
            "motor_envelope_exceeded": self.motor_envelope_exceeded,
            "hinge_in_range": self.hinge_in_range,
            "max_penetration": float(np.max(self.contact[:, self._col("max_depth")],
                                            initial=0.0)),
            "momentum_drift_flight": self.momentum_drift_flight,
            "momentum_scale": self.momentum_scale,
            "energy_excess": self.energy_excess(),
            "settle_time": s.settle_time,
            "time_step": s.plant.time_step,
            "contact_model": s.plant.contact_model,
            "discrete_contact_approximation": s.plant.discrete_contact_approximation,
            "mu": s.contact.mu,
            "leg_policy": s.leg_policy,
            "stance_policy": s.stance_policy,
            "pitch_tolerance": math.radians(s.pitch_tolerance_deg),
            "rate_tolerance": s.rate_tolerance,
            "slip_tolerance": s.slip_tolerance,
            "max_foot_force": s.max_foot_force,
            "wall_time": self.wall_time,
            "units": dict(LANDING_UNITS),
        }

    def timeseries(self) -> dict:
        """Columns for :func:`drake_tail.io.timeseries.write_timeseries` (SI)."""
        columns = {"time": self.time, "x": self.x, "z": self.z, "theta": self.theta,
                   "thetadot": self.thetadot, "q": self.q, "qdot": self.qdot,
                   "com_x": self.com[:, 0], "com_z": self.com[:, 1],
                   "momentum": self.momentum, "energy": self.energy,
                   "actuator_work": self.actuator_work, "hinge_torque": self.hinge_torque}
        if self.roll is not None:
            columns["roll"], columns["roll_rate"] = self.roll, self.roll_rate
        for k, name in enumerate(self.joint_names):
            columns[f"{name}_angle"] = self.leg_q[:, k]
            columns[f"{name}_torque"] = self.leg_torque[:, k]
        for k, name in enumerate(self.contact_columns):
            columns[name] = self.contact[:, k]
        return columns


def appendage_limits(fs, hinge_request, q, qdot) -> "tuple[bool, bool]":
    """``(envelope_exceeded, hinge_in_range)`` of a landing's appendage: whether any requested
    hinge torque [N m] lay outside the motor's envelope at the hinge rate ``qdot`` [rad/s] (or
    beyond the scenario's torque limit), and whether the hinge angle ``q`` [rad] stayed within
    ``fs``'s hinge range (with :data:`~drake_tail.model.robot_hardware.HINGE_RANGE_TOL` where it is
    enforced). ``fs`` is the landing's resolved
    :class:`~drake_tail.drake.flight_scenario.FlightScenario`."""
    envelope = False
    if fs.motor is not None:
        envelope = bool(np.any(exceeds_envelope(fs.motor, hinge_request, qdot,
                                                rtol=CLIP_REPORT_RTOL)))
    if fs.torque_limit is not None:
        envelope = envelope or bool(np.any(np.abs(hinge_request) > fs.torque_limit * (1 + 1e-12)))
    tol = HINGE_RANGE_TOL if fs.hinge_enforce else 0.0
    in_range = bool(np.all(q >= fs.q_min - tol) and np.all(q <= fs.q_max + tol))
    return envelope, in_range
